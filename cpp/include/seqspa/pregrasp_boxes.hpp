#pragma once
// The online pregrasp filter's collision part (METHOD 6.3): every pregrasp's gripper boxes, placed on
// the target's pose and tested against the belt's top and the obstacle boxes in one call.

#include <cstdint>
#include <vector>

#include "seqspa/obb.hpp"

namespace seqspa {

/// Why a pregrasp is dropped: kept, its boxes reach below the belt's top, or one overlaps an obstacle.
enum class PregraspBlock : std::int8_t { Kept = 0, Belt = 1, Obstacle = 2 };

/// The gripper (and wrist) boxes of each pregrasp, in the object frame, grouped by pregrasp.
class PregraspBoxes {
 public:
  /// `boxes[k]` belongs to pregrasp `owner[k]` (in [0, pregrasps), non-decreasing). Throws Error for
  /// sizes that do not match, non-finite boxes or an owner out of range.
  PregraspBoxes(std::vector<Obb> boxes, std::vector<int> owner, int pregrasps);

  int pregrasps() const { return pregrasps_; }

  /// For each pregrasp (those with alive[i] false are left Kept and not tested): Belt when the lowest
  /// corner of one of its boxes on the target at world_T_object lies below belt_top_m (NaN: no belt),
  /// else Obstacle when one of its boxes overlaps an obstacle box (separating-axis test), else Kept.
  std::vector<PregraspBlock> blocked(const Pose& world_T_object, const std::vector<Obb>& obstacles,
                                     double belt_top_m, const std::vector<bool>& alive) const;

 private:
  std::vector<Obb> boxes_;
  std::vector<int> owner_;
  int pregrasps_;
};

}  // namespace seqspa
