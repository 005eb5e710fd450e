#pragma once
// Hildreth's quadratic programming procedure (docs/equations.md, "Hildreth's procedure";
// L. Wang, "Model Predictive Control System Design and Implementation Using MATLAB", 2009,
// section 2.4).
//
// Primal:  min 1/2 x^T H x + f^T x   s.t.  A x <= b.
// 1. x0 = -H^{-1} f. If A x0 <= b (to the feasibility threshold), x0 is the answer: 0 sweeps.
// 2. Otherwise work on the dual  min_{lambda >= 0} 1/2 lambda^T P lambda + lambda^T d  with
//        P = A H^{-1} A^T,   d = b + A H^{-1} f = b - A x0,
//    by Gauss-Seidel sweeps (coordinate-wise exact minimisation, projected on lambda_i >= 0):
//        lambda_i <- max(0, -(d_i + sum_{j != i} P_ij lambda_j) / P_ii),   i = 1..m.
// 3. x = -H^{-1}(f + A^T lambda) = x0 - H^{-1} A^T lambda.
//
// The dual gradient g = d + P lambda equals the primal slack b - A x of x(lambda), so the
// implementation keeps g up to date (O(m) per changed lambda_i) and gets the primal
// violation and the duality gap  sum_i lambda_i |g_i|  of every sweep for free.
//
// Stopping rules (HildrethSettings::stop_rule):
//  - kKkt (default): stop when  max_i (-g_i - threshold_i) <= 0  (primal violation, threshold
//    of feasibility_threshold() with primal_tolerance) and
//    sum_i lambda_i |g_i| <= gap_tolerance (1 + |J(x)|)  (duality gap = complementarity).
//    Stationarity and lambda >= 0 hold by construction.
//  - kMultiplierChange (textbook): stop when ||lambda_k - lambda_{k-1}||_2^2 < multiplier_tolerance.
//    This says "the sweeps stalled", not "x is optimal".
// Both: QpStatus::kSolved only when the rule was met, kMaxIterations when max_sweeps ran out
// (x is then the last iterate and may violate A x <= b; look at result().max_violation).
//
// What Hildreth cannot do: it cannot detect infeasibility. With contradictory constraints the
// dual is unbounded, lambda grows every sweep and the answer is a "compromise" that violates
// the constraints; the status is then kMaxIterations (never kSolved, because the violation
// stays). The only infeasibility it reports (kInfeasible) is the trivially provable one of a
// zero row 0^T x <= b_i with b_i < 0. A zero row with b_i >= 0 is always satisfied and gets
// lambda_i = 0 (the textbook code would divide by P_ii = 0). Convergence is linear and slows
// down when H is ill-conditioned or rows are nearly dependent; use ActiveSetSolver for an
// exact answer.
//
// Polishing (HildrethSettings::polish, on by default, off in textbook()): the sweeps find which
// constraints are active long before their multipliers settle (a multiplier on its way to zero
// can take thousands of sweeps). Once the sign pattern of the multipliers has held for
// polish_after sweeps, the dual's equations on that pattern, P_SS lambda_S = -d_S, are solved
// exactly (an up-looking Cholesky factor of P_SS, dependent rows left out), corrected a few
// times as in a dual active-set method (a wrong-signed multiplier leaves the pattern, the most
// violated row joins it), and the point is kept only if it passes the same kKkt test as a
// sweep. A failed attempt restores the sweeps' point exactly, so polishing never changes what
// the sweeps would do; it can only end them early, with the exact optimum of the pattern. It
// works on the pair form of the kKkt rule (every problem with feasible spans).
#include <array>
#include <memory>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/qp/cholesky_factor.hpp"
#include "uuvmpc/qp/prepared_rows.hpp"
#include "uuvmpc/qp/qp_solver.hpp"

