#pragma once
// Exact dual active-set QP solver of Goldfarb-Idnani type (D. Goldfarb, A. Idnani, "A
// numerically stable dual method for solving strictly convex quadratic programs",
// Math. Programming 27, 1983).
//
// Problem: min 1/2 x^T H x + f^T x s.t. A x <= b. Internally each row is written in the
// paper's form n_i^T x >= c_i with n_i = -a_i, c_i = -b_i, slack s_i(x) = b_i - a_i x.
//
// The method keeps a working set W of linearly independent constraints and a point x that
// minimises J subject to n_i^T x = c_i for i in W with multipliers u >= 0 (a dual-feasible
// "S-pair"). It starts from the unconstrained minimum x = -H^{-1} f, W = {}, and repeats:
//   1. p = the most violated constraint, by normalised violation (a_p x - b_p)/||a_p||;
//      none violated beyond the feasibility threshold -> solved.
//   2. With H = L L^T and the factorisation  J = L^{-T} Q,  J^T N_W = [R; 0]
//      (Q orthogonal, R upper triangular, N_W the normals of W), let d = J^T n_p = [d1; d2]:
//        primal direction  z = J2 d2          (J2: the columns of J past |W|)
//        dual direction    r = R^{-1} d1      (u changes by -t r, u_p by +t)
//      full step   t2 = -s_p(x) / (z^T n_p)   (infinite when z = 0, i.e. n_p depends on N_W)
//      partial step t1 = min_{j in W, r_j > 0} u_j / r_j   (a multiplier reaches zero)
//      t = min(t1, t2). If both are infinite the QP is infeasible (no step can reduce the
//      violation of p while keeping u >= 0) -> kInfeasible. Otherwise x += t z, u += t(-r, 1);
//      if t == t2 add p to W (a Householder reflection maps d2 onto ||d2|| e1, R grows by
//      the column d1, ||d2||); else drop the constraint attaining t1 (R loses a column, Givens
//      rotations restore its triangular form) and repeat step 2 with the same p.
// J and R are updated by orthogonal transformations only: the method never re-factorises and
// never forms H^{-1} explicitly; each add or drop costs O(n^2).
//
// Tolerances (ActiveSetSettings): a constraint is violated when a_i x - b_i exceeds
// feasibility_threshold(||a_i||, b_i, ||x||_inf, primal_tolerance); n_p counts as dependent on
// the working set when ||d2||^2 <= dependency_tolerance ||d||^2 (note ||d||^2 = n_p^T H^{-1} n_p);
// r_j counts as positive when r_j > 1e-14 max(1, ||r||_inf).
// Iteration = one add or drop of the working set; cap max_iterations (0: 10 (n + m)).
//
// Warm start: set_warm_start(lambda) seeds W with {i : lambda_i > 0} (or settings.warm_start
// reuses the last solve's working set). The seeded rows are added in order (dependent ones are
// skipped), x and u are computed for W by one equality-constrained solve through J and R, and
// while some u_j < 0 the most negative is dropped (each drop counts as an iteration). The
// result is a valid S-pair, so the iteration above proceeds unchanged and the answer is the
// same as from a cold start.
// Kept factorisation (reuse_factorisation, default on): while H and the rows are those of the
// last QP solved (kSolved), a warm start whose seeds contain the leading rows w_1 .. w_p of that
// QP's final working set keeps them with their part of J and R instead of adding them again
// (reused_constraints() tells how many): J^T N_W = [R; 0] holds for every leading part of W.
// The MPC meets this with a kept model and unchanged weights (e.g. linearisation = "fixed");
// its answers then differ from those of a fresh start by round-off only.
//
// Equalities and bounds (solve(QpData), a solver built with a QpSize; docs/qp.md): the rows of
// Aeq x = beq enter the working set first, in order (a row that depends on the earlier ones is
// left out, and proves the QP infeasible if x misses it beyond its threshold), and never leave
// it: their multipliers have any sign, and the partial step and the drops look at the
// inequalities only (Goldfarb and Idnani, section 3; Nocedal and Wright, Numerical Optimization,
// section 16.5). A bound x_j <= ub_j or x_j >= lb_j is a constraint of its own with normal -+e_j:
// its violation is read off x_j, and J^T n_p is a row of J (n numbers, no product). Internally the
// constraints are numbered: the rows of A (0 .. m-1), of Aeq (m .. m+meq-1), the lower bounds
// (m+meq+j), the upper bounds (m+meq+n+j).
//
// A positive semidefinite H (settings.semidefinite; docs/qp.md): when H is not numerically
// positive definite, the solver runs the proximal point iteration (R. T. Rockafellar, "Monotone
// operators and the proximal point algorithm", SIAM J. Control Optim. 14, 1976) on the strictly
// convex H + rho I, rho = kProximalWeight max_i H_ii (kProximalWeight when H = 0):
// x_{k+1} = argmin 1/2 x^T H x + f^T x + rho/2 ||x - x_k||^2 over the constraints, x_0 = 0 (the
// first step is the QP with H + rho I and f); each step is this solver's QP with f - rho x_k,
// warm-started from the last working set with its factorisation kept (H + rho I and the rows do
// not change). It stops when ||x_{k+1} - x_k||_inf <= 1e-11 (1 + ||x_{k+1}||_inf) (then
// H x + f + A^T lambda + ... = -rho (x_{k+1} - x_k) is within round-off); kMaxIterations after
// kMaxProximalSteps steps (an unbounded QP, x growing without end, ends so). H + rho I not
// positive definite (an eigenvalue of H below about -rho) is refused: QpDefect::kNotSemidefinite.
#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/qp/cholesky_factor.hpp"
#include "uuvmpc/qp/prepared_rows.hpp"
#include "uuvmpc/qp/qp_solver.hpp"

