// The free surface (sim/free_surface.hpp): a buoyant hull floats partly emerged at the depth
// where its weight balances the buoyancy of its submerged part; a heavy one sinks; a run that
// stays submerged is bit for bit that of the plant without the surface.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/vehicles.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {
namespace {

PlantSettings settings(PlantModel model, bool surface, double dt = 0.01) {
  PlantSettings ps;
  ps.model = model;
  ps.free_surface = surface;
  ps.dt = dt;
  return ps;
}

Vec8 at_depth(double zeta) {
  Vec8 x = Vec8::Zero();
  x[kZeta] = zeta;
  return x;
}

TEST(FreeSurface, EmergedFractionIsThePartOfThePrismAboveZetaZero) {
  FreeSurface s;
  s.enabled = true;
  s.height = 0.4;
  s.buoyancy = 300.0;
  EXPECT_EQ(s.emerged_fraction(5.0), 0.0);    // deep
  EXPECT_EQ(s.emerged_fraction(0.2), 0.0);    // top at the surface
  EXPECT_NEAR(s.emerged_fraction(0.1), 0.25, 1e-15);
  EXPECT_NEAR(s.emerged_fraction(0.0), 0.5, 1e-15);  // CB at the surface: half out
  EXPECT_EQ(s.emerged_fraction(-0.2), 1.0);   // bottom at the surface
  EXPECT_EQ(s.emerged_fraction(-3.0), 1.0);
  EXPECT_NEAR(s.lost_buoyancy(0.0), 150.0, 1e-12);
  s.enabled = false;
  EXPECT_EQ(s.emerged_fraction(-3.0), 0.0);
}

TEST(FreeSurface, DefaultHeightIsHalfTheLength) {
  Vehicle v = test::small_rov();
  EXPECT_EQ(v.hull_height(), 0.40);  // the file's body.height
  v.height.reset();
  EXPECT_DOUBLE_EQ(v.hull_height(), Vehicle::kDefaultHeightRatio * v.length);
  EXPECT_DOUBLE_EQ(v.hull_height(), 0.35);
}

struct Rise {
  double min_zeta = 1e9;
  Vec8 end;
  double end_fraction = 0;
};

/// No thrust from zeta0 for `duration` s; the shallowest depth reached and the last state.
Rise rise(const Vehicle& v, PlantModel model, double zeta0, double duration, double dt = 0.01) {
  Plant plant(VehicleModel(v), settings(model, true, dt), at_depth(zeta0));
  Rise r;
  const long n = std::lround(duration / dt);
  for (long k = 0; k < n; ++k) {
    plant.step(Vec4::Zero(), dt);
    r.min_zeta = std::min(r.min_zeta, plant.state()[kZeta]);
  }
  r.end = plant.state();
  r.end_fraction = plant.emerged_fraction();
  return r;
}

class BuoyantHull : public ::testing::TestWithParam<PlantModel> {};

TEST_P(BuoyantHull, RisesFromTwoMetresAndFloatsWithTheEmergedFractionThatBalancesItsWeight) {
  const Vehicle v = test::small_rov();  // 3 N buoyant, h = 0.40 m
  ASSERT_LT(v.net_buoyancy, 0.0);
  const double W = v.mass * kGravity, B = W - v.net_buoyancy, h = *v.height;
  // At rest (W - B) + f B = 0: f* = (B - W) / B, zeta* = h (1/2 - f*).
  const double f_star = (B - W) / B;
  const double zeta_star = h * (0.5 - f_star);
  EXPECT_NEAR(f_star, 3.0 / (30.0 * kGravity + 3.0), 1e-15);
  EXPECT_NEAR(zeta_star, 0.19596, 1e-5);  // 4 mm of the 0.40 m hull out of the water

  const Rise r = rise(v, GetParam(), 2.0, 200.0);
  EXPECT_NEAR(r.end[kZeta], zeta_star, 1e-5);
  EXPECT_NEAR(r.end_fraction, f_star, 1e-4);
  EXPECT_GT(r.end_fraction, 0.0);  // partly emerged ...
  EXPECT_NEAR(r.end[kW], 0.0, 1e-6);  // ... and at rest
  // It never leaves the water: the shallowest point stays below the fully emerged depth -h/2;
  // measured, it overshoots zeta* by 2.1 cm (2.5 cm of the hull out at the peak, f = 0.063).
  EXPECT_GT(r.min_zeta, -0.5 * h);
  EXPECT_GT(r.min_zeta, zeta_star - 0.03);
  EXPECT_LT(r.min_zeta, zeta_star - 0.01);  // (the overshoot is real: the test sees the rise)
  // The same vehicle without the surface flies on into the air.
  Plant air(VehicleModel(v), settings(GetParam(), false), at_depth(2.0));
  air.advance(Vec4::Zero(), 60.0);
  EXPECT_LT(air.state()[kZeta], -2.0);
}

INSTANTIATE_TEST_SUITE_P(Models, BuoyantHull, ::testing::Values(PlantModel::k4Dof, PlantModel::k6Dof),
                         [](const ::testing::TestParamInfo<PlantModel>& p) { return std::string(choice_name(kPlantModelNames, p.param)); });

TEST(FreeSurface, ABuoyantHullThrownUpwardsComesBackAndFloats) {
  // 2 m/s upwards from 1 m: it breaches (the kinetic energy lifts it partly out), falls back and
  // settles at the same zeta*: the surface force is continuous, with nothing to jump over.
  Vehicle v = test::small_rov();
  Vec8 x0 = at_depth(1.0);
  x0[kW] = -2.0;
  Plant plant(VehicleModel(v), settings(PlantModel::k4Dof, true), x0);
  double min_zeta = 1e9;
  for (int k = 0; k < 30000; ++k) {
    plant.step(Vec4::Zero(), 0.01);
    min_zeta = std::min(min_zeta, plant.state()[kZeta]);
  }
  EXPECT_LT(min_zeta, 0.2);  // it came up past the top-at-the-surface depth h/2
  EXPECT_NEAR(plant.state()[kZeta], plant.free_surface().floating_depth(v.net_buoyancy), 1e-5);
}

TEST(FreeSurface, TheKinksNeedNoSmoothing) {
  // The rise reaches the kink at zeta = h/2 = 0.2 m after about 22 s and bobs on the surface
  // spring after it. RK4 at dt = 0.01 s against dt = 0.001 s, before and after: measured 6e-13 m
  // before, 2.5e-7 m and 7.3e-7 m/s after (1e-5 of the 2 cm overshoot): the kink costs RK4 its
  // order in one step, which a smoothing could not usefully buy back.
  const Vehicle v = test::small_rov();
  for (PlantModel m : {PlantModel::k4Dof, PlantModel::k6Dof}) {
    Plant coarse(VehicleModel(v), settings(m, true, 0.01), at_depth(2.0));
    Plant fine(VehicleModel(v), settings(m, true, 0.001), at_depth(2.0));
    coarse.advance(Vec4::Zero(), 20.0);
    fine.advance(Vec4::Zero(), 20.0);
    ASSERT_GT(coarse.state()[kZeta], 0.2);  // not at the surface yet
    EXPECT_NEAR(coarse.state()[kZeta], fine.state()[kZeta], 1e-11);
    coarse.advance(Vec4::Zero(), 20.0);
    fine.advance(Vec4::Zero(), 20.0);
    ASSERT_GT(coarse.emerged_fraction(), 0.0);  // floating
    EXPECT_NEAR(coarse.state()[kZeta], fine.state()[kZeta], 1e-6);
    EXPECT_NEAR(coarse.state()[kW], fine.state()[kW], 2e-6);
  }
}

TEST(FreeSurface, AHeavyHullAtTheSurfaceSinksAsBefore) {
  Vehicle v = test::small_rov();
  v.net_buoyancy = 3.0;  // 3 N heavy
  const VehicleModel model(v);
  const double W = v.mass * kGravity, B = W - v.net_buoyancy, M33 = model.mass_matrix()(kHeave, kHeave);
  // The first instant at zeta = 0: half the hull out, w' = ((W - B) + B / 2) / (m - Zwdot).
  {
    Plant p(model, settings(PlantModel::k4Dof, true, 1e-4), at_depth(0.0));
    p.step(Vec4::Zero(), 1e-4);
    EXPECT_NEAR(p.state()[kW] / 1e-4, (v.net_buoyancy + 0.5 * B) / M33, 1e-3 * (0.5 * B / M33));
  }
  Plant surface(model, settings(PlantModel::k4Dof, true), at_depth(0.0));
  Plant deep(model, settings(PlantModel::k4Dof, false), at_depth(0.0));
  double last_zeta = 0.0;
  for (int k = 0; k < 12000; ++k) {
    surface.step(Vec4::Zero(), 0.01);
    deep.step(Vec4::Zero(), 0.01);
    ASSERT_GE(surface.state()[kZeta], last_zeta) << "step " << k;  // it only goes down
    last_zeta = surface.state()[kZeta];
  }
  // Once under, the same terminal sinking speed as without the surface (the pull of the
  // emerged half only gave it a head start).
  EXPECT_GT(surface.state()[kZeta], deep.state()[kZeta]);
  EXPECT_NEAR(surface.state()[kW], deep.state()[kW], 1e-9);
  EXPECT_GT(deep.state()[kW], 0.01);
}

TEST(FreeSurface, ARunThatStaysSubmergedIsBitForBitTheSame) {
  // Jiao-long (h = 3.4 m) manoeuvring between 5 and 12 m: with or without the surface, in
  // each plant model and with the thruster-level actuation, every state bit for bit equal.
  const Vehicle v = test::jiaolong();
  const auto model = std::make_shared<const VehicleModel>(v);
  Vec8 x0 = at_depth(5.0);
  x0[kU] = 0.3;
  x0[kW] = 0.1;
  for (PlantModel m : {PlantModel::k4Dof, PlantModel::k6Dof}) {
    for (bool thruster_level : {false, true}) {
      PlantSettings on = settings(m, true), off = settings(m, false);
      on.thruster_level = off.thruster_level = thruster_level;
      Plant a(model, on, x0), b(model, off, x0);
      const auto n = static_cast<Eigen::Index>(v.thruster_layout.size());
      for (int k = 0; k < 200; ++k) {
        const double s = std::sin(0.1 * k);
        const Vec4 tau(2000.0 * s, 500.0 * std::cos(0.07 * k), 1000.0 * s, 1500.0 * s);
        if (thruster_level) {
          const Eigen::VectorXd f = Eigen::VectorXd::Constant(n, 400.0 * s);
          a.advance_thrusters(f, 0.5);
          b.advance_thrusters(f, 0.5);
        } else {
          a.advance(tau, 0.5);
          b.advance(tau, 0.5);
        }
        ASSERT_GT(a.state()[kZeta], 0.5 * *v.height);  // stayed submerged
        ASSERT_EQ(a.emerged_fraction(), 0.0);
        for (int i = 0; i < 8; ++i) ASSERT_EQ(a.state()[i], b.state()[i]) << "state " << i << " step " << k;
        for (int i = 0; i < 4; ++i) ASSERT_EQ(a.roll_pitch()[i], b.roll_pitch()[i]);
      }
    }
  }
}

TEST(FreeSurface, AHullOfAbsurdlySmallHeightIsRefusedForTheRk4Step) {
  Vehicle v = test::small_rov();
  v.height = 1e-5;  // a 10 micron hull bobs at sqrt(297 / 1e-5 / 69.2) = 655 rad/s
  try {
    Plant p(VehicleModel(v), settings(PlantModel::k4Dof, true), at_depth(2.0));
    FAIL() << "accepted";
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "dt");
    EXPECT_NE(std::string(e.what()).find("body.height"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(Plant(VehicleModel(v), settings(PlantModel::k4Dof, false), at_depth(2.0)));
}

}  // namespace
}  // namespace uuvmpc
