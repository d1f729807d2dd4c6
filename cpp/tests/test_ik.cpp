#include <gtest/gtest.h>

#include <random>

#include "seqspa/robot_model.hpp"
#include "test_robot.hpp"

using namespace seqspa;
using seqspa::test::robot;

namespace {
double angle_between(const Mat3& a, const Mat3& b) { return Eigen::AngleAxisd(a.transpose() * b).angle(); }
}  // namespace

TEST(UrIk, DhLengthsAreReadFromTheUr5Urdf) {
  const UrDhParameters& dh = robot().ik().dh();
  EXPECT_NEAR(dh.d1, 0.089159, 1e-12);
  EXPECT_NEAR(dh.a2, -0.425, 1e-12);
  EXPECT_NEAR(dh.a3, -0.39225, 1e-12);
  EXPECT_NEAR(dh.d4, 0.10915, 1e-12);
  EXPECT_NEAR(dh.d5, 0.09465, 1e-12);
  EXPECT_NEAR(dh.d6, 0.0823, 1e-12);
}

TEST(UrIk, EveryBranchReproducesThePoseAndOneIsTheOriginalConfiguration) {
  RobotWorkspace ws = robot().make_workspace();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  int total = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    Vec6 q;
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
    const Pose T = robot().tool_pose(q, ws);
    UrIk::Solutions sols;
    const int n = robot().ik().solve_all(T, sols);
    ASSERT_GE(n, 1);
    total += n;
    for (int k = 0; k < n; ++k) {
      const Pose Tk = robot().tool_pose(sols[k], ws);
      EXPECT_LT((Tk.translation() - T.translation()).norm(), 1e-9);
      EXPECT_LT(angle_between(Tk.linear(), T.linear()), 1e-9);
    }
    const auto nearest = robot().ik().solve_nearest(T, q);
    ASSERT_TRUE(nearest.has_value());
    EXPECT_LT((*nearest - q).cwiseAbs().maxCoeff(), 1e-6);
  }
  EXPECT_GT(total, 6000);  // generic poses have 8 branches
}

TEST(UrIk, UnreachablePosesGiveNoSolution) {
  UrIk::Solutions sols;
  Pose far = Pose::Identity();
  far.translation() = Vec3(2.0, 0.0, 0.3);  // beyond the 0.85 m + 0.39 m reach
  EXPECT_EQ(robot().ik().solve_all(far, sols), 0);
  EXPECT_FALSE(robot().ik().solve_nearest(far, Vec6::Zero()).has_value());
  Pose nan_pose = Pose::Identity();
  nan_pose.translation().x() = std::nan("");
  EXPECT_EQ(robot().ik().solve_all(nan_pose, sols), 0);
}

TEST(UrIk, NearestSolutionRespectsLimitsAndSeedWrapping) {
  RobotWorkspace ws = robot().make_workspace();
  Vec6 q;
  q << 0.3, -1.2, 1.0, -1.4, -1.57, 0.2;
  const Pose T = robot().tool_pose(q, ws);
  Vec6 seed = q;
  seed[0] -= 2 * M_PI;  // the same pose, one turn back on joint 1 (still inside +-2 pi)
  const auto nearest = robot().ik().solve_nearest(T, seed);
  ASSERT_TRUE(nearest.has_value());
  EXPECT_NEAR((*nearest)[0], q[0] - 2 * M_PI, 1e-9);
  for (int j = 0; j < 6; ++j) {
    EXPECT_GE((*nearest)[j], robot().limits().lower[j]);
    EXPECT_LE((*nearest)[j], robot().limits().upper[j]);
  }
}

TEST(UrIk, WristSingularPosesGiveDistinctVerifiedBranches) {
  // At sin q5 = 0 q6 is free (the hint) and q5 = +pi and -pi are one configuration: every branch
  // still reproduces the pose, and no two solutions are the same configuration up to turns. (With q6
  // set to the hint, an exactly singular pose may get no branch: a few percent do; the planner keeps
  // |sin q5| >= min_abs_sin_wrist anyway.)
  int unsolved = 0, poses = 0;
  RobotWorkspace ws = robot().make_workspace();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (double q5 : {0.0, M_PI, -M_PI, 1e-9, -1e-7}) {
    for (int trial = 0; trial < 200; ++trial) {
      Vec6 q;
      for (int j = 0; j < 6; ++j) q[j] = u(rng);
      q[4] = q5;
      const Pose T = robot().tool_pose(q, ws);
      UrIk::Solutions sols;
      const int n = robot().ik().solve_all(T, sols, 0.3);
      ++poses;
      unsolved += n == 0 ? 1 : 0;
      for (int k = 0; k < n; ++k) {
        const Pose Tk = robot().tool_pose(sols[k], ws);
        EXPECT_LT((Tk.translation() - T.translation()).norm(), 1e-7);
        EXPECT_LT(angle_between(Tk.linear(), T.linear()), 1e-7);
        for (int m = 0; m < k; ++m) {
          const Vec6 turns = (sols[k] - sols[m]).unaryExpr([](double d) { return std::remainder(d, 2 * M_PI); });
          EXPECT_GT(turns.cwiseAbs().maxCoeff(), 1e-9) << "q5 " << q5 << " solutions " << m << ", " << k;
        }
      }
    }
  }
  EXPECT_LT(unsolved, poses / 20);
}
