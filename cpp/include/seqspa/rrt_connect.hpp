#pragma once
// A bidirectional rapidly-exploring random tree (RRT-Connect, Kuffner & LaValle 2000) in joint space,
// with random shortcuts: the path behind the optimizer's sampled guess (Planner::sampled_knots), for
// the local minima a smooth bump cannot leave (an arm that must pass an obstacle on its other side).

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "seqspa/types.hpp"

namespace seqspa {

struct RrtSettings {
  double step_rad = 0.4;        ///< longest extension of a tree toward a sample (joint-space norm), rad
  double resolution_rad = 0.08; ///< longest joint step between two checked configurations of an edge, rad
  int max_samples = 150;        ///< random samples before giving up
  int shortcut_attempts = 24;   ///< random shortcuts tried on a found path
  double time_budget_s = 0.001; ///< wall-clock cap of the search and the shortcuts (0: none), s
  std::uint64_t seed = 0;       ///< of the samples and the shortcuts
};

/// True when configuration q (rad) is free.
using ConfigurationFree = std::function<bool(const Vec6& q)>;

/// A path of configurations from `start` to `goal` (both taken as free) whose edges are free at every
/// resolution_rad, samples drawn uniformly in [lower, upper] (rad); nullopt when none was found within
/// max_samples or the time budget. Throws Error for bad settings or bounds.
std::optional<std::vector<Vec6>> rrt_connect(const Vec6& start, const Vec6& goal, const Vec6& lower,
                                             const Vec6& upper, const ConfigurationFree& free,
                                             const RrtSettings& settings);

/// True when every configuration on the segment a -> b, at most resolution_rad apart per joint, is free
/// (a itself is not checked).
bool segment_free(const Vec6& a, const Vec6& b, double resolution_rad, const ConfigurationFree& free);

}  // namespace seqspa
