#include "uuvmpc/qp/hildreth.hpp"

#include <algorithm>
#include <cmath>

#include "uuvmpc/qp/validation.hpp"

namespace uuvmpc::qp {
namespace {

/// The kKkt rule's gap test: sum lambda_i |g_i| <= gap_tolerance (1 + |J(x)|), J = x'Hx/2 + f'x.
bool gap_within_tolerance(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& f,
                          const Eigen::VectorXd& x, double gap, double gap_tolerance, Eigen::VectorXd& Hx) noexcept {
  Hx.noalias() = H * x;
  const double objective = 0.5 * x.dot(Hx) + f.dot(x);
  return gap <= gap_tolerance * (1.0 + std::abs(objective));
}

}  // namespace

HildrethSolver::HildrethSolver(Eigen::Index num_variables, Eigen::Index num_constraints,
                               const HildrethSettings& settings)
    : HildrethSolver(QpSize{num_variables, num_constraints, 0, false}, settings, -1) {}

namespace {
/// Rows of the inequality form [A; Aeq; -Aeq; I; -I] of a problem with equalities and bounds.
Eigen::Index stacked_rows(const QpSize& size) noexcept { return size.m + 2 * size.meq + (size.bounds ? 2 * size.n : 0); }
}  // namespace

HildrethSolver::HildrethSolver(const QpSize& size, const HildrethSettings& settings)
    : HildrethSolver(size, settings, -1) {
  if (size.meq == 0 && !size.bounds) return;
  const Eigen::Index rows = stacked_rows(size);
  // The inner solver sees [A; Aeq; -Aeq; I; -I]; the rows of A, Aeq and -Aeq decide what is
  // degenerate, the bounds' unit rows do not.
  inner_ = Owned<HildrethSolver>(std::unique_ptr<HildrethSolver>(
      new HildrethSolver(QpSize{size.n, rows, 0, false}, settings, size.m + 2 * size.meq)));
  A_all_ = Eigen::MatrixXd::Zero(rows, size.n);
  b_all_ = Eigen::VectorXd::Zero(rows);
}

HildrethSolver::HildrethSolver(const QpSize& size, const HildrethSettings& settings, Eigen::Index classified_rows)
    : QpSolver(size),
      settings_((settings.validate(), settings)),
      cholesky_(size.n),
      x0_(Eigen::VectorXd::Zero(size.n)),
      Hinv_At_(Eigen::MatrixXd::Zero(size.n, size.m)),
      P_(Eigen::MatrixXd::Zero(size.m, size.m)),
      d_(Eigen::VectorXd::Zero(size.m)),
      g_(Eigen::VectorXd::Zero(size.m)),
      rows_(size.m, size.n, classified_rows, classified_rows),
      H_(Eigen::MatrixXd::Zero(size.n, size.n)),
      V_(Eigen::MatrixXd::Zero(size.n, size.m)),
      Pu_(Eigen::MatrixXd::Zero(size.m, size.m)),
      Linv_t_(Eigen::MatrixXd::Zero(size.n, size.n)),
      Hinv_(Eigen::MatrixXd::Zero(size.n, size.n)),
      distinct_(Eigen::VectorXi::Zero(size.m)),
      polish_U_(Eigen::MatrixXd::Zero(size.n, size.n)),
      polish_index_(Eigen::VectorXi::Zero(size.n)),
      polish_side_(Eigen::VectorXi::Zero(size.n)),
      polish_rest_(Eigen::VectorXi::Zero(size.n)),
      polish_rest_side_(Eigen::VectorXi::Zero(size.n)),
      polish_mu_(Eigen::VectorXd::Zero(size.n)),
      polish_forward_(Eigen::VectorXd::Zero(size.n)),
      saved_mu_(Eigen::VectorXd::Zero(size.m)),
      saved_ghat_(Eigen::VectorXd::Zero(size.m)),
      saved_x_(Eigen::VectorXd::Zero(size.n)),
      mu_(Eigen::VectorXd::Zero(size.m)),
      ghat_(Eigen::VectorXd::Zero(size.m)),
      span_(Eigen::VectorXd::Zero(size.m)),
      warm_lambda_(Eigen::VectorXd::Zero(size.m)),
      Hx_(Eigen::VectorXd::Zero(size.n)) {
  verify_tolerance_ = std::max(1e-6, 10.0 * settings_.primal_tolerance);
}

bool HildrethSolver::prepare_constraints(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  if (A.rows() != m_ || A.cols() != n_ || !A.allFinite()) return false;
  if (m_ > 0 && rows_.prepare(A, Eigen::VectorXd::Zero(m_), false)) dual_current_ = false;
  return true;
}

bool HildrethSolver::prepare_hessian(const Eigen::Ref<const Eigen::MatrixXd>& H, bool constrained) noexcept {
  bool refactorised = false;
  if (validate_hessian_cached(H, n_, cholesky_, H_, h_valid_, refactorised) != QpDefect::kNone) {
    dual_current_ = false;
    return false;
  }
  if (refactorised) dual_current_ = false;
  // The dual data is what a constrained solve needs (an unconstrained one stops at x0 first);
  // it needs the rows of prepare_constraints() (or of the last solve).
  if (constrained && !dual_current_ && m_ > 0 && rows_.valid()) {
    compute_dual_data();
    dual_current_ = true;
  }
  return true;
}

bool HildrethSolver::set_warm_start(const Eigen::Ref<const Eigen::VectorXd>& lambda) noexcept {
  if (lambda.size() != m_ || !lambda.allFinite()) return false;
  warm_lambda_ = lambda.cwiseMax(0.0);
  has_warm_start_ = true;
  return true;
}

void HildrethSolver::compute_dual_data() noexcept {
  // The distinct rows and their partners are PreparedRows' (each row has at most one partner).
  const Eigen::MatrixXd& As = rows_.As();
  const Eigen::Index u = rows_.distinct_count();
  for (Eigen::Index c = 0; c < u; ++c) {
    const int up = rows_.distinct_row(c), lo = rows_.partner(c);
    distinct_(up) = static_cast<int>(c);
    if (lo >= 0) distinct_(lo) = static_cast<int>(c);
  }
  num_distinct_ = u;
  auto Pu = Pu_.topLeftCorner(u, u);
  if (rows_.sparse()) {
    // Sparse rows (an MPC's bounds and sums of moves): H^{-1} once, then each column of
    // H^{-1} As^T is a combination of the columns of H^{-1} its row's nonzeros pick, and each
    // entry of Pu = As H^{-1} As^T the same combination of one row of H^{-1} As^T. A sum of moves
    // continues the sum one step shorter (PreparedRows' prefixes): one column, or one term, more.
    // For n = 20 and the MPC's 40 rows, about 7 300 multiply-adds against 32 000 for the dense
    // products below.
    lower_inverse_transpose(cholesky_.matrixLLT(), Linv_t_);
    Hinv_.setZero();
    Hinv_.selfadjointView<Eigen::Lower>().rankUpdate(Linv_t_);  // L^{-T} L^{-1}
    Hinv_.triangularView<Eigen::StrictlyUpper>() = Hinv_.transpose();
    rows_.distinct_columns_times(Hinv_, V_);
    rows_.distinct_lower_rows_times(V_, Pu);  // column c from row c
  } else {
    for (Eigen::Index c = 0; c < u; ++c) V_.col(c) = As.row(rows_.distinct_row(c)).transpose();
    auto V = V_.leftCols(u);
    cholesky_.matrixL().solveInPlace(V);  // L^{-1} As^T
    // As H^{-1} As^T of the distinct rows: the lower triangle by a symmetric rank-n update (half
    // the products of V^T V).
    Pu.setZero();
    Pu.selfadjointView<Eigen::Lower>().rankUpdate(V.transpose());
    cholesky_.matrixU().solveInPlace(V);  // H^{-1} As^T = L^{-T} L^{-1} As^T
  }
  // Mirrored, so that column c of Pu is also row c (exactly symmetric).
  Pu.triangularView<Eigen::StrictlyUpper>() = Pu.transpose();
  expanded_ = false;
}

void HildrethSolver::expand_dual_data() noexcept {
  for (Eigen::Index j = 0; j < m_; ++j) {
    const double sj = rows_.pair(j) >= 0 ? -1.0 : 1.0;
    const Eigen::Index cj = distinct_(j);
    Hinv_At_.col(j) = sj * V_.col(cj);
    for (Eigen::Index i = 0; i < m_; ++i) {
      const double si = rows_.pair(i) >= 0 ? -1.0 : 1.0;
      P_(i, j) = si * sj * Pu_(distinct_(i), cj);
    }
  }
  expanded_ = true;
}

void HildrethSolver::refresh_dual_gradient() noexcept {
  g_ = d_;
  g_.noalias() += P_ * result_.lambda;
}

void HildrethSolver::update_primal() noexcept {
  result_.x = x0_;
  result_.x.noalias() -= Hinv_At_ * result_.lambda;
}

bool HildrethSolver::kkt_satisfied(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                   const Eigen::Ref<const Eigen::VectorXd>& f,
                                   const Eigen::Ref<const Eigen::VectorXd>& b) noexcept {
  update_primal();
  const Eigen::VectorXd& x = result_.x;
  const double x_inf = x.lpNorm<Eigen::Infinity>();
  double gap = 0.0;
  for (Eigen::Index i = 0; i < m_; ++i) {
    // g_i = b_i - a_i x: a negative g_i is a violation.
    if (-g_(i) > feasibility_threshold(rows_.norms()(i), b(i), x_inf, settings_.primal_tolerance)) {
      return false;
    }
    gap += result_.lambda(i) * std::abs(g_(i));
  }
  return gap_within_tolerance(H, f, x, gap, settings_.gap_tolerance, Hx_);
}

bool HildrethSolver::equilibrated_rows_feasible(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                const Eigen::Ref<const Eigen::VectorXd>& b) const noexcept {
  const Eigen::VectorXd& x = result_.x;
  for (Eigen::Index i = 0; i < m_; ++i) {
    if (rows_.scale()(i) == 1.0) continue;  // ordinary rows: decided by the relative check as before
    double r = -b(i), terms = std::abs(b(i));
    for (Eigen::Index j = 0; j < n_; ++j) {
      const double t = A(i, j) * x(j);
      r += t;
      terms += std::abs(t);
    }
    if (!(r <= verify_tolerance_ * terms)) return false;  // NaN-aware
  }
  return true;
}

void HildrethSolver::refresh_pair_point() noexcept {
  const Eigen::Index u = num_distinct_;
  for (Eigen::Index c = 0; c < u; ++c) ghat_(c) = d_(rows_.distinct_row(c));
  ghat_.head(u).noalias() += Pu_.topLeftCorner(u, u) * mu_.head(u);
  result_.x = x0_;
  result_.x.noalias() -= V_.leftCols(u) * mu_.head(u);
}

// Forced inline: it runs for every pair after every sweep, too often to pay for a call.
[[gnu::always_inline]] inline int HildrethSolver::violated_side(Eigen::Index c, double x_inf) const noexcept {
  // g of the upper row is b_u - a x; of the lower row b_l + a x = (b_u + b_l) - g_upper. With a
  // span >= 0 at most one of them can be violated. Raw pointers: with assertions on, Eigen's index
  // checks cost more than this test's arithmetic.
  const double* bs = rows_.bs().data();
  const double* norms = rows_.norms().data();
  const int up = rows_.distinct_rows().data()[c], lo = rows_.partners().data()[c];
  const double tol = settings_.primal_tolerance;
  const double g_up = ghat_.data()[c];
  if (-g_up > feasibility_threshold(norms[up], bs[up], x_inf, tol)) return 1;
  if (lo >= 0 && -(bs[up] + bs[lo] - g_up) > feasibility_threshold(norms[lo], bs[lo], x_inf, tol)) return -1;
  return 0;
}

bool HildrethSolver::pairs_kkt_satisfied(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                         const Eigen::Ref<const Eigen::VectorXd>& f) noexcept {
  const Eigen::Index u = num_distinct_;
  const Eigen::VectorXd& x = result_.x;  // x0 - H^-1 As_distinct^T mu, kept by sweep_pairs
  const double x_inf = x.lpNorm<Eigen::Infinity>();
  // The pair violated at the last test usually still is: asking it first ends most tests of a
  // slow solve after one pair. The answer is the same in any order (one violation decides).
  if (last_violated_ >= 0 && last_violated_ < u && violated_side(last_violated_, x_inf) != 0) return false;
  const int* upper = rows_.distinct_rows().data();
  const int* lower = rows_.partners().data();
  const double* ghat = ghat_.data();
  const double* mu = mu_.data();
  const double* bs = rows_.bs().data();
  double gap = 0.0;
  for (Eigen::Index c = 0; c < u; ++c) {
    if (violated_side(c, x_inf) != 0) {
      last_violated_ = c;
      return false;
    }
    const int up = upper[c], lo = lower[c];
    const double g_up = ghat[c], m = mu[c];
    if (lo >= 0) {
      const double g_lo = bs[up] + bs[lo] - g_up;
      gap += m > 0.0 ? m * std::abs(g_up) : -m * std::abs(g_lo);
    } else {
      gap += m * std::abs(g_up);
    }
  }
  return gap_within_tolerance(H, f, x, gap, settings_.gap_tolerance, Hx_);
}

int HildrethSolver::sweep_pairs(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                const Eigen::Ref<const Eigen::VectorXd>& f, double start, bool& converged,
                                bool& timed_out) noexcept {
  const Eigen::Index u = num_distinct_;
  const Eigen::VectorXd& bs = rows_.bs();
  Eigen::VectorXd& lambda = result_.lambda;
  const auto Pu = Pu_.topLeftCorner(u, u);
  for (Eigen::Index c = 0; c < u; ++c) {
    const int up = rows_.distinct_row(c), lo = rows_.partner(c);
    mu_(c) = lambda(up) - (lo >= 0 ? lambda(lo) : 0.0);
    span_(c) = lo >= 0 ? bs(up) + bs(lo) : 0.0;
  }
  const auto V = V_.leftCols(u);
  refresh_pair_point();
  int sweep = 0;
  converged = pairs_kkt_satisfied(H, f);  // a warm start may already be optimal
  // Sweeps since the sign pattern of mu last changed: a pattern gets its one polishing attempt
  // when this reaches polish_after.
  int unchanged_sweeps = 0;
  while (sweep < settings_.max_sweeps && !converged && !timed_out) {
    ++sweep;
    bool pattern_changed = false;
    // Scalars through raw pointers: with assertions on, Eigen's index checks cost more than the
    // arithmetic of a coordinate at rest (most of them). The vector updates stay Eigen's.
    double* mu = mu_.data();
    const double* ghat = ghat_.data();
    const double* span = span_.data();
    const int* lower = rows_.partners().data();
    for (Eigen::Index c = 0; c < u; ++c) {
      const double p = Pu.data()[c * (Pu.outerStride() + 1)];  // Pu(c, c)
      if (!(p > 0.0)) continue;  // zero row (or one H^{-1} cannot see): its multipliers stay 0
      // Coordinate maximum of the dual over (lambda_upper, lambda_lower) >= 0 with the others
      // fixed: off = g_upper without this pair's own term. The upper row alone gives
      // mu = -off / p, the lower row alone mu = (span - off) / p with span = b_u + b_l >= 0, so
      // the maximum is 0 clipped into [-off / p, (span - off) / p] (one side active or none).
      const double off = ghat[c] - p * mu[c];
      const int lo = lower[c];
      // A pair at rest (mu = 0) that neither side pulls on (off >= 0, and span - off >= 0 when
      // it has a lower row) stays at 0: exactly what the divisions below would give, without them.
      if (mu[c] == 0.0 && off >= 0.0 && (lo < 0 || span[c] - off >= 0.0)) continue;
      double updated = std::max(0.0, -off / p);
      if (lo >= 0) updated = std::min(updated, (span[c] - off) / p);
      const double delta = updated - mu[c];
      if (delta != 0.0) {
        if ((updated > 0.0) != (mu[c] > 0.0) || (updated < 0.0) != (mu[c] < 0.0)) pattern_changed = true;
        mu[c] = updated;
        ghat_.head(u).noalias() += delta * Pu.col(c);  // Pu symmetric
        result_.x.noalias() -= delta * V.col(c);
      }
    }
    // Cheap test on the running g and x first; confirm on freshly computed ones.
    converged = pairs_kkt_satisfied(H, f);
    if (converged) {
      refresh_pair_point();
      converged = pairs_kkt_satisfied(H, f);
    }
    unchanged_sweeps = pattern_changed ? 0 : unchanged_sweeps + 1;
    if (!converged && settings_.polish && unchanged_sweeps == settings_.polish_after) {
      converged = polish_pairs(H, f);
    }
    if (!converged) timed_out = out_of_time(start, settings_.max_time_s);
  }
  if (!converged) refresh_pair_point();  // x afresh (a converged one just was)
  // Back to one multiplier per row (at most one of a pair is nonzero).
  for (Eigen::Index c = 0; c < u; ++c) {
    lambda(rows_.distinct_row(c)) = std::max(mu_(c), 0.0);
    if (rows_.partner(c) >= 0) lambda(rows_.partner(c)) = std::max(-mu_(c), 0.0);
  }
  return sweep;
}

bool HildrethSolver::polish_append(int c, int side) noexcept {
  // Up-looking Cholesky of Pu on the pattern, one pair at a time: with Pu_SS = L L^T so far
  // (U = L^T, column r of U = row r of L), the new row is l = L^{-1} Pu(S, c) and its pivot
  // Pu(c, c) - l.l. A pair whose pivot is not above kPolishPivotFloor Pu(c, c) has a row that is
  // (nearly) a combination of the pattern's rows: it adds nothing and is left out.
  const Eigen::Index r = polish_size_;
  if (r == n_) return false;  // n independent rows already
  double* l = polish_U_.col(r).data();
  double squared = 0.0;
  for (Eigen::Index i = 0; i < r; ++i) {
    const double* ui = polish_U_.col(i).data();
    double t = Pu_(polish_index_(i), c);
    for (Eigen::Index j = 0; j < i; ++j) t -= ui[j] * l[j];
    l[i] = t / ui[i];
    squared += l[i] * l[i];
  }
  const double pivot = Pu_(c, c) - squared;
  if (!(pivot > kPolishPivotFloor * Pu_(c, c))) return false;
  l[r] = std::sqrt(pivot);
  polish_index_(r) = c;
  polish_side_(r) = side;
  ++polish_size_;
  return true;
}

bool HildrethSolver::polish_pairs(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                  const Eigen::Ref<const Eigen::VectorXd>& f) noexcept {
  const Eigen::Index u = num_distinct_;
  const Eigen::VectorXd& norms = rows_.norms();
  // The pattern: each pair with mu != 0, on the side of mu's sign (dependent rows left out).
  polish_size_ = 0;
  polish_forward_size_ = 0;
  for (Eigen::Index c = 0; c < u; ++c) {
    if (mu_(c) != 0.0) polish_append(static_cast<int>(c), mu_(c) > 0.0 ? 1 : -1);
  }
  saved_mu_.head(u) = mu_.head(u);  // what the sweeps had, for when no polished point passes
  saved_ghat_.head(u) = ghat_.head(u);
  saved_x_ = result_.x;
  const auto restore = [&] {
    mu_.head(u) = saved_mu_.head(u);
    ghat_.head(u) = saved_ghat_.head(u);
    result_.x = saved_x_;
    return false;
  };
  // A few rounds of a dual active-set correction of that guess: the pairs whose exact multiplier
  // has the wrong sign leave the pattern; else the most violated pair outside it joins.
  for (int round = 0; round < kPolishRounds; ++round) {
    const Eigen::Index k = polish_size_;
    if (k == 0) return restore();
    // Pu_SS mu_S = target_S - d_S: an active upper row has g = b_u - a x = 0, an active lower
    // one b_l + a x = 0, i.e. g = span. Forward with L, back with L^T = U. The forward part of
    // the rows whose factor the last round kept is kept too: an appended pair costs one row.
    double* z = polish_forward_.data();
    for (Eigen::Index i = polish_forward_size_; i < k; ++i) {
      const int c = polish_index_(i);
      const double* ui = polish_U_.col(i).data();
      double t = (polish_side_(i) > 0 ? 0.0 : span_(c)) - d_(rows_.distinct_row(c));
      for (Eigen::Index j = 0; j < i; ++j) t -= ui[j] * z[j];
      z[i] = t / ui[i];
    }
    polish_forward_size_ = k;
    double* y = polish_mu_.data();
    for (Eigen::Index i = 0; i < k; ++i) y[i] = z[i];
    for (Eigen::Index i = k - 1; i >= 0; --i) {
      double t = y[i];
      for (Eigen::Index j = i + 1; j < k; ++j) t -= polish_U_(i, j) * y[j];
      y[i] = t / polish_U_(i, i);
    }
    Eigen::Index first_wrong = k;
    for (Eigen::Index i = 0; i < k; ++i) {
      if (!std::isfinite(y[i])) return restore();
      if (first_wrong == k && polish_side_(i) * y[i] < 0.0) first_wrong = i;
    }
    if (first_wrong < k) {
      // The rows before the first wrong-signed pair keep their factor; the rest are appended again.
      Eigen::Index rest = 0;
      for (Eigen::Index i = first_wrong; i < k; ++i) {
        if (polish_side_(i) * y[i] < 0.0) continue;
        polish_rest_(rest) = polish_index_(i);
        polish_rest_side_(rest) = polish_side_(i);
        ++rest;
      }
      polish_size_ = first_wrong;
      polish_forward_size_ = first_wrong;  // the rows after it get new factor rows
      for (Eigen::Index i = 0; i < rest; ++i) polish_append(polish_rest_(i), polish_rest_side_(i));
      continue;
    }
    // The candidate: mu on the pattern, ghat = d + Pu_S mu_S and x = x0 - V_S mu_S afresh.
    // (refresh_pair_point() with mu 0 off the pattern, but from the k columns in use only.)
    mu_.head(u).setZero();
    for (Eigen::Index c = 0; c < u; ++c) ghat_(c) = d_(rows_.distinct_row(c));
    result_.x = x0_;
    for (Eigen::Index i = 0; i < k; ++i) {
      const int c = polish_index_(i);
      mu_(c) = y[i];
      ghat_.head(u).noalias() += y[i] * Pu_.col(c).head(u);
      result_.x.noalias() -= y[i] * V_.col(c);
    }
    if (pairs_kkt_satisfied(H, f)) {
      last_polished_ = true;
      return true;
    }
    // The most violated pair (relative to its row's norm) outside the pattern joins it.
    Eigen::Index worst = -1;
    int worst_side = 0;
    double worst_violation = 0.0;
    const double x_inf = result_.x.lpNorm<Eigen::Infinity>();
    for (Eigen::Index c = 0; c < u; ++c) {
      if (mu_(c) != 0.0) continue;
      const int side = violated_side(c, x_inf);
      if (side == 0) continue;
      const int row = side > 0 ? rows_.distinct_row(c) : rows_.partner(c);
      const double g = side > 0 ? ghat_(c) : span_(c) - ghat_(c);  // the violated row's b - a x
      if (-g / norms(row) > worst_violation) {
        worst = c;
        worst_side = side;
        worst_violation = -g / norms(row);
      }
    }
    // Feasible but the gap test failed, or the violated row depends on the pattern's: leave it
    // to the sweeps.
    if (worst < 0 || !polish_append(static_cast<int>(worst), worst_side)) return restore();
  }
  return restore();
}

QpStatus HildrethSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                               const Eigen::Ref<const Eigen::VectorXd>& f,
                               const Eigen::Ref<const Eigen::MatrixXd>& A,
                               const Eigen::Ref<const Eigen::VectorXd>& b) noexcept {
  if (!(inner_ == nullptr)) return reject_problem(QpDefect::kSizeMismatch, false);  // built for solve(QpData)
  return solve_with(H, f, A, b, m_ > 0 && rows_.holds(A));  // A as prepared last: validated then
}

