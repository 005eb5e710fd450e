#include "uuvmpc/control/riccati.hpp"

#include <array>
#include <cmath>
#include <cstdlib>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

namespace uuvmpc {
namespace {

template <int N>
double spectral_radius(const Matrix<N, N>& A) {
  const Eigen::EigenSolver<Matrix<N, N>> es(A);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

TEST(Riccati, ScalarClosedForm) {
  for (const double a : {0.5, 1.0, 1.2, -2.0}) {
    const double b = 0.7, q = 2.0, r = 0.3;
    // b^2 p^2 + (r (1 - a^2) - q b^2) p - q r = 0, positive root.
    const double c1 = r * (1.0 - a * a) - q * b * b;
    const double p_exact = (-c1 + std::sqrt(c1 * c1 + 4.0 * b * b * q * r)) / (2.0 * b * b);
    Matrix<1, 1> A, B, Q, R, P;
    A << a;
    B << b;
    Q << q;
    R << r;
    const RiccatiResult res = solve_dare<1, 1>(A, B, Q, R, P);
    ASSERT_TRUE(res.converged) << "a=" << a;
    EXPECT_NEAR(P(0, 0), p_exact, 1e-10 * p_exact) << "a=" << a;
    const double k = dare_gain<1, 1>(A, B, R, P)(0, 0);
    EXPECT_NEAR(k, b * p_exact * a / (r + b * b * p_exact), 1e-10);
    EXPECT_LT(std::abs(a - b * k), 1.0);
  }
}

TEST(Riccati, DoubleIntegratorResidualAndStability) {
  const double T = 0.1;
  Matrix<2, 2> A;
  A << 1, T, 0, 1;
  Matrix<2, 1> B;
  B << 0.5 * T * T, T;
  const Matrix<2, 2> Q = Matrix<2, 2>::Identity();
  Matrix<1, 1> R;
  R << 1.0;
  Matrix<2, 2> P;
  const RiccatiResult res = solve_dare<2, 1>(A, B, Q, R, P);
  ASSERT_TRUE(res.converged);
  EXPECT_LT(res.residual, 1e-9);
  EXPECT_LT((dare_residual<2, 1>(A, B, Q, R, P)), 1e-9);
  EXPECT_LT(res.iterations, 30);
  // P symmetric positive definite
  EXPECT_LT((P - P.transpose()).norm(), 1e-12 * P.norm());
  const double min_eig = Eigen::SelfAdjointEigenSolver<Matrix<2, 2>>(P).eigenvalues().minCoeff();
  EXPECT_GT(min_eig, 0.0);
  const Matrix<1, 2> K = dare_gain<2, 1>(A, B, R, P);
  EXPECT_LT(spectral_radius<2>(A - B * K), 1.0);
  // agrees with iterating the Riccati difference equation to convergence
  Matrix<2, 2> Pi = Q, Pn;
  Matrix<1, 2> Ki;
  for (int i = 0; i < 20000; ++i) {
    riccati_step<2, 1>(A, B, Q, R, Pi, Pn, Ki);
    Pi = Pn;
  }
  EXPECT_LT((Pi - P).norm(), 1e-8 * P.norm());
  EXPECT_LT((Ki - K).norm(), 1e-8 * K.norm());
}

TEST(Riccati, DualObserverDesign) {
  const double T = 0.2;
  Matrix<2, 2> A;
  A << 1, T, 0, 1;
  Matrix<1, 2> C;
  C << 1, 0;
  Matrix<2, 2> W = Matrix<2, 2>::Zero();
  W(0, 0) = 1e-8;
  W(1, 1) = 1e-4;
  Matrix<1, 1> V;
  V << 1e-4;
  Matrix<2, 2> P;
  const Matrix<2, 2> At = A.transpose();
  const Matrix<2, 1> Ct = C.transpose();
  const RiccatiResult res = solve_dare<2, 1>(At, Ct, W, V, P);
  ASSERT_TRUE(res.converged);
  EXPECT_LT(res.residual, 1e-9);
  const Matrix<2, 1> L = dare_gain<2, 1>(At, Ct, V, P).transpose();
  // L = A P C^T (C P C^T + V)^-1
  const Matrix<2, 1> L2 = A * P * Ct / (C * P * Ct + V)(0, 0);
  EXPECT_LT((L - L2).norm(), 1e-10 * L.norm());
  EXPECT_LT(spectral_radius<2>(A - L * C), 1.0);
}

TEST(Riccati, MarginalAndUnstableLargeSystemNoAllocation) {
  // 12 states, 4 inputs: integrator chains (like the augmented LQR model).
  Matrix<12, 12> A = Matrix<12, 12>::Identity();
  Matrix<12, 4> B = Matrix<12, 4>::Zero();
  for (int i = 0; i < 4; ++i) {
    A(i, i) = 1.01;
    A(4 + i, i) = 0.1;
    A(8 + i, 4 + i) = 0.1;
    B(i, i) = 0.1;
  }
  const Matrix<12, 12> Q = Matrix<12, 12>::Identity();
  const Matrix<4, 4> R = Matrix<4, 4>::Identity() * 0.5;
  Matrix<12, 12> P;
  RiccatiResult res;
  Matrix<4, 12> K;
  Eigen::internal::set_is_malloc_allowed(false);
  res = solve_dare<12, 4>(A, B, Q, R, P);
  K = dare_gain<12, 4>(A, B, R, P);
  Eigen::internal::set_is_malloc_allowed(true);
  ASSERT_TRUE(res.converged);
  EXPECT_LT(res.residual, 1e-9);
  EXPECT_LT(spectral_radius<12>(A - B * K), 1.0);
}

TEST(Riccati, InvalidInputsReportNotConverged) {
  Matrix<1, 1> A, B, Q, R, P;
  A << 1.0;
  B << 1.0;
  Q << 1.0;
  R << -1.0;  // not positive definite
  EXPECT_FALSE((solve_dare<1, 1>(A, B, Q, R, P).converged));
  R << 1.0;
  A << std::nan("");
  EXPECT_FALSE((solve_dare<1, 1>(A, B, Q, R, P).converged));
}

// The observers' B = C^T selects states: riccati_step_selected must give riccati_step's P and K
// (to round-off) for every pattern of measured channels, zero columns included, and allocate
// nothing. A random stable A and a random positive definite P, Q, R at the observer's 12 x 8.
TEST(Riccati, SelectedInputStepMatchesTheGeneralStep) {
  std::srand(7);
  for (int channels = 0; channels < 16; ++channels) {
    Matrix<12, 12> A = 0.1 * Matrix<12, 12>::Random();
    A.diagonal().array() += 0.9;
    if (channels % 2 == 1) {  // the vehicle models' zeros (in A = Ad^T): skipped, same answer
      A.block<4, 4>(4, 0).setZero();
      A.block<8, 4>(0, 8).setZero();
    }
    const Matrix<12, 12> X = Matrix<12, 12>::Random();
    const Matrix<12, 12> P = X * X.transpose() + Matrix<12, 12>::Identity();
    const Matrix<12, 12> Y = Matrix<12, 12>::Random();
    const Matrix<12, 12> Q = 1e-2 * (Y * Y.transpose());
    Matrix<8, 8> R = Matrix<8, 8>::Zero();
    R.diagonal() = (Matrix<8, 1>::Random().array().abs() + 0.1).matrix();
    std::array<int, 8> picked{4, 5, 6, 7, -1, -1, -1, -1};
    Matrix<12, 8> B = Matrix<12, 8>::Zero();
    for (int i = 0; i < 4; ++i) B(4 + i, i) = 1.0;
    for (int i = 0; i < 4; ++i) {
      if ((channels >> i) & 1) {
        picked[static_cast<std::size_t>(4 + i)] = i;
        B(i, 4 + i) = 1.0;
      }
    }
    Matrix<12, 12> P_general, P_selected;
    Matrix<8, 12> K_general, K_selected;
    riccati_step<12, 8>(A, B, Q, R, P, P_general, K_general);
    Eigen::internal::set_is_malloc_allowed(false);
    riccati_step_selected<12, 8>(A, picked, Q, R, P, P_selected, K_selected);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_LT((P_selected - P_general).norm(), 1e-13 * P_general.norm()) << "channels " << channels;
    EXPECT_LT((K_selected - K_general).norm(), 1e-13 * K_general.norm()) << "channels " << channels;
    EXPECT_EQ(P_selected, P_selected.transpose());
    for (int i = 0; i < 4; ++i) {
      if (((channels >> i) & 1) == 0) {  // an unmeasured velocity has no gain
        EXPECT_TRUE(K_selected.row(4 + i).isZero(0.0)) << "channels " << channels << " row " << 4 + i;
      }
    }
  }
}

}  // namespace
}  // namespace uuvmpc
