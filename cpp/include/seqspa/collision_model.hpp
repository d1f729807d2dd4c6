#pragma once
// The robot's collision model for the optimizer: one OBB per collision body (link mesh or gripper
// part) and collision control spheres whose union covers each OBB (seed Fig. 5), all fixed in joint
// frames.

#include <string>
#include <vector>

#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/geometry.hpp>
#include <pinocchio/multibody/model.hpp>

#include "seqspa/obb.hpp"

namespace seqspa {

/// An OBB fixed in the frame of joint `joint` (0 = the fixed base).
struct BodyObb {
  std::string body;        ///< URDF link name the collision geometry belongs to
  std::size_t joint = 0;   ///< Pinocchio joint index whose frame the box is expressed in
  Obb box;                 ///< in the joint frame, metres
  bool gripper = false;    ///< the body hangs below the flange frame (a gripper part)
};

/// A collision control point: a sphere fixed in the frame of joint `joint`.
struct ControlSphere {
  std::size_t body = 0;    ///< index into CollisionModel::obbs() of the OBB that contains it
  std::size_t joint = 0;   ///< Pinocchio joint index
  Vec3 center = Vec3::Zero();  ///< in the joint frame, metres
  double radius = 0.0;         ///< metres
  bool gripper = false;        ///< on a gripper body
};

/// The control spheres of one body (contiguous in CollisionModel::spheres()) and a sphere that
/// encloses them all, for rejecting far obstacles once per body.
struct SphereGroup {
  std::size_t joint = 0;       ///< Pinocchio joint index
  std::size_t first = 0;       ///< index of the body's first sphere
  std::size_t count = 0;       ///< number of its spheres
  Vec3 center = Vec3::Zero();  ///< of the enclosing sphere, in the joint frame, m
  double radius = 0.0;         ///< of the enclosing sphere, m
  bool gripper = false;        ///< a gripper body
};

/// Settings of the control-sphere layout.
struct SphereLayout {
  double max_spacing_m = 0.06;  ///< largest gap between neighbouring sphere centres along a body, m
  std::vector<std::string> bodies_without_spheres = {"base_link"};  ///< static bodies need none
};

/// A box fixed in a joint frame, placed in the world by that frame's pose M (its world centre, when
/// already known, given).
inline Obb placed_box(const Obb& local, const pinocchio::SE3& M, const Vec3& center) {
  Obb box;
  box.center = center;
  box.rotation = M.rotation() * local.rotation;
  box.half_extents = local.half_extents;
  return box;
}
inline Obb placed_box(const Obb& local, const pinocchio::SE3& M) {
  return placed_box(local, M, M.rotation() * local.center + M.translation());
}

/// Appends the points of one geometry object in its parent joint's frame (mesh vertices, or the 8
/// corners of a box) to `points`; throws Error for other shapes.
void append_geometry_points(const pinocchio::GeometryObject& object, std::vector<Vec3>& points);

class CollisionModel {
 public:
  CollisionModel() = default;

  /// Fits an OBB to every geometry object of `geometry` (mesh vertices, or the exact box of a box
  /// primitive), merging objects of the same URDF link, and covers each OBB with n equal spheres
  /// along its longest axis (half extents h0 <= h1 <= h2): centres at -h2 + (2k + 1) h2 / n, at most
  /// max_spacing_m apart, radius sqrt(h0^2 + h1^2 + (h2 / n)^2), so their union contains the box and
  /// the optimizer's clearance is conservative for the OBB check of validation.
  /// Bodies named in `gripper_bodies` are marked as gripper parts.
  static CollisionModel build(const pinocchio::Model& model, const pinocchio::GeometryModel& geometry,
                              const SphereLayout& layout, const std::vector<std::string>& gripper_bodies);

  const std::vector<BodyObb>& obbs() const { return obbs_; }
  const std::vector<ControlSphere>& spheres() const { return spheres_; }
  const std::vector<SphereGroup>& sphere_groups() const { return groups_; }

  /// World OBBs for the joint placements in `data` (after forward kinematics).
  void world_obbs(const pinocchio::Data& data, std::vector<Obb>& out) const;
  /// World sphere centres (3 x n_spheres) for the joint placements in `data`.
  void world_sphere_centers(const pinocchio::Data& data, Eigen::Matrix3Xd& out) const;

 private:
  std::vector<BodyObb> obbs_;
  std::vector<ControlSphere> spheres_;
  std::vector<SphereGroup> groups_;
};

}  // namespace seqspa
