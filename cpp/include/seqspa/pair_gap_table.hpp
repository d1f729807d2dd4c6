#pragma once
// A self-collision pair whose links are two joints apart: their relative pose depends on those two
// joint angles alone, so the hulls' distance is a periodic function of two angles. It is tabulated once
// (GJK at every node of an N x N grid over [0, 2 pi)^2) and bounded between nodes by the pair's
// Lipschitz constants: a lower bound at any angles, or over a box of angles, costs a lookup instead of
// GJK. On the UR5 these pairs (base / upper arm, shoulder / forearm, upper arm / wrist 1, forearm /
// wrist 2) sit a centimetre or two apart at every configuration, where neither bounding spheres nor
// OBBs separate them: before the tables they took most of the planner's self-collision time.

#include <memory>
#include <vector>

#include <pinocchio/multibody/model.hpp>

#include "seqspa/types.hpp"

namespace seqspa {

struct SelfCollisionBody;

class PairGapTable {
 public:
  /// Grid nodes per angle [R]: a bound lies up to (R_a + R_b) pi / N below the nearest node's
  /// distance: on the UR5 8.1 mm for shoulder / forearm, 6.9 mm for base / upper arm, 4.3 mm for upper
  /// arm / wrist 1, 2.5 mm for forearm / wrist 2 (their gaps: 1-2 cm). Building those four tables
  /// takes about 1 s on 2 cores, once per process (every model of the same geometry shares them).
  static constexpr int kDefaultNodes = 512;

  /// The table of a pair (near on joint k - 1, far on joint k + 1 of `model`, both joints revolute arm
  /// joints) or nullptr when the pair is not two revolute joints apart. `lever`: the pair's Lipschitz
  /// constants per arm joint (SelfCollisionPair::lever), m/rad.
  static std::shared_ptr<const PairGapTable> build(const pinocchio::Model& model, const SelfCollisionBody& near,
                                                   const SelfCollisionBody& far, const Vec6& lever,
                                                   int nodes = kDefaultNodes);

  int joint_a() const { return joint_a_; }  ///< arm joint index (0-based) of the first angle
  int joint_b() const { return joint_b_; }  ///< ... and of the second
  int nodes() const { return nodes_; }
  double slack() const { return slack_; }  ///< the most a bound lies below its nearest node's distance, m

  /// A lower bound (m) of the hulls' distance at arm configuration q (rad); <= 0 near an overlap.
  double at(const Vec6& q) const;

  /// A lower bound (m) of the hulls' distance over every configuration whose two angles lie within
  /// `reach_a` and `reach_b` (rad, >= 0) of q's.
  double within(const Vec6& q, double reach_a, double reach_b) const;

 private:
  PairGapTable() = default;
  float node(int level, int i, int j) const;

  int joint_a_ = 0, joint_b_ = 0;
  int nodes_ = 0;
  double step_ = 0.0;   // rad between nodes
  double slack_ = 0.0;  // the most the distance can fall from a node to any point within step / 2, m
  // levels_[0]: the distances at the nodes (row: angle a); levels_[l]: minima of 2^l x 2^l blocks
  std::vector<std::vector<float>> levels_;
};

}  // namespace seqspa
