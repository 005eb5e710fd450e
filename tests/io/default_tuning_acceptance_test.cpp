// Acceptance of the vehicle-dependent default tuning (control/default_tuning.hpp, docs/baselines.md
// "Default tuning from the vehicle") on the shipped scenarios of the other vehicles: their files
// give no gains, so the controllers run with the defaults computed from the vehicle. The rules
// themselves are tested in tests/control/default_tuning_test.cpp.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/former_pid_gains.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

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
  const PidGains g = test::former_jiaolong_gains();  // with Jiao-long's filter times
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
