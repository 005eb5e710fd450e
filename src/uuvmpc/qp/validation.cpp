#include "uuvmpc/qp/validation.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace uuvmpc::qp {

namespace {
/// One pass over H (raw: with assertions on, Eigen's index checks cost more than the tests):
/// its finiteness, its largest entry |H_ij| and its largest asymmetry |H_ij - H_ji|, visiting each
/// pair (i, j), i > j, once. A NaN or infinity fails `<= max`. Local maxima and flags (a result
/// written through a reference is stored on every entry); separate maxima for the two triangles
/// shorten the chains of dependent max operations.
bool hessian_scan(const Eigen::Ref<const Eigen::MatrixXd>& H, Eigen::Index n, double& h_max,
                  double& asymmetry) noexcept {
  const double* hp = H.data();
  const Eigen::Index hs = H.outerStride();
  constexpr double kMax = std::numeric_limits<double>::max();
  double max_lower = 0.0, max_upper = 0.0, asym = 0.0;
  bool finite_lower = true, finite_upper = true;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* col = hp + j * hs;  // H(., j): below the diagonal, the lower triangle
    const double d = std::abs(col[j]);
    finite_lower &= d <= kMax;
    max_lower = d > max_lower ? d : max_lower;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double lo = col[i];         // H(i, j)
      const double up = hp[i * hs + j];  // H(j, i)
      const double a = std::abs(lo), b = std::abs(up), g = std::abs(lo - up);
      finite_lower &= a <= kMax;
      finite_upper &= b <= kMax;
      max_lower = a > max_lower ? a : max_lower;
      max_upper = b > max_upper ? b : max_upper;
      asym = g > asym ? g : asym;
    }
  }
  h_max = max_lower > max_upper ? max_lower : max_upper;
  asymmetry = asym;
  return finite_lower && finite_upper;
}

/// The checks of a finite H (largest entry h_max, largest asymmetry from hessian_scan):
/// symmetric to 1e-10 h_max, and a Cholesky factor without a tiny pivot.
QpDefect hessian_symmetric_definite(const Eigen::Ref<const Eigen::MatrixXd>& H, double h_max, double asymmetry,
                                    CholeskyFactor& cholesky) noexcept {
  if (asymmetry > 1e-10 * h_max) return QpDefect::kNotSymmetric;
  // The factor reads the lower triangle only.
  if (!cholesky.compute(H)) return QpDefect::kNotPositiveDefinite;
  // A tiny pivot means H is singular to working precision: the solvers' H^{-1} would be noise.
  const double min_pivot = cholesky.matrixLLT().diagonal().minCoeff();
  const double max_diag = H.diagonal().maxCoeff();
  if (!(min_pivot > 0.0) || min_pivot * min_pivot < 1e-14 * max_diag) {
    return QpDefect::kNotPositiveDefinite;
  }
  return QpDefect::kNone;
}

/// validate_problem; `check_a` false skips A's finiteness (A passed before, bit for bit).
QpDefect validate_checked(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& f,
                          const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                          Eigen::Index n, Eigen::Index m, bool check_a, CholeskyFactor& cholesky) noexcept {
  if (H.rows() != n || H.cols() != n || f.size() != n || A.rows() != m || A.cols() != n ||
      b.size() != m) {
    return QpDefect::kSizeMismatch;
  }
  double h_max = 0.0, asymmetry = 0.0;
  const bool h_finite = hessian_scan(H, n, h_max, asymmetry);
  if (!h_finite || !f.allFinite() || (check_a && !A.allFinite()) || !b.allFinite()) {
    return QpDefect::kNonFinite;
  }
  return hessian_symmetric_definite(H, h_max, asymmetry, cholesky);
}

/// Copies a validated H into the solver's cache.
void cache_hessian(const Eigen::Ref<const Eigen::MatrixXd>& H, Eigen::MatrixXd& h_cache) noexcept {
  if (H.outerStride() == H.rows()) {  // contiguous: one copy (Eigen copies a Ref column by column)
    std::memcpy(h_cache.data(), H.data(), sizeof(double) * static_cast<std::size_t>(H.size()));
  } else {
    h_cache = H;
  }
}
}  // namespace

QpDefect validate_problem(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& f,
                          const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Index n, Eigen::Index m,
                          CholeskyFactor& cholesky) noexcept {
  return validate_checked(H, f, A, b, n, m, true, cholesky);
}

bool same_entries(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& cache) noexcept {
  if (X.rows() != cache.rows() || X.cols() != cache.cols()) return false;
  const Eigen::Index rows = X.rows();
  // Contiguous X and cache: one memcmp (vectorised by the C library; an entry-wise loop with an
  // early exit is not). Equal bits are equal values because the cache is finite; unequal bits can
  // still be equal values (+0 and -0), so the entry-wise loop decides those.
  if (X.outerStride() == rows && cache.outerStride() == rows &&
      std::memcmp(X.data(), cache.data(), sizeof(double) * static_cast<std::size_t>(X.size())) == 0) {
    return true;
  }
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    const double* x = X.col(j).data();
    const double* c = cache.col(j).data();
    for (Eigen::Index i = 0; i < rows; ++i) {
      if (!(x[i] == c[i])) return false;
    }
  }
  return true;
}

QpDefect validate_problem_cached(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                 const Eigen::Ref<const Eigen::VectorXd>& f,
                                 const Eigen::Ref<const Eigen::MatrixXd>& A,
                                 const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Index n, Eigen::Index m,
                                 bool a_validated,
                                 CholeskyFactor& cholesky, Eigen::MatrixXd& h_cache, bool& h_valid,
                                 bool& refactorised) noexcept {
  refactorised = false;
  const bool sizes = H.rows() == n && H.cols() == n && f.size() == n && A.rows() == m && A.cols() == n && b.size() == m;
  if (sizes && h_valid && same_entries(H, h_cache)) {
    if (!f.allFinite() || !(a_validated || A.allFinite()) || !b.allFinite()) return QpDefect::kNonFinite;
    return QpDefect::kNone;
  }
  h_valid = false;
  const QpDefect defect = validate_checked(H, f, A, b, n, m, !a_validated, cholesky);
  if (defect != QpDefect::kNone) return defect;
  cache_hessian(H, h_cache);
  h_valid = true;
  refactorised = true;
  return QpDefect::kNone;
}

QpDefect validate_hessian_cached(const Eigen::Ref<const Eigen::MatrixXd>& H, Eigen::Index n,
                                 CholeskyFactor& cholesky, Eigen::MatrixXd& h_cache, bool& h_valid,
                                 bool& refactorised) noexcept {
  refactorised = false;
  if (H.rows() != n || H.cols() != n) return QpDefect::kSizeMismatch;
  if (h_valid && same_entries(H, h_cache)) return QpDefect::kNone;
  h_valid = false;
  double h_max = 0.0, asymmetry = 0.0;
  if (!hessian_scan(H, n, h_max, asymmetry)) return QpDefect::kNonFinite;
  const QpDefect defect = hessian_symmetric_definite(H, h_max, asymmetry, cholesky);
  if (defect != QpDefect::kNone) return defect;
  cache_hessian(H, h_cache);
  h_valid = true;
  refactorised = true;
  return QpDefect::kNone;
}

}  // namespace uuvmpc::qp
