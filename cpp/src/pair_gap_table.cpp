#include "seqspa/pair_gap_table.hpp"

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include "seqspa/self_collision.hpp"

namespace seqspa {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kFloatSlack = 1e-6;  // tabulated distances are floats rounded down; m (generous)
constexpr std::size_t kBuildThreads = 4;  // at most this many threads build a table

bool revolute_arm_joint(const pinocchio::Model& model, std::size_t k) {
  if (k < 1 || k >= model.joints.size() || k > static_cast<std::size_t>(kArmDof)) return false;
  const auto& joint = model.joints[k];
  return joint.nq() == 1 && joint.nv() == 1 && joint.idx_q() == static_cast<int>(k - 1) &&
         joint.shortname().rfind("JointModelR", 0) == 0;
}

float rounded_down(double value) {
  float f = static_cast<float>(value);
  if (static_cast<double>(f) > value) f = std::nextafter(f, -INFINITY);
  return f;
}

// Everything that determines a table: both hulls' vertices, the two joints' placements, the relative
// placement at two probe angle pairs (the axes), the levers and the node count.
std::vector<double> table_key(const pinocchio::Model& model, const SelfCollisionBody& near,
                              const SelfCollisionBody& far, double lever_a, double lever_b, int nodes) {
  std::vector<double> key{static_cast<double>(nodes), lever_a, lever_b};
  for (const SelfCollisionBody* body : {&near, &far}) {
    key.push_back(static_cast<double>(body->hull->num_points));
    for (unsigned int v = 0; v < body->hull->num_points; ++v) {
      const auto& p = (*body->hull->points)[v];
      key.insert(key.end(), {p[0], p[1], p[2]});
    }
  }
  for (std::size_t k = near.joint + 1; k <= far.joint; ++k) {
    const Eigen::Matrix4d M = model.jointPlacements[k].toHomogeneousMatrix();
    key.insert(key.end(), M.data(), M.data() + 16);
  }
  pinocchio::Data data(model);
  Eigen::VectorXd q = pinocchio::neutral(model);
  for (const auto& [a, b] : {std::pair{1.0, 0.0}, std::pair{0.0, 1.0}}) {
    q[static_cast<Eigen::Index>(near.joint)] = a;
    q[static_cast<Eigen::Index>(far.joint - 1)] = b;
    pinocchio::forwardKinematics(model, data, q);
    const Eigen::Matrix4d M = (data.oMi[near.joint].inverse() * data.oMi[far.joint]).toHomogeneousMatrix();
    key.insert(key.end(), M.data(), M.data() + 16);
  }
  return key;
}

}  // namespace

