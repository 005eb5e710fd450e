#include "uuvmpc/qp/active_set.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uuvmpc/qp/validation.hpp"

namespace uuvmpc::qp {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Replaces columns (i, j) of M by (c M_i + s M_j, -s M_i + c M_j): M <- M G^T for the plane
/// rotation G that acts on coordinates (i, j).
void rotate_columns(Eigen::MatrixXd& M, Eigen::Index i, Eigen::Index j, double c, double s) noexcept {
  double* mi = M.col(i).data();
  double* mj = M.col(j).data();
  const Eigen::Index rows = M.rows();
  for (Eigen::Index k = 0; k < rows; ++k) {  // one pass over both columns
    const double a = mi[k];
    const double b = mj[k];
    mi[k] = c * a + s * b;
    mj[k] = c * b - s * a;
  }
}

}  // namespace

ActiveSetSolver::ActiveSetSolver(Eigen::Index num_variables, Eigen::Index num_constraints,
                                 const ActiveSetSettings& settings)
    : ActiveSetSolver(QpSize{num_variables, num_constraints, 0, false}, settings) {}

ActiveSetSolver::ActiveSetSolver(const QpSize& size, const ActiveSetSettings& settings)
    : QpSolver(size),
      settings_((settings.validate(), settings)),
      cholesky_(size.n),
      J_(Eigen::MatrixXd::Zero(size.n, size.n)),
      R_(Eigen::MatrixXd::Zero(size.n, size.n)),
      d_(Eigen::VectorXd::Zero(size.n)),
      z_(Eigen::VectorXd::Zero(size.n)),
      r_(Eigen::VectorXd::Zero(size.n)),
      u_(Eigen::VectorXd::Zero(size.n)),
      work_(Eigen::VectorXd::Zero(size.n)),
      v_(Eigen::VectorXd::Zero(size.n)),
      w_(Eigen::VectorXd::Zero(size.n)),
      rows_(size.m + size.meq, size.n, size.m, size.m + size.meq),
      H_(Eigen::MatrixXd::Zero(size.n, size.n)),
      J0_(Eigen::MatrixXd::Zero(size.n, size.n)),
      Ax_(Eigen::VectorXd::Zero(size.m + size.meq)),
      active_(Eigen::VectorXi::Zero(size.n)),
      in_working_set_(Eigen::VectorXi::Zero(size.m + size.meq + (size.bounds ? 2 * size.n : 0))),
      seed_(Eigen::VectorXi::Zero(size.m)),
      seed_flag_(Eigen::VectorXi::Zero(size.m + size.meq + (size.bounds ? 2 * size.n : 0))),
      rows_count_(size.m + size.meq),
      Ast_(Eigen::MatrixXd::Zero(size.meq > 0 ? size.m + size.meq : 0, size.n)),
      bst_(Eigen::VectorXd::Zero(size.meq > 0 ? size.m + size.meq : 0)),
      Hp_(Eigen::MatrixXd::Zero(size.n, size.n)),
      fk_(Eigen::VectorXd::Zero(size.n)),
      xk_(Eigen::VectorXd::Zero(size.n)) {
  verify_tolerance_ = std::max(1e-6, 10.0 * settings_.primal_tolerance);
}

bool ActiveSetSolver::prepare_constraints(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  if (meq_ > 0 || A.rows() != m_ || A.cols() != n_ || !A.allFinite()) return false;
  if (m_ > 0) (void)rows_.prepare(A, Eigen::VectorXd::Zero(m_), false);
  factor_reusable_ = false;  // the working set's factorisation is of the rows before
  return true;
}

bool ActiveSetSolver::set_warm_start(const Eigen::Ref<const Eigen::VectorXd>& lambda) noexcept {
  if (lambda.size() != m_ || !lambda.allFinite()) return false;
  seed_count_ = 0;
  for (Eigen::Index i = 0; i < m_; ++i) {
    if (lambda(i) > 0.0) seed_(seed_count_++) = static_cast<int>(i);
  }
  has_warm_start_ = true;
  return true;
}

