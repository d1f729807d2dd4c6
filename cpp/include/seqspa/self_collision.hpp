#pragma once
// The arm against itself (METHOD.md, robot model): the convex hull of each URDF link's collision
// geometry, fixed in its joint frame, and the link pairs to check. On a serial chain the joints that
// move one link relative to another are those after the nearer link's joint up to the farther's: no
// joint (attached, as the gripper's palm and fingers on the last joint) or one joint (adjacent: the
// mechanism's own clearance) leaves a pair unchecked. A robot's certified list (seqspa.self_collision,
// which also drops the pairs that provably never touch) can replace that default.

#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <coal/collision_data.h>
#include <coal/shape/geometric_shapes.h>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/geometry.hpp>
#include <pinocchio/multibody/model.hpp>

#include "seqspa/collision_model.hpp"
#include "seqspa/obb.hpp"
#include "seqspa/pair_gap_table.hpp"
#include "seqspa/types.hpp"

namespace seqspa {

/// One link for self-collision: its geometry's convex hull and a bounding sphere, in its joint frame.
struct SelfCollisionBody {
  std::string name;                          ///< URDF link name
  std::size_t joint = 0;                     ///< Pinocchio joint index whose frame holds it
  std::shared_ptr<coal::ConvexBase> hull;    ///< convex hull of the link's geometry objects, joint frame
  std::vector<std::size_t> objects;          ///< its geometry objects (the exact meshes), by index
  Vec3 center = Vec3::Zero();                ///< bounding sphere centre, joint frame, m
  double radius = 0.0;                       ///< bounding sphere radius, m
  Obb box;                                   ///< the link's OBB of the collision model, joint frame
};

/// A checked pair: `near` sits on a joint before `far`'s; joints near.joint + 1 .. far.joint move them
/// relative to each other.
struct SelfCollisionPair {
  std::size_t near = 0;  ///< index into SelfCollisionModel::bodies()
  std::size_t far = 0;   ///< index into SelfCollisionModel::bodies()
  /// Per arm joint, base to tip: how far (m) the farther link's points reach from that joint's origin
  /// (0 off the joints between the two): the pair's distance changes by at most lever . |qd| m/s.
  Vec6 lever = Vec6::Zero();
};

/// A lower bound (m, >= 0) of the distance of two links' hulls at placements Ma and Mb (GJK; 0 where
/// they overlap). With `warm` (a request of SelfCollisionModel::warm_request()), GJK starts from that
/// request's last answer and leaves this one in it.
double hull_gap(const SelfCollisionBody& a, const pinocchio::SE3& Ma, const SelfCollisionBody& b,
                const pinocchio::SE3& Mb, const coal::DistanceRequest* warm = nullptr);

/// A lower bound (m, >= 0) of the distance of link a's hull at placement Ma to a box in the world (GJK;
/// 0 where they overlap): a lower bound of the link's mesh distance to it.
double hull_box_gap(const SelfCollisionBody& a, const pinocchio::SE3& Ma, const Obb& box);

/// Distance of a pair with its closest points (world frame, m).
struct SelfDistance {
  double distance = 0.0;        ///< m; negative: penetration depth of the hulls
  Vec3 on_near = Vec3::Zero();  ///< closest point on the nearer link
  Vec3 on_far = Vec3::Zero();   ///< closest point on the farther link
  Vec3 normal = Vec3::Zero();   ///< unit direction in which moving the farther link raises the distance
};

class SelfCollisionModel {
 public:
  SelfCollisionModel() = default;

  /// Hulls of every link with collision geometry (qhull through coal; the OBB from `boxes`, by link
  /// name) and the default pairs: every two links with at least two joints between them. With `pairs`
  /// (link names, either order), exactly those; throws Error for an unknown link or a pair that is
  /// attached or adjacent.
  static SelfCollisionModel build(const pinocchio::Model& model, const pinocchio::GeometryModel& geometry,
                                  const std::vector<BodyObb>& boxes,
                                  const std::vector<std::pair<std::string, std::string>>& pairs = {});

  const std::vector<SelfCollisionBody>& bodies() const { return bodies_; }
  const std::vector<SelfCollisionPair>& pairs() const { return pairs_; }

  /// The distance table of a pair two revolute joints apart (PairGapTable), else nullptr. The tables
  /// are built at the first call (about 1 s for the UR5's four, once per process; thread-safe).
  const PairGapTable* table(std::size_t pair) const;
  /// Builds the tables now (seqspa.Robot does, so that no planning call pays for them).
  void tabulate() const { table(0); }

  /// Lower bound (m) of a pair's distance from the bounding spheres at the placements in `data`.
  double sphere_gap(const pinocchio::Data& data, std::size_t pair) const;
  /// A lower bound (m) of a pair's distance at the placements in `data`, from the cheapest test that
  /// reaches `enough` (m): the bounding spheres', the pair's table at `q` (the arm configuration of
  /// `data`, rad; if given and the pair has one), the OBBs' separating-axis gap, else the hulls'
  /// distance (<= 0 where the hulls overlap).
  /// With `warm` (a request of warm_request(), one per pair), GJK starts from that pair's last answer:
  /// fewer iterations along a trajectory.
  double gap_bound(const pinocchio::Data& data, std::size_t pair, double enough,
                   const coal::DistanceRequest* warm = nullptr, const Vec6* q = nullptr) const;
  /// A distance request for gap_bound that carries GJK's last answer from call to call.
  static coal::DistanceRequest warm_request();
  /// Signed distance of the pair's hulls at the placements in `data`, with closest points: a lower
  /// bound of the meshes' distance.
  SelfDistance hull_distance(const pinocchio::Data& data, std::size_t pair) const;
  /// Distance (m) of the pair's exact geometry (meshes as coal BVH models; 0 when they intersect), at
  /// the placements in `data` and `geometry` (the model's collision geometry). About 100x the hulls' cost.
  double exact_distance(const pinocchio::Data& data, const pinocchio::GeometryModel& geometry,
                        std::size_t pair) const;

 private:
  struct Tables {  // built once, shared by the model's copies
    std::once_flag once;
    pinocchio::Model model;
    std::vector<std::shared_ptr<const PairGapTable>> of_pair;
  };

  std::vector<SelfCollisionBody> bodies_;
  std::vector<SelfCollisionPair> pairs_;
  std::shared_ptr<Tables> tables_;
};

}  // namespace seqspa
