#include <gtest/gtest.h>

#include "seqspa/planner.hpp"
#include "test_planner_requests.hpp"

using namespace seqspa;
using namespace seqspa::test;

namespace {

// A 5 mm box at the corner of link `body`'s OBB (at home) that lies farthest from the link's hull.
Obstacle box_at_loosest_corner(std::size_t body, double& hull_gap_m) {
  RobotWorkspace ws = robot().make_workspace();
  robot().forward_kinematics(home(), ws);
  const BodyObb& obb = robot().collision().obbs()[body];
  const auto& hulls = robot().self_collision().bodies();
  const auto link = std::find_if(hulls.begin(), hulls.end(), [&](const auto& h) { return h.name == obb.body; });
  EXPECT_NE(link, hulls.end());
  const auto& M = ws.data.oMi[obb.joint];
  Obstacle box;
  box.half_extents = Vec3::Constant(0.005);
  hull_gap_m = -1.0;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 sign((corner & 1) ? 1.0 : -1.0, (corner & 2) ? 1.0 : -1.0, (corner & 4) ? 1.0 : -1.0);
    const Vec3 at = M.act(Vec3(obb.box.center + obb.box.rotation * sign.cwiseProduct(obb.box.half_extents)));
    Obb placed;
    placed.center = at;
    placed.half_extents = box.half_extents;
    const double gap = hull_box_gap(*link, M, placed);
    if (gap > hull_gap_m) {
      hull_gap_m = gap;
      box.motion = BodyMotion::fixed(at);
    }
  }
  return box;
}

std::size_t body_named(const std::string& name) {
  const auto& obbs = robot().collision().obbs();
  for (std::size_t b = 0; b < obbs.size(); ++b)
    if (obbs[b].body == name) return b;
  ADD_FAILURE() << "no body " << name;
  return 0;
}

}  // namespace

TEST(PlannerHullGap, ABoxInsideALinksObbButClearOfItsHullIsCertifiedByTheHull) {
  const PlannerSettings s = deterministic_settings();
  const Planner planner(robot(), s);
  RobotWorkspace ws = robot().make_workspace();
  double hull_gap = 0.0;
  const Obstacle box = box_at_loosest_corner(body_named("upper_arm_link"), hull_gap);
  // the precondition: at that corner the OBB overlaps the box and the hull keeps well away from it
  ASSERT_GT(hull_gap, s.validation_margin_m + s.validation_min_gap_m + 0.005);
  ASSERT_TRUE(planner.in_collision(home(), 0.0, {box}, 0.0, ws));  // the OBBs overlap
  const double gap = planner.clearance_bound(home(), 0.0, {box}, ws);
  EXPECT_GE(gap, s.validation_min_gap_m);
  EXPECT_LE(gap, hull_gap - s.validation_margin_m + 1e-9);  // no more than the hull's own distance
  EXPECT_NE(planner.goal_clearance(home(), 0.0, {box}, ws), GoalClearance::Blocked);
}

TEST(PlannerHullGap, ABoxOnTheLinkItselfIsStillACollision) {
  const PlannerSettings s = deterministic_settings();
  const Planner planner(robot(), s);
  RobotWorkspace ws = robot().make_workspace();
  robot().forward_kinematics(home(), ws);
  const BodyObb& obb = robot().collision().obbs()[body_named("upper_arm_link")];
  Obstacle box;
  box.half_extents = Vec3::Constant(0.01);
  box.motion = BodyMotion::fixed(ws.data.oMi[obb.joint].act(obb.box.center));  // the link's middle
  EXPECT_EQ(planner.clearance_bound(home(), 0.0, {box}, ws), -1.0);
  EXPECT_EQ(planner.goal_clearance(home(), 0.0, {box}, ws), GoalClearance::Blocked);
}