bool ActiveSetSolver::set_warm_start_working_set(
    const Eigen::Ref<const Eigen::VectorXi>& indices) noexcept {
  if (indices.size() > m_) return false;
  seed_count_ = 0;
  for (Eigen::Index k = 0; k < indices.size(); ++k) {
    if (indices(k) >= 0 && indices(k) < m_) seed_(seed_count_++) = indices(k);
  }
  has_warm_start_ = true;
  return true;
}

void ActiveSetSolver::compute_d(Eigen::Index p) noexcept {
  if (p < rows_count_) {
    rows_.minus_transpose_times_row(J_, p, d_);  // J^T n_p, n_p = -a_p (nonzeros only when sparse)
    return;
  }
  // A bound: n_p = +e_j (lower, x_j >= lb_j) or -e_j (upper), so J^T n_p is +- row j of J.
  const Eigen::Index k = p - rows_count_;
  const Eigen::Index j = k < n_ ? k : k - n_;
  if (k < n_) {
    d_ = J_.row(j).transpose();
  } else {
    d_ = -J_.row(j).transpose();
  }
}

double ActiveSetSolver::constraint_b(Eigen::Index p) const noexcept {
  if (p < rows_count_) return rows_.bs()(p);
  const Eigen::Index k = p - rows_count_;
  return k < n_ ? -general_->lb(k) : general_->ub(k - n_);
}

double ActiveSetSolver::constraint_dot(Eigen::Index p, const Eigen::VectorXd& x) const noexcept {
  if (p < rows_count_) return rows_.row_dot(p, x);
  const Eigen::Index k = p - rows_count_;
  return k < n_ ? -x(k) : x(k - n_);
}

QpDefect ActiveSetSolver::validate(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                   const Eigen::Ref<const Eigen::VectorXd>& f,
                                   const Eigen::Ref<const Eigen::MatrixXd>& A,
                                   const Eigen::Ref<const Eigen::VectorXd>& b, bool a_held, bool lazy_inverse) noexcept {
  bool refactorised = false;
  const QpDefect defect = validate_problem_cached(H, f, A, b, n_, rows_count_, a_held, cholesky_, H_, h_valid_, refactorised);
  if (defect == QpDefect::kNone) {
    if (refactorised) {
      j0_valid_ = false;  // of the H before
      factor_reusable_ = false;
    }
    // lazy_inverse: formed when the first constraint is added (iterate), if ever.
    if (!lazy_inverse && !j0_valid_) refresh_inverse();
  }
  return defect;
}

void ActiveSetSolver::refresh_inverse() noexcept {
  lower_inverse_transpose(cholesky_.matrixLLT(), J0_);  // J0 = L^{-T}: each solve starts from J = J0
  j0_valid_ = true;
  factor_reusable_ = false;  // J was of the H before
}

bool ActiveSetSolver::prepare_hessian(const Eigen::Ref<const Eigen::MatrixXd>& H, bool /*constrained*/) noexcept {
  // Every solve starts from J0 = L^{-T}, constrained or not: prepared either way.
  bool refactorised = false;
  if (validate_hessian_cached(H, n_, cholesky_, H_, h_valid_, refactorised) != QpDefect::kNone) return false;
  if (refactorised || !j0_valid_) refresh_inverse();
  return true;
}

bool ActiveSetSolver::dependent_on_working_set() const noexcept {
  const Eigen::Index q = active_count_;
  return d_.tail(n_ - q).squaredNorm() <= settings_.dependency_tolerance * d_.squaredNorm();
}