namespace uuvmpc::qp {

struct ActiveSetSettings {
  int max_iterations = 0;               ///< 0: 10 (n + m)
  double primal_tolerance = 1e-10;      ///< relative, see feasibility_threshold()
  double dependency_tolerance = 1e-14;  ///< ||d2||^2 / ||d||^2 below this: n_p depends on W
  /// Start every solve from the previous solve's working set (when no explicit
  /// set_warm_start() is pending and the previous solve was not invalid).
  bool warm_start = false;
  /// Keep the factorisation of the leading rows of the last working set when a warm start's
  /// seeds contain them and H and the rows are unchanged (see solve()); false: every solve
  /// starts from J = L^-T and adds its seeds anew (answers bit for bit those of before 2026-12-22).
  bool reuse_factorisation = true;
  /// Wall-time budget of one solve, s (0: none). Checked at every working-set change; when it
  /// runs out the solve ends with QpStatus::kTimeLimit.
  double max_time_s = 0.0;
  /// Take a positive semidefinite H by the proximal iteration (see above) instead of refusing it
  /// (kNotPositiveDefinite). Not a settings key of the MPC, whose H is positive definite by
  /// construction: `uuvmpc qp` and uuvmpc.solve_qp turn it on.
  bool semidefinite = false;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.integer("max_iterations", s.max_iterations, 0, 100000000);
    v.number("primal_tolerance", s.primal_tolerance, Range::left_open(0.0, 1e-2));
    v.number("dependency_tolerance", s.dependency_tolerance, Range::left_open(0.0, 1e-2));
    v.boolean("warm_start", s.warm_start);
    v.boolean("reuse_factorisation", s.reuse_factorisation);
    v.number("max_time_s", s.max_time_s, Range::closed(0.0, 3600.0), "s");
  }
  /// Throws SettingError naming the field.
  void validate() const { validate_fields(*this); }
};

class ActiveSetSolver final : public QpSolver {
 public:
  /// Allocates every workspace for n variables and m constraints (J and R are n x n).
  ActiveSetSolver(Eigen::Index num_variables, Eigen::Index num_constraints,
                  const ActiveSetSettings& settings = ActiveSetSettings{});
  /// A solver for problems with equalities and bounds of these sizes (solve(QpData)).
  explicit ActiveSetSolver(const QpSize& size, const ActiveSetSettings& settings = ActiveSetSettings{});
  /// Steps of the proximal iteration at most (semidefinite H).
  static constexpr int kMaxProximalSteps = 1000;
  /// rho of the proximal iteration relative to max_i H_ii.
  static constexpr double kProximalWeight = 1e-6;