namespace uuvmpc::qp {

enum class HildrethStopRule {
  kKkt,               ///< primal violation and duality gap small (default)
  kMultiplierChange,  ///< ||delta lambda||^2 < multiplier_tolerance (Wang's textbook)
};

struct HildrethSettings {
  int max_sweeps = 500;  ///< cap on Gauss-Seidel sweeps (kMaxIterations beyond it)
  HildrethStopRule stop_rule = HildrethStopRule::kKkt;
  double primal_tolerance = 1e-9;      ///< relative, see feasibility_threshold()
  double gap_tolerance = 1e-12;        ///< duality gap relative to 1 + |J(x)|
  double multiplier_tolerance = 1e-7;  ///< for kMultiplierChange: bound on ||delta lambda||^2
  /// Start every solve from the previous solve's multipliers (when no explicit
  /// set_warm_start() is pending and the previous solve was not invalid).
  bool warm_start = false;
  /// Polishing (kKkt rule, two-sided rows as pairs): once the sign pattern of the multipliers
  /// has held for `polish_after` sweeps, solve the dual's equations on that pattern exactly
  /// (P restricted to it, by Cholesky) and keep the answer only if it passes the same KKT test
  /// as a sweep; otherwise the sweeps go on from where they were. Off: the sweeps alone.
  bool polish = true;
  int polish_after = 1;  ///< sweeps without a change of sign pattern before a polishing attempt
  /// Wall-time budget of one solve, s (0: none). Checked after every sweep; when it runs out
  /// the solve ends with QpStatus::kTimeLimit.
  double max_time_s = 0.0;

  static constexpr std::array<ChoiceName<HildrethStopRule>, 2> kStopRuleNames{
      {{"kkt", HildrethStopRule::kKkt}, {"multiplier_change", HildrethStopRule::kMultiplierChange}}};
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.integer("max_sweeps", s.max_sweeps, 1, 1000000);
    v.choice("stop_rule", s.stop_rule, kStopRuleNames);
    v.number("primal_tolerance", s.primal_tolerance, Range::left_open(0.0, 1e-2));
    v.number("gap_tolerance", s.gap_tolerance, Range::left_open(0.0, 1e-2));
    v.number("multiplier_tolerance", s.multiplier_tolerance, Range::positive());
    v.boolean("warm_start", s.warm_start);
    v.boolean("polish", s.polish);
    v.integer("polish_after", s.polish_after, 1, 1000000);
    v.number("max_time_s", s.max_time_s, Range::closed(0.0, 3600.0), "s");
  }
  /// Throws SettingError naming the field.
  void validate() const { validate_fields(*this); }

  /// Wang's textbook procedure: 38 sweeps, stop when ||delta lambda||^2 < 1e-7.
  static HildrethSettings textbook() noexcept {
    HildrethSettings s;
    s.max_sweeps = 38;
    s.stop_rule = HildrethStopRule::kMultiplierChange;
    s.multiplier_tolerance = 1e-7;
    s.polish = false;
    return s;
  }
};

class HildrethSolver final : public QpSolver {
 public:
  /// Allocates every workspace for n variables and m constraints (P is m x m).
  HildrethSolver(Eigen::Index num_variables, Eigen::Index num_constraints,
                 const HildrethSettings& settings = HildrethSettings{});
  /// A solver for problems with equalities and bounds of these sizes (solve(QpData)): it solves
  /// their inequality form [A; Aeq; -Aeq; I; -I] x <= [b; beq; -beq; ub; -lb], in which each
  /// equality and each pair of bounds is one two-sided constraint of the pair sweeps (an equality
  /// a pair of span 0, its multiplier of any sign). Hildreth takes a positive definite H only.
  explicit HildrethSolver(const QpSize& size, const HildrethSettings& settings = HildrethSettings{});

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
  const char* name() const noexcept override { return "hildreth"; }

  const HildrethSettings& settings() const noexcept { return settings_; }
  /// The last solve ended on a polished point (see HildrethSettings::polish): its multipliers
  /// are the exact ones of the final pattern, not the sweeps' approximation.
  bool last_polished() const noexcept { return last_polished_; }
  /// Throws SettingError (and changes nothing) for invalid settings.
  void set_settings(const HildrethSettings& settings) {
    settings.validate();
    settings_ = settings;
    verify_tolerance_ = std::max(1e-6, 10.0 * settings.primal_tolerance);
  }

