#pragma once
// Abstract dense QP solver for a fixed problem size (see qp_types.hpp for the problem).
//
// A solver is built for one (n, m): the constructor allocates every workspace, and solve()
// allocates nothing and never throws when the data have that size. Data of another size are
// rejected with QpStatus::kInvalid / QpDefect::kSizeMismatch rather than resized, so that the
// real-time path stays free of heap allocation by construction.
#include "uuvmpc/qp/qp_types.hpp"

namespace uuvmpc::qp {

class PreparedRows;  // prepared_rows.hpp

/// A clock for the wall-time budgets, in seconds from any origin. It must not allocate or throw
/// (the default reads std::chrono::steady_clock). Tests inject a fake one (set_clock).
using QpClock = double (*)() noexcept;
/// std::chrono::steady_clock, in seconds.
double steady_clock_seconds() noexcept;
}  // namespace uuvmpc::qp

namespace uuvmpc::qp {

class QpSolver {
 public:
  virtual ~QpSolver() = default;

  /// Solves min 1/2 x^T H x + f^T x s.t. A x <= b; the answer is in result().
  virtual QpStatus solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                         const Eigen::Ref<const Eigen::VectorXd>& f,
                         const Eigen::Ref<const Eigen::MatrixXd>& A,
                         const Eigen::Ref<const Eigen::VectorXd>& b) noexcept = 0;

  /// Solves the problem with equalities and bounds (qp_types.hpp) of the sizes the solver was
  /// built for (QpSize); data of other sizes are rejected (kSizeMismatch), a NaN bound, lb_j =
  /// +inf or ub_j = -inf too (kBadBounds). lb_j > ub_j proves the QP infeasible. The answer's
  /// lambda_eq and lambda_bounds are the groups' multipliers. Allocates nothing, never throws.
  virtual QpStatus solve(const QpData& data) noexcept = 0;

  /// solve() with the A of the last prepare_constraints() (or of the last solve() that prepared a
  /// new A), which the solver holds: for a caller whose constraint matrix is constant, such as
  /// an MPC's, this skips solve()'s bit-for-bit comparison of A with the prepared copy (m n
  /// entries, a few per cent of a warm solve) and answers exactly as solve(H, f, A, b) would.
  /// With m > 0 and no prepared A (none yet, or the last solve() rejected its A) it returns kInvalid
  /// with QpDefect::kNotPrepared. Size and finiteness of H, f and b are checked as by solve().
  virtual QpStatus solve_prepared(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                  const Eigen::Ref<const Eigen::VectorXd>& f,
                                  const Eigen::Ref<const Eigen::VectorXd>& b) noexcept = 0;

  /// Seeds the next solve() with multipliers (size m), e.g. the previous sample's
  /// lambda: Hildreth starts its sweeps from max(lambda, 0); the active-set solver starts from
  /// the working set {i : lambda_i > 0}. Consumed by the next solve(). Returns false (and seeds
  /// nothing) when the size is not m or an entry is not finite.
  virtual bool set_warm_start(const Eigen::Ref<const Eigen::VectorXd>& lambda) noexcept = 0;

  /// Forgets a pending warm start (the next solve() starts cold, unless settings say otherwise).
  virtual void clear_warm_start() noexcept = 0;

  /// Setup (allocates): prepares what the solver derives from a constraint matrix A (size m x n,
  /// finite) once, its equilibration, sparse rows and pairs, so that the first solve() with
  /// this A costs what the later ones do; solve() still checks that A is the one prepared
  /// (solve_prepared() does not: it uses the prepared A).
  /// Returns false (and prepares nothing) for an A of the wrong size or with a non-finite entry.
  virtual bool prepare_constraints(const Eigen::Ref<const Eigen::MatrixXd>& A) = 0;

  /// Between samples (no allocation, no exceptions): validates and factorises H (n x n) as the
  /// next solve() would, so that a solve() with this H, bit for bit, skips that work and answers
  /// exactly as it would have without. `constrained`: the next problem is expected to have active
  /// constraints, so what the solver needs only then is prepared too (Hildreth's dual data, from
  /// the A of prepare_constraints()). Returns false for a defective H (nothing is kept; solve()
  /// finds and reports the defect). Default: nothing to prepare.
  virtual bool prepare_hessian(const Eigen::Ref<const Eigen::MatrixXd>& /*H*/, bool /*constrained*/) noexcept {
    return false;
  }

