#include "uuvmpc/qp/qp_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "uuvmpc/qp/prepared_rows.hpp"
#include "uuvmpc/qp/row_equilibration.hpp"

namespace uuvmpc::qp {

double steady_clock_seconds() noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

QpSolver::QpSolver(const QpSize& size)
    : n_(size.n),
      m_(size.m),
      meq_(size.meq),
      bounds_(size.bounds),
      Hx_(Eigen::VectorXd::Zero(size.n)),
      residual_(Eigen::VectorXd::Zero(size.m)),
      eq_residual_(Eigen::VectorXd::Zero(size.meq)),
      gradient_(Eigen::VectorXd::Zero(size.n)) {
  result_.x = Eigen::VectorXd::Zero(n_);
  result_.lambda = Eigen::VectorXd::Zero(m_);
  result_.lambda_eq = Eigen::VectorXd::Zero(meq_);
  result_.lambda_bounds = Eigen::VectorXd::Zero(bounds_ ? n_ : 0);
}

QpDefect QpSolver::check_general(const QpData& p) const noexcept {
  const Eigen::Index nb = bounds_ ? n_ : 0;
  if (p.H.rows() != n_ || p.H.cols() != n_ || p.f.size() != n_ || p.A.rows() != m_ || p.A.cols() != n_ ||
      p.b.size() != m_ || p.Aeq.rows() != meq_ || p.Aeq.cols() != n_ || p.beq.size() != meq_ ||
      p.lb.size() != nb || p.ub.size() != nb) {
    return QpDefect::kSizeMismatch;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < nb; ++j) {
    if (std::isnan(p.lb(j)) || std::isnan(p.ub(j)) || p.lb(j) == kInf || p.ub(j) == -kInf) return QpDefect::kBadBounds;
  }
  return QpDefect::kNone;
}

QpStatus QpSolver::reject(QpDefect defect) noexcept {
  result_.x.setZero();
  result_.lambda.setZero();
  result_.status = QpStatus::kInvalid;
  result_.defect = defect;
  result_.iterations = 0;
  const double nan = std::nan("");
  result_.objective = nan;
  result_.max_violation = nan;
  result_.active_constraints = 0;
  result_.kkt_residual = nan;
  result_.complementarity = nan;
  result_.lambda_eq.setZero();
  result_.lambda_bounds.setZero();
  result_.degenerate_rows = 0;
  return QpStatus::kInvalid;
}

QpStatus QpSolver::finish(QpStatus status, int iterations,
                          const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& f,
                          const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::VectorXd>& b, const PreparedRows* rows) noexcept {
  return finish_with(status, iterations, H, f, A, b, nullptr, rows);
}

QpStatus QpSolver::finish_general(QpStatus status, int iterations, const QpData& data,
                                  const PreparedRows* rows) noexcept {
  return finish_with(status, iterations, data.H, data.f, data.A, data.b, &data, rows);
}

QpStatus QpSolver::finish_with(QpStatus status, int iterations, const Eigen::Ref<const Eigen::MatrixXd>& H,
                               const Eigen::Ref<const Eigen::VectorXd>& f,
                               const Eigen::Ref<const Eigen::MatrixXd>& A,
                               const Eigen::Ref<const Eigen::VectorXd>& b, const QpData* general,
                               const PreparedRows* rows) noexcept {
  const Eigen::VectorXd& x = result_.x;
  const Eigen::VectorXd& lambda = result_.lambda;
  // As is A bit for bit: neither equilibrated nor with a degenerate row zeroed.
  const bool rows_are_a = rows != nullptr && m_ > 0 && rows->A().rows() == m_ && !rows->equilibrated() && !rows->zeroed();
  Hx_.noalias() = H * x;
  result_.objective = 0.5 * x.dot(Hx_) + f.dot(x);

  gradient_ = Hx_ + f;
  if (rows_are_a) {
    rows->add_transpose_times(lambda, gradient_);
  } else {
    gradient_.noalias() += A.transpose() * lambda;
  }
  if (general != nullptr) {
    if (meq_ > 0) gradient_.noalias() += general->Aeq.transpose() * result_.lambda_eq;
    if (bounds_) gradient_ += result_.lambda_bounds;
  }
  result_.kkt_residual = gradient_.lpNorm<Eigen::Infinity>();

  double violation = 0.0;
  double complementarity = 0.0;
  int active = 0;
  bool finite = x.allFinite() && lambda.allFinite();
  bool feasible = true;
  bool residuals_finite = true;
  if (m_ > 0) {
    if (rows_are_a) {
      rows->rows_times(x, residual_);
    } else {
      residual_.noalias() = A * x;
    }
    residual_ -= b;
    const double x_inf = x.lpNorm<Eigen::Infinity>();
    for (Eigen::Index i = 0; i < m_; ++i) {
      const double r = residual_(i);
      const double c = lambda(i) * std::abs(r);
      if (!std::isfinite(r)) residuals_finite = false;
      if (!std::isfinite(r) || !std::isfinite(c)) finite = false;
      violation = std::max(violation, r);
      complementarity = std::max(complementarity, c);
      if (lambda(i) > 0.0) ++active;
      // NaN-aware: !(r <= threshold) is true for a NaN residual.
      // A degenerate row was decided by its own rule (PreparedRows::zero_rows_feasible).
      if (r > 0.0 && feasible && !(rows != nullptr && rows->degenerate(i)) &&
          !(r <= feasibility_threshold(stable_row_norm(A, i), b(i), x_inf, verify_tolerance_))) {
        feasible = false;
      }
    }
  }
  if (general != nullptr) {
    if (!result_.lambda_eq.allFinite() || !result_.lambda_bounds.allFinite()) finite = false;
    const double x_inf = x.lpNorm<Eigen::Infinity>();
    if (meq_ > 0) {
      Eigen::VectorXd& req = eq_residual_;
      req.noalias() = general->Aeq * x;
      req -= general->beq;
      for (Eigen::Index i = 0; i < meq_; ++i) {
        const double r = std::abs(req(i));
        if (!std::isfinite(r)) residuals_finite = finite = false;
        violation = std::max(violation, r);
        if (result_.lambda_eq(i) != 0.0) ++active;
        if (feasible && !(rows != nullptr && rows->degenerate(m_ + i)) &&
            !(r <= feasibility_threshold(stable_row_norm(general->Aeq, i), general->beq(i), x_inf, verify_tolerance_))) {
          feasible = false;
        }
      }
    }
    if (bounds_) {
      for (Eigen::Index j = 0; j < n_; ++j) {
        const double lo = general->lb(j), hi = general->ub(j), z = result_.lambda_bounds(j);
        const double r = std::max(lo - x(j), x(j) - hi);  // -inf for a free variable
        if (std::isnan(r)) residuals_finite = finite = false;
        violation = std::max(violation, r);
        const double c = z > 0.0 ? z * std::abs(x(j) - hi) : z < 0.0 ? -z * std::abs(x(j) - lo) : 0.0;
        if (!std::isfinite(c)) finite = false;
        complementarity = std::max(complementarity, c);
        if (z != 0.0) ++active;
        const double bound = r == lo - x(j) ? lo : hi;
        if (r > 0.0 && feasible && !(r <= feasibility_threshold(1.0, bound, x_inf, verify_tolerance_))) feasible = false;
      }
    }
  }
  const double nan = std::nan("");
  result_.max_violation = residuals_finite ? violation : nan;  // std::max would drop a NaN
  result_.complementarity = finite ? complementarity : nan;
  result_.active_constraints = active;
  if (!std::isfinite(result_.objective) || !std::isfinite(result_.kkt_residual)) finite = false;
  // (A status kInvalid that reaches finish is a numerical failure measured before, e.g. by an
  // inner solver: rejected data never get here.)
  result_.defect = status == QpStatus::kInvalid ? QpDefect::kNumericalFailure : QpDefect::kNone;
  if (status == QpStatus::kSolved && !finite) {
    status = QpStatus::kInvalid;
    result_.defect = QpDefect::kNumericalFailure;
  } else if (status == QpStatus::kSolved && !feasible) {
    status = QpStatus::kMaxIterations;
  }
  result_.status = status;
  result_.iterations = iterations;
  result_.degenerate_rows = rows != nullptr && (m_ > 0 || meq_ > 0) ? rows->degenerate_count() : 0;
  return status;
}

}  // namespace uuvmpc::qp