 private:
  /// classified_rows: the rows of A that decide and may be degenerate (-1: all).
  HildrethSolver(const QpSize& size, const HildrethSettings& settings, Eigen::Index classified_rows);
  /// solve() and solve_prepared(); a_held: A is the one rows_ was prepared from (validated then).
  QpStatus solve_with(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& f,
                      const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                      bool a_held) noexcept;
  /// A rejected problem: forgets what depended on it (the rows too, unless they are the held
  /// ones, a_held) and marks the result invalid with `defect`.
  QpStatus reject_problem(QpDefect defect, bool a_held) noexcept;
  /// Fresh g = d + P lambda (drops the round-off the incremental updates accumulate).
  void refresh_dual_gradient() noexcept;
  /// Primal violation and gap test of the kKkt rule, on x = x0 - H^{-1}A^T lambda.
  bool kkt_satisfied(const Eigen::Ref<const Eigen::MatrixXd>& H,
                     const Eigen::Ref<const Eigen::VectorXd>& f,
                     const Eigen::Ref<const Eigen::VectorXd>& b) noexcept;
  void update_primal() noexcept;
  /// The dual data of the distinct rows of the prepared A (a row that is the negative of an
  /// earlier one is its pair's column with the sign flipped): V_ = H^{-1} As^T and
  /// Pu = As H^{-1} As^T, from H^{-1} and the rows' nonzeros when they are sparse, else as V^T V
  /// with V = L^{-1} As^T; the pairs are PreparedRows' distinct rows and partners.
  void compute_dual_data() noexcept;
  /// P_ and Hinv_At_ of every row from the distinct rows' (for the row-by-row sweeps).
  void expand_dual_data() noexcept;
  /// The kKkt sweeps with each two-sided constraint (a row and its negative, l <= a x <= u) as
  /// one multiplier mu = lambda_upper - lambda_lower on the distinct rows: an exact coordinate
  /// maximisation over the pair, P of the distinct rows (u x u instead of m x m). Used by the kKkt
  /// rule when every pair's span bs_upper + bs_lower = u - l is >= 0; writes lambda.
  /// Returns the sweeps taken; sets converged and timed_out.
  int sweep_pairs(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& f,
                  double start, bool& converged, bool& timed_out) noexcept;
  /// Fresh g of the upper rows, d_upper + Pu mu, and x = x0 - V mu (drops the round-off the
  /// sweeps' incremental updates accumulate).
  void refresh_pair_point() noexcept;
  /// Which row of pair c the present point violates beyond its feasibility threshold: +1 the
  /// upper row, -1 the lower one, 0 neither (with a span >= 0 at most one can be).
  int violated_side(Eigen::Index c, double x_inf) const noexcept;
  /// One polishing attempt on the pair form: the pattern is the pairs with mu != 0, its
  /// multipliers come from Pu_SS mu_S = target_S - d_S (target 0 for an active upper row, the
  /// span for an active lower one), corrected for up to kPolishRounds rounds; true (the point
  /// kept) once one passes pairs_kkt_satisfied, else the sweeps' point is restored bit for bit.
  bool polish_pairs(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& f) noexcept;
  /// Appends pair c (side +1 upper, -1 lower) to the pattern's factor; false (and nothing
  /// appended) when its row depends on the pattern's or the pattern has n pairs.
  bool polish_append(int c, int side) noexcept;
  /// kkt_satisfied on the pair form (x = x0 - H^{-1} As_distinct^T mu).
  bool pairs_kkt_satisfied(const Eigen::Ref<const Eigen::MatrixXd>& H,
                           const Eigen::Ref<const Eigen::VectorXd>& f) noexcept;
  /// Rows that were equilibrated (scale != 1): is (A x - b)_i within verify_tolerance_ of
  /// sum_j |a_ij x_j| + |b_i|? (x = result_.x, caller's units.)
  bool equilibrated_rows_feasible(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                  const Eigen::Ref<const Eigen::VectorXd>& b) const noexcept;

