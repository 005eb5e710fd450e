// Vehicle-dependent default tuning of the PID and LQR baselines (control/default_tuning.hpp,
// docs/baselines.md "Default tuning from the vehicle").
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/test_paths.hpp"
#include "uuvmpc/control/default_tuning.hpp"
#include "uuvmpc/control/fuzzy_pid.hpp"
#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/control/pid.hpp"
#include "uuvmpc/study/experiment.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/io/vehicle_file.hpp"

namespace uuvmpc {
namespace {

const VehicleModel& jiaolong() {
  static const VehicleModel model(io::load_vehicle(test::source_path("vehicles/jiaolong.toml")));
  return model;
}

void expect_rel_near(const Vec4& actual, const Vec4& expected, const char* what) {
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(actual(i), expected(i), 1e-12 * std::abs(expected(i))) << what << "[" << i << "]";
  }
}

// (a) The rules reproduce the former hand-typed defaults for Jiao-long at Ts = 0.5 s, so the
// paper's tables (docs/results.md) do not change.
TEST(DefaultTuningJiaolong, BandwidthIsTheFormerChoice) {
  expect_rel_near(pid_default_bandwidth(jiaolong(), 0.5), Vec4(0.2, 0.2, 0.25, 0.25), "omega");
}

/// The former hand-typed defaults (pole placement on Jiao-long at omega = 0.2, 0.2, 0.25, 0.25).
PidGains former_jiaolong_gains() {
  PidGains g;
  g.kp << 3456.0, 6780.0, 10593.75, 29718.75;
  g.ki << 230.4, 452.0, 882.8125, 2476.5625;
  g.kd << 17069.0, 32870.0, 41475.0, 110025.0;
  return g;
}

TEST(DefaultTuningJiaolong, PidGainsAreTheFormerDefaults) {
  const PidGains g = pid_default_gains(jiaolong(), 0.5);
  const PidGains old = former_jiaolong_gains();
  expect_rel_near(g.kp, old.kp, "kp");
  expect_rel_near(g.ki, old.ki, "ki");
  expect_rel_near(g.kd, old.kd, "kd");
  // and the controllers built with default settings use them
  const PidController pid(jiaolong(), 0.5);
  expect_rel_near(pid.gains().kp, old.kp, "PidController kp");
  const FuzzyPidController fuzzy(jiaolong(), 0.5);
  expect_rel_near(fuzzy.base_gains().kd, old.kd, "FuzzyPidController kd");
}

TEST(DefaultTuningJiaolong, PidFilterTimesAreTheFormerDefaults) {
  const Vec4 former_tr(15.0, 15.0, 12.0, 12.0), former_tf(1.0, 1.0, 1.0, 1.0);
  expect_rel_near(pid_default_reference_filter_time(jiaolong(), 0.5), former_tr, "reference_filter_time");
  expect_rel_near(pid_default_derivative_filter_time(0.5), former_tf, "derivative_filter_time");
  const PidSettings s = pid_default_settings(jiaolong(), 0.5);
  expect_rel_near(*s.kp, former_jiaolong_gains().kp, "settings kp");
  expect_rel_near(*s.reference_filter_time, former_tr, "settings reference_filter_time");
  EXPECT_EQ(s.tracking_time, PidSettings{}.tracking_time);
  // a value given in the settings is kept, the rest completed
  PidSettings partial;
  partial.ki = Vec4(1.0, 2.0, 3.0, 4.0);
  const PidSettings c = partial.completed(jiaolong(), 0.5);
  EXPECT_EQ(*c.ki, Vec4(1.0, 2.0, 3.0, 4.0));
  expect_rel_near(*c.kp, former_jiaolong_gains().kp, "completed kp");
}

TEST(DefaultTuningJiaolong, LqrInputWeightIsTheFormerDefault) {
  const Vec4 former(1.0 / (3490.0 * 3490.0), 1.0 / (870.0 * 870.0), 1.0 / (1750.0 * 1750.0), 1.0 / (2790.0 * 2790.0));
  expect_rel_near(lqr_bryson_input_weight(jiaolong().vehicle()), former, "input_weight");
  const LqrController lqr(jiaolong(), 0.5);
  ASSERT_TRUE(lqr.settings().input_weight.has_value());
  expect_rel_near(*lqr.settings().input_weight, former, "LqrController input_weight");
}

// Which limit binds is part of the calibration: thrust in xi/eta (sway is Jiao-long's weakest
// DOF), the delay (ZOH + thruster lag) in zeta/psi with a margin in thrust.
TEST(DefaultTuningJiaolong, ThrustBindsHorizontallyDelayInHeaveAndYaw) {
  const PidBandwidthLimits l = pid_bandwidth_limits(jiaolong(), 0.5);
  EXPECT_NEAR(l.thrust(kSurge), 0.2, 1e-12);
  EXPECT_NEAR(l.thrust(kSway), 0.2, 1e-12);
  EXPECT_GT(l.thrust(kHeave), 1.1 * 0.25);
  EXPECT_GT(l.thrust(kYaw), 1.1 * 0.25);
  EXPECT_NEAR(l.delay(kHeave), 0.25, 1e-12);
}

// Properties of the rules.
TEST(DefaultTuningRules, BandwidthFallsWithSampleTimeAndLag) {
  Vehicle v = jiaolong().vehicle();
  const Vec4 w10 = pid_default_bandwidth(VehicleModel(v), 1.0);
  EXPECT_NEAR(w10(kHeave), 0.1375 / (0.5 + 0.3), 1e-12);  // the delay rule, slower than at 0.5 s
  v.thrusters.time_constant = 0.0;                         // ideal thrusters: ZOH only
  const PidBandwidthLimits l = pid_bandwidth_limits(VehicleModel(v), 0.5);
  EXPECT_NEAR(l.delay(kHeave), 0.1375 / 0.25, 1e-12);
  EXPECT_EQ(l.omega, l.thrust);  // now the thrust binds everywhere
  EXPECT_GT(l.omega(kHeave), 0.25);
}

TEST(DefaultTuningRules, MoreThrustGivesMoreBandwidthWhenThrustBinds) {
  Vehicle v = jiaolong().vehicle();
  v.thrusters.max(kSway) *= 2.0;
  v.thrusters.min(kSway) *= 2.0;
  const Vec4 w = pid_default_bandwidth(VehicleModel(v), 0.5);
  EXPECT_GT(w(kSway), 0.2);
  EXPECT_EQ(w(kSurge), w(kSway));  // xi and eta share the weaker horizontal DOF
}

TEST(DefaultTuningRules, AsymmetricLimitsUseTheSmallerOne) {
  Vehicle v = jiaolong().vehicle();
  v.thrusters.min = -0.6 * v.thrusters.max;  // reverse thrust 60 % of forward
  const Vec4 r = lqr_bryson_input_weight(v);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(r(i), 1.0 / std::pow(0.6 * v.thrusters.max(i), 2));
  const PidBandwidthLimits sym = pid_bandwidth_limits(jiaolong(), 0.5);
  const PidBandwidthLimits asym = pid_bandwidth_limits(VehicleModel(v), 0.5);
  for (int i = 0; i < 4; ++i) EXPECT_LT(asym.thrust(i), sym.thrust(i));
}

TEST(DefaultTuningRules, RejectsBadSampleTime) {
  EXPECT_THROW((void)pid_default_bandwidth(jiaolong(), 0.0), std::invalid_argument);
  EXPECT_THROW((void)pid_default_bandwidth(jiaolong(), -0.1), std::invalid_argument);
  EXPECT_THROW((void)pid_default_derivative_filter_time(NAN), std::invalid_argument);
}

// The MPC's horizon from the braking time with the thrust ramp (default_tuning.hpp).
const VehicleModel& small_rov() {
  static const VehicleModel model(io::load_vehicle(test::source_path("vehicles/small-rov.toml")));
  return model;
}

Vec4 default_mpc_rate(const VehicleModel& m) {
  const MpcSettings s;
  return mpc_thrust_rate(m.vehicle().thrusters, s.rate_limit, s.rate_full_range_s);
}

TEST(DefaultTuningMpc, JiaolongKeepsItsTunedHorizon) {
  // 40 samples at Ts = 0.5 s, the horizon the paper's tables were met with.
  EXPECT_EQ(mpc_default_horizon(jiaolong(), 0.5, default_mpc_rate(jiaolong())), 40);
  EXPECT_EQ(MpcSettings{}.resolved(jiaolong(), 0.5).Np, 40);
}

TEST(DefaultTuningMpc, RampedBrakingIsSlowerAndTendsToTheInstantOne) {
  for (const VehicleModel* m : {&jiaolong(), &small_rov()}) {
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
  const Vec4 instant = braking_times(small_rov());
  const Vec4 ramped = braking_times(small_rov(), default_mpc_rate(small_rov()));
  EXPECT_LT(instant.maxCoeff(), 0.5);
  EXPECT_GT(ramped.maxCoeff(), 2.0);
  EXPECT_GE(mpc_default_horizon(small_rov(), 0.1, default_mpc_rate(small_rov())), 30);
}

// PID pole placement where the damping alone exceeds what the triple pole needs (Kd would be < 0):
// the closed loop m s^3 + d s^2 + Kp s + Ki then has the poles -w, -w, -(d/m - 2w).
TEST(DefaultTuningRules, OverdampedDofGetsADoublePoleAtOmega) {
  const Vehicle& v = small_rov().vehicle();
  const double m = small_rov().mass_matrix()(kSurge, kSurge), d = -v.hydro.Xu;
  const double w = 0.2 * d / (3.0 * m);  // d = 15 m w > 3 m w
  const PidGains g = pid_pole_placement(small_rov(), Vec4::Constant(w));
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
  const PidBandwidthLimits fresh = pid_bandwidth_limits(small_rov(), 0.1);
  const PidBandwidthLimits old = pid_bandwidth_limits(small_rov(), 0.1, delay);
  const double tau = small_rov().vehicle().thrusters.time_constant;
  EXPECT_NEAR(old.delay(kSurge), DefaultTuning::kDelayPhase / (0.05 + tau + 1.5), 1e-12);
  EXPECT_EQ(old.delay(kHeave), fresh.delay(kHeave));
  EXPECT_LT(old.omega(kSurge), fresh.omega(kSurge));
  // The sensors' ages as the scenario declares them (vehicles/small-rov.toml: 1 s, 1 Hz fixes).
  const Vec4 age = small_rov().vehicle().sensors.output_delay(0.1);
  EXPECT_NEAR(age(0), 1.5, 1e-12);
  EXPECT_NEAR(age(2), 0.05, 1e-12);  // 10 Hz pressure sensor, no latency
  EXPECT_EQ(SensorSuite{}.output_delay(0.1), Vec4::Zero());  // the shorthand: fresh every sample
}

// (b) Acceptance: with the default rules, PID, fuzzy PID and LQR meet <= 5 % overshoot and reach
// and hold the +-2 % band on the other vehicles' depth and heading steps.
Scenario load(const std::string& name) {
  return io::load_scenario(test::source_path("scenarios/" + name + ".toml"));
}

struct Case {
  std::string scenario;
  std::string controller;
};

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string s = info.param.scenario + "_" + info.param.controller;
  for (char& c : s) {
    if (c == '-') c = '_';
  }
  return s;
}

class DefaultTuningAcceptance : public ::testing::TestWithParam<Case> {};

TEST_P(DefaultTuningAcceptance, OvershootAtMost5PercentAndSettles) {
  const Case& c = GetParam();
  // The scenario files give no gains: the controllers use the defaults computed from the vehicle.
  const Scenario sc = load(c.scenario);
  ASSERT_FALSE(sc.pid.kp || sc.pid.ki || sc.pid.kd || sc.lqr.input_weight) << "the scenario sets gains";
  const ExperimentResult r = run_experiment(sc, c.controller);
  ASSERT_EQ(r.outputs.size(), 1u);
  const StepMetrics& m = r.outputs[0].m;
  RecordProperty("overshoot_pct", std::to_string(m.overshoot_pct));
  RecordProperty("settling_time_s", m.settling_time_s ? std::to_string(*m.settling_time_s) : "never");
  EXPECT_LE(m.overshoot_pct, 5.0);
  EXPECT_TRUE(m.settling_time_s.has_value()) << "never settled in the +-2 % band";
  EXPECT_LT(m.steady_state_error_pct, 1.0);
  EXPECT_EQ(r.total_violations(), 0u);
  EXPECT_EQ(r.loop.count(StepStatus::kOk), static_cast<int>(r.loop.samples.size()) - 1);
  const std::string settling = m.settling_time_s ? std::to_string(*m.settling_time_s) + " s" : "never";
  std::printf("    %s %s: overshoot %.2f %%, rise %.1f s, settling %s, sse %.3f %%, peak thrust %.3g %.3g %.3g %.3g\n",
              c.scenario.c_str(), c.controller.c_str(), m.overshoot_pct, m.rise_time_s.value_or(NAN), settling.c_str(),
              m.steady_state_error_pct,
              r.dof[0].peak_thrust, r.dof[1].peak_thrust, r.dof[2].peak_thrust, r.dof[3].peak_thrust);
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const char* s : {"rexrov-depth", "rexrov-heading", "bluerov2-depth", "bluerov2-heading"}) {
    for (const char* c : {"pid", "fuzzy-pid", "lqr"}) out.push_back({s, c});
  }
  // The small ROV with its own sensors: the PIDs (reading the navigation filter, as
  // they do once sensors are declared) and the LQR on its dive. The MPC's runs of both small-ROV
  // scenarios are asserted in tests/io/experiment_test.cpp (SmallRov).
  for (const char* c : {"pid", "fuzzy-pid", "lqr"}) out.push_back({"small-rov-depth", c});
  return out;
}