QpStatus HildrethSolver::solve(const QpData& data) noexcept {
  const QpDefect defect = check_general(data);
  if (defect != QpDefect::kNone) return reject_problem(defect, false);
  if (inner_ == nullptr) return solve_with(data.H, data.f, data.A, data.b, m_ > 0 && rows_.holds(data.A));
  // The inequality form: Aeq x = beq as the pair Aeq x <= beq, -Aeq x <= -beq (one multiplier of
  // any sign in the pair sweeps: a pair of span 0), lb <= x <= ub as the pairs x_j <= ub_j,
  // -x_j <= -lb_j. A missing bound (infinite) is the zero row 0 <= 1, which holds and takes no
  // multiplier.
  const Eigen::Index m = m_, meq = meq_, n = n_;
  A_all_.topRows(m) = data.A;
  b_all_.head(m) = data.b;
  A_all_.middleRows(m, meq) = data.Aeq;
  b_all_.segment(m, meq) = data.beq;
  A_all_.middleRows(m + meq, meq) = -data.Aeq;
  b_all_.segment(m + meq, meq) = -data.beq;
  if (bounds_) {
    const Eigen::Index u = m + 2 * meq, l = u + n;
    for (Eigen::Index j = 0; j < n; ++j) {
      A_all_.row(u + j).setZero();
      A_all_.row(l + j).setZero();
      const bool has_ub = std::isfinite(data.ub(j)), has_lb = std::isfinite(data.lb(j));
      A_all_(u + j, j) = has_ub ? 1.0 : 0.0;
      b_all_(u + j) = has_ub ? data.ub(j) : 1.0;
      A_all_(l + j, j) = has_lb ? -1.0 : 0.0;
      b_all_(l + j) = has_lb ? -data.lb(j) : 1.0;
    }
  }
  const QpStatus st = inner_->solve(data.H, data.f, A_all_, b_all_);
  const QpResult& r = inner_->result();
  if (st == QpStatus::kInvalid && r.defect != QpDefect::kNumericalFailure) return reject_problem(r.defect, false);
  result_.x = r.x;
  result_.lambda = r.lambda.head(m);
  result_.lambda_eq = r.lambda.segment(m, meq) - r.lambda.segment(m + meq, meq);
  if (bounds_) result_.lambda_bounds = r.lambda.segment(m + 2 * meq, n) - r.lambda.tail(n);
  last_polished_ = inner_->last_polished();
  const QpStatus status = finish_general(st, r.iterations, data, &inner_->rows_);
  // Each degenerate row of Aeq is counted once (its negated copy is degenerate too).
  int degenerate = 0;
  for (Eigen::Index i = 0; i < m + meq; ++i) degenerate += inner_->rows_.degenerate(i) ? 1 : 0;
  result_.degenerate_rows = degenerate;
  return status;
}

