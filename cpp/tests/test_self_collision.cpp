// The self-collision model (hull lower bounds against the exact meshes, pair levers, the pair list)
// and the planner's self-collision checks: the validation sweep, the goal check and the field.
#include <gtest/gtest.h>

#include <pinocchio/algorithm/kinematics.hpp>

#include <random>

#include "seqspa/gradient_field.hpp"
#include "seqspa/planner.hpp"
#include "test_planner_requests.hpp"

using namespace seqspa;
using seqspa::test::deterministic_settings;
using seqspa::test::home;
using seqspa::test::robot;

namespace {

// Upper arm up, elbow folded back: the wrist and the gripper inside the upper arm and the shoulder.
Vec6 folded() {
  Vec6 q;
  q << 0.0, -M_PI_2, 2.9, 0.0, 0.0, 0.0;
  return q;
}

std::vector<Vec6> random_configurations(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::vector<Vec6> out(static_cast<std::size_t>(n));
  for (Vec6& q : out) {
    for (int j = 0; j < kArmDof; ++j) q[j] = angle(rng);
  }
  return out;
}

std::size_t pair_index(const SelfCollisionModel& self, const std::string& a, const std::string& b) {
  for (std::size_t p = 0; p < self.pairs().size(); ++p) {
    if (self.bodies()[self.pairs()[p].near].name == a && self.bodies()[self.pairs()[p].far].name == b) return p;
  }
  throw std::runtime_error("no pair " + a + " / " + b);
}

// A trajectory at rest at both ends from q0 to q1 over `duration` s (control points on the segment).
UniformBspline straight(const Vec6& q0, const Vec6& q1, double duration, int segments = 12) {
  ControlPoints Q(kArmDof, segments + 3);
  for (int i = 0; i < segments + 3; ++i) {
    const double s = std::clamp((i - 2.0) / (segments - 2.0), 0.0, 1.0);
    const double smooth = s * s * (3.0 - 2.0 * s);
    Q.col(i) = q0 + smooth * (q1 - q0);
  }
  return UniformBspline(Q, duration / segments);
}

// The intersection validate() compares the end with: the tool at rest at the trajectory's end.
Intersection ending_at(const UniformBspline& trajectory) {
  RobotWorkspace ws = robot().make_workspace();
  Intersection hit;
  hit.found = true;
  hit.duration = trajectory.duration();
  hit.q_goal = trajectory.evaluate(trajectory.duration()).q;
  hit.pregrasp = robot().tool_pose(hit.q_goal, ws);
  return hit;
}

}  // namespace

TEST(SelfCollision, DefaultPairsAreEveryTwoLinksAtLeastTwoJointsApart) {
  const SelfCollisionModel& self = robot().self_collision();
  const std::size_t n = self.bodies().size();
  std::size_t expected = 0;
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const auto ja = self.bodies()[a].joint, jb = self.bodies()[b].joint;
      expected += (ja > jb ? ja - jb : jb - ja) >= 2;
    }
  }
  EXPECT_EQ(self.pairs().size(), expected);
  EXPECT_GE(expected, 26u);  // the certified list of seqspa.self_collision has 26 of them
  for (const auto& p : self.pairs()) {
    EXPECT_GE(self.bodies()[p.far].joint, self.bodies()[p.near].joint + 2);
    for (int k = 0; k < kArmDof; ++k) {  // a lever on exactly the joints between the two links
      const bool between = static_cast<std::size_t>(k + 1) > self.bodies()[p.near].joint &&
                           static_cast<std::size_t>(k + 1) <= self.bodies()[p.far].joint;
      EXPECT_EQ(p.lever[k] > 0.0, between);
    }
  }
}

