#include "seqspa/robot_model.hpp"

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/multibody/geometry.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <filesystem>
#include <random>

namespace seqspa {

namespace {

Pose to_pose(const pinocchio::SE3& M) { return Pose(M.toHomogeneousMatrix()); }

Pose rotation_about_z(double angle) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
  return T;
}

void require_positive(const Vec6& v, const std::string& what) {
  for (int j = 0; j < kArmDof; ++j) {
    if (!std::isfinite(v[j]) || v[j] <= 0.0) {
      throw Error(what + "[" + std::to_string(j) + "] must be finite and > 0, got " +
                  std::to_string(v[j]));
    }
  }
}

// Deterministic test configurations inside the limits, for checking the IK's frames.
std::vector<Vec6> probe_configurations(const JointLimits& limits) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vec6> out{Vec6::Zero()};
  for (int i = 0; i < 16; ++i) {
    Vec6 q;
    for (int j = 0; j < kArmDof; ++j) {
      const double lo = std::max(limits.lower[j], -M_PI), hi = std::min(limits.upper[j], M_PI);
      q[j] = lo + (hi - lo) * unit(rng);
    }
    out.push_back(q);
  }
  return out;
}

}  // namespace

RobotModel::RobotModel(const std::string& urdf_path, const RobotSpec& spec,
                       const std::vector<std::string>& package_dirs)
    : spec_(spec) {
  if (!std::filesystem::is_regular_file(urdf_path)) {
    throw Error("robot URDF not found: '" + urdf_path + "'");
  }
  if (spec.arm_joints.size() != static_cast<std::size_t>(kArmDof)) {
    throw Error("RobotSpec.arm_joints must name " + std::to_string(kArmDof) + " joints, got " +
                std::to_string(spec.arm_joints.size()));
  }
  if (!std::isfinite(spec.finger_opening_m) || spec.finger_opening_m < 0.0) {
    throw Error("RobotSpec.finger_opening_m must be finite and >= 0, got " +
                std::to_string(spec.finger_opening_m));
  }
  require_positive(spec.velocity_limit, "RobotSpec.velocity_limit");
  require_positive(spec.acceleration_limit, "RobotSpec.acceleration_limit");

  pinocchio::Model full;
  pinocchio::GeometryModel full_geometry;
  try {
    pinocchio::urdf::buildModel(urdf_path, full);
    pinocchio::urdf::buildGeom(full, urdf_path, pinocchio::COLLISION, full_geometry, package_dirs);
  } catch (const std::exception& e) {
    throw Error("cannot load robot URDF '" + urdf_path + "': " + e.what());
  }

  // Lock every joint but the arm's: fingers at the requested opening.
  std::vector<pinocchio::JointIndex> locked;
  Eigen::VectorXd q_reference = pinocchio::neutral(full);
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(full.njoints); ++j) {
    const std::string& name = full.names[j];
    const auto& arm = spec.arm_joints;
    if (std::find(arm.begin(), arm.end(), name) != arm.end()) {
      if (full.joints[j].nq() != 1 || full.joints[j].shortname().rfind("JointModelR", 0) != 0) {
        throw Error("arm joint '" + name + "' must be a single revolute joint");
      }
      continue;
    }
    const auto& fingers = spec.finger_joints;
    if (std::find(fingers.begin(), fingers.end(), name) == fingers.end()) {
      throw Error("URDF joint '" + name + "' is neither in RobotSpec.arm_joints nor in finger_joints");
    }
    const int idx = full.joints[j].idx_q();
    const double half = 0.5 * spec.finger_opening_m;
    if (half > full.upperPositionLimit[idx] + 1e-12) {
      throw Error("RobotSpec.finger_opening_m = " + std::to_string(spec.finger_opening_m) +
                  " exceeds the gripper's stroke (joint '" + name + "' upper limit " +
                  std::to_string(full.upperPositionLimit[idx]) + " m per finger)");
    }
    q_reference[idx] = half;
    locked.push_back(j);
  }
  for (const auto& name : spec.arm_joints) {
    if (!full.existJointName(name)) throw Error("URDF has no joint named '" + name + "'");
  }
  // Gripper parts: the bodies below the flange frame (read on the full model, whose frame tree the
  // reduction flattens).
  std::vector<std::string> gripper_bodies;
  if (!full.existFrame(spec.flange_frame)) throw Error("URDF has no frame named '" + spec.flange_frame + "'");
  const pinocchio::FrameIndex full_flange = full.getFrameId(spec.flange_frame);
  for (pinocchio::FrameIndex f = 0; f < full.frames.size(); ++f) {
    if (full.frames[f].type != pinocchio::BODY || f == full_flange) continue;
    for (pinocchio::FrameIndex a = f; a != 0; a = full.frames[a].parentFrame) {
      if (a == full_flange) {
        gripper_bodies.push_back(full.frames[f].name);
        break;
      }
      if (full.frames[a].parentFrame == a) break;
    }
  }
  pinocchio::buildReducedModel(full, full_geometry, locked, q_reference, model_, geometry_);
  for (int j = 0; j < kArmDof; ++j) {
    if (model_.names[j + 1] != spec.arm_joints[j]) {
      throw Error("RobotSpec.arm_joints must be in kinematic order base to tip; joint " +
                  std::to_string(j) + " of the URDF chain is '" + model_.names[j + 1] + "'");
    }
  }

  for (int j = 0; j < kArmDof; ++j) {  // the angular part of each joint's motion subspace
    const auto& joint = model_.joints[static_cast<std::size_t>(j + 1)];
    auto joint_data = joint.createData();
    joint.calc(joint_data, Eigen::VectorXd::Zero(model_.nq));
    joint_axes_[static_cast<std::size_t>(j)] = joint_data.S().matrix().block<3, 1>(3, 0).normalized();
  }
  limits_.lower = model_.lowerPositionLimit;
  limits_.upper = model_.upperPositionLimit;
  limits_.velocity = spec.velocity_limit;
  limits_.acceleration = spec.acceleration_limit;
  tool_frame_ = frame_index(spec.tool_frame);
  flange_frame_ = frame_index(spec.flange_frame);
  for (pinocchio::FrameIndex f = 0; f < model_.frames.size(); ++f) {
    if (model_.frames[f].type == pinocchio::BODY) link_frames_.push_back(f);
  }

  // UR geometry from the joint placements (ROS-Industrial URDF convention), then the fixed frames
  // between the DH chain and the URDF, checked on probe configurations.
  const auto& jp = model_.jointPlacements;
  const pinocchio::Frame& flange = model_.frames[flange_frame_];
  if (flange.parentJoint != static_cast<pinocchio::JointIndex>(kArmDof)) {
    throw Error("flange frame '" + spec.flange_frame + "' must be attached to the last arm joint");
  }
  UrDhParameters dh;
  dh.d1 = jp[1].translation().z();
  dh.a2 = -jp[3].translation().z();
  dh.a3 = -jp[4].translation().z();
  dh.d4 = jp[2].translation().y() + jp[3].translation().y() + jp[5].translation().y();
  dh.d5 = jp[6].translation().z();
  dh.d6 = flange.placement.translation().y();

  RobotWorkspace ws = make_workspace();
  const Pose flange_T_tool = to_pose(flange.placement.inverse() * model_.frames[tool_frame_].placement);
  const std::vector<Vec6> probes = probe_configurations(limits_);
  bool matched = false;
  for (double base_angle : {M_PI, 0.0}) {
    const Pose world_T_dhbase = rotation_about_z(base_angle);
    const UrIk bare(dh, world_T_dhbase, Pose::Identity(), limits_.lower, limits_.upper);
    const Pose dhflange_T_flange = bare.forward(Vec6::Zero()).inverse() *
                                   frame_pose(Vec6::Zero(), flange_frame_, ws);
    UrIk candidate(dh, world_T_dhbase, dhflange_T_flange * flange_T_tool, limits_.lower, limits_.upper);
    matched = std::all_of(probes.begin(), probes.end(), [&](const Vec6& q) {
      const Pose a = candidate.forward(q), b = tool_pose(q, ws);
      return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < 1e-8;
    });
    if (matched) {
      ik_ = candidate;
      break;
    }
  }
  if (!matched) {
    throw Error("robot URDF '" + urdf_path + "' is not a UR-type arm: its kinematics do not match the "
                "analytic IK's DH model");
  }

  collision_ = CollisionModel::build(model_, geometry_, spec.spheres, gripper_bodies);
  self_collision_ = SelfCollisionModel::build(model_, geometry_, collision_.obbs(), spec.self_collision_pairs);
}

