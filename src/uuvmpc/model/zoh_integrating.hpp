#pragma once
// Zero-order hold for a model with kinematic (integrating) states, exact and by structure.
//
// The states split as [w; q]: q are integrals of the others (the vehicle's position and heading
// eta, whose rates are J(psi) nu, eq. 1) and enter no derivative:
//   w' = K w + G u,   q' = E w + H u,   u held over the sample Ts.
// Every power X^k (k >= 1) of the augmented matrix X = Ts [K 0 G; E 0 H; 0 0 0] is zero in the
// q columns and the u rows, so it is held as its N x (NW + NU) block Y_k (rows w, q; columns w, u),
// and a product of two of them needs only the w rows of the right factor:
//   Y_{a+b} = Y_a(:, w) Y_b(w, :),
// an N x NW by NW x (NW + NU) product (12 x 8 x 13 = 1248 multiply-adds for the vehicle with
// thruster lag, against 17^3 = 4913 for the full augmented matrix). exp(X) = I + R with R of the
// same shape, so the discrete model is
//   [w; q](k+1) = [w; q](k) + R [w(k); u(k)].
//
// The method is the one Eigen's MatrixExponential uses for the full matrix (Higham, "The scaling
// and squaring method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4),
// 2005): the 1-norm of X picks the Pade degree m in {3, 5, 7, 9, 13} (Higham's theta_m), degree 13
// after scaling by 2^-s; then r_m(X) = (V - U)^-1 (V + U) = I + 2 (V - U)^-1 U with U, V the odd
// and even parts of the numerator, and s squarings. V - U is block triangular here (identity on
// the q and u blocks), so the solve is an NW x NW LU. Results agree with exp of the full matrix
// to round-off (tested in tests/model/zoh_integrating_test.cpp). Fixed sizes: no allocation.
#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

namespace uuvmpc {

namespace zoh_detail {

/// Pade coefficients of degree m, normalised to c_0 = 1:
///   c_j = (2m - j)! m! / ((2m)! j! (m - j)!),  c_j = c_{j-1} (m - j + 1) / (j (2m - j + 1)).
template <int m>
constexpr std::array<double, m + 1> pade_coefficients() {
  std::array<double, m + 1> c{};
  c[0] = 1.0;
  for (int j = 1; j <= m; ++j) c[j] = c[j - 1] * (m - j + 1) / (static_cast<double>(j) * (2 * m - j + 1));
  return c;
}

/// Higham (2005), table 2.3: the largest 1-norm for which degree m (3, 5, 7, 9, 13) is accurate to
/// the unit round-off of double precision.
inline constexpr double kTheta3 = 1.495585217958292e-2;
inline constexpr double kTheta5 = 2.539398330063230e-1;
inline constexpr double kTheta7 = 9.504178996162932e-1;
inline constexpr double kTheta9 = 2.097847961257068e0;
inline constexpr double kTheta13 = 5.371920351148152e0;

}  // namespace zoh_detail

/// R with exp(Ts [K 0 G; E 0 H; 0 0 0]) = I + [R(:, w) 0 R(:, u)] (rows w, q; see the top of this
/// file), from Yc = [K G; E H] (N = NW + NQ rows, NW + NU columns).
template <int NW, int NQ, int NU>
void discretise_zoh_integrating(const Eigen::Matrix<double, NW + NQ, NW + NU>& Yc, double Ts,
                                Eigen::Matrix<double, NW + NQ, NW + NU>& R) noexcept {
  constexpr int N = NW + NQ;
  using Block = Eigen::Matrix<double, N, NW + NU>;
  // Y_a Y_b of two powers, by the w rows of Y_b (the others meet X^a's zero q columns).
  const auto times = [](const Block& a, const Block& b) -> Block {
    return a.template leftCols<NW>().lazyProduct(b.template topRows<NW>());
  };
  Block Y = Ts * Yc;
  // 1-norm of X: its columns are those of Y (and zero ones).
  const double norm = Y.cwiseAbs().colwise().sum().maxCoeff();
  int squarings = 0;
  Block U, V;
  if (!(norm < zoh_detail::kTheta9)) {
    // Scale X by 2^-s into degree 13's range (s as Eigen's: frexp of norm / theta_13), before
    // any power is formed (a large X's square could overflow).
    std::frexp(norm / zoh_detail::kTheta13, &squarings);
    if (squarings < 0 || !std::isfinite(norm)) squarings = 0;  // NaN or inf propagate unsquared
    Y *= std::ldexp(1.0, -squarings);
  }
  const Block Y2 = times(Y, Y);
  if (norm < zoh_detail::kTheta3) {
    constexpr auto c = zoh_detail::pade_coefficients<3>();
    U = times(Y, c[3] * Y2) + c[1] * Y;
    V = c[2] * Y2;
  } else if (norm < zoh_detail::kTheta5) {
    constexpr auto c = zoh_detail::pade_coefficients<5>();
    const Block Y4 = times(Y2, Y2);
    U = times(Y, c[5] * Y4 + c[3] * Y2) + c[1] * Y;
    V = c[4] * Y4 + c[2] * Y2;
  } else if (norm < zoh_detail::kTheta7) {
    constexpr auto c = zoh_detail::pade_coefficients<7>();
    const Block Y4 = times(Y2, Y2), Y6 = times(Y4, Y2);
    U = times(Y, c[7] * Y6 + c[5] * Y4 + c[3] * Y2) + c[1] * Y;
    V = c[6] * Y6 + c[4] * Y4 + c[2] * Y2;
  } else if (norm < zoh_detail::kTheta9) {
    constexpr auto c = zoh_detail::pade_coefficients<9>();
    const Block Y4 = times(Y2, Y2), Y6 = times(Y4, Y2), Y8 = times(Y6, Y2);
    U = times(Y, c[9] * Y8 + c[7] * Y6 + c[5] * Y4 + c[3] * Y2) + c[1] * Y;
    V = c[8] * Y8 + c[6] * Y6 + c[4] * Y4 + c[2] * Y2;
  } else {
    constexpr auto c = zoh_detail::pade_coefficients<13>();
    const Block Y4 = times(Y2, Y2), Y6 = times(Y4, Y2);
    U = times(Y, times(Y6, c[13] * Y6 + c[11] * Y4 + c[9] * Y2) + c[7] * Y6 + c[5] * Y4 + c[3] * Y2) + c[1] * Y;
    V = times(Y6, c[12] * Y6 + c[10] * Y4 + c[8] * Y2) + c[6] * Y6 + c[4] * Y4 + c[2] * Y2;
  }
  // r = I + 2 (V - U)^-1 U. With Qc = V - U (the part of V - U besides I):
  //   w rows: (I + Qc(w, w)) R(w, :) = 2 U(w, :);   q rows: R(q, :) = 2 U(q, :) - Qc(q, w) R(w, :).
  const Block Qc = V - U;
  const Eigen::Matrix<double, NW, NW> Qw = Eigen::Matrix<double, NW, NW>::Identity() + Qc.template topLeftCorner<NW, NW>();
  R.template topRows<NW>() = Eigen::PartialPivLU<Eigen::Matrix<double, NW, NW>>(Qw).solve(2.0 * U.template topRows<NW>());
  R.template bottomRows<NQ>() =
      2.0 * U.template bottomRows<NQ>() - Qc.template bottomLeftCorner<NQ, NW>().lazyProduct(R.template topRows<NW>());
  // Squarings: (I + R)^2 = I + 2 R + R R.
  for (int k = 0; k < squarings; ++k) R = 2.0 * R + times(R, R);
}

}  // namespace uuvmpc
