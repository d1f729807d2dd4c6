"""Planning requests as the loop makes them, and a versioned, pickle-free file of many (a corpus).

A :class:`PlanningRequest` holds everything one request of the SeqSPA loop used: the start state, the
target's prediction, the ranked pregrasps, every obstacle with its motion and clearances, the
observed boxes behind them, and the planner settings and stage timing of the method. Replaying it
(:mod:`seqspa.bench.planner` ``--corpus``) runs the same filter, planner call and grasp-stage check
on the same inputs, without the simulator.

File format (``.npz``, read with ``allow_pickle=False``): ``header``, a JSON text, and ``data``, one
float64 array. In the header every float array is ``{"@": offset, "shape": [...]}`` into ``data``;
scalars, strings and integer lists are plain JSON (Python floats round-trip exactly).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from seqspa.framework.grasp_stages import GraspPlan, StageTiming
from seqspa.framework.perception import predicted_pose, predicted_poses
from seqspa.planning.obstacles import Obstacle
from seqspa.planning.stage_check import GraspStageCheck
from seqspa.prediction import Motion

__all__ = [
    "CORPUS_FORMAT",
    "CORPUS_VERSION",
    "ObservedBox",
    "PlanningRequest",
    "call_groups",
    "load_requests",
    "method_calls",
    "save_requests",
]

CORPUS_FORMAT = "seqspa-request-corpus"
CORPUS_VERSION = 1
CALLS = ("all", "each", "first")
"""How a method calls the planner: every pregrasp in one call (``full``), one call per pregrasp in
rank order until one succeeds (``one_grasp``), or the best-ranked one only (controller modes)."""

Array = NDArray[np.float64]


def method_calls(config) -> str:
    """How a :class:`~seqspa.framework.methods.MethodConfig` calls the planner (:data:`CALLS`)."""
    if config.all_pregrasps:
        return "all"
    return "first" if config.control_rate_hz is not None else "each"


def call_groups(calls: str, k: int) -> list[list[int]]:
    """The pregrasp indices of each planner call for k ranked pregrasps: all in one call, one per
    call in rank order, or the best-ranked one only."""
    if calls == "all":
        return [list(range(k))]
    return [[i] for i in range(k if calls == "each" else min(k, 1))]


@dataclass(frozen=True)
class ObservedBox:
    """An obstacle box as perception reports it: name, kind ("static", "belt", "external"), half
    extents (3,) m, rotation (3, 3) world_R_box, and the centre's Motion."""

    name: str
    kind: str
    half_extents: Array
    rotation: Array
    motion: Motion