QpStatus HildrethSolver::solve_prepared(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                        const Eigen::Ref<const Eigen::VectorXd>& f,
                                        const Eigen::Ref<const Eigen::VectorXd>& b) noexcept {
  if (!(inner_ == nullptr)) return reject_problem(QpDefect::kSizeMismatch, false);
  if (m_ > 0 && !rows_.valid()) return reject_problem(QpDefect::kNotPrepared, true);
  return solve_with(H, f, rows_.A(), b, m_ > 0);
}

QpStatus HildrethSolver::reject_problem(QpDefect defect, bool a_held) noexcept {
  if (!a_held) rows_.invalidate();  // a held A was validated when prepared: still good
  last_polished_ = false;
  dual_current_ = false;
  previous_valid_ = false;
  has_warm_start_ = false;
  return reject(defect);
}

QpStatus HildrethSolver::solve_with(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                    const Eigen::Ref<const Eigen::VectorXd>& f,
                                    const Eigen::Ref<const Eigen::MatrixXd>& A,
                                    const Eigen::Ref<const Eigen::VectorXd>& b, bool a_held) noexcept {
  const double start = budget_start(settings_.max_time_s);
  last_polished_ = false;
  bool refactorised = false;
  const QpDefect defect = validate_problem_cached(H, f, A, b, n_, m_, a_held, cholesky_, H_, h_valid_, refactorised);
  if (refactorised) dual_current_ = false;
  if (defect != QpDefect::kNone) return reject_problem(defect, a_held);

  // The starting multipliers are chosen before result_ is overwritten.
  if (has_warm_start_) {
    result_.lambda = warm_lambda_;
  } else if (!(settings_.warm_start && previous_valid_)) {
    result_.lambda.setZero();
  }
  has_warm_start_ = false;
  previous_valid_ = true;
  // The sweeps work on equilibrated rows (As, bs) and multipliers lambda_s = lambda / scale;
  // for ordinary rows scale = 1 exactly.
  if (m_ > 0) {
    if (rows_.prepare(A, b, a_held)) dual_current_ = false;  // prepared once while A stays the same
    result_.lambda.array() /= rows_.scale().array();
  }
  const Eigen::VectorXd& scale = rows_.scale();
  const Eigen::VectorXd& bs = rows_.bs();
  const Eigen::VectorXd& norms = rows_.norms();

  // 1. Unconstrained optimum.
  x0_ = f;
  cholesky_.solveInPlace(x0_);
  x0_ = -x0_;
  result_.x = x0_;
  if (m_ == 0) {
    return finish(QpStatus::kSolved, 0, H, f, A, b, &rows_);
  }
  rows_.rows_times(x0_, d_);
  d_ = bs - d_;  // d = b - A x0 = slack of x0

  // Zero rows (exact, or degenerate: zero up to round-off, qp_types.hpp) hold or prove the QP
  // infeasible; either way they take no multiplier.
  for (Eigen::Index i = 0; i < m_; ++i) {
    if (norms(i) == 0.0) result_.lambda(i) = 0.0;
  }
  if (!rows_.zero_rows_feasible(b)) {
    result_.lambda.setZero();
    return finish(QpStatus::kInfeasible, 0, H, f, A, b, &rows_);
  }

  const double x0_inf = x0_.lpNorm<Eigen::Infinity>();
  bool x0_feasible = true;
  for (Eigen::Index i = 0; i < m_ && x0_feasible; ++i) {
    x0_feasible = -d_(i) <= feasibility_threshold(norms(i), bs(i), x0_inf,
                                                  settings_.primal_tolerance);
  }
  if (x0_feasible) {
    result_.lambda.setZero();
    return finish(QpStatus::kSolved, 0, H, f, A, b, &rows_);
  }

  // 2. Dual data (kept while H and A stay the same).
  if (!dual_current_) {
    compute_dual_data();
    dual_current_ = true;
  }
  const bool kkt_rule = settings_.stop_rule == HildrethStopRule::kKkt;
  // The kKkt rule sweeps the pair form (sweep_pairs: a two-sided constraint is one multiplier, a
  // one-sided row a pair without partner) when every pair's span u - l is >= 0 (else the problem
  // is infeasible: the row-by-row sweeps say so). The textbook rule sweeps row by row.
  bool by_pairs = kkt_rule;
  for (Eigen::Index c = 0; c < num_distinct_ && by_pairs; ++c) {
    const int lo = rows_.partner(c);
    by_pairs = lo < 0 || bs(rows_.distinct_row(c)) + bs(lo) >= 0.0;  // b is finite: no NaN here
  }
  int sweep = 0;
  bool converged = false;
  bool timed_out = false;
  if (by_pairs) {
    sweep = sweep_pairs(H, f, start, converged, timed_out);  // x and lambda of its mu
  } else {
    if (!expanded_) expand_dual_data();
    refresh_dual_gradient();
    if (kkt_rule && kkt_satisfied(H, f, bs)) {  // a warm start may already be optimal
      result_.lambda.array() *= scale.array();
      return finish(equilibrated_rows_feasible(A, b) ? QpStatus::kSolved : QpStatus::kMaxIterations, 0, H, f, A, b, &rows_);
    }
  }

  Eigen::VectorXd& lambda = result_.lambda;
  while (!by_pairs && sweep < settings_.max_sweeps && !converged && !timed_out) {
    ++sweep;
    double change_squared = 0.0;
    for (Eigen::Index i = 0; i < m_; ++i) {
      const double p_ii = P_(i, i);
      if (!(p_ii > 0.0)) continue;  // zero row (or a row H^{-1} cannot see): lambda_i stays 0
      // g_i - P_ii lambda_i = d_i + sum_{j != i} P_ij lambda_j
      const double off_diagonal = g_(i) - p_ii * lambda(i);
      const double updated = std::max(0.0, -off_diagonal / p_ii);
      const double delta = updated - lambda(i);
      if (delta != 0.0) {
        lambda(i) = updated;
        g_.noalias() += delta * P_.col(i);  // P symmetric: column i is row i
        const double delta_original = delta * scale(i);  // the rule is in the caller's units
        change_squared += delta_original * delta_original;
      }
    }
    if (kkt_rule) {
      // Cheap test on the running g first; confirm on a freshly computed one.
      converged = kkt_satisfied(H, f, bs);
      if (converged) {
        refresh_dual_gradient();
        converged = kkt_satisfied(H, f, bs);
      }
    } else {
      converged = change_squared < settings_.multiplier_tolerance;
    }
    if (!converged) timed_out = out_of_time(start, settings_.max_time_s);
  }

  // 3. Primal answer of the final multipliers (sweep_pairs leaves x = x0 - H^-1 As^T mu).
  if (!by_pairs) update_primal();
  result_.lambda.array() *= scale.array();
  // x = x0 - H^-1 A^T lambda cancels: on an equilibrated (extreme) row the violation it leaves can
  // be far above the round-off of the residual itself (A = [-1e308, 0] leaves 1e292). Such an
  // answer is not called solved: the residual must be within the tolerance of the terms it is
  // made of, sum_j |a_ij x_j| + |b_i| (scale-safe: each term is formed separately).
  if (converged && !equilibrated_rows_feasible(A, b)) converged = false;
  const QpStatus status = converged ? QpStatus::kSolved : timed_out ? QpStatus::kTimeLimit : QpStatus::kMaxIterations;
  return finish(status, sweep, H, f, A, b, &rows_);
}

}  // namespace uuvmpc::qp