void ActiveSetSolver::add_constraint(Eigen::Index p, double u_p) noexcept {
  const Eigen::Index q = active_count_;
  // One Householder reflection G = I - beta v v^T maps d2 onto a multiple of e1; J2 <- J2 G
  // keeps J^T n_p = d (Golub & Van Loan, Matrix Computations, section 5.1.2). It costs
  // 4 n (n - q) multiply-adds as a matrix-vector product and a rank-one update, against
  // 6 n (n - q) for the n - q - 1 plane rotations it replaces, whose chain of square roots (each
  // depending on the last) was as slow as the rotations themselves.
  const Eigen::Index k = n_ - q;  // length of d2
  if (k > 1) {
    const double d0 = d_(q);
    const double sigma = d_.segment(q + 1, k - 1).squaredNorm();
    if (sigma > 0.0) {
      const double mu = std::sqrt(d0 * d0 + sigma);
      // The reflection onto -sign(d0) ||d2|| e1 (v0 = d0 + sign(d0) mu, no cancellation): close
      // to a sign flip of the first column when d2 is close to d0 e1, so J2 stays close to what
      // it was. (The reflection straight onto +||d2|| e1 turns J2 by O(1) in that case, along a
      // direction fixed by the tiny entries of d2, and lost exactness on near-dependent rows.)
      const double v0 = d0 >= 0.0 ? d0 + mu : d0 - mu;
      const double beta = 2.0 * v0 * v0 / (sigma + v0 * v0);
      auto v = v_.head(k);
      v(0) = 1.0;
      v.tail(k - 1) = d_.segment(q + 1, k - 1) / v0;
      w_.noalias() = J_.rightCols(k) * v;
      w_ *= beta;
      J_.rightCols(k).noalias() -= w_ * v.transpose();
      d_(q) = d0 >= 0.0 ? -mu : mu;
      d_.segment(q + 1, k - 1).setZero();
      if (d_(q) < 0.0) {  // R's new diagonal entry positive, as with plane rotations
        J_.col(q) = -J_.col(q);
        d_(q) = mu;
      }
    }
  }
  // (d2 = d0 e1 already: nothing to reflect, R gets d0 as it is, as with the rotations.)
  R_.col(q).head(q + 1) = d_.head(q + 1);
  active_(q) = static_cast<int>(p);
  u_(q) = u_p;
  in_working_set_(p) = 1;
  ++active_count_;
}

void ActiveSetSolver::drop_constraint(Eigen::Index k) noexcept {
  const Eigen::Index q = active_count_;
  in_working_set_(active_(k)) = 0;
  for (Eigen::Index j = k; j + 1 < q; ++j) {
    active_(j) = active_(j + 1);
    u_(j) = u_(j + 1);
    R_.col(j).head(q) = R_.col(j + 1).head(q);
  }
  // R is now upper Hessenberg from column k on: rotate rows (j, j+1) to clear R(j+1, j).
  for (Eigen::Index j = k; j + 1 < q; ++j) {
    const double lower = R_(j + 1, j);
    if (lower == 0.0) continue;
    const double upper = R_(j, j);
    // sqrt rather than std::hypot (much slower); entries are far from overflow at QP scales.
    const double h = std::sqrt(upper * upper + lower * lower);
    const double inv_h = 1.0 / h;  // one division per rotation
    const double c = upper * inv_h;
    const double s = lower * inv_h;
    for (Eigen::Index col = j; col + 1 < q; ++col) {
      const double top = R_(j, col);
      const double bottom = R_(j + 1, col);
      R_(j, col) = c * top + s * bottom;
      R_(j + 1, col) = c * bottom - s * top;
    }
    R_(j + 1, j) = 0.0;
    rotate_columns(J_, j, j + 1, c, s);
  }
  R_.col(q - 1).head(q).setZero();
  u_(q - 1) = 0.0;
  --active_count_;
}

