// The zero-order hold by structure (model/zoh_integrating.hpp) against Eigen's exponential of the
// full augmented matrix, and the vehicle's discrete models built with it (model/discretise.hpp).
#include <gtest/gtest.h>

#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "support/vehicles.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/zoh.hpp"
#include "uuvmpc/model/zoh_integrating.hpp"

namespace uuvmpc {
namespace {

constexpr int kW = 8, kQ = 4, kU = 5, kN = kW + kQ, kS = kN + kU;
using Compact = Eigen::Matrix<double, kN, kW + kU>;
using Full = Eigen::Matrix<double, kS, kS>;

/// Ts [K 0 G; E 0 H; 0 0 0] from Yc = [K G; E H].
Full augmented(const Compact& Yc, double Ts) {
  Full X = Full::Zero();
  X.block<kN, kW>(0, 0) = Ts * Yc.leftCols<kW>();
  X.block<kN, kU>(0, kN) = Ts * Yc.rightCols<kU>();
  return X;
}

/// I + [R(:, w) 0 R(:, u)] padded to the full size (rows u: [0 0 I]).
Full expanded(const Compact& R) {
  Full E = Full::Identity();
  E.block<kN, kW>(0, 0) += R.leftCols<kW>();
  E.block<kN, kU>(0, kN) = R.rightCols<kU>();
  return E;
}

Compact random_model(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Compact Yc = Compact::NullaryExpr([&] { return g(rng); });
  Yc.topLeftCorner<kW, kW>() -= 2.0 * Eigen::Matrix<double, kW, kW>::Identity();  // mostly stable
  return Yc;
}

// Every Pade degree (3, 5, 7, 9, 13) and 13 with up to 7 squarings: the 1-norm of Ts Yc is set to
// each target in turn. The agreement is that of two backward-stable methods: a few unit
// round-offs of exp's norm, doubling with each squaring (measured: 3e-16 relative without
// squarings, 2.5e-14 with 6).
TEST(ZohIntegrating, MatchesTheFullExponentialAtEveryDegree) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Compact Yc = random_model(rng);
    const double norm1 = Yc.cwiseAbs().colwise().sum().maxCoeff();
    for (double target : {0.004, 0.012, 0.1, 0.24, 0.6, 0.94, 1.5, 2.05, 4.0, 30.0, 300.0}) {
      const double Ts = target / norm1;
      Compact R;
      discretise_zoh_integrating<kW, kQ, kU>(Yc, Ts, R);
      const Full reference = augmented(Yc, Ts).exp();
      const double squarings = std::max(0.0, std::ceil(std::log2(target / 5.371920351148152)));
      const double tolerance = 2e-15 * std::exp2(squarings) * reference.norm();
      EXPECT_LE((expanded(R) - reference).norm(), tolerance) << "trial " << trial << ", norm " << target;
    }
  }
}

// A stiff stable model (norm 1e300: 997 squarings) stays finite; powers are formed only after the
// scaling, so nothing overflows. exp(-k Ts) of a decoupled mode underflows to 0, and its input
// column to (1 - exp) / k = 1 / k.
TEST(ZohIntegrating, AStiffModelDoesNotOverflow) {
  Eigen::Matrix<double, 2, 2> Yc;
  Yc << -1e300, 1e300, 1.0, 0.0;  // w' = -k w + k u, q' = w
  Eigen::Matrix<double, 2, 2> R;
  discretise_zoh_integrating<1, 1, 1>(Yc, 1.0, R);
  ASSERT_TRUE(R.allFinite()) << R;
  EXPECT_NEAR(R(0, 0), -1.0, 1e-12);  // w(k+1) = w + R00 w + R01 u = u
  EXPECT_NEAR(R(0, 1), 1.0, 1e-12);
  EXPECT_NEAR(R(1, 0), 0.0, 1e-12);   // q gains the integral of w: u Ts after the (instant) transient
  EXPECT_NEAR(R(1, 1), 1.0, 1e-12);
}

