// The plant simulator: energy, terminal speeds, thruster saturation and lag, current, noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/test_names.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {
namespace {

class EachVehicle : public ::testing::TestWithParam<test::ShippedVehicle> {};

TEST_P(EachVehicle, KineticEnergyNeverIncreasesWithoutThrustOrCurrent) {
  for (bool munk : {false, true}) {
    Vehicle v = GetParam().make();
    v.munk_moment = munk;  // the added-mass Coriolis terms conserve energy: still no increase
    v.net_buoyancy = 0.0;  // W - B (a trimmed vehicle's few newtons) is an external force that does work
    const VehicleModel model(v);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int trial = 0; trial < 10; ++trial) {
      Vec8 x0 = Vec8::Zero();
      x0.head<4>() << U(rng), 0.5 * U(rng), 0.5 * U(rng), 0.2 * U(rng);
      x0[kZeta] = 100.0;  // submerged throughout: the free surface adds nothing (and does work)
      PlantSettings ps;
      ps.thruster_lag = false;
      Plant plant(model, ps, x0);
      double E = model.kinetic_energy(plant.state().head<4>());
      for (int k = 0; k < 3000; ++k) {
        plant.step(Vec4::Zero(), ps.dt);
        const double E_next = model.kinetic_energy(plant.state().head<4>());
        ASSERT_LE(E_next, E * (1.0 + 1e-12)) << "step " << k;
        E = E_next;
      }
      EXPECT_LT(E, model.kinetic_energy(x0.head<4>()));
    }
  }
}