void ActiveSetSolver::solve_on_working_set(const Eigen::Ref<const Eigen::VectorXd>& f) noexcept {
  // With x = J y the objective is 1/2 y^T y + (J^T f)^T y and N_W^T x = c_W reads
  // R^T y1 = c_W, so y1 = R^{-T} c_W, y2 = -(J^T f)_2, and R u = y1 + (J^T f)_1.
  const Eigen::Index q = active_count_;
  work_.noalias() = J_.transpose() * f;
  auto y1 = r_.head(q);
  if (general_ == nullptr) {
    const Eigen::VectorXd& b = rows_.bs();
    for (Eigen::Index i = 0; i < q; ++i) y1(i) = -b(active_(i));
  } else {
    for (Eigen::Index i = 0; i < q; ++i) y1(i) = -constraint_b(active_(i));
  }
  const auto R1 = R_.topLeftCorner(q, q).triangularView<Eigen::Upper>();
  R1.transpose().solveInPlace(y1);
  Eigen::VectorXd& x = result_.x;
  x.noalias() = J_.leftCols(q) * y1;
  x.noalias() -= J_.rightCols(n_ - q) * work_.tail(n_ - q);
  auto u = u_.head(q);
  u = y1 + work_.head(q);
  R1.solveInPlace(u);
}

QpStatus ActiveSetSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                const Eigen::Ref<const Eigen::VectorXd>& f,
                                const Eigen::Ref<const Eigen::MatrixXd>& A,
                                const Eigen::Ref<const Eigen::VectorXd>& b) noexcept {
  if (meq_ > 0 || bounds_) return reject_problem(QpDefect::kSizeMismatch, false);  // built for solve(QpData)
  return solve_with(H, f, A, b, m_ > 0 && rows_.holds(A));  // A as prepared last: validated then
}

QpStatus ActiveSetSolver::solve(const QpData& data) noexcept {
  const QpDefect defect = check_general(data);
  if (defect != QpDefect::kNone) return reject_problem(defect, false);
  if (meq_ == 0) return solve_with(data.H, data.f, data.A, data.b, m_ > 0 && rows_.holds(data.A), &data);
  Ast_.topRows(m_) = data.A;
  Ast_.bottomRows(meq_) = data.Aeq;
  bst_.head(m_) = data.b;
  bst_.tail(meq_) = data.beq;
  return solve_with(data.H, data.f, Ast_, bst_, rows_.holds(Ast_), &data);
}

QpStatus ActiveSetSolver::solve_prepared(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                         const Eigen::Ref<const Eigen::VectorXd>& f,
                                         const Eigen::Ref<const Eigen::VectorXd>& b) noexcept {
  if (meq_ > 0 || bounds_) return reject_problem(QpDefect::kSizeMismatch, false);
  if (m_ > 0 && !rows_.valid()) return reject_problem(QpDefect::kNotPrepared, true);
  return solve_with(H, f, rows_.A(), b, m_ > 0);
}

QpStatus ActiveSetSolver::reject_problem(QpDefect defect, bool a_held) noexcept {
  if (!a_held) rows_.invalidate();  // a held A was validated when prepared: still good
  previous_valid_ = false;
  has_warm_start_ = false;
  factor_reusable_ = false;
  reused_ = 0;
  active_count_ = 0;
  general_ = nullptr;
  proximal_steps_ = 0;
  return reject(defect);
}

