#include "seqspa/grasp_stages.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace seqspa {

namespace {

// sigma(s) = 10 s^3 - 15 s^4 + 6 s^5 for s clipped to [0, 1].
double min_jerk_ramp(double s) {
  const double u = std::clamp(s, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

Pose target_pose(const BodyMotion& motion, const Mat3& rotation, double yaw_rate, double t_now, double t) {
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(yaw_rate * (t - t_now), Vec3::UnitZ()).toRotationMatrix() * rotation;
  X.translation() = motion.position(t);
  return X;
}

}  // namespace

void validate_grasp_stages(const GraspStages& s, std::size_t pregrasps) {
  if (!s.active()) return;
  if (s.grasps.size() != pregrasps || s.backoff_m.size() != pregrasps) {
    throw Error("grasp stages need one grasp and one backoff_m per pregrasp (" + std::to_string(pregrasps) + ")");
  }
  for (std::size_t k = 0; k < pregrasps; ++k) {
    require_finite(s.grasps[k].matrix(), "grasp_stages.grasps[" + std::to_string(k) + "]");
    if (!std::isfinite(s.backoff_m[k])) throw Error("grasp_stages.backoff_m must be finite");
  }
  const std::pair<const char*, double> durations[] = {{"approach_time_s", s.approach_time_s},
                                                      {"close_time_s", s.close_time_s},
                                                      {"lift_time_s", s.lift_time_s},
                                                      {"step_s", s.step_s}};
  for (const auto& [name, value] : durations) {
    if (!(std::isfinite(value) && value > 0.0)) throw Error(std::string("grasp_stages.") + name + " must be finite and > 0");
  }
  // a step that long would skip a whole stage; one that short makes thousands of goals
  if (s.step_s > s.approach_time_s || (s.approach_time_s + s.close_time_s + s.lift_time_s) / s.step_s > 10000.0) {
    throw Error("grasp_stages.step_s must be <= approach_time_s and leave at most 10000 goals");
  }
  if (!std::isfinite(s.lift_height_m) || !std::isfinite(s.yaw_rate)) {
    throw Error("grasp_stages.lift_height_m and yaw_rate must be finite");
  }
  if (!(std::isfinite(s.margin_m) && s.margin_m >= 0.0)) throw Error("grasp_stages.margin_m must be finite and >= 0");
  for (std::size_t k = 0; k < s.boxes.size(); ++k) {
    try {
      validate_obstacle(s.boxes[k], k);
    } catch (const Error& e) {
      throw Error(std::string("grasp_stages.boxes: ") + e.what());
    }
  }
}

void grasp_stage_goals(const GraspStages& s, std::size_t k, const Pose& object_T_tool, const BodyMotion& motion,
                       const Mat3& rotation, double t_now, double t_end, std::vector<double>& times,
                       std::vector<Pose>& goals) {
  const double t_close_end = t_end + s.approach_time_s + s.close_time_s;
  const double stop = t_close_end + s.lift_time_s + 1e-9;
  const auto count = static_cast<std::size_t>(std::max(0.0, std::ceil((stop - t_end) / s.step_s)));
  times.resize(count);
  goals.resize(count);
  const Pose& object_T_grasp = s.grasps[k];
  const Pose lift_start = target_pose(motion, rotation, s.yaw_rate, t_now, t_close_end) * object_T_grasp;
  for (std::size_t i = 0; i < count; ++i) {
    const double t = t_end + static_cast<double>(i) * s.step_s;
    const double elapsed = t - t_end;
    times[i] = t;
    if (t >= t_close_end) {  // LIFT
      goals[i] = lift_start;
      goals[i].translation().z() += s.lift_height_m * min_jerk_ramp((t - t_close_end) / s.lift_time_s);
      continue;
    }
    const Pose X_O = target_pose(motion, rotation, s.yaw_rate, t_now, t);
    if (elapsed < s.approach_time_s) {  // APPROACH
      Pose local = Pose::Identity();
      local.translation().z() = s.backoff_m[k] * min_jerk_ramp(elapsed / s.approach_time_s);
      goals[i] = X_O * object_T_tool * local;
    } else {  // CLOSE
      goals[i] = X_O * object_T_grasp;
    }
  }
}

}  // namespace seqspa
