// Vehicle-dependent default tuning of the PID and LQR baselines (control/default_tuning.hpp,
// docs/baselines.md "Default tuning from the vehicle").
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/former_pid_gains.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/default_tuning.hpp"
#include "uuvmpc/control/fuzzy_pid.hpp"
#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/control/pid.hpp"

namespace uuvmpc {
namespace {

void expect_rel_near(const Vec4& actual, const Vec4& expected, const char* what) {
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(actual(i), expected(i), 1e-12 * std::abs(expected(i))) << what << "[" << i << "]";
  }
}

// (a) The rules reproduce the former hand-typed defaults for Jiao-long at Ts = 0.5 s, so the
// paper's tables (docs/results.md) do not change.
TEST(DefaultTuningJiaolong, BandwidthIsTheFormerChoice) {
  expect_rel_near(pid_default_bandwidth(test::jiaolong_model(), 0.5), Vec4(0.2, 0.2, 0.25, 0.25), "omega");
}

TEST(DefaultTuningJiaolong, PidGainsAreTheFormerDefaults) {
  const PidGains g = pid_default_gains(test::jiaolong_model(), 0.5);
  const PidGains old = test::former_jiaolong_gains();
  expect_rel_near(g.kp, old.kp, "kp");
  expect_rel_near(g.ki, old.ki, "ki");
  expect_rel_near(g.kd, old.kd, "kd");
  // and the controllers built with default settings use them
  const PidController pid(test::jiaolong_model(), 0.5);
  expect_rel_near(pid.gains().kp, old.kp, "PidController kp");
  const FuzzyPidController fuzzy(test::jiaolong_model(), 0.5);
  expect_rel_near(fuzzy.base_gains().kd, old.kd, "FuzzyPidController kd");
}

TEST(DefaultTuningJiaolong, PidFilterTimesAreTheFormerDefaults) {
  const Vec4 former_tr(15.0, 15.0, 12.0, 12.0), former_tf(1.0, 1.0, 1.0, 1.0);
  expect_rel_near(pid_default_reference_filter_time(test::jiaolong_model(), 0.5), former_tr, "reference_filter_time");
  expect_rel_near(pid_default_derivative_filter_time(0.5), former_tf, "derivative_filter_time");
  const PidSettings s = pid_default_settings(test::jiaolong_model(), 0.5);
  expect_rel_near(*s.kp, test::former_jiaolong_gains().kp, "settings kp");
  expect_rel_near(*s.reference_filter_time, former_tr, "settings reference_filter_time");
  EXPECT_EQ(s.tracking_time, PidSettings{}.tracking_time);
  // a value given in the settings is kept, the rest completed
  PidSettings partial;
  partial.ki = Vec4(1.0, 2.0, 3.0, 4.0);
  const PidSettings c = partial.completed(test::jiaolong_model(), 0.5);
  EXPECT_EQ(*c.ki, Vec4(1.0, 2.0, 3.0, 4.0));
  expect_rel_near(*c.kp, test::former_jiaolong_gains().kp, "completed kp");
}

TEST(DefaultTuningJiaolong, LqrInputWeightIsTheFormerDefault) {
  const Vec4 former(1.0 / (3490.0 * 3490.0), 1.0 / (870.0 * 870.0), 1.0 / (1750.0 * 1750.0), 1.0 / (2790.0 * 2790.0));
  expect_rel_near(lqr_bryson_input_weight(test::jiaolong_model().vehicle()), former, "input_weight");
  const LqrController lqr(test::jiaolong_model(), 0.5);
  ASSERT_TRUE(lqr.settings().input_weight.has_value());
  expect_rel_near(*lqr.settings().input_weight, former, "LqrController input_weight");
}

// Which limit binds is part of the calibration: thrust in xi/eta (sway is Jiao-long's weakest
// DOF), the delay (ZOH + thruster lag) in zeta/psi with a margin in thrust.
TEST(DefaultTuningJiaolong, ThrustBindsHorizontallyDelayInHeaveAndYaw) {
  const PidBandwidthLimits l = pid_bandwidth_limits(test::jiaolong_model(), 0.5);
  EXPECT_NEAR(l.thrust(kSurge), 0.2, 1e-12);
  EXPECT_NEAR(l.thrust(kSway), 0.2, 1e-12);
  EXPECT_GT(l.thrust(kHeave), 1.1 * 0.25);
  EXPECT_GT(l.thrust(kYaw), 1.1 * 0.25);
  EXPECT_NEAR(l.delay(kHeave), 0.25, 1e-12);
}

// Properties of the rules.
TEST(DefaultTuningRules, BandwidthFallsWithSampleTimeAndLag) {
  Vehicle v = test::jiaolong_model().vehicle();
  const Vec4 w10 = pid_default_bandwidth(VehicleModel(v), 1.0);
  EXPECT_NEAR(w10(kHeave), 0.1375 / (0.5 + 0.3), 1e-12);  // the delay rule, slower than at 0.5 s
  v.thrusters.time_constant = 0.0;                         // ideal thrusters: ZOH only
  const PidBandwidthLimits l = pid_bandwidth_limits(VehicleModel(v), 0.5);
  EXPECT_NEAR(l.delay(kHeave), 0.1375 / 0.25, 1e-12);
  EXPECT_EQ(l.omega, l.thrust);  // now the thrust binds everywhere
  EXPECT_GT(l.omega(kHeave), 0.25);
}

TEST(DefaultTuningRules, MoreThrustGivesMoreBandwidthWhenThrustBinds) {
  Vehicle v = test::jiaolong_model().vehicle();
  v.thrusters.max(kSway) *= 2.0;
  v.thrusters.min(kSway) *= 2.0;
  const Vec4 w = pid_default_bandwidth(VehicleModel(v), 0.5);
  EXPECT_GT(w(kSway), 0.2);
  EXPECT_EQ(w(kSurge), w(kSway));  // xi and eta share the weaker horizontal DOF
}

TEST(DefaultTuningRules, AsymmetricLimitsUseTheSmallerOne) {
  Vehicle v = test::jiaolong_model().vehicle();
  v.thrusters.min = -0.6 * v.thrusters.max;  // reverse thrust 60 % of forward
  const Vec4 r = lqr_bryson_input_weight(v);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(r(i), 1.0 / std::pow(0.6 * v.thrusters.max(i), 2));
  const PidBandwidthLimits sym = pid_bandwidth_limits(test::jiaolong_model(), 0.5);
  const PidBandwidthLimits asym = pid_bandwidth_limits(VehicleModel(v), 0.5);
  for (int i = 0; i < 4; ++i) EXPECT_LT(asym.thrust(i), sym.thrust(i));
}

TEST(DefaultTuningRules, RejectsBadSampleTime) {
  EXPECT_THROW((void)pid_default_bandwidth(test::jiaolong_model(), 0.0), std::invalid_argument);
  EXPECT_THROW((void)pid_default_bandwidth(test::jiaolong_model(), -0.1), std::invalid_argument);
  EXPECT_THROW((void)pid_default_derivative_filter_time(NAN), std::invalid_argument);
}

// The MPC's horizon from the braking time with the thrust ramp (default_tuning.hpp).
Vec4 default_mpc_rate(const VehicleModel& m) {
  const MpcSettings s;
  return mpc_thrust_rate(m.vehicle().thrusters, s.rate_limit, s.rate_full_range_s);
}

TEST(DefaultTuningMpc, JiaolongKeepsItsTunedHorizon) {
  // 40 samples at Ts = 0.5 s, the horizon the paper's tables were met with.
  EXPECT_EQ(mpc_default_horizon(test::jiaolong_model(), 0.5, default_mpc_rate(test::jiaolong_model())), 40);
  EXPECT_EQ(MpcSettings{}.resolved(test::jiaolong_model(), 0.5).Np, 40);
}

TEST(DefaultTuningMpc, RampedBrakingIsSlowerAndTendsToTheInstantOne) {
  for (const VehicleModel* m : {&test::jiaolong_model(), &test::small_rov_model()}) {
    const Vec4 instant = braking_times(*m);
    const Vec4 ramped = braking_times(*m, default_mpc_rate(*m));
    const Vec4 fast = braking_times(*m, default_mpc_rate(*m) * 1e4);
    for (int i = 0; i < 4; ++i) {
      EXPECT_GT(ramped(i), instant(i)) << i;
      EXPECT_GT(ramped(i), braking_times(*m, default_mpc_rate(*m) * 2.0)(i)) << i;  // faster ramp, sooner stop
      // A near-instant ramp leaves the thruster lag, whose step from +F to -F delivers 2 F tau
      // less impulse than the jump: against a braking force of at least F, at most 2 tau more.
      EXPECT_GE(fast(i), instant(i) - 1e-6) << i;
      EXPECT_LE(fast(i), instant(i) + 2.0 * m->vehicle().thrusters.time_constant + 1e-3) << i;
    }
  }
}

TEST(DefaultTuningMpc, RampDominatesALightVehicle) {
  // A 30 kg ROV stops in about 0.3 s on full reverse thrust, but reversing the thrust over a 4 s
  // full-range ramp takes seconds: the ramp must set its horizon (at Ts = 0.1 s, well over 10).
  const Vec4 instant = braking_times(test::small_rov_model());
  const Vec4 ramped = braking_times(test::small_rov_model(), default_mpc_rate(test::small_rov_model()));
  EXPECT_LT(instant.maxCoeff(), 0.5);
  EXPECT_GT(ramped.maxCoeff(), 2.0);
  EXPECT_GE(mpc_default_horizon(test::small_rov_model(), 0.1, default_mpc_rate(test::small_rov_model())), 30);
}

// PID pole placement where the damping alone exceeds what the triple pole needs (Kd would be < 0):
// the closed loop m s^3 + d s^2 + Kp s + Ki then has the poles -w, -w, -(d/m - 2w).
TEST(DefaultTuningRules, OverdampedDofGetsADoublePoleAtOmega) {
  const Vehicle& v = test::small_rov_model().vehicle();
  const double m = test::small_rov_model().mass_matrix()(kSurge, kSurge), d = -v.hydro.Xu;
  const double w = 0.2 * d / (3.0 * m);  // d = 15 m w > 3 m w
  const PidGains g = pid_pole_placement(test::small_rov_model(), Vec4::Constant(w));
  EXPECT_EQ(g.kd(kSurge), 0.0);
  const double c = d / m - 2.0 * w;
  // (s + w)^2 (s + c) = s^3 + (2w + c) s^2 + (w^2 + 2 w c) s + w^2 c, times m.
  EXPECT_NEAR(g.kp(kSurge), m * (w * w + 2.0 * w * c), 1e-12 * g.kp(kSurge));
  EXPECT_NEAR(g.ki(kSurge), m * w * w * c, 1e-12 * g.ki(kSurge));
  const double p = -w;  // the double root: the polynomial and its derivative vanish there
  EXPECT_NEAR(m * p * p * p + d * p * p + g.kp(kSurge) * p + g.ki(kSurge), 0.0, 1e-9 * g.ki(kSurge));
  EXPECT_NEAR(3.0 * m * p * p + 2.0 * d * p + g.kp(kSurge), 0.0, 1e-9 * g.kp(kSurge));
}

TEST(DefaultTuningRules, OldMeasurementsLowerTheBandwidth) {
  // A position fix 1 s old at 1 Hz is on average 1.5 s old: the delay rule allows for it.
  const Vec4 delay(1.5, 1.5, 0.0, 0.0);
  const PidBandwidthLimits fresh = pid_bandwidth_limits(test::small_rov_model(), 0.1);
  const PidBandwidthLimits old = pid_bandwidth_limits(test::small_rov_model(), 0.1, delay);
  const double tau = test::small_rov_model().vehicle().thrusters.time_constant;
  EXPECT_NEAR(old.delay(kSurge), DefaultTuning::kDelayPhase / (0.05 + tau + 1.5), 1e-12);
  EXPECT_EQ(old.delay(kHeave), fresh.delay(kHeave));
  EXPECT_LT(old.omega(kSurge), fresh.omega(kSurge));
  // The sensors' ages as the scenario declares them (vehicles/small-rov.toml: 1 s, 1 Hz fixes).
  const Vec4 age = test::small_rov_model().vehicle().sensors.output_delay(0.1);
  EXPECT_NEAR(age(0), 1.5, 1e-12);
  EXPECT_NEAR(age(2), 0.05, 1e-12);  // 10 Hz pressure sensor, no latency
  EXPECT_EQ(SensorSuite{}.output_delay(0.1), Vec4::Zero());  // the shorthand: fresh every sample
}

}  // namespace
}  // namespace uuvmpc
