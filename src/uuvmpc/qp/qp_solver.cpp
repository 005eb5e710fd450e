#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif

#include "uuvmpc/qp/qp_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace uuvmpc::qp {

double steady_clock_seconds() noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

QpSolver::QpSolver(Eigen::Index num_variables, Eigen::Index num_constraints)
    : n_(num_variables),
      m_(num_constraints),
      Hx_(Eigen::VectorXd::Zero(num_variables)),
      residual_(Eigen::VectorXd::Zero(num_constraints)),
      gradient_(Eigen::VectorXd::Zero(num_variables)) {
  result_.x = Eigen::VectorXd::Zero(n_);
  result_.lambda = Eigen::VectorXd::Zero(m_);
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
  return QpStatus::kInvalid;
}

QpStatus QpSolver::finish(QpStatus status, int iterations,
                          const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& f,
                          const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::VectorXd>& b, const PreparedRows* rows) noexcept {
  const Eigen::VectorXd& x = result_.x;
  const Eigen::VectorXd& lambda = result_.lambda;
  const bool rows_are_a = rows != nullptr && m_ > 0 && !rows->equilibrated();
  Hx_.noalias() = H * x;
  result_.objective = 0.5 * x.dot(Hx_) + f.dot(x);

  gradient_ = Hx_ + f;
  if (rows_are_a) {
    rows->add_transpose_times(lambda, gradient_);
  } else {
    gradient_.noalias() += A.transpose() * lambda;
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
      if (r > 0.0 && feasible &&
          !(r <= feasibility_threshold(stable_row_norm(A, i), b(i), x_inf, verify_tolerance_))) {
        feasible = false;
      }
    }
  }
  const double nan = std::nan("");
  result_.max_violation = residuals_finite ? violation : nan;  // std::max would drop a NaN
  result_.complementarity = finite ? complementarity : nan;
  result_.active_constraints = active;
  if (!std::isfinite(result_.objective) || !std::isfinite(result_.kkt_residual)) finite = false;
  result_.defect = QpDefect::kNone;
  if (status == QpStatus::kSolved && !finite) {
    status = QpStatus::kInvalid;
    result_.defect = QpDefect::kNumericalFailure;
  } else if (status == QpStatus::kSolved && !feasible) {
    status = QpStatus::kMaxIterations;
  }
  result_.status = status;
  result_.iterations = iterations;
  return status;
}

}  // namespace uuvmpc::qp
