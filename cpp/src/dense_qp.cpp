// Primal active-set method for a small dense strictly convex QP (Nocedal & Wright, Alg. 16.3),
// each working set's equality-constrained minimum solved directly through H's Cholesky factor.
#include "seqspa/dense_qp.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "seqspa/types.hpp"

namespace seqspa {

namespace {

std::string shape(const Eigen::MatrixXd& m) {
  return "(" + std::to_string(m.rows()) + ", " + std::to_string(m.cols()) + ")";
}

}  // namespace

DenseQp::DenseQp(const Eigen::MatrixXd& H, const Eigen::MatrixXd& A, const Eigen::MatrixXd& C,
                 const Eigen::VectorXd& l, const Eigen::VectorXd& u)
    : H_(H), A_(A), C_(C), l_(l), u_(u) {
  const Eigen::Index n = H.rows();
  if (n < 1 || H.cols() != n) throw Error("DenseQp: H must be square and non-empty, got " + shape(H));
  if (A.cols() != n && A.rows() > 0) throw Error("DenseQp: A must have " + std::to_string(n) + " columns, got " + shape(A));
  if (C.cols() != n && C.rows() > 0) throw Error("DenseQp: C must have " + std::to_string(n) + " columns, got " + shape(C));
  if (l.size() != C.rows() || u.size() != C.rows()) {
    throw Error("DenseQp: l and u must have one entry per row of C (" + std::to_string(C.rows()) + ")");
  }
  A_.conservativeResize(A.rows(), n);
  C_.conservativeResize(C.rows(), n);
  require_finite(H, "DenseQp: H");
  require_finite(A_, "DenseQp: A");
  require_finite(C_, "DenseQp: C");
  if (l.hasNaN() || u.hasNaN()) throw Error("DenseQp: l and u must not hold NaN");
  for (Eigen::Index i = 0; i < l.size(); ++i) {
    if (!(l[i] <= u[i])) {
      throw Error("DenseQp: l[" + std::to_string(i) + "] = " + std::to_string(l[i]) + " exceeds u[" +
                  std::to_string(i) + "] = " + std::to_string(u[i]));
    }
  }
  if (!H.isApprox(H.transpose(), 1e-12)) throw Error("DenseQp: H must be symmetric");
  llt_.compute(H);
  if (llt_.info() != Eigen::Success) throw Error("DenseQp: H must be positive definite");
}

void DenseQp::solve_working_set(const Eigen::VectorXd& g, const Eigen::VectorXd& b, const std::vector<int>& rows,
                                const std::vector<int>& sides, Eigen::VectorXd& x,
                                Eigen::VectorXd& lambda) const {
  const Eigen::Index n = H_.rows(), n_eq = A_.rows();
  const Eigen::Index k = n_eq + static_cast<Eigen::Index>(rows.size());
  x = llt_.solve(-g);  // the unconstrained minimum
  lambda.resize(k);
  if (k == 0) return;
  Eigen::MatrixXd M(k, n);
  Eigen::VectorXd r(k);
  M.topRows(n_eq) = A_;
  r.head(n_eq) = b;
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const Eigen::Index row = n_eq + static_cast<Eigen::Index>(j);
    M.row(row) = C_.row(rows[j]);
    r[row] = sides[j] > 0 ? u_[rows[j]] : l_[rows[j]];
  }
  // H x + g + M^T lambda = 0, M x = r:  (M H^-1 M^T) lambda = M x_u - r,  x = x_u - H^-1 M^T lambda.
  const Eigen::MatrixXd hinv_mt = llt_.solve(M.transpose());
  const Eigen::MatrixXd schur = M * hinv_mt;
  lambda = schur.ldlt().solve(M * x - r);
  x -= hinv_mt * lambda;
}