QpStatus ActiveSetSolver::solve_with(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                     const Eigen::Ref<const Eigen::VectorXd>& f,
                                     const Eigen::Ref<const Eigen::MatrixXd>& A,
                                     const Eigen::Ref<const Eigen::VectorXd>& b, bool a_held,
                                     const QpData* general) noexcept {
  const double start = budget_start(settings_.max_time_s);
  proximal_steps_ = 0;
  // A problem of the general form that starts cold may not need J0 = L^{-T} at all (its
  // unconstrained minimum can be feasible): iterate() forms it when the first constraint enters.
  // The inequality-only path (the MPC's) forms it here as before, bit for bit.
  const bool lazy = general != nullptr && meq_ == 0 && !has_warm_start_ && !settings_.warm_start;
  QpDefect defect = validate(H, f, A, b, a_held, lazy);
  // A positive semidefinite H: the proximal iteration on H + rho I (see the header).
  bool proximal = false;
  double rho = 0.0;
  if (defect == QpDefect::kNotPositiveDefinite && settings_.semidefinite && H.rows() == n_ && H.cols() == n_) {
    const double max_diagonal = H.diagonal().maxCoeff();
    rho = kProximalWeight * (max_diagonal > 0.0 ? max_diagonal : 1.0);
    Hp_ = H;
    Hp_.diagonal().array() += rho;
    defect = validate(Hp_, f, A, b, a_held, false);
    if (defect == QpDefect::kNone && !j0_valid_) refresh_inverse();
    if (defect == QpDefect::kNotPositiveDefinite) defect = QpDefect::kNotSemidefinite;
    proximal = true;
  }
  if (defect != QpDefect::kNone) return reject_problem(defect, a_held);
  general_ = general;
  if (!has_warm_start_) {
    if (settings_.warm_start && previous_valid_) {
      seed_.head(active_count_) = active_.head(active_count_);
      seed_count_ = active_count_;
    } else {
      seed_count_ = 0;
    }
  }
  has_warm_start_ = false;
  previous_valid_ = true;
  const Eigen::Index rows = rows_count_;
  const int max_iterations =
      settings_.max_iterations > 0 ? settings_.max_iterations : static_cast<int>(10 * (n_ + rows + (bounds_ ? n_ : 0)));

  // Reuse (Goldfarb and Idnani's factorisation J^T N_W = [R; 0], N_W the working set's normals
  // in order): while H and the rows are those of the last QP solved, its final J and R hold for
  // every leading part (w_1 .. w_p) of its working set, with R's leading p x p block (J's
  // columns beyond p span the rest; later additions and drops turned only those, and R is upper
  // triangular). A warm start whose seeds include w_1 .. w_p keeps them and adds only the other
  // seeds: one Householder update of J fewer for each kept row. The answer is the same QP's
  // optimum; its round-off is that of the kept factorisation, not of adding the rows anew.
  // (Inequality-only problems: a working set with equalities or bounds is not kept.)
  Eigen::Index kept = 0;
  if (settings_.reuse_factorisation && factor_reusable_ && a_held && seed_count_ > 0 && general == nullptr) {
    for (Eigen::Index k = 0; k < seed_count_; ++k) seed_flag_(seed_(k)) = 1;
    while (kept < active_count_ && seed_flag_(active_(kept)) != 0) ++kept;
    for (Eigen::Index k = 0; k < seed_count_; ++k) seed_flag_(seed_(k)) = 0;
  }
  factor_reusable_ = false;
  reused_ = kept;
  // Else J = L^{-T} (Q = I), empty working set. R is not cleared: only its q x q upper triangle
  // is read, and add_constraint writes each column's part of it before any read; its strict
  // lower triangle is zero from construction on (nothing writes a nonzero there).
  if (kept == 0 && j0_valid_) J_ = J0_;
  u_.setZero();
  in_working_set_.setZero();
  active_count_ = kept;
  eq_in_w_ = 0;
  for (Eigen::Index k = 0; k < kept; ++k) in_working_set_(active_(k)) = 1;
  result_.lambda.setZero();
  // The iteration works on equilibrated rows (As, bs); u is in their units and lambda_i =
  // scale_i u_j. For ordinary rows scale = 1 exactly. Prepared once while A stays the same.
  if (rows > 0) rows_.prepare(A, b, a_held);
  rows_.set_vectorised(general != nullptr);  // (dense rows only; the MPC's path as before)
  const Eigen::VectorXd& scale = rows_.scale();

  auto finish_with = [&](QpStatus status, int iterations) noexcept {
    result_.lambda.setZero();
    if (general == nullptr) {
      for (Eigen::Index j = 0; j < active_count_; ++j) {
        result_.lambda(active_(j)) = std::max(0.0, u_(j)) * scale(active_(j));
      }
      const QpStatus st = finish(status, iterations, H, f, A, b, &rows_);
      factor_reusable_ = st == QpStatus::kSolved;
      return st;
    }
    result_.lambda_eq.setZero();
    result_.lambda_bounds.setZero();
    for (Eigen::Index j = 0; j < active_count_; ++j) {
      const Eigen::Index p = active_(j);
      if (p < m_) {
        result_.lambda(p) = std::max(0.0, u_(j)) * scale(p);
      } else if (p < rows) {
        result_.lambda_eq(p - m_) = u_(j) * scale(p);  // an equality's multiplier has any sign
      } else if (p < rows + n_) {
        result_.lambda_bounds(p - rows) -= std::max(0.0, u_(j));
      } else {
        result_.lambda_bounds(p - rows - n_) += std::max(0.0, u_(j));
      }
    }
    const QpStatus st = finish_general(status, iterations, *general, &rows_);
    general_ = nullptr;
    return st;
  };

  // Zero rows (exact, or degenerate: zero up to round-off) hold or prove the QP infeasible.
  if (rows > 0 && !rows_.zero_rows_feasible(b)) {
    solve_on_working_set(f);
    return finish_with(QpStatus::kInfeasible, 0);
  }
  if (general != nullptr && bounds_) {
    for (Eigen::Index j = 0; j < n_; ++j) {  // lb_j > ub_j beyond the threshold of a row x_j <= ub_j at x_j = lb_j
      const double lo = general->lb(j), hi = general->ub(j);
      if (lo - hi > feasibility_threshold(1.0, std::max(std::abs(lo), std::abs(hi)), std::abs(lo), settings_.primal_tolerance)) {
        solve_on_working_set(f);
        return finish_with(QpStatus::kInfeasible, 0);
      }
    }
  }

  int iterations = 0;
  if (!proximal) {
    const QpStatus status = iterate(f, start, max_iterations, false, iterations);
    return finish_with(status, iterations);
  }

  // Proximal steps x_{k+1} = argmin 1/2 x^T H x + f^T x + rho/2 |x - x_k|^2: the QP with H + rho I
  // (factorised above) and f - rho x_k, each from the last one's working set and factorisation.
  xk_.setZero();
  fk_ = f;
  QpStatus status = QpStatus::kMaxIterations;
  for (int k = 0; k < kMaxProximalSteps; ++k) {
    proximal_steps_ = k + 1;
    status = iterate(fk_, start, max_iterations, k > 0, iterations);
    if (status != QpStatus::kSolved) break;
    const Eigen::VectorXd& x = result_.x;
    if (!x.allFinite()) break;
    const double step = (x - xk_).lpNorm<Eigen::Infinity>();
    if (step <= 1e-11 * (1.0 + x.lpNorm<Eigen::Infinity>())) break;
    status = QpStatus::kMaxIterations;
    xk_ = x;
    fk_ = f - rho * xk_;
  }
  return finish_with(status, iterations);
}

