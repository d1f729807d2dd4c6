#include "seqspa/rrt_connect.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

namespace seqspa {

namespace {

struct Tree {
  std::vector<Vec6> nodes;
  std::vector<int> parent;  // -1 at the root

  int nearest(const Vec6& q) const {
    int best = 0;
    double best_d = INFINITY;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const double d = (nodes[i] - q).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    return best;
  }

  int add(const Vec6& q, int from) {
    nodes.push_back(q);
    parent.push_back(from);
    return static_cast<int>(nodes.size()) - 1;
  }

  /// The root ... node path.
  std::vector<Vec6> path_to(int node) const {
    std::vector<Vec6> out;
    for (int i = node; i >= 0; i = parent[i]) out.push_back(nodes[i]);
    std::reverse(out.begin(), out.end());
    return out;
  }
};

enum class Extension { Trapped, Advanced, Reached };

/// One step of at most step_rad from the tree's nearest node toward q.
Extension extend(Tree& tree, const Vec6& q, const RrtSettings& s, const ConfigurationFree& free, int& added) {
  const int near = tree.nearest(q);
  const Vec6 delta = q - tree.nodes[near];
  const double length = delta.norm();
  const bool reaches = length <= s.step_rad;
  const Vec6 target = reaches ? q : Vec6(tree.nodes[near] + delta * (s.step_rad / length));
  if (!segment_free(tree.nodes[near], target, s.resolution_rad, free)) return Extension::Trapped;
  added = tree.add(target, near);
  return reaches ? Extension::Reached : Extension::Advanced;
}

}  // namespace

bool segment_free(const Vec6& a, const Vec6& b, double resolution_rad, const ConfigurationFree& free) {
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / resolution_rad)));
  for (int i = 1; i <= steps; ++i) {
    if (!free(a + (b - a) * (static_cast<double>(i) / steps))) return false;
  }
  return true;
}

std::optional<std::vector<Vec6>> rrt_connect(const Vec6& start, const Vec6& goal, const Vec6& lower,
                                             const Vec6& upper, const ConfigurationFree& free,
                                             const RrtSettings& s) {
  if (!(s.step_rad > 0 && s.resolution_rad > 0 && s.max_samples >= 0 && s.shortcut_attempts >= 0 &&
        s.time_budget_s >= 0))
    throw Error("RrtSettings: need step_rad > 0, resolution_rad > 0, max_samples >= 0, shortcut_attempts >= 0, "
                "time_budget_s >= 0");
  require_finite(start, "rrt_connect start");
  require_finite(goal, "rrt_connect goal");
  if (!lower.allFinite() || !upper.allFinite() || (upper.array() < lower.array()).any())
    throw Error("rrt_connect: the sampling bounds must be finite with lower <= upper");
  const auto started = std::chrono::steady_clock::now();
  const auto out_of_time = [&] {
    return s.time_budget_s > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() > s.time_budget_s;
  };
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  std::vector<Vec6> path;
  if (segment_free(start, goal, s.resolution_rad, free)) {
    path = {start, goal};
  } else {
    Tree from_start, from_goal;
    from_start.add(start, -1);
    from_goal.add(goal, -1);
    Tree* a = &from_start;
    Tree* b = &from_goal;
    for (int sample = 0; sample < s.max_samples && path.empty() && !out_of_time(); ++sample) {
      Vec6 q;
      for (int j = 0; j < kArmDof; ++j) q[j] = lower[j] + (upper[j] - lower[j]) * unit(rng);
      int new_a = -1;
      if (extend(*a, q, s, free, new_a) != Extension::Trapped) {
        // the other tree steps toward the new node until it reaches it or is stopped
        int new_b = -1;
        Extension e = Extension::Advanced;
        while (e == Extension::Advanced) e = extend(*b, a->nodes[new_a], s, free, new_b);
        if (e == Extension::Reached) {
          std::vector<Vec6> half_a = a->path_to(new_a), half_b = b->path_to(new_b);
          half_b.pop_back();  // the meeting node, already in half_a
          half_a.insert(half_a.end(), half_b.rbegin(), half_b.rend());
          if (a != &from_start) std::reverse(half_a.begin(), half_a.end());
          path = std::move(half_a);
        }
      }
      std::swap(a, b);
    }
    if (path.empty()) return std::nullopt;
  }
  // Random shortcuts: two points on the path (anywhere on its edges) joined by a free segment.
  for (int attempt = 0; attempt < s.shortcut_attempts && path.size() > 2 && !out_of_time(); ++attempt) {
    const double edges = static_cast<double>(path.size() - 1);
    double u = unit(rng) * edges, v = unit(rng) * edges;
    if (u > v) std::swap(u, v);
    const std::size_t i = static_cast<std::size_t>(u), k = static_cast<std::size_t>(v);
    if (k <= i) continue;  // on one edge: already straight
    const Vec6 p = path[i] + (path[i + 1] - path[i]) * (u - i);
    const Vec6 r = path[k] + (path[k + 1] - path[k]) * (v - k);
    if (!segment_free(p, r, s.resolution_rad, free)) continue;
    std::vector<Vec6> shorter(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(i) + 1);
    shorter.push_back(p);
    shorter.push_back(r);
    shorter.insert(shorter.end(), path.begin() + static_cast<std::ptrdiff_t>(k) + 1, path.end());
    path = std::move(shorter);
  }
  return path;
}

}  // namespace seqspa