pinocchio::FrameIndex RobotModel::frame_index(const std::string& name) const {
  if (!model_.existFrame(name)) throw Error("robot model has no frame named '" + name + "'");
  return model_.getFrameId(name);
}

void RobotModel::forward_kinematics(const Vec6& q, RobotWorkspace& ws) const {
  require_finite(q, "q");
  pinocchio::forwardKinematics(model_, ws.data, q);
  pinocchio::updateFramePlacements(model_, ws.data);
}

Pose RobotModel::frame_pose(const Vec6& q, pinocchio::FrameIndex frame, RobotWorkspace& ws) const {
  require_finite(q, "q");
  if (frame >= model_.frames.size()) throw Error("frame index out of range");
  pinocchio::forwardKinematics(model_, ws.data, q);
  return to_pose(pinocchio::updateFramePlacement(model_, ws.data, frame));
}

Mat6 RobotModel::frame_jacobian(const Vec6& q, pinocchio::FrameIndex frame, RobotWorkspace& ws) const {
  require_finite(q, "q");
  if (frame >= model_.frames.size()) throw Error("frame index out of range");
  Mat6 J = Mat6::Zero();
  pinocchio::computeFrameJacobian(model_, ws.data, q, frame, pinocchio::LOCAL_WORLD_ALIGNED, J);
  return J;
}

}  // namespace seqspa
