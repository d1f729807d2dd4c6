#pragma once
// The Cartesian stages after a trajectory (APPROACH, CLOSE, LIFT; METHOD 11), predicted on the
// target's motion: their TCP goals, so that a planner call can reject a candidate whose stages would
// hit an obstacle before it spends an optimization on it.

#include <vector>

#include "seqspa/body_motion.hpp"
#include "seqspa/obstacles.hpp"

namespace seqspa {

/// What the stages after each candidate's trajectory must keep clear of, and how they move. Empty
/// `boxes`: no check. The stage goals mirror seqspa.framework.grasp_stages.grasp_stage_poses.
struct GraspStages {
  std::vector<Pose> grasps;       ///< object_T_grasp, one per pregrasp of the request (its order)
  std::vector<double> backoff_m;  ///< approach length along each pregrasp's z axis, m
  std::vector<Obstacle> boxes;    ///< the observed boxes along their motions
  double margin_m = 0.01;         ///< link OBBs grown by this much, m
  double approach_time_s = 0.5;   ///< T_app, s
  double close_time_s = 0.5;      ///< T_close, s
  double lift_time_s = 1.0;       ///< lift duration, s
  double lift_height_m = 0.2;     ///< lift distance, m
  double step_s = 0.05;           ///< step between checked stage goals, s
  /// The target turns about world z at this rate (rad/s) from its rotation at the request's t_now.
  double yaw_rate = 0.0;

  bool active() const { return !boxes.empty(); }
};

/// Throws Error naming the field unless the stages fit a request of `pregrasps` pregrasps (one grasp
/// and backoff each, finite positive durations and step, finite yaw rate and margin >= 0, valid boxes).
void validate_grasp_stages(const GraspStages& stages, std::size_t pregrasps);

/// The stages' times (absolute s, every step_s from t_end to the end of LIFT) and TCP goals
/// world_T_tool after a trajectory that meets pregrasp object_T_tool (index k of `stages`) at t_end:
/// APPROACH moves backoff_m along the pregrasp's z axis by the min-jerk ramp over approach_time_s,
/// CLOSE holds the grasp, LIFT rises lift_height_m from the grasp at the end of CLOSE; the target
/// placed by `motion` and its rotation `rotation` at t_now turned by yaw_rate.
void grasp_stage_goals(const GraspStages& stages, std::size_t k, const Pose& object_T_tool,
                       const BodyMotion& motion, const Mat3& rotation, double t_now, double t_end,
                       std::vector<double>& times, std::vector<Pose>& goals);

}  // namespace seqspa
