#pragma once
// Common vocabulary of the dense QP solvers.
//
// Every solver in this folder solves the convex QP
//
//     minimise    J(x) = 1/2 x^T H x + f^T x          x in R^n
//     subject to  A x <= b                             A in R^{m x n}
//                 Aeq x = beq                          Aeq in R^{meq x n}   (optional)
//                 lb <= x <= ub                        (optional; entries may be -inf / +inf)
//
// with H symmetric positive definite (the active-set solver also takes a positive
// semidefinite H by a proximal iteration, active_set.hpp). Its KKT conditions, with
// multipliers lambda in R^m, lambda_eq in R^meq and lambda_bounds in R^n (z below), are
//
//     stationarity      H x + f + A^T lambda + Aeq^T lambda_eq + z = 0
//     primal feasible   A x - b <= 0,  Aeq x = beq,  lb <= x <= ub
//     dual feasible     lambda >= 0;  z_j >= 0 where x_j = ub_j, z_j <= 0 where x_j = lb_j
//     complementarity   lambda_i (A x - b)_i = 0 for every i, z_j = 0 where lb_j < x_j < ub_j
//
// and, H being positive definite, they have exactly one primal solution x (lambda may be
// non-unique when rows are dependent, e.g. a bound written as the pair [-M; M]). The MPC's
// problems have inequalities only (meq = 0, no bounds): the solvers' fast path.
//
// Degenerate rows: a row of A or Aeq whose norm is at most kDegenerateRowTolerance
// times the largest row norm of A and Aeq is zero up to round-off. It is taken as the zero row:
// 0 <= b_i holds when b_i >= -delta (an equality when |beq_i| <= delta), with
// delta = kDegenerateRhsTolerance max(largest row norm, max |b|, max |beq|), and proves the QP
// infeasible otherwise. Its multiplier is 0; result().degenerate_rows counts such rows.
#include <Eigen/Core>

namespace uuvmpc::qp {

/// What a solve ended with. Only kSolved means "x is the optimum to the solver's tolerance".
enum class QpStatus {
  kSolved,         ///< converged: KKT conditions hold to the solver's tolerances
  kMaxIterations,  ///< iteration / sweep cap hit; x is the last iterate (may violate A x <= b)
  kInfeasible,     ///< proven infeasible (the active-set solver; Hildreth only for 0^T x <= b < 0)
  kInvalid,        ///< the data were rejected before solving (see QpDefect), or the answer was
                   ///< not finite (QpDefect::kNumericalFailure); x is meaningless
  kTimeLimit,      ///< the wall-time budget (settings max_time_s) ran out; x is the last iterate
};
// Verification (QpSolver::finish): a solve that would end in kSolved is checked once more on the
// caller's A and b. If x, lambda, the objective or a residual is not finite the status becomes
// kInvalid with QpDefect::kNumericalFailure; if some row violates A x <= b beyond
// feasibility_threshold(||a_i||, b_i, ||x||_inf, max(1e-6, 10 primal_tolerance)) it becomes
// kMaxIterations ("x is an iterate, not the optimum"). So kSolved is never reported with a NaN
// or with a violation.

/// Exactly "solved", "max_iterations", "infeasible", "invalid", "time_limit".
const char* to_string(QpStatus status) noexcept;

/// Why a problem was rejected (QpStatus::kInvalid), or kNone.
enum class QpDefect {
  kNone,
  kSizeMismatch,          ///< H not n x n, f not n, A not m x n, b not m (or not the solver's n, m)
  kNonFinite,             ///< a NaN or an infinity in H, f, A or b
  kNotSymmetric,          ///< |H_ij - H_ji| > 1e-10 max|H|
  kNotPositiveDefinite,   ///< Cholesky failed, or a pivot L_kk^2 < 1e-14 max H_ii (numerically singular)
  kNumericalFailure,      ///< the data were accepted but the answer is not finite (overflow, NaN)
  kNotPrepared,           ///< solve_prepared() with no constraint matrix prepared (prepare_constraints())
  kNotSemidefinite,       ///< (proximal mode) H + rho I is not positive definite: H has a negative eigenvalue
  kBadBounds,             ///< a bound is NaN, lb_j = +inf or ub_j = -inf
};

/// "none", "size_mismatch", "non_finite", "not_symmetric", "not_positive_definite",
/// "numerical_failure", "not_prepared", "not_positive_semidefinite", "bad_bounds".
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
  double complementarity = 0.0;   ///< max_i lambda_i |(A x - b)_i| (and the bounds' |z_j| |x_j - bound|)
  /// Multipliers of Aeq x = beq (meq; any sign) and of the bounds (n when the solver has bounds,
  /// else empty): z_j > 0 when x_j is at ub_j, z_j < 0 when it is at lb_j, else 0.
  Eigen::VectorXd lambda_eq;
  Eigen::VectorXd lambda_bounds;
  /// Rows of A and Aeq taken as zero rows (see "Degenerate rows" above).
  int degenerate_rows = 0;
};

/// A row of A or Aeq with ||a_i|| <= kDegenerateRowTolerance max_k ||a_k|| is a zero row.
inline constexpr double kDegenerateRowTolerance = 1e-10;
/// A zero row holds when b_i >= -kDegenerateRhsTolerance max(max_k ||a_k||, max |b|, max |beq|).
inline constexpr double kDegenerateRhsTolerance = 1e-9;

/// The sizes of a problem: n variables, m rows of A x <= b, meq rows of Aeq x = beq, and
/// whether there are bounds lb <= x <= ub (n of each).
struct QpSize {
  Eigen::Index n = 0;
  Eigen::Index m = 0;
  Eigen::Index meq = 0;
  bool bounds = false;
};

/// The data of one problem with equalities and bounds (views; empty Aeq (0 x n) and beq without
/// equalities, empty lb and ub without bounds). lb_j may be -inf and ub_j +inf (no bound).
struct QpData {
  Eigen::Ref<const Eigen::MatrixXd> H;
  Eigen::Ref<const Eigen::VectorXd> f;
  Eigen::Ref<const Eigen::MatrixXd> A;
  Eigen::Ref<const Eigen::VectorXd> b;
  Eigen::Ref<const Eigen::MatrixXd> Aeq;
  Eigen::Ref<const Eigen::VectorXd> beq;
  Eigen::Ref<const Eigen::VectorXd> lb;
  Eigen::Ref<const Eigen::VectorXd> ub;
};

/// Threshold under which a residual (A x - b)_i counts as satisfied. It is relative to the size
/// of the terms that make up the row, so scaling a row (a_i, b_i) by any factor does not change
/// the decision:  (A x - b)_i <= tol * (||a_i||_2 (1 + ||x||_inf) + |b_i|).
/// The sum is formed directly; only if it overflows (rows near 1e308) is the tolerance applied
/// to each term first, so that the threshold stays finite.
inline double feasibility_threshold(double row_norm, double b_i, double x_inf_norm,
                                    double tolerance) noexcept {
  const double abs_b = b_i < 0.0 ? -b_i : b_i;
  const double t = tolerance * (row_norm * (1.0 + x_inf_norm) + abs_b);
  if (t <= 1.7e308) return t;
  return (tolerance * row_norm) * (1.0 + x_inf_norm) + tolerance * abs_b;
}

}  // namespace uuvmpc::qp