TEST_P(EachVehicle, ConstantThrustInOneDofReachesTheTerminalSpeed) {
  const Vehicle v = GetParam().make();
  const VehicleModel model(v);
  const HydroCoefficients& h = v.hydro;
  const double quad[4] = {h.Xuu, h.Yvv, h.Zww, h.Nrr};
  const double lin[4] = {h.Xu, h.Yv, h.Zw, h.Nr};
  for (int dof = 0; dof < 4; ++dof) {
    for (double sign : {1.0, -1.0}) {
      Vec4 tau = Vec4::Zero();
      tau[dof] = sign * 0.8 * v.thrusters.max[dof];
      PlantSettings open_water;  // 300 s of heave up would reach the surface from any start
      open_water.free_surface = false;
      Plant plant(model, open_water, Vec8::Zero());
      plant.advance(tau, 300.0);
      // In heave the net buoyancy W - B (> 0 heavy: +zeta) adds to the thrust.
      const double force = tau[dof] + (dof == 2 ? v.net_buoyancy : 0.0);
      const double expected = std::copysign(test::terminal_speed(quad[dof], lin[dof], std::abs(force)), force);
      EXPECT_NEAR(plant.state()[dof], expected, 0.005 * std::abs(expected)) << GetParam().file << " dof " << dof;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Vehicles, EachVehicle, ::testing::ValuesIn(test::kShippedVehicles), test::FileMemberParamName());

TEST(Plant, JiaolongFullThrustSpeedsMatchTheDataSheet) {
  // Data sheet: surge 1.24 m/s, sway 0.25, heave 0.39, yaw 0.10 rad/s at full thrust from rest.
  const Vehicle v = test::jiaolong();
  const VehicleModel model(v);
  const double sheet[4] = {1.24, 0.25, 0.39, 0.10};
  for (int dof = 0; dof < 4; ++dof) {
    Vec4 tau = Vec4::Zero();
    tau[dof] = v.thrusters.max[dof];
    Plant plant(model, PlantSettings{}, Vec8::Zero());
    plant.advance(tau, 200.0);
    EXPECT_NEAR(plant.state()[dof], sheet[dof], 0.01) << "dof " << dof;
  }
}

TEST(Plant, ThrustIsSaturatedAndLaggedFirstOrder) {
  const Vehicle v = test::jiaolong();
  const VehicleModel model(v);
  Plant plant(model, PlantSettings{}, Vec8::Zero());
  const double tau = v.thrusters.time_constant;
  const Vec4 huge(1e7, -1e7, 1e7, -1e7);
  plant.advance(huge, tau);
  const Vec4 sat(v.thrusters.max[0], v.thrusters.min[1], v.thrusters.max[2], v.thrusters.min[3]);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(plant.delivered_thrust()[i], sat[i] * (1.0 - std::exp(-1.0)), 1e-6 * std::abs(sat[i]));
  }
  plant.advance(huge, 20 * tau);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(plant.delivered_thrust()[i], sat[i], 1e-6 * std::abs(sat[i]));
}

TEST(Plant, IdealThrustersDeliverTheSaturatedCommandAtOnce) {
  const Vehicle v = test::jiaolong();
  const VehicleModel model(v);
  PlantSettings ps;
  ps.thruster_lag = false;
  Plant plant(model, ps, Vec8::Zero());
  plant.advance(Vec4(100, 5000, -200, 0), 0.01);
  EXPECT_EQ(plant.delivered_thrust(), Vec4(100, v.thrusters.max[1], -200, 0));
}

TEST(Plant, ThrusterFaultScalesOneDofFromItsTime) {
  const Vehicle v = test::jiaolong();
  const VehicleModel model(v);
  PlantSettings ps;
  ps.thruster_lag = false;
  ps.disturbance.fault = {kHeave, 1.0, 0.25};
  Plant plant(model, ps, Vec8::Zero());
  plant.advance(Vec4(0, 0, 1000, 0), 0.5);
  EXPECT_DOUBLE_EQ(plant.delivered_thrust()[kHeave], 1000.0);
  plant.advance(Vec4(0, 0, 1000, 0), 1.0);
  EXPECT_DOUBLE_EQ(plant.delivered_thrust()[kHeave], 250.0);
}

TEST(Plant, AnUnpoweredVehicleIsCarriedByTheCurrent) {
  const VehicleModel model(test::jiaolong());
  PlantSettings ps;
  ps.disturbance.current.before = Current::Zero();
  ps.disturbance.current.after = Current(0.2, 0.1, 0.0);
  ps.disturbance.current.step_time = 10.0;
  Vec8 x0 = Vec8::Zero();
  x0[kZeta] = 10.0;  // submerged (at zeta = 0 the free surface would sink the neutral hull)
  Plant plant(model, ps, x0);
  plant.advance(Vec4::Zero(), 10.0);
  EXPECT_LE((plant.state() - x0).norm(), 1e-12);
  plant.advance(Vec4::Zero(), 2000.0);  // surge: linear damping only at low speed, slow
  const Vec8 f = model.derivative(plant.state(), Vec4::Zero(), ps.disturbance.current.after);
  EXPECT_NEAR(f[kXi], 0.2, 2e-3);
  EXPECT_NEAR(f[kEta], 0.1, 2e-3);
}

TEST(Plant, MeasurementNoiseIsSeededWithTheGivenSpread) {
  const VehicleModel model(test::jiaolong());
  PlantSettings ps;
  ps.disturbance.noise_std = Vec4(0.1, 0.0, 0.02, 0.001);
  ps.disturbance.seed = 42;
  Plant a(model, ps, Vec8::Zero()), b(model, ps, Vec8::Zero());
  Vec4 sum = Vec4::Zero(), sq = Vec4::Zero();
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const Vec4 ya = a.measure().y, yb = b.measure().y;
    ASSERT_EQ(ya, yb);  // same seed, same sequence
    sum += ya;
    sq += ya.cwiseProduct(ya);
  }
  for (int i = 0; i < 4; ++i) {
    const double sd = std::sqrt(sq[i] / n - std::pow(sum[i] / n, 2));
    EXPECT_NEAR(sd, ps.disturbance.noise_std[i], 0.03 * ps.disturbance.noise_std[i] + 1e-15);
  }
}