DenseQpResult DenseQp::solve(const Eigen::VectorXd& g, const Eigen::VectorXd& b, const Eigen::VectorXd& x0,
                             const DenseQpSettings& settings) const {
  const Eigen::Index n = H_.rows(), n_eq = A_.rows(), n_in = C_.rows();
  if (g.size() != n || x0.size() != n || b.size() != n_eq) {
    throw Error("DenseQp::solve: g and x0 need " + std::to_string(n) + " entries and b " + std::to_string(n_eq) +
                ", got " + std::to_string(g.size()) + ", " + std::to_string(x0.size()) + " and " +
                std::to_string(b.size()));
  }
  require_finite(g, "DenseQp::solve: g");
  require_finite(b, "DenseQp::solve: b");
  require_finite(x0, "DenseQp::solve: x0");
  if (!(settings.tolerance > 0.0) || settings.max_iterations < 0) {
    throw Error("DenseQp::solve: tolerance must be > 0 and max_iterations >= 0");
  }
  const double tol = settings.tolerance;
  const Eigen::VectorXd cx0 = C_ * x0;
  for (Eigen::Index i = 0; i < n_in; ++i) {
    if (cx0[i] < l_[i] - tol || cx0[i] > u_[i] + tol) {
      throw Error("DenseQp::solve: x0 violates inequality row " + std::to_string(i));
    }
  }
  if (n_eq > 0 && ((A_ * x0 - b).cwiseAbs().maxCoeff() > tol)) {
    throw Error("DenseQp::solve: x0 violates the equalities");
  }

  DenseQpResult result;
  result.x = x0;
  std::vector<int> rows, sides;  // working set: inequality row and active side (+1 upper, -1 lower)
  std::vector<char> in_working(static_cast<std::size_t>(n_in), 0);
  Eigen::VectorXd target, lambda;
  for (;;) {
    solve_working_set(g, b, rows, sides, target, lambda);
    const Eigen::VectorXd step = target - result.x;
    if (step.norm() <= tol * (1.0 + result.x.norm())) {
      result.x = target;
      // Optimal unless an active bound pulls the wrong way: drop the worst one.
      int worst = -1;
      double worst_value = -tol;
      for (std::size_t j = 0; j < rows.size(); ++j) {
        const double signed_value = sides[j] * lambda[n_eq + static_cast<Eigen::Index>(j)];
        if (signed_value < worst_value) {
          worst_value = signed_value;
          worst = static_cast<int>(j);
        }
      }
      if (worst < 0) break;
      if (result.iterations >= settings.max_iterations) {
        result.status = DenseQpStatus::kMaxIterations;
        break;
      }
      in_working[static_cast<std::size_t>(rows[static_cast<std::size_t>(worst)])] = 0;
      rows.erase(rows.begin() + worst);
      sides.erase(sides.begin() + worst);
      ++result.iterations;
      continue;
    }
    // Move toward the working set's minimum until a bound outside the working set blocks.
    double alpha = 1.0;
    int blocking = -1, blocking_side = 0;
    const Eigen::VectorXd c_step = C_ * step, c_x = C_ * result.x;
    for (Eigen::Index i = 0; i < n_in; ++i) {
      if (in_working[static_cast<std::size_t>(i)]) continue;
      const double rate = c_step[i];
      if (rate > 0.0) {
        const double room = std::max(0.0, (u_[i] - c_x[i]) / rate);
        if (room < alpha) alpha = room, blocking = static_cast<int>(i), blocking_side = 1;
      } else if (rate < 0.0) {
        const double room = std::max(0.0, (l_[i] - c_x[i]) / rate);
        if (room < alpha) alpha = room, blocking = static_cast<int>(i), blocking_side = -1;
      }
    }
    if (blocking < 0) {
      result.x = target;
      continue;  // at the working set's minimum: the multiplier test decides
    }
    result.x += alpha * step;
    if (result.iterations >= settings.max_iterations) {
      result.status = DenseQpStatus::kMaxIterations;
      break;
    }
    rows.push_back(blocking);
    sides.push_back(blocking_side);
    in_working[static_cast<std::size_t>(blocking)] = 1;
    ++result.iterations;
  }
  // Multipliers of the final working set, in ProxQP's convention.
  result.y = lambda.head(n_eq);
  result.z = Eigen::VectorXd::Zero(n_in);
  if (result.status == DenseQpStatus::kSolved) {
    for (std::size_t j = 0; j < rows.size(); ++j) result.z[rows[j]] = lambda[n_eq + static_cast<Eigen::Index>(j)];
  }
  return result;
}

}  // namespace seqspa
