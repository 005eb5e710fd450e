// The nonlinear MPC's prediction (control/mpc_rti.hpp): the discrete map and its exact derivative.
#include <gtest/gtest.h>

#include <cmath>

#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc_rti.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.5;

struct Case {
  bool lag;
  int substeps;
};

class RtiMap : public ::testing::TestWithParam<Case> {};

/// A moving, turning state with thrust lagging its command and a slow force.
void moving_state(Vec12& z, Vec4& u, Vec4& d) {
  z.setZero();
  z.head<4>() << 1.1, -0.3, 0.25, 0.08;        // u v w r
  z.segment<4>(4) << 3.0, -2.0, 5.0, 0.7;      // xi eta zeta psi
  z.tail<4>() << 4000.0, -1500.0, 2500.0, 900.0;  // delivered thrust
  u << 6000.0, 1000.0, -2000.0, -1500.0;
  d << 300.0, -200.0, 150.0, 80.0;
}

TEST_P(RtiMap, DerivativeIsTheCentralDifferenceOfTheMap) {
  // S = d z+/d [z, u, d] against central differences of advance() itself: a wrong term of the
  // variational equations shows as an O(1) relative error, the differences' own is about 1e-8.
  const VehicleModel model(test::jiaolong());
  RtiSettings rs;
  rs.substeps = GetParam().substeps;
  const RtiPrediction rti(model, kTs, rs, 4, 2, 4, GetParam().lag);
  Vec12 z0;
  Vec4 u0, d0;
  moving_state(z0, u0, d0);
  if (!GetParam().lag) z0.tail<4>().setZero();  // (the estimator's T states without the lag)
  RtiPrediction::Sensitivity S;
  Vec12 z = z0;
  rti.advance(model, z, u0, d0, &S);
  Vec12 plain = z0;
  rti.advance(model, plain, u0, d0, nullptr);
  EXPECT_TRUE((plain.array() == z.array()).all()) << "the map with and without its derivative";
  // The structure RtiPrediction's condensing relies on, exactly: xi, eta, zeta enter nothing
  // (their columns are I's), and T+ depends on T alone among the states, as e I.
  EXPECT_TRUE((S.middleCols<3>(kXi).array() == Eigen::Matrix<double, 12, 12>::Identity().middleCols<3>(kXi).array()).all());
  EXPECT_TRUE((S.block<4, 8>(8, 0).isZero(0.0)));
  const Mat4 TT = S.block<4, 4>(8, 8);
  EXPECT_TRUE((TT.array() == (TT(0, 0) * Mat4::Identity()).array()).all());
  Eigen::Matrix<double, 20, 1> p0;
  p0 << z0, u0, d0;
  const Eigen::Matrix<double, 20, 1> scale = p0.cwiseAbs().cwiseMax(1.0);
  for (int j = 0; j < 20; ++j) {
    const double h = 1e-6 * scale[j];
    auto at = [&](double sign) {
      Eigen::Matrix<double, 20, 1> p = p0;
      p[j] += sign * h;
      Vec12 zz = p.head<12>();
      rti.advance(model, zz, p.segment<4>(12), p.tail<4>(), nullptr);
      return zz;
    };
    const Vec12 fd = (at(1.0) - at(-1.0)) / (2.0 * h);
    for (int i = 0; i < 12; ++i) {
      const double tol = 1e-6 * (std::abs(fd[i]) + 1e-3 * (1.0 + S.row(i).cwiseAbs().maxCoeff()));
      EXPECT_NEAR(S(i, j), fd[i], tol) << "row " << i << ", column " << j;
    }
  }
}

TEST_P(RtiMap, TheLagIsIntegratedExactly) {
  // T(Ts) = u + (T - u) exp(-Ts / tau) for a held command, whatever the substeps.
  const VehicleModel model(test::jiaolong());
  RtiSettings rs;
  rs.substeps = GetParam().substeps;
  const RtiPrediction rti(model, kTs, rs, 4, 2, 4, GetParam().lag);
  Vec12 z;
  Vec4 u, d;
  moving_state(z, u, d);
  const Vec4 T0 = z.tail<4>();
  rti.advance(model, z, u, d, nullptr);
  const double tau = model.vehicle().thrusters.time_constant;
  const Vec4 expected = GetParam().lag ? Vec4(u + (T0 - u) * std::exp(-kTs / tau)) : u;
  EXPECT_LE((z.tail<4>() - expected).cwiseAbs().maxCoeff(), 1e-9 * u.cwiseAbs().maxCoeff());
}

INSTANTIATE_TEST_SUITE_P(Cases, RtiMap,
                         ::testing::Values(Case{true, 1}, Case{true, 3}, Case{false, 1}, Case{false, 2}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.lag ? "Lag" : "NoLag") + std::to_string(i.param.substeps);
                         });

}  // namespace
}  // namespace uuvmpc
