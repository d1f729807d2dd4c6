"""Why a grasp build kept too few grasps: the step that lost them, the counts, what to try.

A build narrows its candidates step by step, and records how many survive each (the ``counts`` of
:class:`~seqspa.grasping.sampling.GraspCandidates` and of a database's metadata):

    surface_points -> ray_hits -> opening_fits -> antipodal        (surface pairs)
    -> orientations -> clear_of_support -> collision_free -> evaluated -> lifted -> kept   (grasps)

A pair becomes one grasp per rotation u about its axis (7 by default), so a pair count n stands for
n x rotations grasps. The step that lost the grasps is the first whose count, in grasps, falls below
the number required (k = 10, the pregrasp clusters an episode needs). :class:`GraspBuildError` names
it, lists the counts and says what to try.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from seqspa.decomposition import DecompositionSettings

PAIR_STEPS = ("surface_points", "ray_hits", "opening_fits", "antipodal")


@dataclass(frozen=True)
class FunnelStep:
    """One step of the build that can lose candidates.

    Attributes:
        key: its count's name in the counts dict.
        label: what the count counts (``"<n> <label>"`` reads as a sentence fragment).
        lost: what it means when this step lost the grasps.
        hint: what to try.
    """

    key: str
    label: str
    lost: str
    hint: str


CONCAVE_HINT = (
    "it was collided as its convex hull, which hides a concave object's inside, rims and handles: "
    "decompose it into convex parts (--decompose always; DecompositionSettings(mode='always'))"
)
PARTS_HINT = (
    "its {parts} convex parts may close gaps the fingers need: decompose finer (load it with "
    "load_mesh(..., decomposition=DecompositionSettings(threshold=0.02)) and build_database)"
)
CONCAVE_STEPS = ("collision_free", "lifted")
"""Steps a concave object loses its grasps at when its collision shape hides its rims and handles."""
CONVEX_FILL = DecompositionSettings().convex_fill
"""An object filling at least this fraction of its convex hull is treated as convex in the hints (the
YCB scans of the bottles, cans and boxes fill 84-94 %, a 8 cm cup with 6 mm walls 32 %)."""
FUNNEL = (
    FunnelStep(
        "surface_points",
        "surface points sampled",
        "too few surface points were sampled",
        "sample more (--surface-points / SamplingSettings.n_surface_points)",
    ),
    FunnelStep(
        "ray_hits",
        "found the other side",
        "rays from the surface inwards found no other side",
        "the mesh is open or its normals point inwards: close its holes or export it with outward normals",
    ),
    FunnelStep(
        "opening_fits",
        "pairs fit the stroke",
        "no surface pair fits the gripper's stroke",
        "the object is wider than the stroke everywhere (or thinner than the minimum opening): check the "
        "mesh scale (--units / units=), or use a smaller object",
    ),
    FunnelStep(
        "antipodal",
        "pairs antipodal",
        "no fitting pair lies inside the friction cone",
        "opposite surfaces are not parallel enough: a smoother (finer) mesh helps; "
        "SamplingSettings.friction_coefficient widens the cone",
    ),
    FunnelStep(
        "orientations",
        "grasps (pairs x rotations)",
        "too few grasps after the rotations about the contact axes",
        "sample more surface points (--surface-points)",
    ),
    FunnelStep(
        "clear_of_support",
        "keep the open gripper above the support",
        "the open gripper would hit the support plane",
        "the object is too flat to grasp from the side and too wide to grasp from above",
    ),
    FunnelStep(
        "collision_free",
        "keep the open gripper off the object",
        "the open gripper hits the object (its hull, or its convex parts) at the grasps that fit",
        "sample more surface points (--surface-points) to find more of the few that fit",
    ),
    FunnelStep(
        "evaluated",
        "evaluated in physics",
        "too few candidates were evaluated",
        "evaluate more (--candidates N, 0 = all)",
    ),
    FunnelStep(
        "lifted",
        "lifted in enough trials",
        "too few candidates passed the noisy lift test",
        "evaluate more candidates (--candidates, 0 = all) or sample more (--surface-points); check the "
        "mass (--mass)",
    ),
    FunnelStep("kept", "kept", "the build kept fewer (its --keep)", "raise --keep"),
)
STEPS = {step.key: step for step in FUNNEL}


class GraspBuildError(ValueError):
    """A grasp build that keeps fewer grasps than required (the object, not the call, is the cause).

    Attributes:
        object_name: the object.
        step: the :data:`FUNNEL` key of the step that lost the grasps.
        counts: the counts of every step that ran.
        required: the grasps the build had to keep.
    """

    def __init__(self, message: str, object_name: str, step: str, counts: Mapping[str, int], required: int):
        super().__init__(message)
        self.object_name = object_name
        self.step = step
        self.counts = dict(counts)
        self.required = required

    def __reduce__(self):
        """Pickle with every field (so the error crosses process pools intact)."""
        return (type(self), (str(self), self.object_name, self.step, self.counts, self.required))


def rotations_per_pair(counts: Mapping[str, int], default: int = 7) -> int:
    """Grasps per surface pair (the rotations u about the axis), from the counts when they tell."""
    pairs, grasps = counts.get("antipodal", 0), counts.get("orientations", 0)
    return max(1, round(grasps / pairs)) if pairs > 0 and grasps > 0 else default


def lost_step(counts: Mapping[str, int], required: int, rotations: int | None = None) -> str | None:
    """The first :data:`FUNNEL` step whose count, in grasps, is below ``required``; None if none is."""
    per_pair = rotations if rotations is not None else rotations_per_pair(counts)
    for step in FUNNEL:
        if step.key not in counts:
            continue
        grasps = counts[step.key] * (per_pair if step.key in PAIR_STEPS else 1)
        if grasps < required:
            return step.key
    return None


def format_counts(counts: Mapping[str, int]) -> str:
    """The funnel as one line: ``"10000 surface points sampled -> 9990 found the other side -> ..."``."""
    return " -> ".join(f"{counts[s.key]} {s.label}" for s in FUNNEL if s.key in counts)


def explain(
    object_name: str,
    counts: Mapping[str, int],
    required: int,
    kept: int = 0,
    detail: str = "",
    step: str | None = None,
    headline: str = "",
    fill: float | None = None,
    parts: int = 0,
) -> GraspBuildError:
    """The error of a build that keeps ``kept`` < ``required`` grasps.

    Args:
        object_name: the object.
        counts: the counts of the steps that ran.
        required: grasps the build must keep.
        kept: grasps it has (0 when it stopped before the physics).
        detail: a sentence about the failing step (e.g. the best success rate).
        step: the failing step, when the caller knows it; default :func:`lost_step`.
        headline: the first sentence; default "the grasp build keeps <kept> grasps, fewer than ...".
        fill: the object's hull fill (:attr:`~seqspa.objects.ObjectModel.fill`; None: unknown); a
            concave object gets a hint about its collision shape.
        parts: its convex parts (0: collided as its hull).
    """
    key = step or lost_step(counts, required) or "lifted"
    found = STEPS[key]
    first = headline or (
        f"object {object_name!r}: the grasp build keeps {kept} grasps, fewer than the {required} an "
        "episode needs"
    )
    hint = found.hint
    if key in CONCAVE_STEPS and (fill is None or fill < CONVEX_FILL):
        filled = "" if fill is None else f"the object fills {100 * fill:.0f} % of its convex hull: "
        hint += f"; {filled}" + (PARTS_HINT.format(parts=parts) if parts else CONCAVE_HINT)
    text = (
        f"{first}. Lost at step {key!r}: {found.lost}"
        + (f" ({detail})" if detail else "")
        + f". Counts: {format_counts(counts)}. Try: {hint}."
    )
    return GraspBuildError(text, object_name, key, counts, required)


def shortfall(object_name: str, counts: Mapping[str, int], n_grasps: int, required: int) -> str:
    """Why a stored database with ``n_grasps`` < ``required`` grasps cannot serve an episode.

    ``counts`` are its metadata's (possibly of an older build, without every step).
    """
    text = (
        f"it holds {n_grasps} grasps of {object_name!r}, fewer than the k = {required} pregrasps an "
        "episode needs"
    )
    known = {k: int(v) for k, v in counts.items() if isinstance(v, int | float)}
    if "lifted" not in known and {"evaluated", "dropped_low_success"} <= known.keys():
        known["lifted"] = known["evaluated"] - known["dropped_low_success"]  # older metadata
    key = lost_step(known, required) if known else None
    if key is not None:
        text += f"; its build lost them at step {key!r} ({STEPS[key].lost}; {format_counts(known)})"
    return text + ". Rebuild it with `seqspa grasps build`, which now fails with the cause and what to try"
