#pragma once
// Discrete algebraic Riccati equation (DARE), header-only, fixed sizes, no heap allocation:
//
//   P = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q,        K = (R + B^T P B)^-1 B^T P A
//
// solved by the structured doubling algorithm (SDA; Chu, Fan, Lin & Wang, "Structure-preserving
// algorithms for periodic discrete-time algebraic Riccati equations", Int. J. Control 2004):
//   A_0 = A, G_0 = B R^-1 B^T, H_0 = Q, and with W_k = I + G_k H_k,
//   A_{k+1} = A_k W_k^-1 A_k
//   G_{k+1} = G_k + A_k W_k^-1 G_k A_k^T
//   H_{k+1} = H_k + A_k^T H_k W_k^-1 A_k
// H_k -> P quadratically when (A, B) is stabilisable and (A, Q^1/2) detectable (R > 0, Q >= 0).
// W_k is never singular (its eigenvalues are 1 + eig(G H) >= 1 for G, H >= 0).
//
// The dual (Kalman / observer) use: solve_dare(A^T, C^T, W, V, P) gives the steady-state
// one-step prediction covariance P of x(k+1) = A x + w, y = C x + v (cov w = W, cov v = V), and
// the predictor gain is L = A P C^T (C P C^T + V)^-1 = dare_gain(A^T, C^T, V, P)^T.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