  HildrethSettings settings_;
  CholeskyFactor cholesky_;               // H = L L^T
  Eigen::VectorXd x0_;                    // n, -H^{-1} f
  Eigen::MatrixXd Hinv_At_;               // n x m, H^{-1} A^T
  Eigen::MatrixXd P_;                     // m x m, A H^{-1} A^T
  Eigen::VectorXd d_;                     // m, b - A x0
  Eigen::VectorXd g_;                     // m, d + P lambda = b - A x(lambda)
  PreparedRows rows_;                     // diag(scale) A (the rows the sweeps work on), norms, pairs
  Eigen::MatrixXd H_;                     // n x n, the H cholesky_ was computed from
  Eigen::MatrixXd V_;                     // n x m work: the distinct rows' H^{-1} As^T (dense rows: L^{-1} As^T first)
  Eigen::MatrixXd Pu_;                    // m x m work: P of the distinct rows
  Eigen::MatrixXd Linv_t_;                // n x n work: L^{-T} (sparse rows)
  Eigen::MatrixXd Hinv_;                  // n x n work: H^{-1} = L^{-T} L^{-1} (sparse rows)
  Eigen::VectorXi distinct_;              // m: row i's column in V_ (its pair's for a paired row)
  Eigen::Index num_distinct_ = 0;         // u: the distinct rows (columns of V_ and Pu_ in use)
  bool expanded_ = false;                 // P_ and Hinv_At_ are those of the present dual data
  Eigen::Index last_violated_ = -1;       // the pair pairs_kkt_satisfied found violated last (a hint)
  static constexpr int kPolishRounds = 64;  // corrections of the pattern per polishing attempt
  static constexpr double kPolishPivotFloor = 1e-10;  // relative pivot of a dependent pair's row
  Eigen::MatrixXd polish_U_;              // n x n: L^T of Pu on the pattern (at most n rows)
  Eigen::VectorXi polish_index_, polish_side_;  // n: the pattern's pairs; +1 upper, -1 lower active
  Eigen::VectorXi polish_rest_, polish_rest_side_;  // n: work of a correction
  Eigen::Index polish_size_ = 0;          // pairs in the pattern
  Eigen::VectorXd polish_mu_;             // n: the pattern's exact multipliers
  Eigen::VectorXd polish_forward_;        // n: L^{-1} (target - d) of the pattern, first polish_forward_size_ valid
  Eigen::Index polish_forward_size_ = 0;
  Eigen::VectorXd saved_mu_, saved_ghat_, saved_x_;  // the sweeps' point during an attempt
  Eigen::VectorXd mu_, ghat_;             // u: lambda_upper - lambda_lower; g of the upper row
  Eigen::VectorXd span_;                  // u: b_upper + b_lower of each pair (0 without a partner)
  bool h_valid_ = false;                  // H_ and cholesky_ are those of a validated H
  bool dual_current_ = false;             // Hinv_At_ and P_ are those of H_ and the prepared A
  Eigen::VectorXd warm_lambda_;           // m, pending warm start
  Eigen::VectorXd Hx_;                    // n
  bool has_warm_start_ = false;
  bool previous_valid_ = false;
  bool last_polished_ = false;
  /// A unique_ptr that copies what it points to (the solvers are copyable values).
  template <class T>
  struct Owned {
    std::unique_ptr<T> p;
    Owned() = default;
    explicit Owned(std::unique_ptr<T> q) : p(std::move(q)) {}
    Owned(const Owned& o) : p(o.p ? std::make_unique<T>(*o.p) : nullptr) {}
    Owned(Owned&&) noexcept = default;
    Owned& operator=(const Owned& o) {
      if (this != &o) p = o.p ? std::make_unique<T>(*o.p) : nullptr;
      return *this;
    }
    Owned& operator=(Owned&&) noexcept = default;
    ~Owned() = default;
    T* operator->() const noexcept { return p.get(); }
    bool operator==(std::nullptr_t) const noexcept { return p == nullptr; }
  };
  // A problem with equalities or bounds: the solver of its inequality form and that form's data.
  Owned<HildrethSolver> inner_;
  Eigen::MatrixXd A_all_;
  Eigen::VectorXd b_all_;
};

}  // namespace uuvmpc::qp
