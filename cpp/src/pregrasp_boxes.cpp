#include "seqspa/pregrasp_boxes.hpp"

#include <cmath>
#include <string>

#include "seqspa/obstacles.hpp"

namespace seqspa {

PregraspBoxes::PregraspBoxes(std::vector<Obb> boxes, std::vector<int> owner, int pregrasps)
    : boxes_(std::move(boxes)), owner_(std::move(owner)), pregrasps_(pregrasps) {
  if (pregrasps < 0) throw Error("PregraspBoxes: pregrasps must be >= 0");
  if (owner_.size() != boxes_.size()) throw Error("PregraspBoxes: one owner per box");
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    const Obb& b = boxes_[k];
    if (!b.center.allFinite() || !b.rotation.allFinite() || !b.half_extents.allFinite() ||
        (b.half_extents.array() < 0.0).any()) {
      throw Error("PregraspBoxes: box " + std::to_string(k) + " must be finite with half extents >= 0");
    }
    if (owner_[k] < 0 || owner_[k] >= pregrasps || (k > 0 && owner_[k] < owner_[k - 1])) {
      throw Error("PregraspBoxes: owners must be non-decreasing pregrasp indices in [0, pregrasps)");
    }
  }
}

std::vector<PregraspBlock> PregraspBoxes::blocked(const Pose& world_T_object, const std::vector<Obb>& obstacles,
                                                  double belt_top_m, const std::vector<bool>& alive) const {
  if (alive.size() != static_cast<std::size_t>(pregrasps_)) throw Error("PregraspBoxes: one alive flag per pregrasp");
  std::vector<PregraspBlock> out(static_cast<std::size_t>(pregrasps_), PregraspBlock::Kept);
  const bool belt = !std::isnan(belt_top_m);
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    const auto i = static_cast<std::size_t>(owner_[k]);
    if (!alive[i] || out[i] != PregraspBlock::Kept) continue;
    const Obb box = boxes_[k].transformed(world_T_object);
    // lowest corner: c_z - sum_j |R_zj| h_j
    if (belt && box.center.z() - box.rotation.row(2).cwiseAbs().dot(box.half_extents) < belt_top_m) {
      out[i] = PregraspBlock::Belt;
    }
  }
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    const auto i = static_cast<std::size_t>(owner_[k]);
    if (!alive[i] || out[i] != PregraspBlock::Kept) continue;
    const Obb box = boxes_[k].transformed(world_T_object);
    for (const Obb& obstacle : obstacles) {
      if (boxes_overlap(box, obstacle, 0.0)) {
        out[i] = PregraspBlock::Obstacle;
        break;
      }
    }
  }
  return out;
}

}  // namespace seqspa
