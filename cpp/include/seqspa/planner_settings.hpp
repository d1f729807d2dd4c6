#pragma once
// Every setting of the motion generator (intersection search, optimizer, validation) in one struct,
// mirrored field by field by the Python dataclass seqspa.planning.PlannerSettings. METHOD.md 7-9.

namespace seqspa {

struct PlannerSettings {
  // Intersection search (METHOD 7.3).
  double intersection_t_min_s = 0.3;        ///< earliest meeting time tried, s
  double intersection_t_max_s = 6.0;        ///< latest meeting time tried, s
  double intersection_step_s = 0.05;        ///< step between tried meeting times, s
  int intersection_coarse_steps = 4;        ///< the coarse pass tries every this many steps, the fine pass
                                            ///< the coarse_steps - 1 on each side of its winner
  double intersection_time_weight = 45.0;   ///< rho in J(T) + rho T, (rad/s^3)^2 per s [R]
  double intersection_feasibility = 0.8;    ///< primitives must stay within this fraction of the limits
  double min_abs_sin_wrist = 0.05;          ///< |sin q5| below this is too near the wrist singularity
  double min_abs_sin_elbow = 0.05;          ///< |sin q3| below this along APPROACH, CLOSE, LIFT: the elbow
                                            ///< too near straight (the reach's edge) for the tracker [R]
  int intersection_ik_failures_to_stop = 5; ///< consecutive IK failures (after a success) end the search
  bool intersection_earliest = false;       ///< take the earliest feasible time instead of the best score
  double intersection_patience_s = 0.5;     ///< the coarse pass stops this long after the best time while the score rises, s
  double dls_damping = 0.01;                ///< mu of the damped least squares end velocity

  // B-spline (METHOD 7.4, 8.1).
  double segment_duration_s = 0.1;  ///< target knot span, s
  int min_segments = 8;             ///< at least this many segments

  // Cost weights and scales (METHOD 8.2-8.6).
  double smoothness_weight = 1.0;
  double collision_weight = 10.0;
  double feasibility_weight = 1.0;
  double terminal_weight = 1.0;
  double joint_limit_weight = 1.0;
  double jerk_reference = 20.0;            ///< j_ref of the smoothness term, rad/s^3
  double max_velocity = 2.83;              ///< planning velocity limit per joint, rad/s (0.9 x the UR5's pi)
  double max_acceleration = 4.5;           ///< planning acceleration limit per joint, rad/s^2 (0.9 x 5)
  bool exact_terminal = true;              ///< end state met exactly (else the penalty below)
  double terminal_position_sigma = 0.01;   ///< rad (penalty terminal only)
  double terminal_velocity_sigma = 0.05;   ///< rad/s (penalty terminal only)

  // L-BFGS (METHOD 8.7).
  int lbfgs_memory = 16;
  int max_iterations = 6;  ///< per L-BFGS run: short runs from several guesses beat long runs from one (README)
  double gradient_tolerance = 1e-4;        ///< stop when |grad|_inf falls below this
  double relative_decrease_tolerance = 1e-6; ///< stop when an iteration lowers the cost less than this
  double time_budget_s = 0.002;            ///< wall-clock cap per trajectory; the best iterate is kept
  bool collision_restart = false;          ///< if the result collides, double collision_weight once
  double feasibility_restart_factor = 1.0;  ///< if it breaks the limits, rerun once with feasibility_weight
                                             ///< times this (1 = no restart)
  bool lifted_guess = true;  ///< when the first guess fails, optimize once more from a guess through a
                             ///< raised arm at mid-time (upper arm vertical, elbow |q3| <= lifted_elbow_rad)
  double lifted_elbow_rad = 1.0;  ///< elbow angle of the raised arm (UR convention: 0 = arm straight), rad
  bool approach_guess = true;  ///< a guess that holds the tool back along the pregrasp's approach axis
                               ///< before the end (the last guess, or the first: approach_guess_first)
  bool approach_guess_first = false;  ///< it is the first guess (else the last, after the lifted one)
  double approach_guess_backoff_m = 0.1;  ///< how far back along the approach axis, m
  double approach_guess_lead_s = 1.0;     ///< that far ahead of the end (at most mid-time), s
  bool sampled_guess = false;  ///< the rescue of a collision first descends from a guess along an
                               ///< RRT-Connect path around the obstacles (Planner::sampled_knots); off:
                               ///< +0.1-0.2 points of success for +6 % p90 on the corpus (README) [R]
  double sampled_guess_inflation_m = 0.01;  ///< its configurations keep the link OBBs this far from obstacles, m
  double sampled_guess_spread_rad = 1.0;    ///< it samples each joint this far beyond the start and goal, rad
  int sampled_guess_samples = 150;          ///< random samples of one search
  double sampled_guess_time_budget_s = 0.001;  ///< wall-clock cap of one search, s
  int sampled_guess_seed = 0;               ///< of the samples (each search starts from it)
  bool accept_valid_initial = true;  ///< keep the initial spline (0 iterations) when it has no collision,
                                     ///< feasibility or joint-limit cost and passes validation

  // Validation (METHOD 9).
  double validation_margin_m = 0.005;       ///< link OBBs grown by this much, m
  double validation_min_gap_m = 0.001;      ///< least certified gap beyond the margin (closer: a collision), m
  double validation_max_step_s = 0.1;       ///< longest time between two check samples, s
  double self_collision_margin_m = 0.002;   ///< least distance between two checked links (hulls or meshes), m
  double self_collision_clearance_m = 0.02; ///< the self-collision field acts on link pairs nearer than this, m
  double limit_tolerance = 1.05;            ///< velocity / acceleration may exceed the planning limit this much
  double terminal_position_tolerance_m = 0.005;
  double terminal_angle_tolerance_rad = 0.0349;  ///< 2 degrees
  double terminal_velocity_tolerance_mps = 0.01;

  // Multi-pregrasp planning.
  int threads = 1;  ///< worker threads for several pregrasps (1 = the calling thread only)
  bool plan_all = false;  ///< optimize every pregrasp (else skip those that cannot beat a valid one)
  /// A meeting whose grasp stages are blocked (PlanRequest::stages) is searched again this many
  /// times, each from stage_retry_step_s after the blocked one (0: the candidate is dropped).
  int stage_retries = 8;
  double stage_retry_step_s = 0.5;  ///< s
  /// A request whose every optimized candidate failed (collision, self-collision or a limit) is
  /// rescued: the first rescue_candidates of them by arrival are optimized again with this many
  /// L-BFGS iterations per run, the collision restart and rescue_feasibility_restart_factor
  /// (rescue_max_iterations = 0 or rescue_candidates = 0: no rescue).
  int rescue_max_iterations = 20;
  double rescue_feasibility_restart_factor = 30.0;
  int rescue_candidates = 1;
};

/// Throws Error naming the first field out of its range (or not finite).
void check_planner_settings(const PlannerSettings& settings);

}  // namespace seqspa
