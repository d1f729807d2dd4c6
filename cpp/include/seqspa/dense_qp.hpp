#pragma once
// A small dense strictly convex QP solved exactly by a primal active-set method:
//
//   min_x 1/2 x^T H x + g^T x   s.t.  A x = b,   l <= C x <= u,
//
// with H symmetric positive definite. Used by the Bezier predictor (METHOD 6.4: 6 variables, 9
// two-sided rows). Multipliers follow ProxQP's convention: H x + g + A^T y + C^T z = 0, z_i > 0 where
// the upper bound of row i is active, z_i < 0 where the lower bound is, 0 where neither is.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <vector>

namespace seqspa {

/// Settings of DenseQp::solve.
struct DenseQpSettings {
  double tolerance = 1e-9;  ///< step length (units of x) and multiplier sign (units of g) tolerance
  int max_iterations = 200;  ///< working-set changes before giving up
};

enum class DenseQpStatus {
  kSolved,         ///< x satisfies the KKT conditions
  kMaxIterations,  ///< max_iterations working-set changes without reaching them (x feasible, not optimal)
};

/// The answer of DenseQp::solve.
struct DenseQpResult {
  DenseQpStatus status = DenseQpStatus::kSolved;
  Eigen::VectorXd x;  ///< minimiser
  Eigen::VectorXd y;  ///< equality multipliers (rows of A)
  Eigen::VectorXd z;  ///< inequality multipliers (rows of C): > 0 upper active, < 0 lower active
  int iterations = 0;  ///< working-set changes (0: the equality-constrained minimum was the answer)
};

/// The QP's fixed part (H, A, C, l, u), factorised once; solve() then takes a linear term, the
/// equality right-hand side and a feasible start. Throws Error for wrong sizes, non-finite entries,
/// l > u, or an H that is not symmetric positive definite.
class DenseQp {
 public:
  DenseQp(const Eigen::MatrixXd& H, const Eigen::MatrixXd& A, const Eigen::MatrixXd& C,
          const Eigen::VectorXd& l, const Eigen::VectorXd& u);

  /// The minimiser for linear term g and equality right-hand side b, from x0 (which must satisfy
  /// A x0 = b and l <= C x0 <= u within the tolerance; Error otherwise).
  DenseQpResult solve(const Eigen::VectorXd& g, const Eigen::VectorXd& b, const Eigen::VectorXd& x0,
                      const DenseQpSettings& settings = {}) const;

  int variables() const { return static_cast<int>(H_.rows()); }
  int equalities() const { return static_cast<int>(A_.rows()); }
  int inequalities() const { return static_cast<int>(C_.rows()); }

 private:
  /// The minimiser over {A x = b, C_W x = bound_W}: x and the multipliers (equalities first).
  void solve_working_set(const Eigen::VectorXd& g, const Eigen::VectorXd& b, const std::vector<int>& rows,
                         const std::vector<int>& sides, Eigen::VectorXd& x, Eigen::VectorXd& lambda) const;

  Eigen::MatrixXd H_, A_, C_;
  Eigen::VectorXd l_, u_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace seqspa
