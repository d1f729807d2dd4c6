#pragma once
// Obstacles for planning: oriented boxes moving along a BodyMotion, with the clearance the optimizer
// keeps from them; point-to-box signed distance and box-box overlap.

#include <vector>

#include "seqspa/body_motion.hpp"
#include "seqspa/obb.hpp"

namespace seqspa {

/// An oriented box moving along `motion` (its centre), orientation held fixed.
struct Obstacle {
  Vec3 half_extents = Vec3::Constant(0.05);  ///< m, each > 0
  Mat3 rotation = Mat3::Identity();          ///< world_R_box
  BodyMotion motion = BodyMotion::fixed(Vec3::Zero());
  double clearance_m = 0.05;          ///< clearance the optimizer keeps from arm spheres, m (> 0)
  double gripper_clearance_m = 0.01;  ///< the same for gripper spheres, m (> 0)
  /// True for the grasp target: gripper spheres and gripper OBBs ignore it (the approach to the grasp
  /// is the Cartesian controller's business), arm links do not.
  bool ignore_gripper = false;
  /// Planner-internal, 0 as given (m, >= 0): added to the arm / gripper spheres' distances to this box
  /// when the plan's start (or a candidate's goal) lies inside its clearance, so that the collision
  /// cost vanishes there and no sphere need come closer to the box than it already is at that end.
  double distance_offset_m = 0.0;
  double gripper_distance_offset_m = 0.0;

  /// The box at absolute time t (s).
  Obb at(double t) const {
    Obb box;
    box.center = motion.position(t);
    box.rotation = rotation;
    box.half_extents = half_extents;
    return box;
  }
};

/// Throws Error naming `index` unless the obstacle's fields are finite and positive where required.
void validate_obstacle(const Obstacle& obstacle, std::size_t index);

/// Signed distance (m) from point x to a box (negative inside) and its gradient (unit outward
/// direction) in `normal`. At the exact centre the normal is the box's z axis.
double box_signed_distance(const Obb& box, const Vec3& x, Vec3& normal);

/// The largest gap (m) between the boxes' projections over the 15 separating-axis candidates, each
/// axis normalised: a lower bound of the distance between the boxes when > 0; <= 0 when no axis
/// separates them (they overlap).
double boxes_separation(const Obb& a, const Obb& b);

/// True when the two boxes overlap after growing `a` by `inflation_m` on every side (separating-axis
/// test over the 15 candidate axes).
bool boxes_overlap(const Obb& a, const Obb& b, double inflation_m = 0.0);

}  // namespace seqspa
