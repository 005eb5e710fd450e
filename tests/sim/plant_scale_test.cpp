// PlantSettings::scale: the plant's own coefficients. Each multiplier must reach
// the integrated dynamics: checked through identities the scaled coefficients alone determine
// (initial acceleration = thrust / scaled mass, terminal speeds, the lag's time constant, the
// sinking speed of an added net buoyancy), against numbers computed here from the file's values.
#include <gtest/gtest.h>

#include <cmath>

#include "support/vehicles.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {
namespace {

TEST(PlantScale, IdentityScaleKeepsTheGivenModel) {
  const auto model = std::make_shared<const VehicleModel>(test::jiaolong());
  const Plant plant(model, PlantSettings{}, Vec8::Zero());
  EXPECT_EQ(&plant.model(), model.get());
}

TEST(PlantScale, MassAndAddedMassSetTheInitialAcceleration) {
  const Vehicle v = test::jiaolong();
  const auto model = std::make_shared<const VehicleModel>(v);
  const double m[4] = {v.mass, v.mass, v.mass, v.Iz};
  const double ma[4] = {-v.hydro.Xudot, -v.hydro.Yvdot, -v.hydro.Zwdot, -v.hydro.Nrdot};
  for (const auto& [s_mass, s_added] : {std::pair{1.1, 0.5}, std::pair{0.9, 1.5}, std::pair{1.0, 2.0}}) {
    PlantSettings ps;
    ps.thruster_lag = false;
    ps.scale.mass = s_mass;
    ps.scale.added_mass = s_added;
    for (int dof = 0; dof < 4; ++dof) {
      Vec8 x0 = Vec8::Zero();
      x0[kZeta] = 10.0;  // submerged: no free-surface force in the acceleration
      Plant plant(model, ps, x0);
      Vec4 tau = Vec4::Zero();
      tau[dof] = 500.0;
      const double h = 1e-4;  // from rest the damping is O(h): acceleration = T / (s_m m + s_a m_A)
      plant.step(tau, h);
      const double expected = 500.0 / (s_mass * m[dof] + s_added * ma[dof]);
      EXPECT_NEAR(plant.state()[dof] / h, expected, 1e-3 * expected) << "dof " << dof << " mass x" << s_mass;
      // The controllers' model is untouched.
      EXPECT_DOUBLE_EQ(model->mass_matrix()(dof, dof), m[dof] + ma[dof]);
    }
  }
}

TEST(PlantScale, DampingSetsTheTerminalSpeed) {
  const Vehicle v = test::jiaolong();
  const HydroCoefficients& h = v.hydro;
  const double quad[4] = {h.Xuu, h.Yvv, h.Zww, h.Nrr};
  const double lin[4] = {h.Xu, h.Yv, h.Zw, h.Nr};
  for (double s : {0.7, 1.3}) {
    PlantSettings ps;
    ps.scale.damping = s;
    for (int dof = 0; dof < 4; ++dof) {
      Vec4 tau = Vec4::Zero();
      tau[dof] = 0.8 * v.thrusters.max[dof];
      Plant plant(VehicleModel(v), ps, Vec8::Zero());
      plant.advance(tau, 300.0);
      const double expected = test::terminal_speed(s * quad[dof], s * lin[dof], tau[dof]);
      EXPECT_NEAR(plant.state()[dof], expected, 1e-4 * expected) << "damping x" << s << " dof " << dof;
      // and it differs from the unscaled vehicle's by much more than that tolerance
      EXPECT_GT(std::abs(expected - test::terminal_speed(quad[dof], lin[dof], tau[dof])), 0.05 * expected);
    }
  }
}

TEST(PlantScale, ThrusterLagScalesTheTimeConstant) {
  const Vehicle v = test::jiaolong();
  for (double s : {0.5, 2.0}) {
    PlantSettings ps;
    ps.scale.thruster_lag = s;
    Plant plant(VehicleModel(v), ps, Vec8::Zero());
    const double tau = s * v.thrusters.time_constant;
    plant.advance(Vec4(1000.0, 0, 0, 0), tau);
    EXPECT_NEAR(plant.delivered_thrust()[0], 1000.0 * (1.0 - std::exp(-1.0)), 1e-6 * 1000.0) << "lag x" << s;
    EXPECT_DOUBLE_EQ(plant.model().vehicle().thrusters.time_constant, tau);
  }
}

TEST(PlantScale, AddedNetBuoyancySinksAtTheHeaveTerminalSpeed) {
  const Vehicle v = test::jiaolong();
  PlantSettings ps;
  ps.scale.net_buoyancy = 400.0;  // N heavier: sinks (+zeta)
  Plant plant(VehicleModel(v), ps, Vec8::Zero());
  plant.advance(Vec4::Zero(), 300.0);
  const double expected = test::terminal_speed(v.hydro.Zww, v.hydro.Zw, 400.0);
  EXPECT_NEAR(plant.state()[kW], expected, 1e-4 * expected);
  EXPECT_DOUBLE_EQ(plant.model().vehicle().net_buoyancy, v.net_buoyancy + 400.0);
}

TEST(PlantScale, EveryHydrodynamicCoefficientIsScaledByItsKind) {
  Vehicle v = test::jiaolong();
  v.hydro.Yrdot = v.hydro.Nvdot = -100.0;
  v.hydro.Xvr = 12.0;  // a cross term: scaled as damping
  VehicleScale s;
  s.added_mass = 0.5;
  s.damping = 2.0;
  const Vehicle w = scaled_vehicle(v, s);
  for (const HydroCoefficientInfo& c : kHydroCoefficients) {
    const bool added = std::string(c.key).ends_with("dot");
    EXPECT_DOUBLE_EQ(w.hydro.*c.member, (added ? 0.5 : 2.0) * (v.hydro.*c.member)) << c.key;
  }
  EXPECT_EQ(w.name, v.name);
}

TEST(PlantScale, OutOfRangeMultipliersAreRefusedNamingTheKey) {
  const Vehicle v = test::jiaolong();
  auto key_of = [&](auto set) -> std::string {
    PlantSettings ps;
    set(ps.scale);
    try {
      Plant plant(VehicleModel(v), ps, Vec8::Zero());
    } catch (const SettingError& e) {
      return e.key() + ": " + e.problem();
    }
    return "";
  };
  EXPECT_EQ(key_of([](VehicleScale& s) { s.mass = 0.0; }), "scale.mass: must be in [0.1, 10] (got 0)");
  EXPECT_EQ(key_of([](VehicleScale& s) { s.added_mass = -0.5; }), "scale.added_mass: must be in [0.1, 10] (got -0.5)");
  EXPECT_EQ(key_of([](VehicleScale& s) { s.damping = 11.0; }), "scale.damping: must be in [0.1, 10] (got 11)");
  EXPECT_NE(key_of([](VehicleScale& s) { s.thruster_lag = std::nan(""); }).find("scale.thruster_lag: must be a finite number"),
            std::string::npos);
  EXPECT_NE(key_of([](VehicleScale& s) { s.net_buoyancy = INFINITY; }).find("scale.net_buoyancy: must be a finite number"),
            std::string::npos);
}

}  // namespace
}  // namespace uuvmpc