TEST(SelfCollision, AGivenPairListIsTakenAndAdjacentOrUnknownLinksAreRefused) {
  RobotSpec spec;
  spec.self_collision_pairs = {{"wrist_3_link", "upper_arm_link"}};
  const RobotModel one(SEQSPA_TEST_URDF, spec);
  ASSERT_EQ(one.self_collision().pairs().size(), 1u);
  const auto& p = one.self_collision().pairs()[0];
  EXPECT_EQ(one.self_collision().bodies()[p.near].name, "upper_arm_link");  // ordered base to tip
  spec.self_collision_pairs = {{"forearm_link", "wrist_1_link"}};
  EXPECT_THROW(RobotModel(SEQSPA_TEST_URDF, spec), Error);
  spec.self_collision_pairs = {{"forearm_link", "no_such_link"}};
  EXPECT_THROW(RobotModel(SEQSPA_TEST_URDF, spec), Error);
}

TEST(SelfCollision, SpheresBoxesAndHullsBoundTheMeshDistanceFromBelow) {
  const SelfCollisionModel& self = robot().self_collision();
  RobotWorkspace ws = robot().make_workspace();
  int touching = 0;
  for (const Vec6& q : random_configurations(60, 7)) {
    pinocchio::forwardKinematics(robot().model(), ws.data, q);
    for (std::size_t p = 0; p < self.pairs().size(); ++p) {
      const double mesh = self.exact_distance(ws.data, robot().collision_geometry(), p);
      const SelfDistance hull = self.hull_distance(ws.data, p);
      touching += mesh <= 0.0;
      EXPECT_LE(self.sphere_gap(ws.data, p), mesh + 1e-9);
      EXPECT_LE(hull.distance, mesh + 1e-4 * std::abs(mesh) + 1e-9);  // (GJK's relative tolerance)
      EXPECT_LE(self.gap_bound(ws.data, p, 1.0), std::max(mesh, 0.0) + 1e-6);
      if (mesh <= 0.0) EXPECT_LE(self.gap_bound(ws.data, p, 1.0), 0.0);  // a touch is never cleared
      if (hull.distance > 1e-4) EXPECT_NEAR((hull.on_far - hull.on_near).norm(), hull.distance, 1e-5);
    }
  }
  EXPECT_GT(touching, 0);  // random configurations fold the arm into itself now and then
}

TEST(SelfCollision, EveryTierOfTheGapBoundStaysBelowTheHullDistance) {
  const SelfCollisionModel& self = robot().self_collision();
  RobotWorkspace ws = robot().make_workspace();
  int cheap = 0;  // bounds that reached `enough` without the hulls (spheres or OBBs)
  for (const Vec6& q : random_configurations(200, 11)) {
    pinocchio::forwardKinematics(robot().model(), ws.data, q);
    for (std::size_t p = 0; p < self.pairs().size(); ++p) {
      const double hull = std::max(self.hull_distance(ws.data, p).distance, 0.0);
      for (const double enough : {0.0, 0.003, 0.01, 0.03, 0.1}) {
        const double bound = self.gap_bound(ws.data, p, enough);
        EXPECT_LE(bound, hull * (1.0 + 1e-4) + 1e-9) << "pair " << p << " enough " << enough;
        if (hull > enough + 0.03) EXPECT_GE(bound, enough) << "pair " << p;  // the hull tier is reached
        cheap += enough > 0.0 && bound >= enough && bound < hull * (1.0 - 1e-3);
      }
    }
  }
  EXPECT_GT(cheap, 0);
}

TEST(SelfCollision, APairsDistanceChangesNoFasterThanItsLevers) {
  const SelfCollisionModel& self = robot().self_collision();
  RobotWorkspace ws = robot().make_workspace();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> step(-0.02, 0.02);
  for (const Vec6& q : random_configurations(40, 9)) {
    Vec6 dq;
    for (int j = 0; j < kArmDof; ++j) dq[j] = step(rng);
    for (std::size_t p = 0; p < self.pairs().size(); ++p) {
      pinocchio::forwardKinematics(robot().model(), ws.data, q);
      const double before = self.hull_distance(ws.data, p).distance;
      pinocchio::forwardKinematics(robot().model(), ws.data, q + dq);
      const double after = self.hull_distance(ws.data, p).distance;
      if (before <= 0.0 || after <= 0.0) continue;  // (penetration depths are not distances)
      EXPECT_LE(std::abs(after - before), self.pairs()[p].lever.dot(dq.cwiseAbs()) + 1e-5);
    }
  }
}

