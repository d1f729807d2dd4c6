#pragma once
// The robot model: URDF loaded by Pinocchio, reduced to the 6 arm joints with the gripper locked open;
// forward kinematics, frame Jacobians, joint limits, analytic IK and the collision models (obstacles, self).

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/geometry.hpp>
#include <pinocchio/multibody/model.hpp>

#include "seqspa/collision_model.hpp"
#include "seqspa/ik.hpp"
#include "seqspa/self_collision.hpp"
#include "seqspa/types.hpp"

namespace seqspa {

/// What the model needs beyond the URDF. Defaults: UR5 + the project's 2F-85-like gripper.
/// UR5 limits: the datasheet gives 180 deg/s (pi rad/s) on every joint and no acceleration limit
/// (the arm is torque-limited); 5 rad/s^2 is the conservative value of the ROS-Industrial UR MoveIt
/// configuration. Position limits come from the URDF.
struct RobotSpec {
  std::vector<std::string> arm_joints = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                         "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"};
  std::string tool_frame = "gripper_tcp";  ///< the tool-centre frame (between the finger pads)
  std::string flange_frame = "tool0";      ///< the arm's flange frame
  std::vector<std::string> finger_joints = {"gripper_left_finger_joint", "gripper_right_finger_joint"};
  double finger_opening_m = 0.085;  ///< opening the fingers are locked at (0 .. 0.085 m)
  Vec6 velocity_limit = Vec6::Constant(M_PI);  ///< rad/s, per joint
  Vec6 acceleration_limit = Vec6::Constant(5.0);  ///< rad/s^2, per joint
  SphereLayout spheres;  ///< collision control-sphere layout
  /// Link pairs checked against each other (either order); empty: every two links with at least two
  /// joints between them (SelfCollisionModel). seqspa.Robot passes its certified list.
  std::vector<std::pair<std::string, std::string>> self_collision_pairs;
};

/// Joint limits of the arm, base to tip.
struct JointLimits {
  Vec6 lower = Vec6::Zero();         ///< rad
  Vec6 upper = Vec6::Zero();         ///< rad
  Vec6 velocity = Vec6::Zero();      ///< rad/s
  Vec6 acceleration = Vec6::Zero();  ///< rad/s^2
};

/// Preallocated scratch space for one thread's kinematics calls (Pinocchio Data).
struct RobotWorkspace {
  explicit RobotWorkspace(const pinocchio::Model& model) : data(model) {}
  pinocchio::Data data;
};

/// Immutable after construction; thread-safe for calls that take a RobotWorkspace.
class RobotModel {
 public:
  /// Loads `urdf_path` (package:// URIs resolved against `package_dirs`). Throws Error when the file
  /// is missing or malformed, or a joint or frame named in `spec` is absent or of the wrong type.
  explicit RobotModel(const std::string& urdf_path, const RobotSpec& spec = RobotSpec{},
                      const std::vector<std::string>& package_dirs = {});

  const pinocchio::Model& model() const { return model_; }
  const pinocchio::GeometryModel& collision_geometry() const { return geometry_; }
  const RobotSpec& spec() const { return spec_; }
  const JointLimits& limits() const { return limits_; }
  const UrIk& ik() const { return ik_; }
  const CollisionModel& collision() const { return collision_; }
  const SelfCollisionModel& self_collision() const { return self_collision_; }
  pinocchio::FrameIndex tool_frame() const { return tool_frame_; }
  pinocchio::FrameIndex flange_frame() const { return flange_frame_; }
  /// Each arm joint's rotation axis in its own frame (unit vectors), base to tip.
  const std::array<Vec3, kArmDof>& joint_axes() const { return joint_axes_; }
  /// Body frames (one per URDF link), in model order.
  const std::vector<pinocchio::FrameIndex>& link_frames() const { return link_frames_; }
  /// Frame index by name; throws Error for an unknown name.
  pinocchio::FrameIndex frame_index(const std::string& name) const;

  RobotWorkspace make_workspace() const { return RobotWorkspace(model_); }

  /// Joint and frame placements for `q` (rad), into `ws.data` (oMi, oMf). Throws on non-finite q.
  void forward_kinematics(const Vec6& q, RobotWorkspace& ws) const;
  /// world_T_frame(q).
  Pose frame_pose(const Vec6& q, pinocchio::FrameIndex frame, RobotWorkspace& ws) const;
  /// world_T_tool(q) of the tool-centre frame.
  Pose tool_pose(const Vec6& q, RobotWorkspace& ws) const { return frame_pose(q, tool_frame_, ws); }
  /// 6x6 Jacobian of `frame` at its origin, world-aligned axes: rows (v_x, v_y, v_z, w_x, w_y, w_z).
  Mat6 frame_jacobian(const Vec6& q, pinocchio::FrameIndex frame, RobotWorkspace& ws) const;

 private:
  RobotSpec spec_;
  pinocchio::Model model_;
  pinocchio::GeometryModel geometry_;
  JointLimits limits_;
  UrIk ik_;
  CollisionModel collision_;
  SelfCollisionModel self_collision_;
  pinocchio::FrameIndex tool_frame_ = 0, flange_frame_ = 0;
  std::vector<pinocchio::FrameIndex> link_frames_;
  std::array<Vec3, kArmDof> joint_axes_;
};

}  // namespace seqspa
