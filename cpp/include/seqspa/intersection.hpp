#pragma once
// Intersection estimate (METHOD.md 7.3): when and where the arm should meet a moving pregrasp.

#include <array>
#include <functional>

#include "seqspa/body_motion.hpp"
#include "seqspa/bspline.hpp"
#include "seqspa/min_jerk.hpp"
#include "seqspa/planner_settings.hpp"
#include "seqspa/robot_model.hpp"

namespace seqspa {

/// The grasp target: its predicted motion and its orientation (held at the latest observation).
struct TargetState {
  BodyMotion motion = BodyMotion::fixed(Vec3::Zero());
  Mat3 rotation = Mat3::Identity();  ///< world_R_object
  /// A meeting after this absolute time (s) is taken only when no earlier one can be: a replan keeps
  /// the arrival of the plan it replaces instead of pushing it back (inf: no preference).
  double latest_arrival = INFINITY;
  /// The velocity (m/s) the pregrasp is met with, in place of the motion's: the no-prediction case
  /// (METHOD 7.3), a target at rest at its current pose met with its measured velocity. NaN: the
  /// motion's velocity at the meeting.
  Vec3 end_velocity = Vec3::Constant(NAN);

  /// The velocity (m/s) the pregrasp is met with at absolute time t (s).
  Vec3 velocity_at(double t) const { return end_velocity.allFinite() ? end_velocity : motion.velocity(t); }
  /// The yaw rate (rad/s, about world z) the target turns at: the motion's (0 without yaw, or when
  /// the pregrasp is met with end_velocity: the target held at its current pose).
  double yaw_rate() const { return end_velocity.allFinite() ? 0.0 : motion.yaw_rate(); }
  /// world_T_object at absolute time t (s): `rotation` (the pose at t_now, s) turned about world z
  /// by yaw_rate() (t - t_now), at the motion's position.
  Pose pose_at(double t, double t_now) const;
  /// The twist (linear m/s, angular rad/s; world frame) of a point fixed to the target at `lever`
  /// (m) from its centre, at absolute time t (s): velocity_at(t) + w x lever, w = yaw_rate() z.
  Vec6 point_twist(const Vec3& lever, double t) const;
};

struct Intersection {
  bool found = false;
  double duration = 0.0;      ///< T*, s from the plan start
  Vec6 q_goal = Vec6::Zero();   ///< joint goal, rad
  Vec6 qd_goal = Vec6::Zero();  ///< joint velocity matching the target's velocity, rad/s
  Vec6 qdd_goal = Vec6::Zero(); ///< the primitive's end acceleration, rad/s^2
  Pose pregrasp = Pose::Identity();  ///< world_T_tool at the meeting time
  Vec3 pregrasp_velocity = Vec3::Zero();  ///< m/s
  std::array<MinJerkAxis, kArmDof> primitives{};
  double score = 0.0;
  bool tight = false;  ///< the goal is free but inside an obstacle's clearance (its score is penalized)
  int samples = 0;  ///< meeting times tried
  int branch = -1;  ///< IK branch of q_goal
  bool refined = false;  ///< the fine pass ran (else duration is the coarse pass's, within fine_steps steps)
};

/// The fine pass tries this many intersection_step_s steps on each side of the coarse winner.
inline int fine_steps(const PlannerSettings& s) { return s.intersection_coarse_steps - 1; }

/// How a goal configuration stands against the obstacles: its arm overlaps one (Blocked), is free but
/// inside the clearance the optimizer keeps, so the collision cost cannot vanish at the fixed end
/// (Tight), or is clear of every clearance (Clear). ToolBlocked and ToolTight: the same caused by the
/// bodies on the last joint (wrist 3 and the gripper), whose pose the tool pose fixes, so every IK
/// branch of the goal is at least as bad (no other branch is searched).
enum class GoalClearance { Blocked, Tight, Clear, ToolBlocked, ToolTight };

/// The clearance of goal configuration q (rad) at absolute time t (s).
using GoalCheck = std::function<GoalClearance(const Vec6& q, double t)>;

/// The damped least-squares joint velocity (rad/s) that moves the tool frame at q with `twist`
/// (v; w: m/s, rad/s, world-aligned at the tool origin); damping mu.
Vec6 dls_joint_velocity(const RobotModel& robot, RobotWorkspace& ws, const Vec6& q, const Vec6& twist,
                        double damping);

/// Searches meeting times T in [t_min, t_max] for the pregrasp object_T_tool placed on the target
/// (world_T_tool(t) = [R_obj, p_obj(t)] * object_T_tool), from the arm state `start` at absolute time
/// t_now (s). IK follows one branch (first the one nearest the start); each sample is scored by the
/// primitives' closed-form jerk cost plus rho T and must keep the primitives within the feasibility
/// fraction. At a sample that would win, a goal that is not Clear is replaced by the best-scoring
/// branch whose goal is Clear, else the best-scoring one that is not Blocked (none: not a candidate);
/// a Tight goal's score carries a large penalty, so any Clear meeting time wins over it. The coarse pass
/// samples every intersection_coarse_steps steps; `refine` then runs refine_intersection (else the result is left unrefined).
Intersection find_intersection(const RobotModel& robot, RobotWorkspace& ws, const JointState& start,
                               double t_now, const TargetState& target, const Pose& object_T_tool,
                               const PlannerSettings& settings, const GoalCheck& goal_ok = nullptr,
                               bool refine = true);

/// The fine pass: fine_steps steps on each side of an unrefined coarse winner `best` (from its goal and
/// IK branch), which it replaces by a better-scoring sample; nothing to do once refined.
void refine_intersection(const RobotModel& robot, RobotWorkspace& ws, const JointState& start, double t_now,
                         const TargetState& target, const Pose& object_T_tool, const PlannerSettings& settings,
                         const GoalCheck& goal_ok, Intersection& best);

}  // namespace seqspa
