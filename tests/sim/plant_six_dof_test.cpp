// The 6-DOF plant (PlantSettings::model = k6Dof): it reproduces the 4-DOF plant when nothing
// excites roll or pitch, a heel decays at the natural roll period, energy, allocation-free steps.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "support/vehicles.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {
namespace {

PlantSettings six_dof() {
  PlantSettings ps;
  ps.model = PlantModel::k6Dof;
  return ps;
}

// A command sequence that moves every DOF both ways, with a current that steps: the states of the
// two plants must agree to 1e-9 over the whole run (zG = 0: nothing drives roll or pitch).
TEST(PlantSixDof, ReproducesTheFourDofPlantWithoutRollOrPitchExcitation) {
  Vehicle v = test::jiaolong();
  v.zG = 0.0;
  const auto model = std::make_shared<const VehicleModel>(v);
  PlantSettings p4;
  p4.disturbance.current.before = Current(0.1, -0.05, 0.02);
  p4.disturbance.current.after = Current(-0.2, 0.15, 0.0);
  p4.disturbance.current.step_time = 50.0;
  PlantSettings p6 = p4;
  p6.model = PlantModel::k6Dof;
  Vec8 x0 = Vec8::Zero();
  x0 << 0.3, -0.1, 0.05, 0.02, 1.0, -2.0, 3.0, 0.4;
  Plant four(model, p4, x0), six(model, p6, x0);
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double s = std::sin(0.07 * k), c = std::cos(0.05 * k);
    const Vec4 cmd(3000.0 * s, 800.0 * c, 1500.0 * s * c, 2500.0 * (c - 0.3));
    four.advance(cmd, 0.5);
    six.advance(cmd, 0.5);
    worst = std::max(worst, (four.state() - six.state()).cwiseAbs().maxCoeff());
    // zero but for the round-off of the 6x6 inverse of the mass matrix
    ASSERT_LE(six.roll_pitch().cwiseAbs().maxCoeff(), 1e-14) << "sample " << k;
  }
  EXPECT_LE(worst, 1e-9);
  EXPECT_EQ((four.delivered_thrust() - six.delivered_thrust()).cwiseAbs().maxCoeff(), 0.0);
  RecordProperty("max_state_difference", std::to_string(worst));
}

// Zero crossings (upward) of a sampled signal, linearly interpolated.
std::vector<double> up_crossings(const std::vector<double>& t, const std::vector<double>& y) {
  std::vector<double> c;
  for (std::size_t k = 1; k < y.size(); ++k) {
    if (y[k - 1] < 0.0 && y[k] >= 0.0) c.push_back(t[k - 1] + (t[k] - t[k - 1]) * (-y[k - 1]) / (y[k] - y[k - 1]));
  }
  return c;
}

struct Decay {
  double period = 0;                 ///< mean period between up-crossings, s
  std::vector<double> peaks;         ///< successive maxima
};

Decay free_decay(const Vehicle& v, int index, double angle, double duration) {
  Plant plant(VehicleModel(v), six_dof(), Vec8::Zero());
  Vec4 rp = Vec4::Zero();
  rp[index] = angle;
  plant.set_roll_pitch(rp);
  std::vector<double> t{0.0}, y{angle};
  while (plant.time() < duration) {
    plant.advance(Vec4::Zero(), 0.02);
    t.push_back(plant.time());
    y.push_back(plant.roll_pitch()[index]);
  }
  Decay d;
  const std::vector<double> c = up_crossings(t, y);
  if (c.size() >= 2) d.period = (c.back() - c.front()) / static_cast<double>(c.size() - 1);
  for (std::size_t k = 1; k + 1 < y.size(); ++k) {
    if (y[k] > y[k - 1] && y[k] >= y[k + 1] && y[k] > 0.0) d.peaks.push_back(y[k]);
  }
  return d;
}

// A heel decays, oscillating at T = 2 pi sqrt((Ix - Kpdot) / (W GM_T)) (GM_T = zG submerged); the
// sway coupling m zG of M_RB and the light damping shift it by well under 2 %.
TEST(PlantSixDof, HeelDecaysAtTheNaturalRollPeriod) {
  const Vehicle v = test::jiaolong();
  const double W = v.mass * 9.80665;
  const double T_roll = 2.0 * std::numbers::pi * std::sqrt((v.Ix - v.hydro.Kpdot) / (W * v.zG));
  const Decay d = free_decay(v, 2, 5.0 * std::numbers::pi / 180.0, 12.0 * T_roll);
  ASSERT_GE(d.peaks.size(), 8u);
  EXPECT_NEAR(d.period, T_roll, 0.02 * T_roll);
  for (std::size_t k = 1; k < d.peaks.size(); ++k) EXPECT_LT(d.peaks[k], d.peaks[k - 1]) << "peak " << k;
  EXPECT_LT(d.peaks.back(), 0.9 * d.peaks.front());
  RecordProperty("roll_period_s", std::to_string(d.period));
  RecordProperty("roll_natural_period_s", std::to_string(T_roll));
  std::printf("roll: period %.4f s, natural %.4f s, peaks %.3f -> %.3f deg\n", d.period, T_roll,
              d.peaks.front() * 180 / std::numbers::pi, d.peaks.back() * 180 / std::numbers::pi);
}