namespace uuvmpc {

template <int R, int C>
using Matrix = Eigen::Matrix<double, R, C>;

struct RiccatiResult {
  bool converged = false;       ///< relative change below tol and P finite
  int iterations = 0;           ///< doubling steps taken
  double residual = std::numeric_limits<double>::infinity();  ///< ||DARE(P) - P||_F / max(||P||_F, 1e-300)
};

/// Relative residual of P in the DARE, ||A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q - P||_F / ||P||_F.
template <int N, int M>
double dare_residual(const Matrix<N, N>& A, const Matrix<N, M>& B, const Matrix<N, N>& Q,
                     const Matrix<M, M>& R, const Matrix<N, N>& P) noexcept {
  const Matrix<M, M> S = R + B.transpose() * P * B;
  const Matrix<M, N> BtPA = B.transpose() * P * A;
  const Eigen::LLT<Matrix<M, M>> ldlt(S);
  const Matrix<M, N> X = ldlt.solve(BtPA);
  const Matrix<N, N> res = A.transpose() * P * A - BtPA.transpose() * X + Q - P;
  const double scale = std::max(P.norm(), 1e-300);
  return res.norm() / scale;
}

/// Solves the DARE for P (stabilising solution). P is written even when not converged (last
/// iterate). No allocation, no exceptions. Requires R symmetric positive definite.
template <int N, int M>
RiccatiResult solve_dare(const Matrix<N, N>& A, const Matrix<N, M>& B, const Matrix<N, N>& Q,
                         const Matrix<M, M>& R, Matrix<N, N>& P, int max_iter = 60,
                         double tol = 1e-13) noexcept {
  RiccatiResult result;
  const Eigen::LLT<Matrix<M, M>> Rllt(R);
  if (Rllt.info() != Eigen::Success || !A.allFinite() || !B.allFinite() || !Q.allFinite()) {
    P = Q;
    return result;
  }
  Matrix<N, N> Ak = A;
  Matrix<N, N> G = B * Rllt.solve(B.transpose());
  G = 0.5 * (G + G.transpose()).eval();
  Matrix<N, N> H = 0.5 * (Q + Q.transpose());
  const Matrix<N, N> I = Matrix<N, N>::Identity();
  bool small_change = false;
  for (int k = 0; k < max_iter; ++k) {
    const Matrix<N, N> W = I + G * H;
    const Eigen::PartialPivLU<Matrix<N, N>> lu(W);
    const Matrix<N, N> WinvA = lu.solve(Ak);           // W^-1 A_k
    const Matrix<N, N> WinvG = lu.solve(G);            // W^-1 G_k
    const Matrix<N, N> Hn = H + Ak.transpose() * H * WinvA;
    const Matrix<N, N> Gn = G + Ak * WinvG * Ak.transpose();
    const Matrix<N, N> An = Ak * WinvA;
    result.iterations = k + 1;
    if (!Hn.allFinite() || !Gn.allFinite() || !An.allFinite()) {
      P = H;
      return result;
    }
    const double change = (Hn - H).norm();
    H = 0.5 * (Hn + Hn.transpose());
    G = 0.5 * (Gn + Gn.transpose());
    Ak = An;
    if (change <= tol * std::max(H.norm(), 1e-300)) {
      small_change = true;
      break;
    }
  }
  P = H;
  result.residual = dare_residual<N, M>(A, B, Q, R, P);
  result.converged = small_change && std::isfinite(result.residual);
  return result;
}

/// K = (R + B^T P B)^-1 B^T P A (the LQR gain, u = -K x). No allocation.
template <int N, int M>
Matrix<M, N> dare_gain(const Matrix<N, N>& A, const Matrix<N, M>& B, const Matrix<M, M>& R,
                       const Matrix<N, N>& P) noexcept {
  const Matrix<M, M> S = R + B.transpose() * P * B;
  const Eigen::LLT<Matrix<M, M>> ldlt(S);
  return ldlt.solve(B.transpose() * P * A);
}

/// One step of the Riccati difference equation, P_next = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q,
/// also giving the gain K = (R + B^T P B)^-1 B^T P A of that step. Used dually (A^T, C^T) for the
/// time-varying Kalman predictor. No allocation.
template <int N, int M>
void riccati_step(const Matrix<N, N>& A, const Matrix<N, M>& B, const Matrix<N, N>& Q,
                  const Matrix<M, M>& R, const Matrix<N, N>& P, Matrix<N, N>& P_next,
                  Matrix<M, N>& K) noexcept {
  // Coefficient-wise products (lazyProduct): at these sizes (N <= 12) Eigen would otherwise send
  // each product to its blocked GEMM kernel, whose packing costs more than the arithmetic.
  // P is symmetric, so B^T P = (P B)^T and B^T P A = (P B)^T A.
  const Matrix<N, M> PB = P.lazyProduct(B);
  const Matrix<N, N> PA = P.lazyProduct(A);
  Matrix<M, M> S = B.transpose().lazyProduct(PB);
  S += R;
  const Matrix<M, N> BtPA = PB.transpose().lazyProduct(A);
  const Eigen::LLT<Matrix<M, M>> ldlt(S);
  K = ldlt.solve(BtPA);
  Matrix<N, N> Pn = A.transpose().lazyProduct(PA);
  Pn.noalias() -= BtPA.transpose().lazyProduct(K);
  Pn += Q;
  P_next = 0.5 * (Pn + Pn.transpose());
}

/// X A, skipping A's exact zeros (for finite X they add exactly 0). Column j of the product is
/// the combination of X's columns that A's column j picks: the observers' A = Ad^T has about
/// 40 % zeros (the vehicle models' block pattern), which this skips without knowing it.
template <int N>
Matrix<N, N> times_skipping_zeros(const Matrix<N, N>& X, const Matrix<N, N>& A) noexcept {
  Matrix<N, N> out;
  for (int j = 0; j < N; ++j) {
    Matrix<N, 1> acc = Matrix<N, 1>::Zero();
    for (int k = 0; k < N; ++k) {
      const double a = A(k, j);
      if (a != 0.0) acc += a * X.col(k);
    }
    out.col(j) = acc;
  }
  return out;
}

/// riccati_step for an input matrix that selects states, B = [e_{s_0} ... e_{s_{M-1}}] (s_j < 0:
/// a zero column), as the observers' dual use has it (B = C^T, C picks the measured states). Then
/// P B is a choice of P's columns, B^T P B of its entries and B^T P A of the rows of P A, so the
/// three products with B are copies, and a zero column of B has a zero row of K. P must be
/// symmetric (as riccati_step leaves it), so that A^T P A = (P A)^T A; A's exact zeros are
/// skipped. At N = 12, M = 8 with 4 channels selected and Jiao-long's A, about half of
/// riccati_step's multiply-adds. Equal to riccati_step up to round-off (summation order).
template <int N, int M>
void riccati_step_selected(const Matrix<N, N>& A, const std::array<int, M>& selected, const Matrix<N, N>& Q,
                           const Matrix<M, M>& R, const Matrix<N, N>& P, Matrix<N, N>& P_next,
                           Matrix<M, N>& K) noexcept {
  const Matrix<N, N> PA = times_skipping_zeros<N>(P, A);
  Matrix<M, M> S = R;
  Matrix<M, N> BtPA = Matrix<M, N>::Zero();
  for (int i = 0; i < M; ++i) {
    const int si = selected[static_cast<std::size_t>(i)];
    if (si < 0) continue;
    BtPA.row(i) = PA.row(si);
    for (int j = 0; j < M; ++j) {
      const int sj = selected[static_cast<std::size_t>(j)];
      if (sj >= 0) S(i, j) += P(si, sj);
    }
  }
  const Eigen::LLT<Matrix<M, M>> llt(S);
  // Column by column: Eigen unrolls the triangular solves of a small fixed-size vector, while a
  // matrix right-hand side goes to its general blocked kernel (a third of this step at 8 x 12).
  for (int j = 0; j < N; ++j) K.col(j) = llt.solve(Matrix<M, 1>(BtPA.col(j)));
  Matrix<N, N> Pn = times_skipping_zeros<N>(Matrix<N, N>(PA.transpose()), A);  // A^T P A
  Matrix<N, N> gain_term = Matrix<N, N>::Zero();  // (B^T P A)^T K, over the selected rows only
  for (int i = 0; i < M; ++i) {
    if (selected[static_cast<std::size_t>(i)] >= 0) gain_term.noalias() += BtPA.row(i).transpose() * K.row(i);
  }
  Pn -= gain_term;
  Pn += Q;
  P_next = 0.5 * (Pn + Pn.transpose());
}

}  // namespace uuvmpc
