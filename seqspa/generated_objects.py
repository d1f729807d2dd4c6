"""The project's generated object models: the five YCB stand-ins and two concave objects.

The five (:data:`~seqspa.objects.OBJECT_NAMES`) are lofted rounded cross-sections with the YCB
dimensions of METHOD.md section 2.4 and the YCB masses; the mug and the bowl
(:data:`~seqspa.objects.CONCAVE_NAMES`) are solids of revolution with the YCB mug's and bowl's sizes
and masses, the mug's handle a chain of capsules united by manifold3d. ``python -m
seqspa.generated_objects --write assets/objects`` writes them (OBJ + JSON with the mass + URDF, and
for the concave ones their convex parts, also into ``assets/decompositions``), which is how
``assets/objects/`` was made.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from seqspa.decomposition import SHIPPED_RELPATH, DecompositionSettings, parts_file_name, write_parts
from seqspa.objects import (
    SHIPPED_NAMES,
    ObjectModel,
    import_trimesh,
    load_mesh,
    object_from_mesh,
    write_object,
)
from seqspa.robot_description import assets_dir


def _superellipse_ring(a: float, b: float, exponent: float, segments: int) -> NDArray[np.float64]:
    t = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    power = 2.0 / exponent
    return np.stack([a * np.sign(c) * np.abs(c) ** power, b * np.sign(s) * np.abs(s) ** power], axis=1)


def loft(
    rings: Sequence[tuple[float, float, float]], exponent: float, segments: int = 48
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A closed, watertight solid of stacked superellipse cross-sections.

    Args:
        rings: (z m, half width a along x m, half depth b along y m), bottom to top, z increasing.
        exponent: superellipse exponent (2: ellipse; larger: squarer, rounded corners).
        segments: vertices per ring.

    Returns:
        (vertices (n, 3) m, faces (m, 3)), outward winding.
    """
    if len(rings) < 2:
        raise ValueError("loft needs at least two rings")
    zs = [r[0] for r in rings]
    if any(z1 <= z0 for z0, z1 in zip(zs, zs[1:], strict=False)):
        raise ValueError("loft rings must have increasing z")
    vertices = []
    for z, a, b in rings:
        ring = _superellipse_ring(a, b, exponent, segments)
        vertices.append(np.column_stack([ring, np.full(segments, z)]))
    vertices.append(np.array([[0.0, 0.0, zs[0]], [0.0, 0.0, zs[-1]]]))
    v = np.vstack(vertices)
    faces = []
    n = segments
    for i in range(len(rings) - 1):
        for j in range(n):
            a0, a1 = i * n + j, i * n + (j + 1) % n
            b0, b1 = a0 + n, a1 + n
            faces += [(a0, a1, b1), (a0, b1, b0)]
    bottom, top = len(rings) * n, len(rings) * n + 1
    last = (len(rings) - 1) * n
    for j in range(n):
        faces.append((bottom, (j + 1) % n, j))
        faces.append((top, last + j, last + (j + 1) % n))
    return v, np.asarray(faces, dtype=np.int64)


def _bevelled(z0: float, z1: float, a: float, b: float, bevel: float) -> list[tuple[float, float, float]]:
    """Rings of a straight prism from z0 to z1 with a chamfer of ``bevel`` m at both ends."""
    k = 1.0 - bevel / min(a, b)
    return [(z0, a * k, b * k), (z0 + bevel, a, b), (z1 - bevel, a, b), (z1, a * k, b * k)]