  QpStatus solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                 const Eigen::Ref<const Eigen::VectorXd>& f,
                 const Eigen::Ref<const Eigen::MatrixXd>& A,
                 const Eigen::Ref<const Eigen::VectorXd>& b) noexcept override;
  QpStatus solve(const QpData& data) noexcept override;
  QpStatus solve_prepared(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& f,
                          const Eigen::Ref<const Eigen::VectorXd>& b) noexcept override;

  bool set_warm_start(const Eigen::Ref<const Eigen::VectorXd>& lambda) noexcept override;
  bool prepare_constraints(const Eigen::Ref<const Eigen::MatrixXd>& A) override;
  bool prepare_hessian(const Eigen::Ref<const Eigen::MatrixXd>& H, bool constrained) noexcept override;
  void clear_warm_start() noexcept override { has_warm_start_ = false; }
  const char* name() const noexcept override { return "active_set"; }
  /// Steps of the proximal iteration the last solve took (0: H was positive definite).
  [[nodiscard]] int proximal_steps() const noexcept { return proximal_steps_; }

  /// Seeds the next solve with an explicit working set (row indices; out-of-range and duplicate
  /// indices are ignored). Returns false if more than m indices are given.
  bool set_warm_start_working_set(const Eigen::Ref<const Eigen::VectorXi>& indices) noexcept;

  /// How many working-set rows the last solve kept from the one before, with their factorisation,
  /// instead of adding them again (0: it started from J = L^-T; see solve()).
  [[nodiscard]] Eigen::Index reused_constraints() const noexcept { return reused_; }

  /// Row indices of the final working set of the last solve (in the order they were added).
  Eigen::Ref<const Eigen::VectorXi> working_set() const noexcept {
    return active_.head(active_count_);
  }

  const ActiveSetSettings& settings() const noexcept { return settings_; }
  /// Throws SettingError (and changes nothing) for invalid settings.
  void set_settings(const ActiveSetSettings& settings) {
    settings.validate();
    settings_ = settings;
    verify_tolerance_ = std::max(1e-6, 10.0 * settings.primal_tolerance);
  }

 private:
  /// d = J^T n_p with n_p = -a_p^T (the prepared row p).
  void compute_d(Eigen::Index p) noexcept;
  /// validate_problem, skipping the symmetry check and the factorisation when H is bit for bit
  /// the last validated one (then cholesky_ and J0_ are reused). a_held: A is the one rows_ was
  /// prepared from (validated then).
  QpDefect validate(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& f,
                    const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                    bool a_held, bool lazy_inverse = false) noexcept;
  /// solve() and solve_prepared(): a_held as for validate(); `general`: the problem with
  /// equalities and bounds (A and b are then its rows [A; Aeq], [b; beq]), else nullptr.
  QpStatus solve_with(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& f,
                      const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                      bool a_held, const QpData* general = nullptr) noexcept;
  /// The iteration from the working set as set up (kept rows, or J = J0): adds the equalities
  /// (unless `keep_all`) and the seeds, then runs the dual active-set loop for the linear term
  /// fe. Counts into `iterations`.
  QpStatus iterate(const Eigen::Ref<const Eigen::VectorXd>& fe, double start, int max_iterations, bool keep_all,
                   int& iterations) noexcept;
  /// b of constraint p in the internal form a_p x <= b_p (rows: bs; bounds: -lb_j, ub_j).
  [[nodiscard]] double constraint_b(Eigen::Index p) const noexcept;
  /// a_p x of constraint p.
  [[nodiscard]] double constraint_dot(Eigen::Index p, const Eigen::VectorXd& x) const noexcept;
  /// A rejected problem: forgets what depended on it (the rows too, unless they are the held
  /// ones, a_held) and marks the result invalid with `defect`.
  QpStatus reject_problem(QpDefect defect, bool a_held) noexcept;
  /// Appends constraint p (d must be J^T n_p) with multiplier u_p.
  void add_constraint(Eigen::Index p, double u_p) noexcept;
  /// Removes working-set position k.
  void drop_constraint(Eigen::Index k) noexcept;
  /// x and u of the equality-constrained problem on the current working set.
  void solve_on_working_set(const Eigen::Ref<const Eigen::VectorXd>& f) noexcept;
  /// J0 = L^{-T} of a new factor.
  void refresh_inverse() noexcept;
  bool dependent_on_working_set() const noexcept;

  ActiveSetSettings settings_;
  CholeskyFactor cholesky_;
  Eigen::MatrixXd J_;          // n x n, L^{-T} Q
  Eigen::MatrixXd R_;          // n x n, upper triangular in its leading q x q block
  Eigen::VectorXd d_;          // n
  Eigen::VectorXd z_;          // n
  Eigen::VectorXd r_;          // n
  Eigen::VectorXd u_;          // n, multipliers of the working set, in working-set order
  Eigen::VectorXd work_;       // n
  Eigen::VectorXd v_;          // n, Householder vector of add_constraint
  Eigen::VectorXd w_;          // n, J2 v
  PreparedRows rows_;          // diag(scale) A, its norms and sparse rows: the rows the iteration works on
  Eigen::MatrixXd H_;          // n x n, the H that cholesky_ and J0_ were computed from
  Eigen::MatrixXd J0_;         // n x n, L^{-T} of that H
  bool h_valid_ = false;       // H_, cholesky_ and J0_ are those of a validated H
  bool j0_valid_ = false;      // J0_ is L^{-T} of cholesky_ (a general cold solve may form it late)
  Eigen::VectorXd Ax_;         // m
  Eigen::VectorXi active_;     // n, working-set row indices
  Eigen::VectorXi in_working_set_;  // m, 1 when the row is in W
  Eigen::VectorXi seed_;       // m, pending warm-start rows
  Eigen::VectorXi seed_flag_;  // m, scratch: 1 for the rows of seed_ while the reuse is decided
  Eigen::Index active_count_ = 0;
  Eigen::Index seed_count_ = 0;
  bool has_warm_start_ = false;
  bool previous_valid_ = false;
  /// J_, R_ and active_ (in order) are the factorisation of the working set a solve ended with
  /// kSolved, for the H of cholesky_ and the rows of rows_ as they still are.
  bool factor_reusable_ = false;
  Eigen::Index reused_ = 0;
  // Equalities and bounds.
  Eigen::Index rows_count_ = 0;   // m + meq: the rows of rows_
  Eigen::Index eq_in_w_ = 0;      // the equalities at the front of the working set
  Eigen::MatrixXd Ast_;           // (m + meq) x n when meq > 0: [A; Aeq]
  Eigen::VectorXd bst_;           // m + meq when meq > 0: [b; beq]
  const QpData* general_ = nullptr;  // during a solve(QpData)
  // Proximal iteration.
  Eigen::MatrixXd Hp_;            // n x n, H + rho I
  Eigen::VectorXd fk_, xk_;       // n, f - rho x_k and x_k
  int proximal_steps_ = 0;
};

}  // namespace uuvmpc::qp
