#include <gtest/gtest.h>

#include "seqspa/planner.hpp"
#include "test_planner_requests.hpp"

using namespace seqspa;
using namespace seqspa::test;

namespace {

PlannerSettings sampled_settings() {
  PlannerSettings s = deterministic_settings();
  s.sampled_guess = true;
  s.sampled_guess_time_budget_s = 0.0;  // bounded by the samples only: the same path on any machine
  s.sampled_guess_samples = 2000;
  return s;
}

}  // namespace

TEST(PlannerSampledGuess, GoesAroundABoxOnTheStraightPathAndKeepsTheEnds) {
  const PlannerSettings s = sampled_settings();
  const Planner planner(robot(), s);
  PlannerWorkspace pws(robot(), s);
  PlanRequest request = simple_request(1);
  request.start.q[0] += 1.2;  // the shoulder swings 1.2 rad to the target: a long way round
  const Candidate c = planner.intersect(request, 0, pws);
  ASSERT_TRUE(c.intersection.found);
  const Intersection& hit = c.intersection;
  const int K = 20;
  // nothing in the way: the straight line is free and the plain guess is near it
  EXPECT_FALSE(planner.sampled_knots(request, hit, request.obstacles, K, pws.robot).has_value());

  // a box where the wrist passes halfway along the straight joint-space line
  const Vec6 mid = 0.5 * (request.start.q + hit.q_goal);
  robot().forward_kinematics(mid, pws.robot);
  Obstacle box;
  box.half_extents = Vec3::Constant(0.03);
  box.motion = BodyMotion::fixed(pws.robot.data.oMi[4].translation());
  request.obstacles = {box};
  ASSERT_TRUE(planner.in_collision(mid, hit.duration / 2, request.obstacles, 0.0, pws.robot));
  ASSERT_FALSE(planner.in_collision(request.start.q, 0.0, request.obstacles, s.sampled_guess_inflation_m, pws.robot));
  ASSERT_FALSE(planner.in_collision(hit.q_goal, hit.duration, request.obstacles, s.sampled_guess_inflation_m, pws.robot));

  const auto knots = planner.sampled_knots(request, hit, request.obstacles, K, pws.robot);
  ASSERT_TRUE(knots.has_value());
  ASSERT_EQ(knots->cols(), K + 1);
  EXPECT_TRUE(knots->col(0).isApprox(request.start.q, 1e-12));
  EXPECT_TRUE(knots->col(K).isApprox(hit.q_goal, 1e-12));
  for (int m = 0; m <= K; ++m) {
    EXPECT_FALSE(planner.in_collision(knots->col(m), hit.duration * m / K, request.obstacles, 0.0, pws.robot)) << m;
  }
  // the same path again (seeded), and none with no samples
  const auto again = planner.sampled_knots(request, hit, request.obstacles, K, pws.robot);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(*again, *knots);
  PlannerSettings none = s;
  none.sampled_guess_samples = 0;
  const Planner no_samples(robot(), none);
  EXPECT_FALSE(no_samples.sampled_knots(request, hit, request.obstacles, K, pws.robot).has_value());
}

TEST(PlannerSampledGuess, BadSettingsThrowNamingTheField) {
  PlannerSettings s;
  s.sampled_guess_inflation_m = -0.01;
  EXPECT_THROW(Planner(robot(), s), Error);
  s = PlannerSettings{};
  s.sampled_guess_samples = -1;
  EXPECT_THROW(Planner(robot(), s), Error);
  s = PlannerSettings{};
  s.sampled_guess_time_budget_s = NAN;
  try {
    const Planner p(robot(), s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sampled_guess_time_budget_s"), std::string::npos) << e.what();
  }
}
