"""Shared helpers of the grasping tests: the YCB test-mesh folder and small synthetic grasp sets."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from seqspa.grasping.database import GraspDatabase
from seqspa.se3 import pose, rotation_about

REPO = Path(__file__).resolve().parents[1]
YCB_DIR = Path(os.environ.get("SEQSPA_YCB_DIR", str(REPO.parent / "shared" / "ycb")))
YCB_OBJECTS = ("bleach_cleanser", "mustard_bottle", "potted_meat_can", "tomato_soup_can")


def small_build(seed: int, surface_points: int):
    """BuildSettings of a seeded build small enough for a test: 10 candidates, 10 kept, 2 lifts each."""
    from seqspa.grasping.build import BuildSettings
    from seqspa.grasping.evaluation import EvaluationSettings
    from seqspa.grasping.sampling import SamplingSettings

    return BuildSettings(
        seed=seed,
        n_evaluate=10,
        keep=10,
        sampling=SamplingSettings(n_surface_points=surface_points, seed=seed),
        evaluation=EvaluationSettings(n_trials=2),
    )


def ycb_mesh(name: str) -> Path:
    """Path of a real YCB mesh; skips the test when the folder is absent."""
    path = YCB_DIR / name / f"{name}.obj"
    if not path.is_file():
        pytest.skip(f"real YCB mesh {path} not found (set SEQSPA_YCB_DIR to the folder with the YCB meshes)")
    return path


def top_down(position, yaw: float = 0.0) -> np.ndarray:
    """A top-down grasp pose (z_G = -e_z) with the closing axis at ``yaw`` rad."""
    c, s = np.cos(yaw), np.sin(yaw)
    rotation = np.array([[-s, c, 0.0], [c, s, 0.0], [0.0, 0.0, -1.0]])
    return pose(rotation, position)


def synthetic_database(n_per_group: int = 6, seed: int = 0) -> GraspDatabase:
    """Grasps in well-separated groups (positions 5 cm apart, orientations 90 deg apart)."""
    rng = np.random.default_rng(seed)
    poses = []
    for group in range(4):
        center = np.array([0.05 * group, 0.0, 0.0])
        for _ in range(n_per_group):
            T = top_down(center + rng.normal(0.0, 0.002, 3), yaw=0.5 * np.pi * (group % 2))
            T[:3, :3] = rotation_about(rng.normal(size=3), np.radians(2.0)) @ T[:3, :3]
            poses.append(T)
    poses = np.array(poses)
    return database_of(poses, np.linspace(1.0, 0.6, len(poses)), opening_m=0.05)


def database_of(poses, rates, opening_m: float) -> GraspDatabase:
    """A grasp database of given poses (k, 4, 4) and success rates (k,), all opened to opening_m (m),
    from 20 trials each."""
    poses = np.asarray(poses, dtype=np.float64)
    rates = np.asarray(rates, dtype=np.float64)
    k = len(poses)
    return GraspDatabase(
        T_OG=poses,
        g=poses[:, :3, 3].copy(),
        axis=poses[:, :3, 1].copy(),
        u=np.zeros(k),
        l=np.full(k, opening_m),
        w=0.022,
        contacts=np.zeros((k, 2, 3)),
        cone_angle=np.zeros(k),
        success_rate=rates,
        successes=np.round(rates * 20).astype(np.int64),
        trials=np.full(k, 20, dtype=np.int64),
        candidate_index=np.arange(k, dtype=np.int64),
        metadata={},
    )


def cup_profile(radius: float, height: float, wall: float) -> np.ndarray:
    """(r, z) outline, m, of a straight cup (open at the top): revolve it about z for a closed solid."""
    return np.array(
        [
            [0.0, 0.0],
            [radius, 0.0],
            [radius, height],
            [radius - wall, height],
            [radius - wall, wall],
            [0.0, wall],
        ]
    )


def bowl_profile(radius: float, height: float, wall: float, n: int = 12) -> np.ndarray:
    """(r, z) outline, m, of a bowl: an elliptic shell from the foot to the rim and back inside."""
    t = np.linspace(0.0, 0.5 * np.pi, n)
    outer = np.column_stack([radius * np.sin(t), height * (1.0 - np.cos(t))])
    inner = np.column_stack(
        [(radius - wall) * np.sin(t[::-1]), wall + (height - wall) * (1.0 - np.cos(t[::-1]))]
    )
    return np.vstack([outer, inner])


def revolved(profile: np.ndarray, sections: int = 48):
    """The watertight solid of revolution of an (r, z) outline about z (a ``trimesh.Trimesh``)."""
    import trimesh

    return trimesh.creation.revolve(profile, sections=sections)