TEST(PlantSixDof, TrimDecaysAtTheNaturalPitchPeriod) {
  const Vehicle v = test::jiaolong();
  const double W = v.mass * 9.80665;
  const double T_pitch = 2.0 * std::numbers::pi * std::sqrt((v.Iy - v.hydro.Mqdot) / (W * v.zG));
  const Decay d = free_decay(v, 3, 3.0 * std::numbers::pi / 180.0, 8.0 * T_pitch);
  ASSERT_GE(d.peaks.size(), 5u);
  EXPECT_NEAR(d.period, T_pitch, 0.02 * T_pitch);
  for (std::size_t k = 1; k < d.peaks.size(); ++k) EXPECT_LT(d.peaks[k], d.peaks[k - 1]) << "peak " << k;
  std::printf("pitch: period %.4f s, natural %.4f s, peaks %.3f -> %.3f deg\n", d.period, T_pitch,
              d.peaks.front() * 180 / std::numbers::pi, d.peaks.back() * 180 / std::numbers::pi);
}

// Kinetic + potential energy: conserved by the undamped plant (RK4 error only), never increased by
// the damped one (no thrust, no current).
TEST(PlantSixDof, EnergyIsConservedWithoutDampingAndDecreasesWithIt) {
  for (bool damped : {false, true}) {
    for (bool munk : {false, true}) {
      Vehicle v = test::jiaolong();
      v.munk_moment = munk;
      v.net_buoyancy = 200.0;
      if (!damped) {
        for (const HydroCoefficientInfo& c : kHydroCoefficients) {
          if (!std::string_view(c.key).ends_with("dot")) v.hydro.*c.member = 0.0;
        }
      }
      PlantSettings ps = six_dof();
      ps.thruster_lag = false;
      Vec8 x0 = Vec8::Zero();
      x0 << 0.5, 0.2, -0.1, 0.05, 0, 0, 10.0, 0.3;
      Plant plant(VehicleModel(v), ps, x0);
      plant.set_roll_pitch(Vec4(0.02, -0.01, 0.15, -0.1));
      const SixDofModel& m = *plant.six_dof_model();
      auto energy = [&] {
        const Vec12 x = plant.state6();
        return m.kinetic_energy(x.head<6>()) + m.potential_energy(x);
      };
      const double E0 = energy();
      const double scale = m.kinetic_energy(plant.state6().head<6>()) + m.weight() * v.zG * 0.02;
      double E = E0, drift = 0.0;
      for (int k = 0; k < 2000; ++k) {
        plant.step(Vec4::Zero(), 0.01);
        const double En = energy();
        if (damped) {
          ASSERT_LE(En, E + 1e-9 * scale) << "munk " << munk << " step " << k;
        }
        drift = std::max(drift, std::abs(En - E0));
        E = En;
      }
      if (damped) {
        EXPECT_LT(E, E0 - 0.1 * scale) << "munk " << munk;
      } else {
        EXPECT_LE(drift, 1e-7 * scale) << "munk " << munk;
      }
    }
  }
}

TEST(PlantSixDof, StepsAllocateNothing) {
  PlantSettings ps = six_dof();
  ps.disturbance.current.before = Current(0.1, 0.2, 0.0);
  ps.disturbance.noise_std = Vec4(0.01, 0.01, 0.01, 0.001);
  Plant plant(VehicleModel(test::jiaolong()), ps, Vec8::Zero());
  plant.set_roll_pitch(Vec4(0.0, 0.0, 0.05, 0.02));
  Eigen::internal::set_is_malloc_allowed(false);
  plant.advance(Vec4(1000.0, -300.0, 500.0, 200.0), 5.0);
  const Measurement m = plant.measure();
  const Vec4 rp = plant.roll_pitch();
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(m.y.allFinite());
  EXPECT_TRUE(rp.allFinite());
}

TEST(PlantSixDof, FourDofPlantHasNoRollOrPitch) {
  Plant plant(VehicleModel(test::jiaolong()), PlantSettings{}, Vec8::Zero());
  EXPECT_EQ(plant.roll_pitch(), Vec4::Zero());
  EXPECT_EQ(plant.six_dof_model(), nullptr);
  EXPECT_THROW(plant.set_roll_pitch(Vec4(0, 0, 0.1, 0)), std::invalid_argument);
  Plant six(VehicleModel(test::jiaolong()), six_dof(), Vec8::Zero());
  EXPECT_THROW(six.set_roll_pitch(Vec4(0, 0, 0, 1.5)), std::invalid_argument);
}

TEST(PlantSixDof, NeedsTheRollAndPitchInertias) {
  Vehicle v = test::jiaolong();
  v.Iy = 0.0;
  try {
    Plant plant(VehicleModel(v), six_dof(), Vec8::Zero());
    FAIL() << "no error";
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "body.Iy");
  }
}

}  // namespace
}  // namespace uuvmpc