TEST(SelfCollision, ValidationRejectsATrajectoryThroughTheFoldAndPassesOneThatStaysClear) {
  const Planner planner(robot(), deterministic_settings());
  RobotWorkspace ws = robot().make_workspace();
  PlanRequest request = seqspa::test::simple_request(1);
  const UniformBspline into_fold = straight(home(), folded(), 4.0);
  EXPECT_EQ(planner.validate(into_fold, request, ending_at(into_fold), ws), PlanStatus::SelfCollision);
  Vec6 turned = home();
  turned[0] += 0.8;  // the base turns, nothing folds
  const UniformBspline clear = straight(home(), turned, 4.0);
  EXPECT_EQ(planner.validate(clear, request, ending_at(clear), ws), PlanStatus::Ok);
}

TEST(SelfCollision, AFoldedGoalIsBlockedAndHomeIsClear) {
  const Planner planner(robot(), deterministic_settings());
  RobotWorkspace ws = robot().make_workspace();
  EXPECT_EQ(planner.goal_clearance(folded(), 0.0, {}, ws), GoalClearance::Blocked);
  EXPECT_EQ(planner.goal_clearance(home(), 0.0, {}, ws), GoalClearance::Clear);
}

TEST(SelfCollision, TheForearmAndWrist2AreNearAtHomeButClear) {
  // the nearest pair in most poses: its hulls come within centimetres, the meshes stay apart
  const SelfCollisionModel& self = robot().self_collision();
  RobotWorkspace ws = robot().make_workspace();
  pinocchio::forwardKinematics(robot().model(), ws.data, home());
  const std::size_t p = pair_index(self, "forearm_link", "wrist_2_link");
  EXPECT_GT(self.hull_distance(ws.data, p).distance, 0.0);
  EXPECT_LT(self.sphere_gap(ws.data, p), 0.0);  // the spheres alone could not tell
}

TEST(SelfCollision, TheFieldsGradientMatchesFiniteDifferencesAndPushesTheLinksApart) {
  CollisionWorkspace ws(robot());
  const double clearance = 0.05;
  Vec6 q = folded();
  q[2] = 2.5;  // folded, the wrist near the upper arm and the shoulder but not through them
  Vec6 g;
  const double cost = self_collision_cost(robot(), ws, q, clearance, g);
  ASSERT_GT(cost, 0.0);
  for (int j = 0; j < kArmDof; ++j) {
    const double h = 1e-6;
    Vec6 dq = Vec6::Zero(), unused;
    dq[j] = h;
    const double numeric = (self_collision_cost(robot(), ws, q + dq, clearance, unused) -
                            self_collision_cost(robot(), ws, q - dq, clearance, unused)) / (2 * h);
    EXPECT_NEAR(g[j], numeric, 1e-3 * std::max(1.0, std::abs(numeric))) << "joint " << j;
  }
  Vec6 unused;  // a small step down the gradient lowers the cost
  EXPECT_LT(self_collision_cost(robot(), ws, q - 1e-3 * g / g.norm(), clearance, unused), cost);
  EXPECT_EQ(self_collision_cost(robot(), ws, home(), 0.005, g), 0.0);  // clear at home
  EXPECT_TRUE(g.isZero());
}

TEST(SelfCollision, AStartThatTouchesItselfIsStartInCollision) {
  const Planner planner(robot(), deterministic_settings());
  PlanRequest request = seqspa::test::simple_request(2);
  request.start.q = folded();
  const PlanResult result = planner.plan(request);
  ASSERT_EQ(result.candidates.size(), 2u);
  for (const Candidate& c : result.candidates) EXPECT_EQ(c.status, PlanStatus::StartInCollision);
  RobotWorkspace ws = robot().make_workspace();
  EXPECT_TRUE(planner.self_touching(folded(), ws));
  EXPECT_FALSE(planner.self_touching(home(), ws));
}
