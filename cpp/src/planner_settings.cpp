// The range checks of PlannerSettings, every field named in its error.
#include <cmath>
#include <string>
#include <utility>

#include "seqspa/planner_settings.hpp"
#include "seqspa/types.hpp"

namespace seqspa {

namespace {

void require(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

constexpr int kMaxIntersectionSteps = 1000000;  // meeting times one search may try
constexpr int kMaxSegments = 100000;            // B-spline segments of one trajectory

}  // namespace

void check_planner_settings(const PlannerSettings& s) {
  require(s.intersection_t_min_s > 0 && s.intersection_t_max_s >= s.intersection_t_min_s &&
              s.intersection_step_s > 0,
          "PlannerSettings: need 0 < intersection_t_min_s <= intersection_t_max_s and intersection_step_s > 0");
  require(s.intersection_coarse_steps >= 1 && s.intersection_coarse_steps <= 100,
          "PlannerSettings: intersection_coarse_steps must be in [1, 100]");
  require(s.segment_duration_s > 0 && s.min_segments >= 4, "PlannerSettings: segment_duration_s > 0, min_segments >= 4");
  require(s.max_velocity > 0 && s.max_acceleration > 0 && s.jerk_reference > 0,
          "PlannerSettings: max_velocity, max_acceleration and jerk_reference must be > 0");
  require(s.smoothness_weight >= 0 && s.collision_weight >= 0 && s.feasibility_weight >= 0 &&
              s.terminal_weight >= 0 && s.joint_limit_weight >= 0,
          "PlannerSettings: weights must be >= 0");
  require(s.terminal_position_sigma > 0 && s.terminal_velocity_sigma > 0, "PlannerSettings: sigmas must be > 0");
  require(s.lbfgs_memory >= 1 && s.max_iterations >= 0, "PlannerSettings: lbfgs_memory >= 1, max_iterations >= 0");
  require(s.validation_margin_m >= 0 && s.validation_min_gap_m > 0 && s.validation_max_step_s > 0,
          "PlannerSettings: validation_margin_m >= 0, validation_min_gap_m > 0, validation_max_step_s > 0");
  require(s.self_collision_margin_m >= 0 && s.self_collision_clearance_m > 0,
          "PlannerSettings: self_collision_margin_m >= 0, self_collision_clearance_m > 0");
  require(s.threads >= 1 && s.threads <= 64, "PlannerSettings: threads must be in [1, 64]");
  require(s.stage_retries >= 0 && s.stage_retries <= 100 && std::isfinite(s.stage_retry_step_s) &&
              s.stage_retry_step_s > 0.0,
          "PlannerSettings: stage_retries must be in [0, 100] and stage_retry_step_s finite and > 0");
  require(s.rescue_max_iterations >= 0 && s.rescue_max_iterations <= 1000 && s.rescue_candidates >= 0 &&
              s.rescue_feasibility_restart_factor >= 1.0 && s.rescue_feasibility_restart_factor <= 1e6,
          "PlannerSettings: rescue_max_iterations must be in [0, 1000], rescue_candidates >= 0 and "
          "rescue_feasibility_restart_factor in [1, 1e6]");
  // Every real-valued field finite (NaN passes none of the comparisons that use it later).
  const std::pair<const char*, double> reals[] = {
      {"intersection_t_min_s", s.intersection_t_min_s},
      {"intersection_t_max_s", s.intersection_t_max_s},
      {"intersection_step_s", s.intersection_step_s},
      {"intersection_patience_s", s.intersection_patience_s},
      {"intersection_time_weight", s.intersection_time_weight},
      {"intersection_feasibility", s.intersection_feasibility},
      {"min_abs_sin_wrist", s.min_abs_sin_wrist},
      {"min_abs_sin_elbow", s.min_abs_sin_elbow},
      {"dls_damping", s.dls_damping},
      {"segment_duration_s", s.segment_duration_s},
      {"smoothness_weight", s.smoothness_weight},
      {"collision_weight", s.collision_weight},
      {"feasibility_weight", s.feasibility_weight},
      {"terminal_weight", s.terminal_weight},
      {"joint_limit_weight", s.joint_limit_weight},
      {"jerk_reference", s.jerk_reference},
      {"max_velocity", s.max_velocity},
      {"max_acceleration", s.max_acceleration},
      {"terminal_position_sigma", s.terminal_position_sigma},
      {"terminal_velocity_sigma", s.terminal_velocity_sigma},
      {"gradient_tolerance", s.gradient_tolerance},
      {"relative_decrease_tolerance", s.relative_decrease_tolerance},
      {"time_budget_s", s.time_budget_s},
      {"validation_margin_m", s.validation_margin_m},
      {"validation_min_gap_m", s.validation_min_gap_m},
      {"validation_max_step_s", s.validation_max_step_s},
      {"self_collision_margin_m", s.self_collision_margin_m},
      {"self_collision_clearance_m", s.self_collision_clearance_m},
      {"limit_tolerance", s.limit_tolerance},
      {"terminal_position_tolerance_m", s.terminal_position_tolerance_m},
      {"terminal_angle_tolerance_rad", s.terminal_angle_tolerance_rad},
      {"terminal_velocity_tolerance_mps", s.terminal_velocity_tolerance_mps},
      {"feasibility_restart_factor", s.feasibility_restart_factor},
      {"lifted_elbow_rad", s.lifted_elbow_rad},
      {"approach_guess_backoff_m", s.approach_guess_backoff_m},
      {"approach_guess_lead_s", s.approach_guess_lead_s},
      {"rescue_feasibility_restart_factor", s.rescue_feasibility_restart_factor},
      {"sampled_guess_inflation_m", s.sampled_guess_inflation_m},
      {"sampled_guess_spread_rad", s.sampled_guess_spread_rad},
      {"sampled_guess_time_budget_s", s.sampled_guess_time_budget_s}};
  for (const auto& [name, value] : reals) {
    require(std::isfinite(value), std::string("PlannerSettings: ") + name + " must be finite");
  }
  require(s.intersection_patience_s >= 0, "PlannerSettings: intersection_patience_s must be >= 0");
  require(s.intersection_time_weight >= 0 && s.intersection_feasibility > 0 && s.min_abs_sin_wrist >= 0 &&
              s.min_abs_sin_elbow >= 0 && s.min_abs_sin_elbow < 1 &&
              s.dls_damping >= 0 && s.intersection_ik_failures_to_stop >= 1,
          "PlannerSettings: need intersection_time_weight >= 0, intersection_feasibility > 0, "
          "min_abs_sin_wrist >= 0, min_abs_sin_elbow in [0, 1), dls_damping >= 0, "
          "intersection_ik_failures_to_stop >= 1");
  require(s.gradient_tolerance >= 0 && s.relative_decrease_tolerance >= 0 && s.time_budget_s >= 0 &&
              s.limit_tolerance > 0,
          "PlannerSettings: tolerances and time_budget_s must be >= 0, limit_tolerance > 0");
  require(s.terminal_position_tolerance_m >= 0 && s.terminal_angle_tolerance_rad >= 0 &&
              s.terminal_velocity_tolerance_mps >= 0,
          "PlannerSettings: terminal tolerances must be >= 0");
  // Bounded work and memory: meeting times tried, spline segments, L-BFGS memory.
  require((s.intersection_t_max_s - s.intersection_t_min_s) / s.intersection_step_s <= kMaxIntersectionSteps,
          "PlannerSettings: (intersection_t_max_s - intersection_t_min_s) / intersection_step_s must be <= " +
              std::to_string(kMaxIntersectionSteps));
  require(s.min_segments <= kMaxSegments && s.intersection_t_max_s / s.segment_duration_s <= kMaxSegments,
          "PlannerSettings: min_segments and intersection_t_max_s / segment_duration_s must be <= " +
              std::to_string(kMaxSegments));
  require(s.lbfgs_memory <= 1000, "PlannerSettings: lbfgs_memory must be <= 1000");
  require(s.feasibility_restart_factor >= 1.0 && s.feasibility_restart_factor <= 1e6,
          "PlannerSettings: feasibility_restart_factor must be in [1, 1e6]");
  require(s.lifted_elbow_rad >= 0.0 && s.lifted_elbow_rad <= M_PI, "PlannerSettings: lifted_elbow_rad must be in [0, pi]");
  require(s.approach_guess_backoff_m >= 0.0 && s.approach_guess_backoff_m <= 1.0 && s.approach_guess_lead_s > 0.0,
          "PlannerSettings: approach_guess_backoff_m must be in [0, 1] m and approach_guess_lead_s > 0");
  require(s.sampled_guess_inflation_m >= 0.0 && s.sampled_guess_inflation_m <= 0.5 &&
              s.sampled_guess_spread_rad >= 0.0 && s.sampled_guess_spread_rad <= 2.0 * M_PI &&
              s.sampled_guess_samples >= 0 && s.sampled_guess_samples <= 100000 &&
              s.sampled_guess_time_budget_s >= 0.0 && s.sampled_guess_time_budget_s <= 10.0 &&
              s.sampled_guess_seed >= 0,
          "PlannerSettings: need sampled_guess_inflation_m in [0, 0.5] m, sampled_guess_spread_rad in [0, 2 pi], "
          "sampled_guess_samples in [0, 100000], sampled_guess_time_budget_s in [0, 10] s, sampled_guess_seed >= 0");
}

}  // namespace seqspa