INSTANTIATE_TEST_SUITE_P(OtherVehicles, DefaultTuningAcceptance, ::testing::ValuesIn(cases()), case_name);

// Why the rules exist: the former defaults (Jiao-long's numbers) do not meet the criterion on
// RexROV's heading step.
TEST(DefaultTuningFormerDefaults, JiaolongPidGainsFailOnRexrovHeading) {
  Scenario sc = load("rexrov-heading");
  const PidGains g = former_jiaolong_gains();  // with Jiao-long's filter times
  sc.pid.kp = g.kp;
  sc.pid.ki = g.ki;
  sc.pid.kd = g.kd;
  sc.pid.reference_filter_time = Vec4(15.0, 15.0, 12.0, 12.0);
  sc.pid.derivative_filter_time = Vec4(1.0, 1.0, 1.0, 1.0);
  const ExperimentResult r = run_experiment(sc, "pid");
  ASSERT_EQ(r.outputs.size(), 1u);
  const StepMetrics& m = r.outputs[0].m;
  std::printf("    rexrov-heading pid with Jiao-long's gains: overshoot %.2f %%, settling %s\n", m.overshoot_pct,
              m.settling_time_s ? std::to_string(*m.settling_time_s).c_str() : "never");
  EXPECT_TRUE(m.overshoot_pct > 5.0 || !m.settling_time_s.has_value());
}

}  // namespace
}  // namespace uuvmpc