TEST(Plant, InvalidSettingsAreRefused) {
  const VehicleModel model(test::jiaolong());
  PlantSettings ps;
  ps.dt = 0.0;
  EXPECT_THROW(Plant(model, ps, Vec8::Zero()), std::invalid_argument);
  ps = {};
  ps.disturbance.noise_std[0] = -1;
  EXPECT_THROW(Plant(model, ps, Vec8::Zero()), std::invalid_argument);
  ps = {};
  Vec8 x = Vec8::Zero();
  x[0] = std::nan("");
  EXPECT_THROW(Plant(model, ps, x), std::invalid_argument);
}

}  // namespace
}  // namespace uuvmpc

namespace uuvmpc {
namespace {

// Stiff damping: sub-stepped, refused, or stopped with a reason (never a NaN state).
TEST(StiffDamping, JiaolongAtFullThrustNeedsNoSubsteps) {
  const VehicleModel model(test::jiaolong());
  Plant plant(model, PlantSettings{}, Vec8::Zero());
  plant.advance(model.vehicle().thrusters.max, 120.0);  // every DOF at full thrust: top speeds
  EXPECT_EQ(plant.max_substeps(), 1);
  EXPECT_FALSE(plant.failed());
}

TEST(StiffDamping, StiffLinearDampingIsSubsteppedAndMatchesAFineStep) {
  Vehicle v = test::jiaolong();
  v.hydro.Yv = -1e8;  // sway time constant of a few 1e-4 s against dt = 0.01 s
  const VehicleModel model(v);
  Vec8 x0 = Vec8::Zero();
  x0[kV] = 0.5;
  x0[kU] = 1.0;
  PlantSettings coarse;
  coarse.thruster_lag = false;
  PlantSettings fine = coarse;
  fine.dt = 1e-5;
  Plant a(model, coarse, x0), b(model, fine, x0);
  const Vec4 tau(1000.0, 500.0, 0.0, 200.0);
  a.advance(tau, 2.0);
  b.advance(tau, 2.0);
  ASSERT_FALSE(a.failed());
  EXPECT_GE(a.max_substeps(), 10);
  EXPECT_EQ(b.max_substeps(), 1);
  ASSERT_TRUE(a.state().allFinite());
  EXPECT_LT((a.state() - b.state()).cwiseAbs().maxCoeff(), 1e-6) << (a.state() - b.state()).transpose();
}

TEST(StiffDamping, LinearDampingBeyondTheSubstepBudgetIsRefusedNamingDt) {
  Vehicle v = test::jiaolong();
  v.hydro.Yv = -1e11;  // needs about 4000 sub-steps of dt = 0.01 s
  PlantSettings ps;
  try {
    check_integrable(v, ps);
    FAIL() << "not refused";
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "dt");
    EXPECT_NE(std::string(e.what()).find("linear damping"), std::string::npos) << e.what();
  }
  ps.dt = 1e-3;  // within the budget at a shorter step
  EXPECT_NO_THROW(check_integrable(v, ps));
}

TEST(StiffDamping, ExtremeQuadraticDampingStopsThePlantWithAReason) {
  Vehicle v = test::jiaolong();
  v.hydro.Yvv = -1e308;
  const VehicleModel model(v);
  Vec8 x0 = Vec8::Zero();
  x0[kV] = 0.1;
  Plant plant(model, PlantSettings{}, x0);
  plant.advance(Vec4::Zero(), 0.5);
  ASSERT_TRUE(plant.failed());
  EXPECT_TRUE(plant.state().allFinite());
  EXPECT_TRUE(plant.state() == x0);  // the refused step changed nothing
  EXPECT_NE(std::string(plant.failure_reason()).find("too stiff to integrate at t = 0 s"), std::string::npos)
      << plant.failure_reason();
}

}  // namespace
}  // namespace uuvmpc
