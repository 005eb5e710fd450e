#pragma once
// Common vocabulary of the dense QP solvers.
//
// Every solver in this folder solves the strictly convex inequality-constrained QP
//
//     minimise    J(x) = 1/2 x^T H x + f^T x          x in R^n
//     subject to  A x <= b                             A in R^{m x n}
//
// with H symmetric positive definite. Its KKT conditions, with multipliers lambda in R^m, are
//
//     stationarity      H x + f + A^T lambda = 0
//     primal feasible   A x - b <= 0
//     dual feasible     lambda >= 0
//     complementarity   lambda_i (A x - b)_i = 0      for every i
//
// and, H being positive definite, they have exactly one primal solution x (lambda may be
// non-unique when rows are dependent, e.g. a bound written as the pair [-M; M]).
#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace uuvmpc::qp {

/// What a solve ended with. Only kSolved means "x is the optimum to the solver's tolerance".
enum class QpStatus {
  kSolved,         ///< converged: KKT conditions hold to the solver's tolerances
  kMaxIterations,  ///< iteration / sweep cap hit; x is the last iterate (may violate A x <= b)
  kInfeasible,     ///< proven infeasible (the active-set solver; Hildreth only for 0^T x <= b < 0)
  kInvalid,        ///< the data were rejected before solving (see QpDefect); x is meaningless
};

/// Exactly "solved", "max_iterations", "infeasible", "invalid".
const char* to_string(QpStatus status) noexcept;

/// Why a problem was rejected (QpStatus::kInvalid), or kNone.
enum class QpDefect {
  kNone,
  kSizeMismatch,          ///< H not n x n, f not n, A not m x n, b not m (or not the solver's n, m)
  kNonFinite,             ///< a NaN or an infinity in H, f, A or b
  kNotSymmetric,          ///< |H_ij - H_ji| > 1e-10 max|H|
  kNotPositiveDefinite,   ///< Cholesky failed, or a pivot L_kk^2 < 1e-14 max H_ii (numerically singular)
};

/// "none", "size_mismatch", "non_finite", "not_symmetric", "not_positive_definite".
const char* to_string(QpDefect defect) noexcept;

/// The answer of one solve. All vectors are sized at solver construction and never reallocated.
struct QpResult {
  Eigen::VectorXd x;        ///< primal answer (n)
  Eigen::VectorXd lambda;   ///< multipliers (m), lambda >= 0; 0 for constraints not in use
  QpStatus status = QpStatus::kInvalid;
  QpDefect defect = QpDefect::kNone;  ///< set when status == kInvalid
  int iterations = 0;       ///< Hildreth: Gauss-Seidel sweeps; active set: working-set changes
  double objective = 0.0;   ///< 1/2 x^T H x + f^T x
  double max_violation = 0.0;     ///< max(0, max_i (A x - b)_i)
  int active_constraints = 0;     ///< number of lambda_i > 0
  double kkt_residual = 0.0;      ///< stationarity || H x + f + A^T lambda ||_inf
  double complementarity = 0.0;   ///< max_i lambda_i |(A x - b)_i|
};

/// Checks sizes (against n, m), finiteness, symmetry of H and positive definiteness by
/// factorising H = L L^T into `cholesky` (which must already be sized n x n to stay free of heap
/// allocation). Returns QpDefect::kNone when the problem is acceptable; never throws.
QpDefect validate_problem(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& f,
                          const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Index n, Eigen::Index m,
                          Eigen::LLT<Eigen::MatrixXd>& cholesky) noexcept;

/// Threshold under which a residual (A x - b)_i counts as satisfied. It is relative to the size
/// of the terms that make up the row, so scaling a row (a_i, b_i) by any factor does not change
/// the decision:  (A x - b)_i <= tol * (||a_i||_2 (1 + ||x||_inf) + |b_i|).
inline double feasibility_threshold(double row_norm, double b_i, double x_inf_norm,
                                    double tolerance) noexcept {
  return tolerance * (row_norm * (1.0 + x_inf_norm) + (b_i < 0.0 ? -b_i : b_i));
}

}  // namespace uuvmpc::qp
