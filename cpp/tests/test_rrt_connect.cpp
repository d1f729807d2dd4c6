#include <gtest/gtest.h>

#include <cmath>

#include "seqspa/rrt_connect.hpp"

using namespace seqspa;

namespace {

// A wall across joint 0 at 0.4 < q0 < 0.6, open only where q1 > 0.8: the straight line from
// (0, 0, ...) to (1, 0, ...) crosses it, and a path must climb q1 to pass.
bool outside_wall(const Vec6& q) { return !(q[0] > 0.4 && q[0] < 0.6 && q[1] < 0.8); }

RrtSettings exhaustive() {
  RrtSettings s;
  s.max_samples = 5000;
  s.time_budget_s = 0.0;  // no wall-clock cap: the test must not depend on the machine's speed
  return s;
}

}  // namespace

TEST(RrtConnect, FindsAPathAroundAWallWhoseEverySegmentIsFree) {
  const Vec6 start = Vec6::Zero();
  Vec6 goal = Vec6::Zero();
  goal[0] = 1.0;
  const Vec6 lower = Vec6::Constant(-1.5), upper = Vec6::Constant(1.5);
  const RrtSettings s = exhaustive();
  const auto path = rrt_connect(start, goal, lower, upper, outside_wall, s);
  ASSERT_TRUE(path.has_value());
  ASSERT_GE(path->size(), 3u);  // the straight line is blocked
  EXPECT_EQ(path->front(), start);
  EXPECT_EQ(path->back(), goal);
  bool climbs = false;
  for (std::size_t i = 0; i + 1 < path->size(); ++i) {
    EXPECT_TRUE(segment_free((*path)[i], (*path)[i + 1], s.resolution_rad, outside_wall)) << "edge " << i;
    climbs = climbs || (*path)[i][1] > 0.8;
    EXPECT_TRUE(((*path)[i].array() >= lower.array() - 1e-12).all() &&
                ((*path)[i].array() <= upper.array() + 1e-12).all());
  }
  EXPECT_TRUE(climbs);
}

TEST(RrtConnect, IsDeterministicForASeedAndDiffersAcrossSeeds) {
  Vec6 goal = Vec6::Zero();
  goal[0] = 1.0;
  RrtSettings s = exhaustive();
  const Vec6 lower = Vec6::Constant(-1.5), upper = Vec6::Constant(1.5);
  const auto a = rrt_connect(Vec6::Zero(), goal, lower, upper, outside_wall, s);
  const auto b = rrt_connect(Vec6::Zero(), goal, lower, upper, outside_wall, s);
  s.seed = 7;
  const auto c = rrt_connect(Vec6::Zero(), goal, lower, upper, outside_wall, s);
  ASSERT_TRUE(a && b && c);
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t i = 0; i < a->size(); ++i) EXPECT_EQ((*a)[i], (*b)[i]);
  bool differs = a->size() != c->size();
  for (std::size_t i = 0; !differs && i < a->size(); ++i) differs = (*a)[i] != (*c)[i];
  EXPECT_TRUE(differs);
}

TEST(RrtConnect, AFreeStraightLineIsTheWholePath) {
  Vec6 goal = Vec6::Constant(0.3);
  const auto path = rrt_connect(Vec6::Zero(), goal, Vec6::Constant(-1), Vec6::Constant(1),
                                [](const Vec6&) { return true; }, exhaustive());
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->size(), 2u);
}

TEST(RrtConnect, AnEnclosedGoalHasNoPath) {
  Vec6 goal = Vec6::Zero();
  goal[0] = 1.0;
  // every configuration farther than 0.2 rad from the goal (and not the start itself) is blocked
  const ConfigurationFree near_ends = [&](const Vec6& q) { return (q - goal).norm() < 0.2 || q.norm() < 0.2; };
  RrtSettings s = exhaustive();
  s.max_samples = 300;
  EXPECT_FALSE(rrt_connect(Vec6::Zero(), goal, Vec6::Constant(-1.5), Vec6::Constant(1.5), near_ends, s));
}

TEST(RrtConnect, RefusesBadSettingsAndBounds) {
  const ConfigurationFree free = [](const Vec6&) { return true; };
  RrtSettings s;
  s.step_rad = 0.0;
  EXPECT_THROW(rrt_connect(Vec6::Zero(), Vec6::Ones(), -Vec6::Ones(), Vec6::Ones(), free, s), Error);
  s = RrtSettings{};
  EXPECT_THROW(rrt_connect(Vec6::Zero(), Vec6::Ones(), Vec6::Ones(), -Vec6::Ones(), free, s), Error);
  Vec6 bad = Vec6::Zero();
  bad[2] = NAN;
  EXPECT_THROW(rrt_connect(bad, Vec6::Ones(), -Vec6::Ones(), Vec6::Ones(), free, s), Error);
}
