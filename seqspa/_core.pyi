"""
seqspa C++ core (private; use the seqspa package)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BezierPredictor', 'BezierPredictorSettings', 'BodyMotion', 'Candidate', 'GraspStages', 'MultiModelPredictor', 'MultiModelPredictorSettings', 'ObservationGateSettings', 'Obstacle', 'PlanResult', 'Planner', 'PlannerSettings', 'PregraspBoxes', 'RobotModel', 'RobotSpec', 'SeqspaError', 'SphereLayout', 'TrajectoryCost', 'collision_cost', 'solve_dense_qp', 'update_bezier_predictors', 'update_multi_model_predictors']
class SeqspaError(ValueError):
    pass
class SphereLayout:
    """
    Layout of the collision control spheres.
    """
    def __init__(self) -> None:
        ...
    @property
    def bodies_without_spheres(self) -> list[str]:
        """
        bodies that get no spheres (static ones)
        """
    @bodies_without_spheres.setter
    def bodies_without_spheres(self, arg0: collections.abc.Sequence[str]) -> None:
        ...
    @property
    def max_spacing_m(self) -> float:
        """
        largest gap between neighbouring sphere centres along a body, m
        """
    @max_spacing_m.setter
    def max_spacing_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class RobotSpec:
    """
    What the robot model needs beyond the URDF (UR5 + gripper).
    """
    def __init__(self) -> None:
        ...
    @property
    def acceleration_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        rad/s^2 per joint
        """
    @acceleration_limit.setter
    def acceleration_limit(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"]) -> None:
        ...
    @property
    def arm_joints(self) -> list[str]:
        """
        the 6 arm joints, base to tip
        """
    @arm_joints.setter
    def arm_joints(self, arg0: collections.abc.Sequence[str]) -> None:
        ...
    @property
    def finger_joints(self) -> list[str]:
        """
        gripper joints (locked)
        """
    @finger_joints.setter
    def finger_joints(self, arg0: collections.abc.Sequence[str]) -> None:
        ...
    @property
    def finger_opening_m(self) -> float:
        """
        locked opening, m
        """
    @finger_opening_m.setter
    def finger_opening_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def flange_frame(self) -> str:
        """
        flange frame name
        """
    @flange_frame.setter
    def flange_frame(self, arg0: str) -> None:
        ...
    @property
    def self_collision_pairs(self) -> list[tuple[str, str]]:
        """
        link pairs checked against each other; empty: every two links >= 2 joints apart
        """
    @self_collision_pairs.setter
    def self_collision_pairs(self, arg0: collections.abc.Sequence[tuple[str, str]]) -> None:
        ...
    @property
    def spheres(self) -> SphereLayout:
        """
        control-sphere layout
        """
    @spheres.setter
    def spheres(self, arg0: SphereLayout) -> None:
        ...
    @property
    def tool_frame(self) -> str:
        """
        tool-centre frame name
        """
    @tool_frame.setter
    def tool_frame(self, arg0: str) -> None:
        ...
    @property
    def velocity_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        rad/s per joint
        """
    @velocity_limit.setter
    def velocity_limit(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 1]"]) -> None:
        ...
class RobotModel:
    """
    UR-type arm + gripper: FK, Jacobians, IK, collision model.
    """
    def __init__(self, urdf_path: str, spec: RobotSpec = ..., package_dirs: collections.abc.Sequence[str] = []) -> None:
        """
        Load the URDF; the non-arm joints are locked (fingers at spec.finger_opening_m).
        """
    def frame_pose(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], frame: str | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        world_T_frame (4x4) at q (rad, (6,)); frame defaults to the tool-centre frame
        """
    def ik_all(self, pose: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"], q6_hint: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
        """
        All IK branches (n, 6) of a tool-centre pose (4x4, world); n = 0 when unreachable
        """
    def ik_nearest(self, pose: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"], seed: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], weights: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"] | None:
        """
        The IK branch nearest seed (rad) in weighted joint distance, or None if unreachable
        """
    def jacobian(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], frame: str | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        6x6 Jacobian of the frame origin, world-aligned axes, rows (v; w); default tool frame
        """
    def link_poses(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> numpy.typing.NDArray[numpy.float64]:
        """
        world poses (n_links, 4, 4) of every link frame, in link_names order
        """
    def local_obbs(self) -> tuple:
        """
        OBBs in their joint frames: (centers (n,3), rotations (n,3,3), half_extents (n,3)), m
        """
    def local_spheres(self) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], list[int], list[int], list[bool]]:
        """
        control spheres in joint frames: (centers (m,3), radii (m,), obb index, joint index, gripper)
        """
    def self_distances(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        per checked self pair at q (rad): (bounding-sphere gap, hull distance, mesh distance), m
        """
    def self_gap_bounds(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], enough_m: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        per checked self pair at q (rad): a lower bound of its distance, m, from the cheapest test that reaches enough_m (bounding spheres, the pair's distance table, OBBs, else hulls: the planner's goal check)
        """
    def tabulate_self_collision(self) -> None:
        """
        build the distance tables of the pairs two joints apart now (else at the first planning call)
        """
    def world_obbs(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> tuple:
        """
        world OBBs at q: (centers (n,3), rotations (n,3,3), half_extents (n,3)), m
        """
    def world_spheres(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        world centres (m, 3) of the control spheres at q, m
        """
    @property
    def acceleration_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        joint acceleration limits, rad/s^2 (6,)
        """
    @property
    def dh_parameters(self) -> dict:
        """
        the UR DH lengths (m) read from the URDF
        """
    @property
    def joint_names(self) -> list[str]:
        """
        arm joint names, base to tip
        """
    @property
    def link_names(self) -> list[str]:
        """
        names of the link (body) frames, in model order
        """
    @property
    def lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        joint position lower limits, rad (6,)
        """
    @property
    def obb_bodies(self) -> list[str]:
        """
        collision body (URDF link) of each OBB
        """
    @property
    def obb_gripper(self) -> list[bool]:
        """
        whether each OBB is a gripper part (below the flange)
        """
    @property
    def obb_joints(self) -> list[int]:
        """
        Pinocchio joint index (0 = base) each OBB is fixed to
        """
    @property
    def self_collision_pairs(self) -> list[tuple[str, str]]:
        """
        the checked self-collision pairs (nearer link, farther link)
        """
    @property
    def tool_frame(self) -> str:
        """
        tool-centre frame name
        """
    @property
    def upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        joint position upper limits, rad (6,)
        """
    @property
    def velocity_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        joint velocity limits, rad/s (6,)
        """
class PlannerSettings:
    """
    Every setting of the motion generator (METHOD 7-9).
    """
    def __init__(self) -> None:
        ...
    @property
    def accept_valid_initial(self) -> bool:
        """
        keep the initial spline when it has no collision, feasibility or joint-limit cost and validates
        """
    @accept_valid_initial.setter
    def accept_valid_initial(self, arg0: bool) -> None:
        ...
    @property
    def approach_guess(self) -> bool:
        """
        a guess that holds the tool back along its approach axis before the end
        """
    @approach_guess.setter
    def approach_guess(self, arg0: bool) -> None:
        ...
    @property
    def approach_guess_backoff_m(self) -> float:
        """
        how far back along the approach axis, m
        """
    @approach_guess_backoff_m.setter
    def approach_guess_backoff_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def approach_guess_first(self) -> bool:
        """
        the approach-held guess is the first (else the last, after the lifted one)
        """
    @approach_guess_first.setter
    def approach_guess_first(self, arg0: bool) -> None:
        ...
    @property
    def approach_guess_lead_s(self) -> float:
        """
        that far ahead of the end (at most mid-time), s
        """
    @approach_guess_lead_s.setter
    def approach_guess_lead_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def collision_restart(self) -> bool:
        """
        if the result collides, double collision_weight once
        """
    @collision_restart.setter
    def collision_restart(self, arg0: bool) -> None:
        ...
    @property
    def collision_weight(self) -> float:
        """
        collision weight
        """
    @collision_weight.setter
    def collision_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dls_damping(self) -> float:
        """
        mu of the damped least squares end velocity
        """
    @dls_damping.setter
    def dls_damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def exact_terminal(self) -> bool:
        """
        end state met exactly (else the penalty below)
        """
    @exact_terminal.setter
    def exact_terminal(self, arg0: bool) -> None:
        ...
    @property
    def feasibility_restart_factor(self) -> float:
        """
        if the result breaks the limits, rerun once with feasibility_weight times this (1 = no restart)
        """
    @feasibility_restart_factor.setter
    def feasibility_restart_factor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def feasibility_weight(self) -> float:
        """
        feasibility weight
        """
    @feasibility_weight.setter
    def feasibility_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gradient_tolerance(self) -> float:
        """
        stop when |grad|_inf falls below this
        """
    @gradient_tolerance.setter
    def gradient_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def intersection_coarse_steps(self) -> int:
        """
        the coarse pass tries every this many steps, the fine pass coarse_steps - 1 on each side
        """
    @intersection_coarse_steps.setter
    def intersection_coarse_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def intersection_earliest(self) -> bool:
        """
        take the earliest feasible time instead of the best score
        """
    @intersection_earliest.setter
    def intersection_earliest(self, arg0: bool) -> None:
        ...
    @property
    def intersection_feasibility(self) -> float:
        """
        primitives must stay within this fraction of the limits
        """
    @intersection_feasibility.setter
    def intersection_feasibility(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def intersection_ik_failures_to_stop(self) -> int:
        """
        consecutive IK failures (after a success) end the search
        """
    @intersection_ik_failures_to_stop.setter
    def intersection_ik_failures_to_stop(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def intersection_patience_s(self) -> float:
        """
        the coarse pass stops this long after the best time while the score rises, s
        """
    @intersection_patience_s.setter
    def intersection_patience_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def intersection_step_s(self) -> float:
        """
        step between tried meeting times, s
        """
    @intersection_step_s.setter
    def intersection_step_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def intersection_t_max_s(self) -> float:
        """
        latest meeting time tried, s
        """
    @intersection_t_max_s.setter
    def intersection_t_max_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def intersection_t_min_s(self) -> float:
        """
        earliest meeting time tried, s
        """
    @intersection_t_min_s.setter
    def intersection_t_min_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def intersection_time_weight(self) -> float:
        """
        rho in J(T) + rho T, (rad/s^3)^2 per s
        """
    @intersection_time_weight.setter
    def intersection_time_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def jerk_reference(self) -> float:
        """
        j_ref of the smoothness term, rad/s^3
        """
    @jerk_reference.setter
    def jerk_reference(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def joint_limit_weight(self) -> float:
        """
        joint limit weight
        """
    @joint_limit_weight.setter
    def joint_limit_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lbfgs_memory(self) -> int:
        """
        lbfgs memory
        """
    @lbfgs_memory.setter
    def lbfgs_memory(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def lifted_elbow_rad(self) -> float:
        """
        elbow |q3| of the raised arm of the lifted guess, rad
        """
    @lifted_elbow_rad.setter
    def lifted_elbow_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lifted_guess(self) -> bool:
        """
        when the first guess fails, optimize once more from a guess through a raised arm at mid-time
        """
    @lifted_guess.setter
    def lifted_guess(self, arg0: bool) -> None:
        ...
    @property
    def limit_tolerance(self) -> float:
        """
        velocity / acceleration may exceed the planning limit this much
        """
    @limit_tolerance.setter
    def limit_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_acceleration(self) -> float:
        """
        planning acceleration limit per joint, rad/s^2
        """
    @max_acceleration.setter
    def max_acceleration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        """
        max iterations
        """
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_velocity(self) -> float:
        """
        planning velocity limit per joint, rad/s
        """
    @max_velocity.setter
    def max_velocity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_abs_sin_elbow(self) -> float:
        """
        |sin q3| below this along APPROACH, CLOSE and LIFT blocks the stages: the elbow too near straight
        """
    @min_abs_sin_elbow.setter
    def min_abs_sin_elbow(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_abs_sin_wrist(self) -> float:
        """
        |sin q5| below this is too near the wrist singularity
        """
    @min_abs_sin_wrist.setter
    def min_abs_sin_wrist(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_segments(self) -> int:
        """
        at least this many segments
        """
    @min_segments.setter
    def min_segments(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def plan_all(self) -> bool:
        """
        optimize every pregrasp (else skip those that cannot beat a valid one)
        """
    @plan_all.setter
    def plan_all(self, arg0: bool) -> None:
        ...
    @property
    def relative_decrease_tolerance(self) -> float:
        """
        stop when an iteration lowers the cost less than this
        """
    @relative_decrease_tolerance.setter
    def relative_decrease_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rescue_candidates(self) -> int:
        """
        at most this many failed candidates rescued, the earliest arrivals
        """
    @rescue_candidates.setter
    def rescue_candidates(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def rescue_feasibility_restart_factor(self) -> float:
        """
        the rescue's feasibility restart factor
        """
    @rescue_feasibility_restart_factor.setter
    def rescue_feasibility_restart_factor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rescue_max_iterations(self) -> int:
        """
        L-BFGS iterations of the rescue of a request with no valid candidate (0: none)
        """
    @rescue_max_iterations.setter
    def rescue_max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sampled_guess(self) -> bool:
        """
        the rescue of a collision first descends from a guess along an RRT-Connect path around the obstacles
        """
    @sampled_guess.setter
    def sampled_guess(self, arg0: bool) -> None:
        ...
    @property
    def sampled_guess_inflation_m(self) -> float:
        """
        its configurations keep the link OBBs this far from obstacles, m
        """
    @sampled_guess_inflation_m.setter
    def sampled_guess_inflation_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sampled_guess_samples(self) -> int:
        """
        random samples of one search
        """
    @sampled_guess_samples.setter
    def sampled_guess_samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sampled_guess_seed(self) -> int:
        """
        of the samples (each search starts from it)
        """
    @sampled_guess_seed.setter
    def sampled_guess_seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sampled_guess_spread_rad(self) -> float:
        """
        it samples each joint this far beyond the start and goal, rad
        """
    @sampled_guess_spread_rad.setter
    def sampled_guess_spread_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sampled_guess_time_budget_s(self) -> float:
        """
        wall-clock cap of one search, s
        """
    @sampled_guess_time_budget_s.setter
    def sampled_guess_time_budget_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def segment_duration_s(self) -> float:
        """
        target knot span, s
        """
    @segment_duration_s.setter
    def segment_duration_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def self_collision_clearance_m(self) -> float:
        """
        the self-collision field acts on link pairs nearer than this, m
        """
    @self_collision_clearance_m.setter
    def self_collision_clearance_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def self_collision_margin_m(self) -> float:
        """
        least distance between two checked links (hulls or meshes), m
        """
    @self_collision_margin_m.setter
    def self_collision_margin_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def smoothness_weight(self) -> float:
        """
        smoothness weight
        """
    @smoothness_weight.setter
    def smoothness_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stage_retries(self) -> int:
        """
        searches again after a meeting whose grasp stages are blocked
        """
    @stage_retries.setter
    def stage_retries(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def stage_retry_step_s(self) -> float:
        """
        each from this long after the blocked meeting, s
        """
    @stage_retry_step_s.setter
    def stage_retry_step_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def terminal_angle_tolerance_rad(self) -> float:
        """
        2 degrees
        """
    @terminal_angle_tolerance_rad.setter
    def terminal_angle_tolerance_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def terminal_position_sigma(self) -> float:
        """
        rad (penalty terminal only)
        """
    @terminal_position_sigma.setter
    def terminal_position_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def terminal_position_tolerance_m(self) -> float:
        """
        terminal position tolerance m
        """
    @terminal_position_tolerance_m.setter
    def terminal_position_tolerance_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def terminal_velocity_sigma(self) -> float:
        """
        rad/s (penalty terminal only)
        """
    @terminal_velocity_sigma.setter
    def terminal_velocity_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def terminal_velocity_tolerance_mps(self) -> float:
        """
        terminal velocity tolerance mps
        """
    @terminal_velocity_tolerance_mps.setter
    def terminal_velocity_tolerance_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def terminal_weight(self) -> float:
        """
        terminal weight
        """
    @terminal_weight.setter
    def terminal_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threads(self) -> int:
        """
        worker threads for several pregrasps (1 = the calling thread only)
        """
    @threads.setter
    def threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def time_budget_s(self) -> float:
        """
        wall-clock cap per trajectory; the best iterate is kept
        """
    @time_budget_s.setter
    def time_budget_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def validation_margin_m(self) -> float:
        """
        link OBBs grown by this much, m
        """
    @validation_margin_m.setter
    def validation_margin_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def validation_max_step_s(self) -> float:
        """
        longest time between two check samples, s
        """
    @validation_max_step_s.setter
    def validation_max_step_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def validation_min_gap_m(self) -> float:
        """
        least certified gap beyond the margin (closer: a collision), m
        """
    @validation_min_gap_m.setter
    def validation_min_gap_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class BodyMotion:
    """
    A Bezier motion with linear head and tail (seqspa Motion).
    """
    @staticmethod
    def fixed(position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> BodyMotion:
        """
        a body at rest at position (3,), m
        """
    def __init__(self, control_points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"], t_start: typing.SupportsFloat | typing.SupportsIndex, duration: typing.SupportsFloat | typing.SupportsIndex, yaw_ref: typing.SupportsFloat | typing.SupportsIndex | None = None, yaw_rate: typing.SupportsFloat | typing.SupportsIndex = 0.0, t_observed: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Bezier control points (n+1, 3) m, start time s, duration s; with yaw_ref (rad), the yaw yaw_ref + yaw_rate (t - t_observed) (rad/s, s)
        """
    def position(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        position (3,) m at time t, s
        """
    def velocity(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        velocity (3,) m/s at time t, s
        """
    def yaw(self, t: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        yaw about world z at time t (s), rad (0 without yaw)
        """
    @property
    def has_yaw(self) -> bool:
        """
        whether the yaw is predicted
        """
    @property
    def max_speed(self) -> float:
        """
        largest speed bound, m/s
        """
    @property
    def yaw_rate(self) -> float:
        """
        yaw rate, rad/s (0 without yaw)
        """
class Obstacle:
    """
    An oriented box moving along a BodyMotion.
    """
    def __init__(self, half_extents: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], rotation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], motion: BodyMotion, clearance_m: typing.SupportsFloat | typing.SupportsIndex = 0.05, gripper_clearance_m: typing.SupportsFloat | typing.SupportsIndex = 0.01, ignore_gripper: bool = False) -> None:
        ...
    @property
    def clearance_m(self) -> float:
        ...
    @property
    def gripper_clearance_m(self) -> float:
        ...
    @property
    def half_extents(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def ignore_gripper(self) -> bool:
        ...
    @property
    def motion(self) -> BodyMotion:
        ...
    @property
    def rotation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
class GraspStages:
    """
    APPROACH, CLOSE and LIFT after each candidate's meeting, checked before it is optimized.
    """
    def __init__(self, grasps: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], backoff_m: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], boxes: collections.abc.Sequence[Obstacle], margin_m: typing.SupportsFloat | typing.SupportsIndex, approach_time_s: typing.SupportsFloat | typing.SupportsIndex, close_time_s: typing.SupportsFloat | typing.SupportsIndex, lift_time_s: typing.SupportsFloat | typing.SupportsIndex, lift_height_m: typing.SupportsFloat | typing.SupportsIndex, step_s: typing.SupportsFloat | typing.SupportsIndex, yaw_rate: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        object_T_grasp (k,4,4) and backoff_m (k,) m per pregrasp; the boxes the stages must not touch (link OBBs grown by margin_m, m); the stages' durations (s), lift height (m) and check step (s); the target's yaw rate about world z, rad/s
        """
class Candidate:
    """
    The planner's outcome for one pregrasp.
    """
    @property
    def arrival_time(self) -> float:
        ...
    @property
    def control_points(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
        ...
    @property
    def cost(self) -> dict:
        ...
    @property
    def dt(self) -> float:
        ...
    @property
    def duration(self) -> float:
        ...
    @property
    def evaluations(self) -> int:
        ...
    @property
    def found_intersection(self) -> bool:
        ...
    @property
    def intersection_samples(self) -> int:
        ...
    @property
    def intersection_time_s(self) -> float:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def optimization_time_s(self) -> float:
        ...
    @property
    def pregrasp_index(self) -> int:
        ...
    @property
    def pregrasp_pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def pregrasp_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def q_goal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def qd_goal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def solve_time_s(self) -> float:
        ...
    @property
    def stage_check_time_s(self) -> float:
        ...
    @property
    def status(self) -> str:
        ...
    @property
    def stop(self) -> int:
        ...
    @property
    def validation_time_s(self) -> float:
        ...
class PlanResult:
    def arrays(self) -> tuple:
        """
        Every candidate's fields as arrays, one row each, in one call: (statuses, pregrasp_index (n,), arrival_time (n,), q_goal (n,6), qd_goal (n,6), pregrasp_pose (n,4,4), pregrasp_velocity (n,3), cost (n,6: smoothness, collision, feasibility, terminal, joint_limits, total), iterations_evaluations (n,2), times (n,5: solve, intersection, optimization, validation, stage_check; s), control_points (list: (m,6) or None), dt (n,))
        """
    @property
    def best(self) -> int:
        ...
    @property
    def candidates(self) -> list[Candidate]:
        ...
    @property
    def wall_time_s(self) -> float:
        ...
class Planner:
    """
    Multi-pregrasp motion generator.
    """
    def __init__(self, robot: RobotModel, settings: PlannerSettings) -> None:
        ...
    def clearance_bound(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], t: typing.SupportsFloat | typing.SupportsIndex, obstacles: collections.abc.Sequence[Obstacle]) -> float:
        """
        The gap (m) the validation certifies between the arm's bodies grown by validation_margin_m and the obstacles at time t (OBBs, refined by the links' convex hulls), or -1 below validation_min_gap_m
        """
    def first_hit(self, qs: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 6]"], times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], obstacles: collections.abc.Sequence[Obstacle], inflation_m: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> float:
        """
        The first of times (k,) s at which the arm at qs (k,6) rad overlaps an obstacle (link OBBs grown by inflation_m), or inf
        """
    def first_hit_along(self, poses: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], seed: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], t_from: typing.SupportsFloat | typing.SupportsIndex, obstacles: collections.abc.Sequence[Obstacle], inflation_m: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> float:
        """
        Follow tool poses (k,4,4) at times (k,) s through IK (each branch nearest the last, from seed; unreachable poses skipped): the first time >= t_from whose link OBBs (grown by inflation_m) overlap an obstacle, or inf
        """
    def in_collision(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], t: typing.SupportsFloat | typing.SupportsIndex, obstacles: collections.abc.Sequence[Obstacle], inflation_m: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> bool:
        """
        True when the link OBBs (grown by inflation_m) overlap an obstacle at time t
        """
    def plan(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], qdd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], t_now: typing.SupportsFloat | typing.SupportsIndex, target_motion: BodyMotion, target_rotation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"], pregrasps: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], obstacles: collections.abc.Sequence[Obstacle], latest_arrival: typing.SupportsFloat | typing.SupportsIndex = ..., stages: GraspStages | None = None, target_velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] | None = None) -> PlanResult:
        """
        Plan every pregrasp (object_T_tool, (k,4,4)) from the arm state (rad, rad/s, rad/s^2) at t_now (s); meetings after latest_arrival (absolute s) only when no earlier one can be; with stages, a candidate whose APPROACH, CLOSE or LIFT would hit a box is not optimized (stage_collision); target_velocity (3,) m/s: the pregrasp is met with it instead of the motion's velocity
        """
class TrajectoryCost:
    """
    The optimizer's objective J(x), for tests and tools.
    """
    def __call__(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> tuple[float, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], dict]:
        """
        (J, dJ/dx, breakdown) at x
        """
    def __init__(self, robot: RobotModel, settings: PlannerSettings, obstacles: collections.abc.Sequence[Obstacle], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], qdd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], q_goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], qd_goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], dt: typing.SupportsFloat | typing.SupportsIndex, segments: typing.SupportsInt | typing.SupportsIndex, t_start: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def pack(self, control_points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 6]"], end_acceleration: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        variables x of control points (n, 6)
        """
    def unpack(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
        """
        control points (n, 6) of variables x
        """
    @property
    def num_variables(self) -> int:
        ...
class PregraspBoxes:
    """
    Every pregrasp's gripper boxes (object frame), tested at once.
    """
    def __init__(self, centers: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], rotations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], half_extents: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], owner: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], pregrasps: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        boxes (object frame: centres (n,3) m, rotations (n,3,3), half extents (n,3) m), box k of pregrasp owner[k] (non-decreasing)
        """
    def blocked(self, world_T_object: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"], centers: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], rotations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], half_extents: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], belt_top_m: typing.SupportsFloat | typing.SupportsIndex, alive: collections.abc.Sequence[bool]) -> numpy.typing.NDArray[numpy.int8]:
        """
        per pregrasp (n,) int8: 0 kept, 1 below belt_top_m (m; NaN: no belt), 2 overlapping an obstacle box (centres (m,3), rotations (m,3,3), half extents (m,3), m); pregrasps not alive are left 0
        """
    @property
    def pregrasps(self) -> int:
        ...
class ObservationGateSettings:
    """
    Mirror of seqspa.prediction.ObservationGateSettings.
    """
    def __init__(self) -> None:
        ...
    @property
    def max_gap_s(self) -> float:
        """
        a larger time gap restarts, s
        """
    @max_gap_s.setter
    def max_gap_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_time_step_s(self) -> float:
        """
        closer stamps repeat, s
        """
    @min_time_step_s.setter
    def min_time_step_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outlier_margin_m(self) -> float:
        """
        noise margin, m
        """
    @outlier_margin_m.setter
    def outlier_margin_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outlier_reset_count(self) -> int:
        """
        outliers in a row that restart
        """
    @outlier_reset_count.setter
    def outlier_reset_count(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def outlier_speed_mps(self) -> float:
        """
        outlier speed, m/s
        """
    @outlier_speed_mps.setter
    def outlier_speed_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class BezierPredictorSettings:
    """
    Mirror of seqspa.prediction.BezierPredictorSettings (no gate).
    """
    def __init__(self) -> None:
        ...
    @property
    def confidence_kappa_s(self) -> float:
        """
        kappa, s
        """
    @confidence_kappa_s.setter
    def confidence_kappa_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def degree(self) -> int:
        """
        Bezier degree n
        """
    @degree.setter
    def degree(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def horizon_s(self) -> float:
        """
        prediction horizon, s
        """
    @horizon_s.setter
    def horizon_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_accel_mps2(self) -> float:
        """
        acceleration control point bound, m/s^2
        """
    @max_accel_mps2.setter
    def max_accel_mps2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_speed_mps(self) -> float:
        """
        velocity control point bound, m/s
        """
    @max_speed_mps.setter
    def max_speed_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_yaw_rate_radps(self) -> float:
        """
        yaw rate bound, rad/s
        """
    @max_yaw_rate_radps.setter
    def max_yaw_rate_radps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_observations(self) -> int:
        """
        observations before predicting
        """
    @min_observations.setter
    def min_observations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def pass_through_newest(self) -> bool:
        """
        equality B(tau_N) = p_N
        """
    @pass_through_newest.setter
    def pass_through_newest(self, arg0: bool) -> None:
        ...
    @property
    def qp_eps_abs(self) -> float:
        """
        active-set tolerance
        """
    @qp_eps_abs.setter
    def qp_eps_abs(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def qp_max_iter(self) -> int:
        """
        active-set working-set changes per axis
        """
    @qp_max_iter.setter
    def qp_max_iter(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def queue_size(self) -> int:
        """
        observations kept, N
        """
    @queue_size.setter
    def queue_size(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def smoothness_weight(self) -> float:
        """
        lambda, dimensionless
        """
    @smoothness_weight.setter
    def smoothness_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_model(self) -> str:
        """
        'rate' or 'hold'
        """
    @yaw_model.setter
    def yaw_model(self, arg0: str) -> None:
        ...
class BezierPredictor:
    """
    The Bezier QP predictor's core for one body (METHOD 6).
    """
    def __init__(self, settings: BezierPredictorSettings, gate: ObservationGateSettings) -> None:
        ...
    def reset(self) -> None:
        """
        forget the observations, the Motion and the gate's state
        """
    def static_yaw(self) -> float:
        """
        yaw of the not-ready static Motion, rad (NaN if none)
        """
    def update(self, t: typing.SupportsFloat | typing.SupportsIndex, position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], yaw: typing.SupportsFloat | typing.SupportsIndex, has_yaw: bool) -> tuple:
        """
        add (t s, position (3,) m, yaw rad, has_yaw) and refit: (status, prediction_error_m, queue_cleared, outlier_restart, qp_iterations, fallback, t_start, duration, t_observed, yaw_ref, yaw_rate, residual_m, n_observations, points (3n, 3) [control points; velocity; acceleration] or None)
        """
    @property
    def fit_positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (N, 3) m, queue of the latest fit
        """
    @property
    def fit_times(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (N,) s, queue of the latest fit
        """
    @property
    def n_observations(self) -> int:
        ...
    @property
    def ready(self) -> bool:
        ...
class MultiModelPredictorSettings:
    """
    Mirror of seqspa.prediction.MultiModelPredictorSettings.
    """
    def __init__(self) -> None:
        ...
    @property
    def agile_jerk_psd(self) -> float:
        """
        agile turn: white jerk, m^2/s^5
        """
    @agile_jerk_psd.setter
    def agile_jerk_psd(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def default_model(self) -> int:
        """
        model used before any score
        """
    @default_model.setter
    def default_model(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def initial_accel_std_mps2(self) -> float:
        """
        prior acceleration std, m/s^2
        """
    @initial_accel_std_mps2.setter
    def initial_accel_std_mps2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def initial_speed_std_mps(self) -> float:
        """
        prior velocity std, m/s
        """
    @initial_speed_std_mps.setter
    def initial_speed_std_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def line_break_threshold(self) -> float:
        """
        line: residual drop / noise variance
        """
    @line_break_threshold.setter
    def line_break_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def line_min_segment(self) -> int:
        """
        line: observations each side of a change
        """
    @line_min_segment.setter
    def line_min_segment(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def line_window(self) -> int:
        """
        line: observations fitted at most
        """
    @line_window.setter
    def line_window(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_turn_rate_radps(self) -> float:
        """
        turn rate bound, rad/s
        """
    @max_turn_rate_radps.setter
    def max_turn_rate_radps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def position_noise_m(self) -> float:
        """
        Kalman measurement noise std, m
        """
    @position_noise_m.setter
    def position_noise_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def score_forgetting(self) -> float:
        """
        score forgetting factor in [0, 1)
        """
    @score_forgetting.setter
    def score_forgetting(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def score_window_s(self) -> float:
        """
        oldest prediction scored, s
        """
    @score_window_s.setter
    def score_window_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def turn_jerk_psd(self) -> float:
        """
        turn: white jerk, m^2/s^5
        """
    @turn_jerk_psd.setter
    def turn_jerk_psd(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_observations(self) -> int:
        """
        observations before a prediction is scored
        """
    @warm_observations.setter
    def warm_observations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class MultiModelPredictor:
    """
    The multi-model predictor's core for one body (issue 19).
    """
    def __init__(self, settings: MultiModelPredictorSettings, bezier: BezierPredictorSettings, gate: ObservationGateSettings) -> None:
        ...
    def reset(self) -> None:
        """
        forget the observations, the scores and the Motion
        """
    def static_yaw(self) -> float:
        """
        yaw of the not-ready static Motion, rad (NaN if none)
        """
    def update(self, t: typing.SupportsFloat | typing.SupportsIndex, position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], yaw: typing.SupportsFloat | typing.SupportsIndex, has_yaw: bool) -> tuple[tuple, int]:
        """
        add (t s, position (3,) m, yaw rad, has_yaw), rescore and refit: (BezierPredictor.update's tuple for the selected model's Motion, selected model index)
        """
    @property
    def model(self) -> int:
        """
        the selected model's index
        """
    @property
    def n_observations(self) -> int:
        ...
    @property
    def ready(self) -> bool:
        ...
    @property
    def scores(self) -> typing.Annotated[list[float], "FixedSize(4)"]:
        """
        each model's score, m (NaN: none yet)
        """
def collision_cost(robot: RobotModel, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], t: typing.SupportsFloat | typing.SupportsIndex, obstacles: collections.abc.Sequence[Obstacle]) -> tuple[float, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]]:
    """
    (J_c(q), dJ_c/dq) of one configuration with the obstacles at time t
    """
def solve_dense_qp(H: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], g: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], C: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], l: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], x0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, max_iterations: typing.SupportsInt | typing.SupportsIndex = 200) -> tuple[bool, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], int]:
    """
    min 1/2 x'Hx + g'x s.t. Ax = b, l <= Cx <= u from a feasible x0 (active set): (solved, x, y, z, iterations), H x + g + A'y + C'z = 0
    """
def update_bezier_predictors(predictors: collections.abc.Sequence[BezierPredictor], times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"], yaws: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], has_yaw: collections.abc.Sequence[bool]) -> list:
    """
    update predictors[k] with observation k (times (k,) s, positions (k, 3) m, yaws (k,) rad); one BezierPredictor.update tuple each
    """
def update_multi_model_predictors(predictors: collections.abc.Sequence[MultiModelPredictor], times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 3]"], yaws: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], has_yaw: collections.abc.Sequence[bool]) -> list:
    """
    update predictors[k] with observation k (times (k,) s, positions (k, 3) m, yaws (k,) rad); one MultiModelPredictor.update tuple each
    """