TEST(ZohIntegrating, DoubleIntegratorIsExact) {
  // w' = u, q' = w: R = [0 Ts; Ts Ts^2/2] in rows (w, q), columns (w, u).
  Eigen::Matrix<double, 2, 2> Yc;
  Yc << 0.0, 1.0, 1.0, 0.0;
  for (double Ts : {1e-3, 0.5, 3.0, 40.0}) {
    Eigen::Matrix<double, 2, 2> R;
    discretise_zoh_integrating<1, 1, 1>(Yc, Ts, R);
    EXPECT_NEAR(R(0, 0), 0.0, 1e-15);
    EXPECT_NEAR(R(0, 1), Ts, 1e-15 * Ts);
    EXPECT_NEAR(R(1, 0), Ts, 1e-15 * Ts);
    EXPECT_NEAR(R(1, 1), 0.5 * Ts * Ts, 1e-15 * Ts * Ts);
  }
}

// The vehicle's models by structure equal the full exponentials of eq. 5 (with and without the
// thrusters' lag) at states across the envelope; this also checks the permutation between z's
// order [nu; eta; T] and the [w; q] of the structured form.
TEST(ZohIntegrating, VehicleModelsMatchTheFullExponential) {
  const VehicleModel model(test::jiaolong());
  const double tau = model.vehicle().thrusters.time_constant;
  ASSERT_GT(tau, 0.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    Vec8 x;
    for (int i = 0; i < 3; ++i) x[i] = 1.5 * U(rng);
    x[3] = 0.3 * U(rng);
    for (int i = 4; i < 7; ++i) x[i] = 100.0 * U(rng);
    x[7] = 4.0 * U(rng);
    const double Ts = trial % 3 == 0 ? 0.1 : (trial % 3 == 1 ? 0.5 : 2.0);
    LpvModel lpv;
    model.lpv(x, lpv);

    const DiscreteModel full8 = discretise_vehicle_full(model, lpv, Ts);
    const DiscreteModel d = discretise_vehicle(model, lpv, Ts);
    EXPECT_LE((d.Ad - full8.Ad).norm(), 1e-13 * full8.Ad.norm());
    EXPECT_LE((d.Bd - full8.Bd).norm(), 1e-13 * full8.Bd.norm());
    EXPECT_LE((d.dd - full8.dd).norm(), 1e-13 * (1.0 + d.dd.norm()));

    const ActuatedModel full = discretise_actuated_full(model, lpv, Ts);
    const ActuatedModel m = discretise_actuated(model, lpv, Ts, true);
    ASSERT_TRUE(m.lag);
    EXPECT_LE((m.Ad - full.Ad).norm(), 1e-13 * full.Ad.norm()) << "trial " << trial;
    EXPECT_LE((m.Bd - full.Bd).norm(), 1e-13 * full.Bd.norm()) << "trial " << trial;
    EXPECT_LE((m.dd - full.dd).norm(), 1e-13 * (1.0 + full.dd.norm())) << "trial " << trial;
    // The structure's exact entries: eta's columns are identity, T's rows only their own lag.
    EXPECT_TRUE((m.Ad.block<12, 4>(0, 4) == Mat12::Identity().block<12, 4>(0, 4)));
    EXPECT_TRUE((m.Ad.block<4, 8>(8, 0).isZero(0.0)));
  }
}

// A model whose eta columns are not zero (not the vehicle's quasi-LPV form) takes the full
// exponential: the result is exactly discretise_zoh's.
TEST(ZohIntegrating, AModelOutsideThePatternTakesTheFullExponential) {
  const VehicleModel model(test::jiaolong());
  LpvModel lpv;
  model.lpv(Vec8::Constant(0.3), lpv);
  lpv.A(0, 7) = 0.01;  // surge depending on heading
  Mat8 Ad8;
  Mat84 Bd8;
  discretise_zoh<8, 4>(lpv.A, lpv.B, 0.5, Ad8, Bd8);
  const DiscreteModel d = discretise_vehicle(model, lpv, 0.5);
  EXPECT_TRUE(d.Ad == Ad8);
  EXPECT_TRUE(d.Bd == Bd8);
  EXPECT_NE(d.Ad(0, 7), 0.0);
}

TEST(ZohIntegrating, AllocatesNothing) {
  const VehicleModel model(test::jiaolong());
  LpvModel lpv;
  model.lpv(Vec8::Constant(0.3), lpv);
  ActuatedModel m;
  Eigen::internal::set_is_malloc_allowed(false);  // Eigen's guard: an allocation asserts
  for (double Ts : {0.01, 0.5, 50.0}) m = discretise_actuated(model, lpv, Ts, true);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(m.Ad.allFinite());
}

}  // namespace
}  // namespace uuvmpc
