// The distance tables of the self-collision pairs two joints apart: which pairs get one, their bounds
// against GJK on the hulls (below it, and near it), the window bound over a box of angles, sharing.
#include <gtest/gtest.h>

#include <pinocchio/algorithm/kinematics.hpp>

#include <random>

#include "seqspa/self_collision.hpp"
#include "test_robot.hpp"

using namespace seqspa;
using seqspa::test::robot;

namespace {

Vec6 random_configuration(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-2.0 * M_PI, 2.0 * M_PI);
  Vec6 q;
  for (int j = 0; j < kArmDof; ++j) q[j] = angle(rng);
  return q;
}

double hull_distance(const Vec6& q, std::size_t pair, RobotWorkspace& ws) {
  pinocchio::forwardKinematics(robot().model(), ws.data, q);
  return std::max(robot().self_collision().hull_distance(ws.data, pair).distance, 0.0);
}

std::vector<std::size_t> tabulated_pairs() {
  std::vector<std::size_t> out;
  for (std::size_t p = 0; p < robot().self_collision().pairs().size(); ++p) {
    if (robot().self_collision().table(p) != nullptr) out.push_back(p);
  }
  return out;
}

}  // namespace

TEST(PairGapTable, ThePairsTwoJointsApartAndOnlyThemAreTabulated) {
  const SelfCollisionModel& self = robot().self_collision();
  std::vector<std::string> names;
  for (std::size_t p = 0; p < self.pairs().size(); ++p) {
    const SelfCollisionPair& pair = self.pairs()[p];
    const SelfCollisionBody& near = self.bodies()[pair.near];
    const SelfCollisionBody& far = self.bodies()[pair.far];
    const PairGapTable* table = self.table(p);
    EXPECT_EQ(table != nullptr, far.joint == near.joint + 2) << near.name << " / " << far.name;
    if (table == nullptr) continue;
    EXPECT_EQ(table->joint_a(), static_cast<int>(near.joint));  // (arm joint index of joint near + 1)
    EXPECT_EQ(table->joint_b(), static_cast<int>(far.joint) - 1);
    EXPECT_LT(table->slack(), 0.009);
    names.push_back(near.name + "/" + far.name);
  }
  // (the default pair list: seqspa.Robot's certified one leaves the wrist 1 pairs out)
  const std::vector<std::string> expected{"base_link/upper_arm_link",        "shoulder_link/forearm_link",
                                          "upper_arm_link/wrist_1_link",     "forearm_link/wrist_2_link",
                                          "wrist_1_link/wrist_3_link",       "wrist_1_link/gripper_palm",
                                          "wrist_1_link/gripper_left_finger", "wrist_1_link/gripper_right_finger"};
  EXPECT_EQ(names, expected);
}

TEST(PairGapTable, ItsBoundLiesBelowTheHullDistanceAndWithinTwiceItsSlack) {
  RobotWorkspace ws = robot().make_workspace();
  std::mt19937 rng(3);
  for (const std::size_t p : tabulated_pairs()) {
    const PairGapTable& table = *robot().self_collision().table(p);
    for (int k = 0; k < 400; ++k) {
      const Vec6 q = random_configuration(rng);
      const double hull = hull_distance(q, p, ws);
      const double bound = table.at(q);
      EXPECT_LE(bound, hull * (1.0 + 1e-4) + 1e-9) << "pair " << p;
      EXPECT_GE(bound, hull - 2.0 * table.slack() - 1e-4) << "pair " << p;  // (nearest node within step / 2)
    }
  }
}

TEST(PairGapTable, TheWindowBoundHoldsOverItsWholeBoxOfAngles) {
  RobotWorkspace ws = robot().make_workspace();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> reach(0.0, 0.4), unit(-1.0, 1.0);
  for (const std::size_t p : tabulated_pairs()) {
    const PairGapTable& table = *robot().self_collision().table(p);
    for (int k = 0; k < 40; ++k) {
      const Vec6 q = random_configuration(rng);
      const double ra = reach(rng), rb = reach(rng);
      const double bound = table.within(q, ra, rb);
      EXPECT_EQ(table.within(q, 0.0, 0.0), table.at(q));
      EXPECT_LE(bound, table.within(q, 0.5 * ra, 0.5 * rb));  // a larger box: never a larger bound
      EXPECT_LE(table.within(q, 2.0 * M_PI, 2.0 * M_PI), bound);
      for (int m = 0; m < 25; ++m) {
        Vec6 x = q;
        x[table.joint_a()] += ra * unit(rng);
        x[table.joint_b()] += rb * unit(rng);
        EXPECT_LE(bound, hull_distance(x, p, ws) * (1.0 + 1e-4) + 1e-9) << "pair " << p;
      }
    }
  }
}

TEST(PairGapTable, ModelsOfTheSameRobotShareTheirTables) {
  const RobotModel other(SEQSPA_TEST_URDF);
  for (const std::size_t p : tabulated_pairs()) {
    EXPECT_EQ(other.self_collision().table(p), robot().self_collision().table(p));
  }
}

TEST(PairGapTable, ANodeCountThatIsNotAPowerOfTwoInRangeIsRefused) {
  const SelfCollisionModel& self = robot().self_collision();
  const SelfCollisionPair& pair = self.pairs()[tabulated_pairs().front()];
  for (const int nodes : {0, 4, 100, 8192}) {
    EXPECT_THROW(PairGapTable::build(robot().model(), self.bodies()[pair.near], self.bodies()[pair.far], pair.lever,
                                     nodes),
                 Error);
  }
}
