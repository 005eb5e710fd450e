// Eqs. 1-3 (rotation R, Euler-rate matrix T, 4-DOF block R1) and ZOH discretisation.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/zoh.hpp"
#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {
namespace {

TEST(Kinematics, RotationIsOrthonormalWithUnitDeterminant) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  for (int k = 0; k < 200; ++k) {
    const Mat3 R = rotation_body_to_earth(U(rng), 0.5 * U(rng), U(rng));
    EXPECT_LE((R.transpose() * R - Mat3::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  }
}

TEST(Kinematics, FourDofBlockIsTheRotationWithZeroRollAndPitch) {
  for (double psi : {-2.0, 0.0, 0.3, 1.5, 3.1}) {
    const Mat3 R = rotation_body_to_earth(0.0, 0.0, psi);
    const Mat4 R1 = rotation_4dof(psi);
    EXPECT_LE((R1.topLeftCorner<3, 3>() - R).norm(), 1e-15);
    EXPECT_EQ(R1(3, 3), 1.0);
  }
  // T(0, 0) maps the yaw rate straight to psi'.
  EXPECT_LE((euler_rate_matrix(0.0, 0.0) - Mat3::Identity()).norm(), 1e-15);
}

TEST(Kinematics, EulerRateMatrixMatchesTheDerivativeOfTheRotation) {
  // R' = R S(omega): check T against a finite difference of the Euler angles.
  const double phi = 0.2, theta = -0.3, psi = 1.1;
  const Vec3 omega(0.05, -0.02, 0.04);
  const Vec3 angles_dot = euler_rate_matrix(phi, theta) * omega;
  const double h = 1e-6;
  const Mat3 R0 = rotation_body_to_earth(phi, theta, psi);
  const Mat3 R1 = rotation_body_to_earth(phi + h * angles_dot[0], theta + h * angles_dot[1], psi + h * angles_dot[2]);
  const Mat3 S = R0.transpose() * (R1 - R0) / h;
  EXPECT_NEAR(S(2, 1), omega[0], 1e-6);
  EXPECT_NEAR(S(0, 2), omega[1], 1e-6);
  EXPECT_NEAR(S(1, 0), omega[2], 1e-6);
}

TEST(Kinematics, FullTurnAtConstantYawRateReturnsRotationToIdentity) {
  // Integrate the Euler angles with eq. 2 (RK4) under a body rate (0, 0, r) for 2 pi / r.
  const double r = 0.1;
  const int n = 2000;
  const double T = 2.0 * std::numbers::pi / r, h = T / n;
  Vec3 a = Vec3::Zero();
  const Vec3 omega(0.0, 0.0, r);
  auto f = [&](const Vec3& e) { return Vec3(euler_rate_matrix(e[0], e[1]) * omega); };
  for (int k = 0; k < n; ++k) {
    const Vec3 k1 = f(a), k2 = f(a + 0.5 * h * k1), k3 = f(a + 0.5 * h * k2), k4 = f(a + h * k3);
    a += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_LE((rotation_body_to_earth(a[0], a[1], a[2]) - Mat3::Identity()).norm(), 1e-10);
  EXPECT_LE((rotation_4dof(a[2]) - Mat4::Identity()).norm(), 1e-10);
}

TEST(Kinematics, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3.0 * std::numbers::pi / 2.0), -std::numbers::pi / 2.0, 1e-15);
  EXPECT_NEAR(wrap_angle(-3.0 * std::numbers::pi / 2.0), std::numbers::pi / 2.0, 1e-15);
  EXPECT_NEAR(wrap_angle(std::numbers::pi), std::numbers::pi, 1e-15);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-15);
  EXPECT_NEAR(wrap_angle(0.2 + 8.0 * std::numbers::pi), 0.2, 1e-13);
}

TEST(Discretise, DoubleIntegratorMatchesClosedForm) {
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  const Eigen::Vector2d B(0, 1);
  for (double T : {0.01, 0.5, 3.0}) {
    Eigen::Matrix2d Ad;
    Eigen::Vector2d Bd;
    discretise_zoh<2, 1>(A, B, T, Ad, Bd);
    Eigen::Matrix2d Ad_exact;
    Ad_exact << 1, T, 0, 1;
    EXPECT_LE((Ad - Ad_exact).norm(), 1e-14 * (1 + T));
    EXPECT_NEAR(Bd[0], T * T / 2.0, 1e-14 * (1 + T * T));
    EXPECT_NEAR(Bd[1], T, 1e-14 * (1 + T));
  }
}

TEST(Discretise, FirstOrderLagMatchesClosedForm) {
  const Eigen::Matrix<double, 1, 1> A(-2.0), B(3.0);
  Eigen::Matrix<double, 1, 1> Ad, Bd;
  discretise_zoh<1, 1>(A, B, 0.25, Ad, Bd);
  EXPECT_NEAR(Ad(0), std::exp(-0.5), 1e-15);
  EXPECT_NEAR(Bd(0), 3.0 / 2.0 * (1.0 - std::exp(-0.5)), 1e-15);
}

}  // namespace
}  // namespace uuvmpc
