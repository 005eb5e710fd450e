// Honour EIGEN_RUNTIME_NO_MALLOC in the library too, so a test that forbids allocation around
// solve() is checking the solver's own Eigen code and not only its own translation unit.
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif

#include "uuvmpc/qp/qp_types.hpp"

#include <algorithm>
#include <cmath>

namespace uuvmpc::qp {

const char* to_string(QpStatus status) noexcept {
  switch (status) {
    case QpStatus::kSolved: return "solved";
    case QpStatus::kMaxIterations: return "max_iterations";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kInvalid: return "invalid";
  }
  return "invalid";
}

const char* to_string(QpDefect defect) noexcept {
  switch (defect) {
    case QpDefect::kNone: return "none";
    case QpDefect::kSizeMismatch: return "size_mismatch";
    case QpDefect::kNonFinite: return "non_finite";
    case QpDefect::kNotSymmetric: return "not_symmetric";
    case QpDefect::kNotPositiveDefinite: return "not_positive_definite";
  }
  return "none";
}

QpDefect validate_problem(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& f,
                          const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Index n, Eigen::Index m,
                          Eigen::LLT<Eigen::MatrixXd>& cholesky) noexcept {
  if (H.rows() != n || H.cols() != n || f.size() != n || A.rows() != m || A.cols() != n ||
      b.size() != m) {
    return QpDefect::kSizeMismatch;
  }
  if (!H.allFinite() || !f.allFinite() || !A.allFinite() || !b.allFinite()) {
    return QpDefect::kNonFinite;
  }
  const double h_max = H.cwiseAbs().maxCoeff();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      if (std::abs(H(i, j) - H(j, i)) > 1e-10 * h_max) return QpDefect::kNotSymmetric;
    }
  }
  // LLT reads the lower triangle only; compute() reuses the n x n storage it was built with.
  cholesky.compute(H);
  if (cholesky.info() != Eigen::Success) return QpDefect::kNotPositiveDefinite;
  // A tiny pivot means H is singular to working precision: the solvers' H^{-1} would be noise.
  const double min_pivot = cholesky.matrixLLT().diagonal().minCoeff();
  const double max_diag = H.diagonal().maxCoeff();
  if (!(min_pivot > 0.0) || min_pivot * min_pivot < 1e-14 * max_diag) {
    return QpDefect::kNotPositiveDefinite;
  }
  return QpDefect::kNone;
}

}  // namespace uuvmpc::qp