@dataclass(frozen=True)
class PlanningRequest:
    """One planning request of the loop (SI units, world = UR5 base frame).

    Attributes:
        condition, object_name, path, episode_seed, method: the episode it came from.
        index: the request's number within its episode (0 = the first).
        stage: the loop's stage when it asked ("wait" or "pregrasp").
        t_request: when the loop asked, s; t_start: the state's time, the plan's t = 0, s.
        q, qd, qdd: (6,) the commanded state at t_start: rad, rad/s, rad/s^2.
        target_motion: the target's predicted Motion; target_rotation (3, 3) its last observed
            rotation (tilt kept, yaw predicted); target_half_extents (3,) m.
        boxes: the observed obstacle boxes (the filter's and the grasp-stage check's input).
        obstacles: what the planner avoids (conveyor boxes, the target, the boxes), with clearances.
        pregrasp_index: (k,) the ranked pregrasps' numbers; T_OP, T_OG (k, 4, 4) object_T_tool of
            pregrasp and grasp (symmetry applied), backoff_m (k,) m, f (k,) the ranking metric, m.
        calls: how the method calls the planner (:data:`CALLS`).
        planner_settings: the PlannerSettings fields the loop planned with.
        timing: the Cartesian stages' timing; check_margin_m the grasp-stage check's OBB growth, m.
        latest_arrival: the arrival (s) of the plan this replan would replace, the planner's
            ``latest_arrival``; None for a first plan (and in files written before it was recorded).
        target_velocity: (3,) m/s the pregrasp is met with instead of the motion's (the planner's
            ``target_velocity``; the no-prediction methods); None: the motion's.
    """

    condition: int
    object_name: str
    path: str
    episode_seed: int
    method: str
    index: int
    stage: str
    t_request: float
    t_start: float
    q: Array
    qd: Array
    qdd: Array
    target_motion: Motion
    target_rotation: Array
    target_half_extents: Array
    boxes: tuple[ObservedBox, ...]
    obstacles: tuple[Obstacle, ...]
    pregrasp_index: tuple[int, ...]
    T_OP: Array
    T_OG: Array
    backoff_m: Array
    f: Array
    calls: str
    planner_settings: dict[str, Any] = field(default_factory=dict)
    timing: StageTiming = field(default_factory=StageTiming)
    check_margin_m: float = 0.01
    latest_arrival: float | None = None
    target_velocity: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        if self.calls not in CALLS:
            raise ValueError(f"PlanningRequest.calls must be one of {CALLS}, got {self.calls!r}")
        k = len(self.pregrasp_index)
        for name in ("T_OP", "T_OG"):
            if np.shape(getattr(self, name)) != (k, 4, 4):
                raise ValueError(f"PlanningRequest.{name} must have shape ({k}, 4, 4)")
        for name in ("backoff_m", "f"):
            if np.shape(getattr(self, name)) != (k,):
                raise ValueError(f"PlanningRequest.{name} must have shape ({k},)")

    # -- what the loop derives from it ----------------------------------------------------------
    def target_pose(self, t: float) -> Array:
        """The target's predicted pose X_O(t) (4, 4), as the loop's perception gives it."""
        return predicted_pose(self.target_motion, self.target_rotation, t)

    def target_poses(self, times) -> Array:
        """X_O (k, 4, 4) at times (k,) s."""
        return predicted_poses(self.target_motion, self.target_rotation, times)

    def grasp_plans(self) -> list[GraspPlan]:
        """One :class:`GraspPlan` per ranked pregrasp, in rank order."""
        return [GraspPlan(self.T_OP[i], self.T_OG[i], float(self.backoff_m[i])) for i in range(len(self.f))]

    def box_obstacles(self) -> list[Obstacle]:
        """The observed boxes as planner obstacles (default clearances): the grasp-stage check's."""
        return [Obstacle(b.half_extents, b.rotation, b.motion) for b in self.boxes]

    def grasp_stage_check(self) -> GraspStageCheck:
        """The grasp-stage check of this request's pregrasps (rank order) as the planner takes it."""
        return GraspStageCheck.of(
            self.T_OG,
            self.backoff_m,
            self.box_obstacles(),
            self.timing,
            self.check_margin_m,
            self.target_motion.yaw_rate if self.target_motion.has_yaw else 0.0,
        )

    def oriented_boxes(self):
        """The observed boxes at t_start as a :class:`seqspa.OrientedBoxes` (the filter's), or None."""
        from seqspa.robot import OrientedBoxes

        if not self.boxes:
            return None
        return OrientedBoxes(
            np.array([b.motion.position(self.t_start) for b in self.boxes]),
            np.array([b.rotation for b in self.boxes]),
            np.array([b.half_extents for b in self.boxes]),
            tuple(b.name for b in self.boxes),
        )

    # -- serialisation --------------------------------------------------------------------------
    def to_tree(self) -> dict[str, Any]:
        """A nested dict of JSON values and float arrays (see the module docstring)."""
        return {
            "episode": {
                "condition": self.condition,
                "object_name": self.object_name,
                "path": self.path,
                "episode_seed": self.episode_seed,
                "method": self.method,
            },
            "index": self.index,
            "stage": self.stage,
            "t_request": self.t_request,
            "t_start": self.t_start,
            "start": np.array([self.q, self.qd, self.qdd]),
            "target": {
                "motion": _motion_tree(self.target_motion),
                "rotation": np.asarray(self.target_rotation),
                "half_extents": np.asarray(self.target_half_extents),
            },
            "boxes": [
                {
                    "name": b.name,
                    "kind": b.kind,
                    "half_extents": np.asarray(b.half_extents),
                    "rotation": np.asarray(b.rotation),
                    "motion": _motion_tree(b.motion),
                }
                for b in self.boxes
            ],
            "obstacles": [_obstacle_tree(o) for o in self.obstacles],
            "pregrasps": {
                "index": list(self.pregrasp_index),
                "T_OP": np.asarray(self.T_OP),
                "T_OG": np.asarray(self.T_OG),
                "backoff_m": np.asarray(self.backoff_m),
                "f": np.asarray(self.f),
            },
            "calls": self.calls,
            "planner_settings": dict(self.planner_settings),
            "timing": {name: getattr(self.timing, name) for name in StageTiming.__dataclass_fields__},
            "check_margin_m": self.check_margin_m,
            "latest_arrival": self.latest_arrival,
            "target_velocity": self.target_velocity,
        }

    @classmethod
    def from_tree(cls, tree: dict[str, Any]) -> PlanningRequest:
        """Inverse of :meth:`to_tree`."""
        start = np.asarray(tree["start"], dtype=np.float64)
        target, grasps = tree["target"], tree["pregrasps"]
        return cls(
            **tree["episode"],
            index=int(tree["index"]),
            stage=str(tree["stage"]),
            t_request=float(tree["t_request"]),
            t_start=float(tree["t_start"]),
            q=start[0],
            qd=start[1],
            qdd=start[2],
            target_motion=Motion.from_arrays(target["motion"]),
            target_rotation=np.asarray(target["rotation"]),
            target_half_extents=np.asarray(target["half_extents"]),
            boxes=tuple(
                ObservedBox(
                    b["name"], b["kind"], b["half_extents"], b["rotation"], Motion.from_arrays(b["motion"])
                )
                for b in tree["boxes"]
            ),
            obstacles=tuple(_obstacle_from_tree(o) for o in tree["obstacles"]),
            pregrasp_index=tuple(int(i) for i in grasps["index"]),
            T_OP=np.asarray(grasps["T_OP"]).reshape(-1, 4, 4),
            T_OG=np.asarray(grasps["T_OG"]).reshape(-1, 4, 4),
            backoff_m=np.asarray(grasps["backoff_m"]).reshape(-1),
            f=np.asarray(grasps["f"]).reshape(-1),
            calls=str(tree["calls"]),
            planner_settings=dict(tree["planner_settings"]),
            timing=StageTiming(**tree["timing"]),
            check_margin_m=float(tree["check_margin_m"]),
            latest_arrival=None if tree.get("latest_arrival") is None else float(tree["latest_arrival"]),
            target_velocity=None
            if tree.get("target_velocity") is None
            else np.asarray(tree["target_velocity"], dtype=np.float64),
        )


