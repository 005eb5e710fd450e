// Properties and identities of the vehicle model (model/dynamics.hpp, eqs. 3-5).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "support/test_names.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/model/dynamics.hpp"

namespace uuvmpc {
namespace {

Vec8 random_state(std::mt19937& rng, double speed) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Vec8 x;
  for (int i = 0; i < 3; ++i) x[i] = speed * U(rng);
  x[kR] = 0.2 * speed * U(rng);
  for (int i = 4; i < 7; ++i) x[i] = 50.0 * U(rng);
  x[kPsi] = 4.0 * U(rng);
  return x;
}

class EachVehicle : public ::testing::TestWithParam<test::ShippedVehicle> {};

TEST_P(EachVehicle, LpvFormReproducesTheNonlinearRightHandSideExactly) {
  for (bool munk : {false, true}) {
    Vehicle v = GetParam().make();
    v.munk_moment = munk;
    const VehicleModel model(v);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    LpvModel lpv;
    for (int k = 0; k < 500; ++k) {
      const Vec8 x = random_state(rng, 2.0);
      const Vec4 tau = v.thrusters.max.cwiseProduct(Vec4(U(rng), U(rng), U(rng), U(rng)));
      model.lpv(x, lpv);
      const Vec8 f = model.derivative(x, tau);
      const Vec8 g = lpv.A * x + lpv.B * tau + lpv.d;
      ASSERT_LE((f - g).norm(), 1e-12 * (1.0 + f.norm())) << "state " << x.transpose();
    }
  }
}

TEST_P(EachVehicle, ForceJacobianMatchesCentralDifferencesOfTheBodyForces) {
  // d(f_RB + f_H)/d nu against central differences, away from the kinks of |.| (a wrong sign or a
  // missing factor 2 shows as an O(1) relative error; the differences' own is about 1e-9).
  for (bool munk : {false, true}) {
    Vehicle v = GetParam().make();
    v.munk_moment = munk;
    const VehicleModel model(v);
    std::mt19937 rng(11);
    for (int k = 0; k < 200; ++k) {
      const Vec4 nu = random_state(rng, 2.0).head<4>();
      if ((nu.cwiseAbs().array() < 0.05).any()) continue;
      const auto forces = [&](const Vec4& n) { return Vec4(model.rigid_body_coriolis(n) + model.hydrodynamic_forces(n)); };
      const Mat4 J = model.force_jacobian(nu);
      Mat4 fd;
      for (int j = 0; j < 4; ++j) {
        const double h = 1e-6;
        Vec4 a = nu, b = nu;
        a[j] += h;
        b[j] -= h;
        fd.col(j) = (forces(a) - forces(b)) / (2.0 * h);
      }
      const double scale = 1.0 + fd.cwiseAbs().maxCoeff();
      ASSERT_LE((J - fd).cwiseAbs().maxCoeff(), 1e-6 * scale) << "munk " << munk << " nu " << nu.transpose();
    }
  }
}

TEST_P(EachVehicle, ForceJacobianAtRestIsTheLinearDamping) {
  const VehicleModel model(GetParam().make());
  const HydroCoefficients& h = model.vehicle().hydro;
  const Mat4 J = model.force_jacobian(Vec4::Zero());
  Mat4 D = Mat4::Zero();
  D(kSurge, kU) = h.Xu;
  D(kSway, kV) = h.Yv;
  D(kHeave, kW) = h.Zw;
  D(kYaw, kR) = h.Nr;
  EXPECT_EQ(J, D);
}

TEST_P(EachVehicle, MassMatrixIsSymmetricPositiveDefinite) {
  const VehicleModel model(GetParam().make());
  const Mat4& M = model.mass_matrix();
  EXPECT_EQ((M - M.transpose()).norm(), 0.0);
  const Eigen::SelfAdjointEigenSolver<Mat4> eig(M);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  EXPECT_NEAR((M * model.mass_matrix_inverse() - Mat4::Identity()).norm(), 0.0, 1e-12);
}

TEST_P(EachVehicle, BIsTheInverseMassMatrixAndDiagonalWithoutCoupling) {
  const VehicleModel model(GetParam().make());
  LpvModel lpv;
  model.lpv(Vec8::Zero(), lpv);
  const Vehicle& v = model.vehicle();
  const Vec4 paper(1.0 / (v.mass - v.hydro.Xudot), 1.0 / (v.mass - v.hydro.Yvdot), 1.0 / (v.mass - v.hydro.Zwdot),
                   1.0 / (v.Iz - v.hydro.Nrdot));
  Mat4 expected = paper.asDiagonal();
  EXPECT_LE((lpv.B.topRows<4>() - expected).norm(), 1e-15);
  EXPECT_EQ(lpv.B.bottomRows<4>().norm(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Vehicles, EachVehicle, ::testing::ValuesIn(test::kShippedVehicles), test::FileMemberParamName());

TEST(Dynamics, LpvIdentityHoldsWithEveryTermCouplingAndNetBuoyancy) {
  const Vehicle v = test::fully_coupled_jiaolong();
  const VehicleModel model(v);
  std::mt19937 rng(11);
  LpvModel lpv;
  for (int k = 0; k < 1000; ++k) {
    const Vec8 x = random_state(rng, 1.5);
    const Vec4 tau(1000, -300, 500, 200);
    model.lpv(x, lpv);
    const Vec8 f = model.derivative(x, tau);
    ASSERT_LE((f - (lpv.A * x + lpv.B * tau + lpv.d)).norm(), 1e-12 * (1.0 + f.norm()));
  }
  // With coupling the control matrix is the full inverse mass matrix, not diagonal.
  model.lpv(Vec8::Zero(), lpv);
  EXPECT_NE(lpv.B(kSway, kYaw), 0.0);
  EXPECT_NEAR(lpv.d[kW], model.mass_matrix_inverse()(2, 2) * 150.0, 1e-15);
}

TEST(Dynamics, CouplingMustBeSymmetricAndMassPositiveDefinite) {
  Vehicle v = test::jiaolong();
  v.hydro.Yrdot = -100.0;
  v.hydro.Nvdot = -200.0;
  EXPECT_THROW(VehicleModel{v}, std::invalid_argument);
  v.hydro.Nvdot = v.hydro.Yrdot = -1e6;  // |coupling| far beyond sqrt(M22 M44)
  EXPECT_THROW(VehicleModel{v}, std::invalid_argument);
}

TEST(Dynamics, KinematicsFollowEquation3) {
  const VehicleModel model(test::jiaolong());
  Vec8 x = Vec8::Zero();
  x.head<4>() << 1.0, 0.5, 0.2, 0.03;
  x[kPsi] = 0.7;
  const Vec8 f = model.derivative(x, Vec4::Zero());
  EXPECT_NEAR(f[kXi], std::cos(0.7) * 1.0 - std::sin(0.7) * 0.5, 1e-15);
  EXPECT_NEAR(f[kEta], std::sin(0.7) * 1.0 + std::cos(0.7) * 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(f[kZeta], 0.2);
  EXPECT_DOUBLE_EQ(f[kPsi], 0.03);
}

TEST(Dynamics, DragOpposesMotionInBothDirections) {
  const VehicleModel model(test::jiaolong());
  for (int dof = 0; dof < 4; ++dof) {
    for (double s : {-0.5, 0.5}) {
      Vec8 x = Vec8::Zero();
      x[dof] = s;
      const Vec8 f = model.derivative(x, Vec4::Zero());
      EXPECT_LT(f[dof] * s, 0.0) << "dof " << dof << " speed " << s;
    }
  }
}

TEST(Dynamics, CurrentActsThroughTheRelativeVelocity) {
  const VehicleModel model(test::jiaolong());
  // Moving with the water (no relative velocity) means no hydrodynamic force.
  Vec8 x = Vec8::Zero();
  x[kPsi] = 0.4;
  const Current c(0.3, -0.2, 0.05);
  x.head<4>() = VehicleModel::body_current(c, x[kPsi]);
  const Vec8 f = model.derivative(x, Vec4::Zero(), c);
  EXPECT_LE(f.head<4>().norm(), 1e-15);
  EXPECT_NEAR(f[kXi], 0.3, 1e-15);
  EXPECT_NEAR(f[kEta], -0.2, 1e-15);
  EXPECT_NEAR(f[kZeta], 0.05, 1e-15);
}

}  // namespace
}  // namespace uuvmpc
