#include <gtest/gtest.h>

#include <random>

#include "seqspa/dense_qp.hpp"
#include "seqspa/types.hpp"

using namespace seqspa;

namespace {

struct Problem {
  Eigen::MatrixXd H, A, C;
  Eigen::VectorXd g, b, l, u;
};

// A random strictly convex QP with n variables, n_eq equalities and n_in two-sided rows; x = 0 is
// feasible (b = 0, l < 0 < u) and the bounds are tight enough that several are active.
Problem random_problem(std::mt19937& rng, int n, int n_eq, int n_in) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> width(0.05, 1.0);
  Problem p;
  const Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
  p.H = M * M.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  p.g = Eigen::VectorXd::NullaryExpr(n, [&] { return 3.0 * normal(rng); });
  p.A = Eigen::MatrixXd::NullaryExpr(n_eq, n, [&] { return normal(rng); });
  p.b = Eigen::VectorXd::Zero(n_eq);
  p.C = Eigen::MatrixXd::NullaryExpr(n_in, n, [&] { return normal(rng); });
  p.l = -Eigen::VectorXd::NullaryExpr(n_in, [&] { return width(rng); });
  p.u = Eigen::VectorXd::NullaryExpr(n_in, [&] { return width(rng); });
  return p;
}

// The KKT conditions of the answer: stationarity, feasibility, the multipliers' signs, complementarity.
void expect_kkt(const Problem& p, const DenseQpResult& r, double tol) {
  ASSERT_EQ(r.status, DenseQpStatus::kSolved);
  const Eigen::VectorXd stationarity = p.H * r.x + p.g + p.A.transpose() * r.y + p.C.transpose() * r.z;
  EXPECT_LT(stationarity.cwiseAbs().maxCoeff(), tol);
  if (p.A.rows() > 0) {
    EXPECT_LT((p.A * r.x - p.b).cwiseAbs().maxCoeff(), tol);
  }
  const Eigen::VectorXd cx = p.C * r.x;
  for (Eigen::Index i = 0; i < cx.size(); ++i) {
    EXPECT_GE(cx[i], p.l[i] - tol) << "row " << i;
    EXPECT_LE(cx[i], p.u[i] + tol) << "row " << i;
    if (r.z[i] > 0.0) {
      EXPECT_NEAR(cx[i], p.u[i], tol) << "row " << i << " upper multiplier " << r.z[i];
    }
    if (r.z[i] < 0.0) {
      EXPECT_NEAR(cx[i], p.l[i], tol) << "row " << i << " lower multiplier " << r.z[i];
    }
  }
}

}  // namespace

TEST(DenseQp, RandomProblemsSatisfyTheKktConditions) {
  std::mt19937 rng(7);
  int with_active = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 2 + trial % 7, n_eq = trial % 3 == 0 ? 1 : 0, n_in = 1 + trial % 11;
    const Problem p = random_problem(rng, n, n_eq, n_in);
    const DenseQp qp(p.H, p.A, p.C, p.l, p.u);
    const DenseQpResult r = qp.solve(p.g, p.b, Eigen::VectorXd::Zero(n));
    expect_kkt(p, r, 1e-8);
    if (r.z.cwiseAbs().maxCoeff() > 0.0) ++with_active;
  }
  EXPECT_GT(with_active, 1000);  // the test exercises the active set, not only the free minimum
}

TEST(DenseQp, WithNoActiveBoundTheAnswerIsTheFreeMinimumInZeroIterations) {
  Eigen::MatrixXd H(2, 2), C(1, 2);
  H << 2.0, 0.5, 0.5, 1.0;
  C << 1.0, 1.0;
  const Eigen::VectorXd g = Eigen::Vector2d(-1.0, 0.5), l = Eigen::VectorXd::Constant(1, -10.0),
                        u = Eigen::VectorXd::Constant(1, 10.0);
  const DenseQpResult r = DenseQp(H, Eigen::MatrixXd(0, 2), C, l, u).solve(g, Eigen::VectorXd(0), Eigen::Vector2d::Zero());
  EXPECT_EQ(r.iterations, 0);
  EXPECT_LT((r.x - H.llt().solve(-g)).norm(), 1e-15);
  EXPECT_EQ(r.z[0], 0.0);
}

TEST(DenseQp, ABoxBoundIsMetWithThePositiveUpperMultiplier) {
  // min 1/2 (x - 3)^2 s.t. -1 <= x <= 1: x = 1, z = 2.
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(1, 1), C = Eigen::MatrixXd::Identity(1, 1);
  const DenseQpResult r = DenseQp(H, Eigen::MatrixXd(0, 1), C, Eigen::VectorXd::Constant(1, -1.0),
                                  Eigen::VectorXd::Constant(1, 1.0))
                              .solve(Eigen::VectorXd::Constant(1, -3.0), Eigen::VectorXd(0), Eigen::VectorXd::Zero(1));
  EXPECT_DOUBLE_EQ(r.x[0], 1.0);
  EXPECT_DOUBLE_EQ(r.z[0], 2.0);
  EXPECT_EQ(r.iterations, 1);
}

TEST(DenseQp, AnIterationCapReportsMaxIterationsWithAFeasiblePoint) {
  std::mt19937 rng(3);
  const Problem p = random_problem(rng, 6, 0, 9);
  DenseQpSettings settings;
  settings.max_iterations = 0;
  const DenseQp qp(p.H, p.A, p.C, p.l, p.u);
  const DenseQpResult full = qp.solve(p.g, p.b, Eigen::VectorXd::Zero(6));
  ASSERT_GT(full.iterations, 0);
  const DenseQpResult r = qp.solve(p.g, p.b, Eigen::VectorXd::Zero(6), settings);
  EXPECT_EQ(r.status, DenseQpStatus::kMaxIterations);
  const Eigen::VectorXd cx = p.C * r.x;
  EXPECT_TRUE(((cx - p.l).array() >= -1e-12).all() && ((p.u - cx).array() >= -1e-12).all());
}

TEST(DenseQp, InvalidInputThrowsANamedError) {
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(2, 2), none(0, 2);
  const Eigen::VectorXd lo = Eigen::Vector2d(-1, -1), hi = Eigen::Vector2d(1, 1);
  EXPECT_THROW(DenseQp(-I, none, I, lo, hi), Error);             // not positive definite
  EXPECT_THROW(DenseQp(I, none, I, hi, lo), Error);              // l > u
  EXPECT_THROW(DenseQp(I, none, I, lo, Eigen::Vector3d::Ones()), Error);  // sizes
  Eigen::MatrixXd bad = I;
  bad(0, 1) = std::nan("");
  EXPECT_THROW(DenseQp(bad, none, I, lo, hi), Error);
  const DenseQp qp(I, none, I, lo, hi);
  EXPECT_THROW(qp.solve(Eigen::Vector2d::Zero(), Eigen::VectorXd(0), Eigen::Vector2d(2.0, 0.0)), Error);  // infeasible x0
  EXPECT_THROW(qp.solve(Eigen::Vector3d::Zero(), Eigen::VectorXd(0), Eigen::Vector2d::Zero()), Error);
}
