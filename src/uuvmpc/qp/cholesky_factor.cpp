#include "uuvmpc/qp/cholesky_factor.hpp"

#include <cmath>

namespace uuvmpc::qp {

// The factor's and the inverse's loops are element-wise updates of contiguous columns (no
// reductions): vectorising them (the dynamic cost model, which -O2's very cheap one is not) gives
// the same numbers, computed two or four at a time.
[[gnu::optimize("-fvect-cost-model=dynamic")]] bool CholeskyFactor::compute(const Eigen::Ref<const Eigen::MatrixXd>& H) noexcept {
  const Eigen::Index n = L_.rows();
  const double* h = H.data();
  const Eigen::Index hs = H.outerStride();
  double* l = L_.data();  // column-major, n rows
  for (Eigen::Index j = 0; j < n; ++j) {
    double* c = l + j * n;  // column j of L, from row j: H(j:n, j) - L(j:n, 0:j) L(j, 0:j)^T
    for (Eigen::Index i = j; i < n; ++i) c[i] = h[j * hs + i];
    // c -= column k of L times L(j, k); a zero multiplier adds exactly nothing (e.g. the slack
    // rows of soft output limits) and is skipped.
    const auto subtract = [c, j, n](const double* ck, double ljk) noexcept {
      if (ljk != 0.0) {
        for (Eigen::Index i = j; i < n; ++i) c[i] -= ck[i] * ljk;
      }
    };
    // The earlier columns two at a time, each entry updated by column k and then by k + 1: the
    // one-column loop's arithmetic in its order, with half the passes over c.
    Eigen::Index k = 0;
    for (; k + 1 < j; k += 2) {
      const double* ck = l + k * n;
      const double* ck1 = ck + n;
      const double ljk = ck[j], ljk1 = ck1[j];
      if (ljk != 0.0 && ljk1 != 0.0) {
        for (Eigen::Index i = j; i < n; ++i) c[i] = (c[i] - ck[i] * ljk) - ck1[i] * ljk1;
      } else {
        subtract(ck, ljk);
        subtract(ck1, ljk1);
      }
    }
    if (k < j) subtract(l + k * n, l[k * n + j]);
    if (!(c[j] > 0.0)) return false;
    const double d = std::sqrt(c[j]);
    c[j] = d;
    for (Eigen::Index i = j + 1; i < n; ++i) c[i] /= d;
  }
  return true;
}

[[gnu::optimize("-fvect-cost-model=dynamic")]] void lower_inverse_transpose(const Eigen::MatrixXd& L, Eigen::MatrixXd& Xt) noexcept {
  const Eigen::Index n = L.rows();
  const double* lp = L.data();
  const Eigen::Index ls = L.outerStride();
  // Row i of X = L^{-1} is column i of Xt: X(i, j) = (delta_ij - sum_{k=j..i-1} L(i, k) X(k, j))
  // / L(i, i), the sum taken in increasing k as forward substitution on the columns of X takes
  // it. Column i of Xt is (e_i less the columns k < i of Xt weighted by L(i, k)) divided by
  // L(i, i), nonzero in rows 0..i only.
  for (Eigen::Index i = 0; i < n; ++i) {
    double* x = Xt.col(i).data();
    for (Eigen::Index r = 0; r < n; ++r) x[r] = 0.0;
    x[i] = 1.0;
    for (Eigen::Index k = 0; k < i; ++k) {
      const double lik = lp[k * ls + i];
      if (lik == 0.0) continue;
      const double* xk = Xt.col(k).data();
      for (Eigen::Index r = 0; r <= k; ++r) x[r] -= xk[r] * lik;
    }
    const double lii = lp[i * ls + i];
    for (Eigen::Index r = 0; r <= i; ++r) x[r] /= lii;
  }
}

}  // namespace uuvmpc::qp