  virtual const char* name() const noexcept = 0;

  const QpResult& result() const noexcept { return result_; }
  Eigen::Index num_variables() const noexcept { return n_; }
  Eigen::Index num_constraints() const noexcept { return m_; }
  Eigen::Index num_equalities() const noexcept { return meq_; }
  bool has_bounds() const noexcept { return bounds_; }
  /// The clock of the wall-time budget (max_time_s of the solver's settings); nullptr restores
  /// the steady clock.
  void set_clock(QpClock clock) noexcept { clock_ = clock != nullptr ? clock : &steady_clock_seconds; }

 protected:
  /// Allocates the result and the workspace of finish(). Requires n >= 1, m >= 0, meq >= 0.
  explicit QpSolver(const QpSize& size);
  QpSolver(const QpSolver&) = default;
  QpSolver& operator=(const QpSolver&) = default;

  /// Marks the result invalid (x = 0, lambda = 0) and returns kInvalid.
  QpStatus reject(QpDefect defect) noexcept;

  /// Fills the measured fields of result_ (objective, violation, residuals, active count) from
  /// result_.x and result_.lambda, sets status and iterations, and returns the status.
  /// A kSolved is verified first (see qp_types.hpp): a non-finite answer becomes kInvalid /
  /// kNumericalFailure, a violation beyond verify_tolerance_ becomes kMaxIterations.
  /// `rows`, when given, must be prepared from this A: if it is not equilibrated (As is A bit for
  /// bit) A x and A^T lambda are formed from its nonzeros (and pairs) instead of the dense A.
  QpStatus finish(QpStatus status, int iterations, const Eigen::Ref<const Eigen::MatrixXd>& H,
                  const Eigen::Ref<const Eigen::VectorXd>& f,
                  const Eigen::Ref<const Eigen::MatrixXd>& A,
                  const Eigen::Ref<const Eigen::VectorXd>& b, const PreparedRows* rows = nullptr) noexcept;
  /// finish() of a problem with equalities and bounds: result_.lambda_eq and lambda_bounds enter
  /// the KKT residual, |Aeq x - beq| and the bounds' violations max_violation and the
  /// verification (of a kSolved). `rows` as for finish(); a row it calls degenerate is decided
  /// by its own rule and not verified against its threshold again.
  QpStatus finish_general(QpStatus status, int iterations, const QpData& data, const PreparedRows* rows) noexcept;
  /// The checks of solve(QpData) that do not depend on the solver: sizes, and finite-or-infinite
  /// bounds (kNone, kSizeMismatch or kBadBounds; H, f, A, b are validated by the solver).
  QpDefect check_general(const QpData& data) const noexcept;

  Eigen::Index n_;
  Eigen::Index m_;
  Eigen::Index meq_ = 0;
  bool bounds_ = false;
  QpResult result_;
  double verify_tolerance_ = 1e-6;  ///< relative tolerance of finish()'s feasibility check
  QpClock clock_ = &steady_clock_seconds;
  /// Start of a budgeted solve (0 when budget_s <= 0: no budget, the clock is never read).
  double budget_start(double budget_s) const noexcept { return budget_s > 0.0 ? clock_() : 0.0; }
  /// True when a budget budget_s > 0 started at `start` has run out (one clock read, no allocation).
  bool out_of_time(double start, double budget_s) const noexcept {
    return budget_s > 0.0 && !(clock_() - start < budget_s);
  }

 private:
  QpStatus finish_with(QpStatus status, int iterations, const Eigen::Ref<const Eigen::MatrixXd>& H,
                       const Eigen::Ref<const Eigen::VectorXd>& f, const Eigen::Ref<const Eigen::MatrixXd>& A,
                       const Eigen::Ref<const Eigen::VectorXd>& b, const QpData* general,
                       const PreparedRows* rows) noexcept;

  Eigen::VectorXd Hx_;        // n
  Eigen::VectorXd residual_;  // m, A x - b
  Eigen::VectorXd eq_residual_;  // meq, Aeq x - beq
  Eigen::VectorXd gradient_;  // n, H x + f + A^T lambda
};

}  // namespace uuvmpc::qp
