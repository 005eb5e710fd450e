#include "uuvmpc/qp/row_equilibration.hpp"

#include <algorithm>
#include <cmath>

namespace uuvmpc::qp {

namespace {
constexpr double kNormLow = 1e-150;
constexpr double kNormHigh = 1e150;
// Rows outside [1e-8, 1e8] are equilibrated: besides overflow and underflow, the solvers' few
// absolute floors (e.g. the active set's 1e-14 max(1, ||r||)) assume rows of moderate size.
constexpr double kOrdinaryLow = 1e-8;
constexpr double kOrdinaryHigh = 1e8;

double scaled_norm(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Index i) noexcept {
  double s = 0.0;
  for (Eigen::Index j = 0; j < A.cols(); ++j) s = std::max(s, std::abs(A(i, j)));
  if (!(s > 0.0) || !std::isfinite(s)) return s;
  double sum = 0.0;
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    const double t = A(i, j) / s;
    sum += t * t;
  }
  return s * std::sqrt(sum);
}
}  // namespace

double stable_row_norm(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Index i) noexcept {
  const double plain = A.row(i).norm();
  if (plain >= kNormLow && plain <= kNormHigh) return plain;
  return scaled_norm(A, i);
}

void equilibrate_rows(const Eigen::Ref<const Eigen::MatrixXd>& A,
                      const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> scale,
                      Eigen::Ref<Eigen::MatrixXd> As, Eigen::Ref<Eigen::VectorXd> bs,
                      Eigen::Ref<Eigen::VectorXd> norms) noexcept {
  norms = A.rowwise().norm();
  As = A;
  bs = b;
  scale.setOnes();
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    if (norms(i) >= kOrdinaryLow && norms(i) <= kOrdinaryHigh) continue;
    const double true_norm = scaled_norm(A, i);
    if (!(true_norm > 0.0) || !std::isfinite(true_norm)) {
      norms(i) = true_norm;  // a zero row stays a zero row
      continue;
    }
    const double s = std::ldexp(1.0, -std::ilogb(true_norm));
    scale(i) = s;
    As.row(i) *= s;
    bs(i) *= s;
    norms(i) = true_norm * s;
  }
}

}  // namespace uuvmpc::qp