def _motion_tree(motion: Motion) -> dict[str, Any]:
    arrays = motion.to_arrays()
    del arrays["t_end"], arrays["tail_velocity"]  # derived
    return arrays


def _obstacle_tree(o: Obstacle) -> dict[str, Any]:
    return {
        "half_extents": np.asarray(o.half_extents),
        "rotation": np.asarray(o.rotation),
        "motion": _motion_tree(o.motion),
        "clearance_m": float(o.clearance_m),
        "gripper_clearance_m": float(o.gripper_clearance_m),
        "ignore_gripper": bool(o.ignore_gripper),
    }


def _obstacle_from_tree(tree: dict[str, Any]) -> Obstacle:
    return Obstacle(
        np.asarray(tree["half_extents"]),
        np.asarray(tree["rotation"]),
        Motion.from_arrays(tree["motion"]),
        clearance_m=float(tree["clearance_m"]),
        gripper_clearance_m=float(tree["gripper_clearance_m"]),
        ignore_gripper=bool(tree["ignore_gripper"]),
    )


# -- the file --------------------------------------------------------------------------------------


def _encode(value: Any, chunks: list[Array], offset: list[int]) -> Any:
    if isinstance(value, np.ndarray):
        array = np.ascontiguousarray(value, dtype=np.float64)
        chunks.append(array.reshape(-1))
        ref = {"@": offset[0], "shape": list(array.shape)}
        offset[0] += array.size
        return ref
    if isinstance(value, dict):
        return {key: _encode(item, chunks, offset) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_encode(item, chunks, offset) for item in value]
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    return value


def _decode(value: Any, data: Array) -> Any:
    if isinstance(value, dict):
        if set(value) == {"@", "shape"}:
            start, shape = int(value["@"]), tuple(int(n) for n in value["shape"])
            size = int(np.prod(shape)) if shape else 1
            if start < 0 or start + size > len(data):
                raise ValueError("request corpus: an array reference points outside the data")
            return data[start : start + size].reshape(shape).copy()
        return {key: _decode(item, data) for key, item in value.items()}
    if isinstance(value, list):
        return [_decode(item, data) for item in value]
    return value


def save_requests(path: str | Path, requests: Sequence[PlanningRequest], info: dict[str, Any]) -> Path:
    """Write requests (and ``info``, a JSON-ready dict: how the corpus was made) to ``path``
    (``.npz``); returns the path."""
    chunks: list[Array] = []
    offset = [0]
    header = {
        "format": CORPUS_FORMAT,
        "version": CORPUS_VERSION,
        "info": info,
        "requests": [_encode(r.to_tree(), chunks, offset) for r in requests],
    }
    data = np.concatenate(chunks) if chunks else np.zeros(0)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as handle:  # a file object: numpy adds no ".npz" to the name
        np.savez_compressed(handle, header=np.array(json.dumps(header)), data=data)
    return path


def load_requests(path: str | Path) -> tuple[list[PlanningRequest], dict[str, Any]]:
    """Read a corpus written by :func:`save_requests`: (requests, info).

    Raises:
        ValueError: not a request corpus, another version, or damaged contents.
    """
    try:
        with np.load(Path(path), allow_pickle=False) as archive:
            header = json.loads(str(archive["header"]))
            data = np.asarray(archive["data"], dtype=np.float64)
    except (OSError, KeyError, ValueError, json.JSONDecodeError) as error:
        raise ValueError(f"{path}: not a readable request corpus ({error})") from error
    if not isinstance(header, dict) or header.get("format") != CORPUS_FORMAT:
        raise ValueError(f"{path}: not a {CORPUS_FORMAT} file")
    if header.get("version") != CORPUS_VERSION:
        raise ValueError(
            f"{path}: corpus version {header.get('version')}, this seqspa reads {CORPUS_VERSION}"
        )
    try:
        requests = [PlanningRequest.from_tree(_decode(tree, data)) for tree in header["requests"]]
    except (KeyError, TypeError) as error:
        raise ValueError(f"{path}: damaged request ({error!r})") from error
    return requests, dict(header.get("info", {}))