// flatten: the loop's small Eigen helpers (block views, norms) inlined into it, as they were when
// the loop was part of solve_with (calls to them out of line would cost the MPC's QPs time).
[[gnu::flatten]] QpStatus ActiveSetSolver::iterate(const Eigen::Ref<const Eigen::VectorXd>& fe, double start,
                                                   int max_iterations, bool keep_all, int& iterations) noexcept {
  const Eigen::Index rows = rows_count_;
  const bool equilibrated = rows > 0 && rows_.equilibrated();
  const Eigen::VectorXd& bs = rows_.bs();
  const Eigen::VectorXd& norms = rows_.norms();
  const QpData* general = general_;

  // J0 not formed yet (a cold general problem without equalities, see solve_with): x0 = -H^{-1} f
  // by the factor's two triangular solves, and J0 only once a constraint is violated.
  bool unformed = !j0_valid_;
  if (unformed) {
    result_.x = fe;
    cholesky_.solveInPlace(result_.x);
    result_.x = -result_.x;
  } else if (!keep_all) {
    // Equalities first (Goldfarb and Idnani, section 3): they never leave the working set. A row
    // that depends on the earlier ones is left out (in_working_set_ = 2) and checked below.
    for (Eigen::Index i = m_; i < rows; ++i) {
      if (norms(i) == 0.0 || active_count_ >= n_) {
        if (norms(i) != 0.0) in_working_set_(i) = 2;
        continue;
      }
      compute_d(i);
      if (dependent_on_working_set()) {
        in_working_set_(i) = 2;
        continue;
      }
      add_constraint(i, 0.0);
    }
    if (meq_ > 0) eq_in_w_ = active_count_;  // (a solve with equalities keeps no earlier rows)
    // Warm start: seed the working set, then make the multipliers non-negative.
    for (Eigen::Index k = 0; k < seed_count_ && active_count_ < n_; ++k) {
      const Eigen::Index i = seed_(k);
      if (norms(i) == 0.0 || in_working_set_(i) != 0) continue;
      compute_d(i);
      if (dependent_on_working_set()) continue;
      add_constraint(i, 0.0);
    }
  }
  if (!unformed) solve_on_working_set(fe);
  if (!keep_all && meq_ > 0) {
    // A left-out equality row must hold at x: it is a combination of the rows in W, on which x
    // stays from now on, so a miss now is a contradiction among the equalities.
    const Eigen::VectorXd& x = result_.x;
    const double x_inf = x.lpNorm<Eigen::Infinity>();
    for (Eigen::Index i = m_; i < rows; ++i) {
      if (in_working_set_(i) != 2) continue;
      const double r = std::abs(rows_.row_dot(i, x) - bs(i));
      if (!(r <= feasibility_threshold(norms(i), bs(i), x_inf, std::max(1e-9, 10.0 * settings_.primal_tolerance)))) {
        return QpStatus::kInfeasible;
      }
    }
  }
  const Eigen::Index qe = eq_in_w_;
  while (active_count_ > qe) {
    Eigen::Index k = 0;
    if (u_.segment(qe, active_count_ - qe).minCoeff(&k) >= 0.0) break;
    drop_constraint(qe + k);
    ++iterations;
    solve_on_working_set(fe);
  }

  Eigen::VectorXd& x = result_.x;
  for (;;) {
    // Step 1: the most violated constraint, by violation per unit row norm.
    const double x_inf = x.lpNorm<Eigen::Infinity>();
    Eigen::Index p = -1;
    double worst = 0.0;
    // A two-sided constraint (a row and its negative) is one product a x for both sides. Ties
    // go to the lower row index, as a scan of the rows in order would have it.
    // Raw pointers: with assertions on, Eigen's index checks cost more than this scan's arithmetic.
    const double* bsp = bs.data();
    const double* normp = norms.data();
    const int* in_w = in_working_set_.data();
    const auto consider = [&](Eigen::Index i, double a_x) noexcept {
      const double violation = a_x - bsp[i];
      if (!(violation > 0.0)) return;  // the threshold is >= 0: most rows end here
      if (in_w[i] != 0 || normp[i] == 0.0) return;
      if (violation > feasibility_threshold(normp[i], bsp[i], x_inf, settings_.primal_tolerance)) {
        const double score = violation / normp[i];
        if (score > worst || (score == worst && i < p)) {
          worst = score;
          p = i;
        }
      }
    };
    if (rows > 0) rows_.distinct_rows_times(x, Ax_);  // the nonzeros only, when As is sparse
    const double* ax = Ax_.data();
    for (Eigen::Index c = 0; c < rows_.distinct_count(); ++c) {
      const Eigen::Index i = rows_.distinct_row(c);
      const double a_x = ax[i];
      consider(i, a_x);
      const int k = rows_.partner(c);
      if (k >= 0) consider(k, -a_x);  // exactly the partner row's product (rounding is symmetric)
    }
    if (bounds_) {
      // Simple bounds: the violation is read off x_j (row norm 1). Lower bound j is constraint
      // rows + j, the upper one rows + n + j; a bound in W is not a candidate.
      const double* lb = general->lb.data();
      const double* ub = general->ub.data();
      const double* xv = x.data();
      for (Eigen::Index j = 0; j < n_; ++j) {
        const double below = lb[j] - xv[j], above = xv[j] - ub[j];  // -inf for a missing bound
        if (below > 0.0 && in_w[rows + j] == 0 &&
            below > feasibility_threshold(1.0, lb[j], x_inf, settings_.primal_tolerance) && below > worst) {
          worst = below;
          p = rows + j;
        } else if (above > 0.0 && in_w[rows + n_ + j] == 0 &&
                   above > feasibility_threshold(1.0, ub[j], x_inf, settings_.primal_tolerance) && above > worst) {
          worst = above;
          p = rows + n_ + j;
        }
      }
    }
    if (p < 0) {
      // x accumulated by steps loses the digits of tiny b_i of an equilibrated row (x = x0 + t z
      // cancels); recompute it from the working set, x = J R^{-T}(-b_W) - J2 J2^T f, which uses
      // b_W directly. Only then: ordinary QPs keep their bit-identical answers.
      if (equilibrated) solve_on_working_set(fe);
      return QpStatus::kSolved;
    }

    if (unformed) {  // the first violated constraint: J = J0 now, and x from it as usual
      refresh_inverse();
      J_ = J0_;
      unformed = false;
      solve_on_working_set(fe);
    }
    // Step 2: move towards satisfying p until it is added to the working set.
    double u_p = 0.0;
    for (;;) {
      if (iterations >= max_iterations) return QpStatus::kMaxIterations;
      if (out_of_time(start, settings_.max_time_s)) return QpStatus::kTimeLimit;
      ++iterations;
      const Eigen::Index q = active_count_;
      compute_d(p);
      z_.noalias() = J_.rightCols(n_ - q) * d_.tail(n_ - q);
      auto r = r_.head(q);
      r = d_.head(q);
      R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r);

      // Partial step: the first working-set multiplier to reach zero along -r (the equalities'
      // multipliers, at the front, have any sign: they are never dropped).
      const double r_floor = 1e-14 * std::max(1.0, q > 0 ? r.lpNorm<Eigen::Infinity>() : 0.0);
      double t_partial = kInfinity;
      Eigen::Index k_drop = -1;
      for (Eigen::Index j = qe; j < q; ++j) {
        if (r(j) > r_floor) {
          const double ratio = u_(j) / r(j);
          if (ratio < t_partial) {
            t_partial = ratio;
            k_drop = j;
          }
        }
      }
      t_partial = std::max(t_partial, 0.0);

      if (dependent_on_working_set()) {
        // z = 0: no primal step reduces the violation of p.
        if (k_drop < 0) return QpStatus::kInfeasible;
        u_.head(q) -= t_partial * r;  // pure dual step
        u_p += t_partial;
        drop_constraint(k_drop);
        continue;
      }

      const double zn = d_.tail(n_ - q).squaredNorm();  // z^T n_p = ||d2||^2 > 0
      const double slack = general == nullptr ? bs(p) - rows_.row_dot(p, x) : constraint_b(p) - constraint_dot(p, x);  // s_p(x) < 0
      const double t_full = std::max(0.0, -slack / zn);
      const double t = std::min(t_partial, t_full);
      x.noalias() += t * z_;
      u_.head(q) -= t * r;
      u_p += t;
      if (t_full <= t_partial) {
        add_constraint(p, u_p);
        break;
      }
      drop_constraint(k_drop);
    }
  }
}

}  // namespace uuvmpc::qp