def revolve(
    profile: Sequence[tuple[float, float]], segments: int = 64
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A closed, watertight solid of revolution about z.

    Args:
        profile: (r m, z m) points of the solid's half section, from the axis at the bottom
            (r = 0) round the outside to the axis at the top (r = 0), counter-clockwise seen from +y.
        segments: vertices per ring.

    Returns:
        (vertices (n, 3) m, faces (m, 3)), outward winding.
    """
    points = np.asarray(profile, dtype=np.float64)
    if len(points) < 3 or points[0, 0] != 0.0 or points[-1, 0] != 0.0 or np.any(points[1:-1, 0] <= 0):
        raise ValueError("revolve: the profile must start and end on the axis (r = 0) and leave it between")
    rings = points[1:-1]
    t = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    vertices = [np.column_stack([r * np.cos(t), r * np.sin(t), np.full(segments, z)]) for r, z in rings]
    vertices.append(np.array([[0.0, 0.0, points[0, 1]], [0.0, 0.0, points[-1, 1]]]))
    n, faces = segments, []
    for i in range(len(rings) - 1):
        for j in range(n):
            a0, a1 = i * n + j, i * n + (j + 1) % n
            faces += [(a0, a1, a1 + n), (a0, a1 + n, a0 + n)]
    bottom, top, last = len(rings) * n, len(rings) * n + 1, (len(rings) - 1) * n
    for j in range(n):
        faces.append((bottom, (j + 1) % n, j))
        faces.append((top, last + j, last + (j + 1) % n))
    return np.vstack(vertices), np.asarray(faces, dtype=np.int64)


MUG = {"radius": 0.040, "height": 0.082, "wall": 0.006, "bottom": 0.008, "handle_tube": 0.0065}
"""The generated mug, m: YCB 025_mug's 80 mm diameter and 82 mm height; ceramic-like 6 mm walls."""
BOWL = {"rim_radius": 0.0795, "foot_radius": 0.040, "height": 0.053, "wall": 0.006}
"""The generated bowl, m: YCB 024_bowl's 159 mm diameter and 53 mm height; 6 mm walls."""


def _mug_mesh():
    """A mug: a revolved cup with a D-shaped handle (a chain of capsules), united by manifold3d."""
    trimesh = import_trimesh()
    r, h, wall, bottom, tube = (MUG[k] for k in ("radius", "height", "wall", "bottom", "handle_tube"))
    cup = trimesh.Trimesh(
        *revolve(
            [
                (0.0, 0.0),
                (r - 0.003, 0.0),
                (r, 0.003),
                (r, h),
                (r - wall, h),
                (r - wall, bottom),
                (0.0, bottom),
            ]
        )
    )
    angles = np.linspace(-0.5 * np.pi, 0.5 * np.pi, 13)
    path = np.column_stack([r - 0.003 + 0.027 * np.cos(angles), 0.0 * angles, 0.044 + 0.025 * np.sin(angles)])
    pieces = [cup] + [
        trimesh.creation.cylinder(radius=tube, segment=[p0, p1], sections=16)
        for p0, p1 in zip(path[:-1], path[1:], strict=True)
    ]
    pieces += [
        trimesh.creation.icosphere(subdivisions=2, radius=tube).apply_translation(p) for p in path[1:-1]
    ]
    cavity = trimesh.creation.cylinder(
        radius=r - wall, segment=[(0, 0, bottom), (0, 0, h + 0.01)], sections=64
    )
    try:  # the handle's ends reach into the cup: cut the cavity out again
        return trimesh.boolean.difference(
            [trimesh.boolean.union(pieces, engine="manifold"), cavity], engine="manifold"
        )
    except (ImportError, ValueError) as error:  # pragma: no cover - manifold3d is a dependency
        raise ImportError("generating the mug needs manifold3d: pip install manifold3d") from error


def _bowl_profile(segments: int = 10) -> list[tuple[float, float]]:
    """The bowl's half section: a foot ring, a wall curving out to the rim, a rounded rim."""
    rim, foot, h, wall = (BOWL[k] for k in ("rim_radius", "foot_radius", "height", "wall"))
    s = np.linspace(0.0, 1.0, segments)
    outer = [(foot + (rim - foot) * np.sin(0.5 * np.pi * x), 0.004 + (h - 0.004) * x**1.5) for x in s]
    inner = [(max(ro - wall, 0.002), max(z, 0.006)) for ro, z in reversed(outer[1:])]
    return [(0.0, 0.0), (foot, 0.0), *outer, (rim - 0.5 * wall, h + 0.001), *inner[:-1], (0.0, 0.006)]


def _bottle(
    body_top: float, a: float, b: float, neck: list[tuple[float, float, float]], exponent: float
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A bottle: a body of half sizes a x b (m) with a 3 mm bottom chamfer up to body_top (m), then
    the shoulder / cap rings ``neck`` ((z, a, b), m)."""
    return loft(_bevelled(0.0, body_top, a, b, 0.003)[:-1] + neck, exponent=exponent, segments=64)


def _generated_shape(name: str) -> tuple[NDArray[np.float64], NDArray[np.int64], str]:
    """(vertices, faces, description) of a generated object, bottom at z = 0 (recentred later)."""
    trimesh = import_trimesh()
    if name == "sugar_box":  # 0.038 x 0.089 x 0.175 m box
        box = trimesh.creation.box(extents=(0.038, 0.089, 0.175))
        box.apply_translation((0.0, 0.0, 0.0875))
        return np.asarray(box.vertices), np.asarray(box.faces), "box 0.038 x 0.089 x 0.175 m"
    if name == "tomato_soup_can":  # cylinder 0.066 x 0.101 m, 2 mm chamfered rims
        v, f = loft(_bevelled(0.0, 0.101, 0.033, 0.033, 0.002), exponent=2.0, segments=64)
        return v, f, "cylinder diameter 0.066 x 0.101 m, chamfered rims"
    if name == "potted_meat_can":  # rounded rectangle 0.050 x 0.097, height 0.082 m
        v, f = loft(_bevelled(0.0, 0.082, 0.025, 0.0485, 0.002), exponent=6.0, segments=64)
        return v, f, "rounded box 0.050 x 0.097 x 0.082 m"
    if name == "mustard_bottle":  # oval body 0.050 x 0.085, shoulder, cap; 0.175 m tall
        neck = ((0.140, 0.022, 0.036), (0.150, 0.016, 0.024), (0.155, 0.012, 0.013), (0.172, 0.012, 0.012))
        v, f = _bottle(0.128, 0.025, 0.0425, [*neck, (0.175, 0.009, 0.009)], exponent=3.0)
        return v, f, "oval bottle 0.050 x 0.085 x 0.175 m with shoulder and cap"
    if name == "bleach_cleanser":  # rounded body 0.065 x 0.098, shoulder, cap; 0.250 m tall
        neck = ((0.205, 0.028, 0.038), (0.218, 0.020, 0.024), (0.224, 0.017, 0.017), (0.247, 0.017, 0.017))
        v, f = _bottle(0.190, 0.0325, 0.049, [*neck, (0.250, 0.014, 0.014)], exponent=4.0)
        return v, f, "rounded bottle 0.065 x 0.098 x 0.250 m with shoulder and cap"
    if name == "mug":
        mesh = _mug_mesh()
        return (
            np.asarray(mesh.vertices),
            np.asarray(mesh.faces),
            "mug diameter 0.080 x 0.082 m, 6 mm walls, D handle",
        )
    if name == "bowl":
        v, f = revolve(_bowl_profile(), segments=72)
        return v, f, "bowl diameter 0.159 x 0.053 m, 6 mm walls"
    raise ValueError(f"no generated model named {name!r}; known: {SHIPPED_NAMES}")


def generate_object(name: str, decomposition: DecompositionSettings | None = None) -> ObjectModel:
    """The project's generated stand-in for a YCB object (METHOD.md section 2.4 sizes, YCB mass)."""
    v, f, _ = _generated_shape(name)
    return object_from_mesh(v, f, name, None, center=True, source="generated", decomposition=decomposition)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Write the project's generated object models.")
    parser.add_argument("--write", type=Path, required=True, help="output folder (e.g. assets/objects)")
    parser.add_argument("names", nargs="*", default=list(SHIPPED_NAMES), help="objects (default: all)")
    args = parser.parse_args(argv)
    for name in args.names:
        _, _, description = _generated_shape(name)
        obj = generate_object(name, DecompositionSettings(mode="never"))
        paths = write_object(obj, args.write, description)
        loaded = load_mesh(paths["obj"], name=name, mass_kg=obj.mass_kg)  # the digest episodes will see
        if loaded.collision_parts and loaded.decomposition:  # ship the written mesh's parts in the cache
            write_object(loaded, args.write, description)
            shipped = assets_dir() / SHIPPED_RELPATH / parts_file_name(loaded.digest, loaded.decomposition)
            write_parts(loaded.collision_parts, shipped, f"seqspa convex parts of {name} ({loaded.digest})")
            print(shipped)
        print(paths["obj"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