std::shared_ptr<const PairGapTable> PairGapTable::build(const pinocchio::Model& model, const SelfCollisionBody& near,
                                                        const SelfCollisionBody& far, const Vec6& lever, int nodes) {
  if (nodes < 8 || nodes > 4096 || (nodes & (nodes - 1)) != 0) {
    throw Error("PairGapTable: nodes must be a power of two in [8, 4096], got " + std::to_string(nodes));
  }
  const std::size_t ka = near.joint + 1, kb = far.joint;
  if (kb != ka + 1 || !revolute_arm_joint(model, ka) || !revolute_arm_joint(model, kb)) return nullptr;
  const int ia = static_cast<int>(ka - 1), ib = static_cast<int>(kb - 1);
  // (one table per geometry, process-wide: models of the same robot share it)
  static std::mutex mutex;
  static std::map<std::vector<double>, std::shared_ptr<const PairGapTable>> cache;
  std::vector<double> key = table_key(model, near, far, lever[ia], lever[ib], nodes);
  const std::lock_guard<std::mutex> lock(mutex);
  if (const auto it = cache.find(key); it != cache.end()) return it->second;

  auto table = std::shared_ptr<PairGapTable>(new PairGapTable());
  table->joint_a_ = ia;
  table->joint_b_ = ib;
  table->nodes_ = nodes;
  table->step_ = kTwoPi / nodes;
  // any point is within step / 2 of its nearest node in each angle
  table->slack_ = 0.5 * table->step_ * (lever[ia] + lever[ib]) + kFloatSlack;
  const auto n = static_cast<std::size_t>(nodes);
  std::vector<float> distances(n * n);
  const auto rows = [&](std::size_t first, std::size_t stride) {  // GJK along each row, warm-started
    pinocchio::Data data(model);
    Eigen::VectorXd q = pinocchio::neutral(model);
    const coal::DistanceRequest warm = SelfCollisionModel::warm_request();
    for (std::size_t i = first; i < n; i += stride) {
      q[ia] = static_cast<double>(i) * table->step_;
      for (std::size_t j = 0; j < n; ++j) {
        q[ib] = static_cast<double>(j) * table->step_;
        pinocchio::forwardKinematics(model, data, q);
        distances[i * n + j] =
            rounded_down(hull_gap(near, data.oMi[near.joint], far, data.oMi[far.joint], &warm));
      }
    }
  };
  const std::size_t threads = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, kBuildThreads);
  std::vector<std::thread> workers;
  for (std::size_t t = 1; t < threads; ++t) workers.emplace_back(rows, t, threads);
  rows(0, threads);
  for (std::thread& worker : workers) worker.join();
  table->levels_.push_back(std::move(distances));
  for (std::size_t size = n / 2; size >= 1; size /= 2) {  // minima of 2 x 2 blocks of the level below
    const std::vector<float>& below = table->levels_.back();
    std::vector<float> level(size * size);
    for (std::size_t i = 0; i < size; ++i) {
      for (std::size_t j = 0; j < size; ++j) {
        const std::size_t r = 2 * i * (2 * size) + 2 * j;
        level[i * size + j] = std::min({below[r], below[r + 1], below[r + 2 * size], below[r + 2 * size + 1]});
      }
    }
    table->levels_.push_back(std::move(level));
  }
  cache.emplace(std::move(key), table);
  return table;
}

float PairGapTable::node(int level, int i, int j) const {
  const int size = nodes_ >> level;
  return levels_[static_cast<std::size_t>(level)][static_cast<std::size_t>(i * size + j)];
}

double PairGapTable::at(const Vec6& q) const {
  const auto nearest = [&](double angle) {
    const auto i = static_cast<int>(std::lround(angle / step_)) % nodes_;
    return i < 0 ? i + nodes_ : i;
  };
  return node(0, nearest(q[joint_a_]), nearest(q[joint_b_])) - slack_;
}

double PairGapTable::within(const Vec6& q, double reach_a, double reach_b) const {
  // the nearest nodes of the angles in range, unwrapped: [lo, hi] with 0 <= lo (or every node)
  const auto nodes_in = [&](double angle, double reach, long& lo, long& hi) {
    const double base = angle - kTwoPi * std::floor(angle / kTwoPi);  // in [0, 2 pi)
    lo = std::lround((base - reach) / step_) + nodes_;
    hi = std::lround((base + reach) / step_) + nodes_;
    if (!(hi - lo < nodes_)) {  // (NaN too)
      lo = 0;
      hi = nodes_ - 1;
    }
  };
  long a_lo, a_hi, b_lo, b_hi;
  nodes_in(q[joint_a_], reach_a, a_lo, a_hi);
  nodes_in(q[joint_b_], reach_b, b_lo, b_hi);
  // the finest level on which the range spans at most 4 blocks per angle (coarser blocks: a looser
  // but still valid minimum)
  int level = 0;
  while (level + 1 < static_cast<int>(levels_.size()) &&
         std::max((a_hi >> level) - (a_lo >> level), (b_hi >> level) - (b_lo >> level)) > 3) {
    ++level;
  }
  const long size = nodes_ >> level;
  float smallest = INFINITY;
  for (long i = a_lo >> level; i <= a_hi >> level; ++i) {
    for (long j = b_lo >> level; j <= b_hi >> level; ++j) {
      smallest = std::min(smallest, node(level, static_cast<int>(i % size), static_cast<int>(j % size)));
    }
  }
  return smallest - slack_;
}

}  // namespace seqspa
