// The paper's experiments: every scenario with every controller respects every limit and tracks;
// the default MPC meets the paper's published figures; bad scenario files are refused by key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>

#include "support/test_names.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

struct Case {
  const char* scenario;
  const char* controller;
};

// "depth" with "fuzzy-pid" -> "depth_fuzzy_pid".
std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return test::test_name(std::string(info.param.scenario) + "_" + info.param.controller);
}

// No step status that is not usable, and every sample's thrust finite and within the box of the
// controllers' vehicle.
void expect_usable_steps_within_the_box(const Scenario& sc, const ExperimentResult& r) {
  for (int k = 0; k < 6; ++k) {
    const auto s = static_cast<StepStatus>(k);
    if (!usable(s)) {
      EXPECT_EQ(r.loop.count(s), 0) << to_string(s);
    }
  }
  const ThrusterLimits& lim = sc.vehicle.thrusters;
  for (const LoggedSample& s : r.loop.samples) {
    ASSERT_TRUE(s.thrust.allFinite()) << s.t;
    ASSERT_TRUE(((s.thrust - lim.max).array() <= 1e-9 * lim.max.array()).all()) << s.t;
    ASSERT_TRUE(((s.thrust - lim.min).array() >= 1e-9 * lim.min.array()).all()) << s.t;
  }
}

class EveryScenarioAndController : public ::testing::TestWithParam<Case> {};

TEST_P(EveryScenarioAndController, RespectsEveryLimitAndTracksWithoutOffset) {
  const Scenario sc = io::load_scenario(test::source_path(std::string("scenarios/") + GetParam().scenario + ".toml"));
  const ExperimentResult r = run_experiment(sc, GetParam().controller);
  EXPECT_EQ(r.total_violations(), 0u);
  ASSERT_FALSE(r.outputs.empty());
  for (const OutputMetrics& o : r.outputs) {
    EXPECT_LT(o.m.steady_state_error_pct, 1.0) << kOutputNames[o.output];
    EXPECT_TRUE(o.m.settling_time_s.has_value()) << kOutputNames[o.output];
  }
  expect_usable_steps_within_the_box(sc, r);
}

INSTANTIATE_TEST_SUITE_P(Paper, EveryScenarioAndController,
                         ::testing::Values(Case{"depth", "mpc"}, Case{"depth", "pid"}, Case{"depth", "fuzzy-pid"},
                                           Case{"depth", "lqr"}, Case{"heading", "mpc"}, Case{"heading", "pid"},
                                           Case{"heading", "fuzzy-pid"}, Case{"heading", "lqr"}, Case{"hover", "mpc"},
                                           Case{"hover", "pid"}, Case{"hover", "fuzzy-pid"}, Case{"hover", "lqr"}),
                         case_name);

// The scenarios beyond the paper (current and noise, a thruster fault, another vehicle): every
// controller keeps within the limits and ends at the target.
class ExtraScenario : public ::testing::TestWithParam<Case> {};

TEST_P(ExtraScenario, StaysWithinLimitsAndEndsAtTheTarget) {
  const Scenario sc = io::load_scenario(test::source_path(std::string("scenarios/") + GetParam().scenario + ".toml"));
  const ExperimentResult r = run_experiment(sc, GetParam().controller);
  EXPECT_EQ(r.total_violations(), 0u);
  for (const OutputMetrics& o : r.outputs) {
    EXPECT_LT(o.m.steady_state_error_pct, 2.0) << kOutputNames[o.output];
  }
  EXPECT_EQ(r.loop.count(StepStatus::kNumericalError) + r.loop.count(StepStatus::kQpInfeasible) +
                r.loop.count(StepStatus::kInvalidInput),
            0);
}

INSTANTIATE_TEST_SUITE_P(BeyondThePaper, ExtraScenario,
                         ::testing::Values(Case{"hover-current", "mpc"}, Case{"hover-current", "lqr"},
                                           Case{"hover-current", "pid"}, Case{"depth-fault", "mpc"},
                                           Case{"depth-fault", "pid"}, Case{"depth-fault", "fuzzy-pid"},
                                           Case{"depth-fault", "lqr"}, Case{"bluerov2-hover", "mpc"},
                                           Case{"small-rov-depth", "mpc"}, Case{"small-rov-depth", "lqr"},
                                           Case{"small-rov-depth", "pid"}, Case{"small-rov-depth", "fuzzy-pid"}),
                         case_name);

// Another vehicle with the sensors it carries (vehicles/small-rov.toml): its scenarios
// run with every controller at its defaults within the thrust limits, every step usable, without
// a QP fallback warning, settled with at most 5 % overshoot (measured, MPC / LQR / PID / fuzzy
// PID: hover xi 2.9 / 2.9 / 3.4 / 4.6 %, psi 0.4 / 0.3 / 0.3 / 1.7 %; depth 1.7 / 0.3 / 3.6 / 4.9 %).
class VehicleSensorScenario : public ::testing::TestWithParam<Case> {};

TEST_P(VehicleSensorScenario, RunsWithinTheLimitsWithTheVehiclesOwnSensors) {
  const Scenario sc = io::load_scenario(test::source_path(std::string("scenarios/") + GetParam().scenario + ".toml"));
  ASSERT_TRUE(sc.plant.sensors.position.enabled && sc.plant.sensors.depth.enabled &&
              sc.plant.sensors.heading.enabled && sc.plant.sensors.dvl.enabled && sc.plant.sensors.gyro.enabled)
      << "the scenario should use the vehicle file's sensors";
  const ExperimentResult r = run_experiment(sc, GetParam().controller);
  EXPECT_EQ(r.total_violations(), 0u);
  // No fallback warning (metrics.json warns above 5 % of the steps).
  for (const std::string& w : io::experiment_warnings(r)) EXPECT_EQ(w.find("fell back"), std::string::npos) << w;
  expect_usable_steps_within_the_box(sc, r);
  ASSERT_FALSE(r.outputs.empty());
  for (const OutputMetrics& o : r.outputs) {
    EXPECT_TRUE(std::isfinite(o.m.steady_state_error_pct)) << kOutputNames[o.output];
    EXPECT_LE(o.m.overshoot_pct, 5.0) << kOutputNames[o.output];
    EXPECT_TRUE(o.m.settling_time_s.has_value()) << kOutputNames[o.output];
    std::printf("    %s %s %s: overshoot %.2f %%, settling %s, sse %.3f %%\n", GetParam().scenario,
                GetParam().controller, kOutputNames[o.output], o.m.overshoot_pct,
                o.m.settling_time_s ? (std::to_string(*o.m.settling_time_s) + " s").c_str() : "never",
                o.m.steady_state_error_pct);
  }
}

INSTANTIATE_TEST_SUITE_P(SmallRov, VehicleSensorScenario,
                         ::testing::Values(Case{"small-rov-hover", "mpc"}, Case{"small-rov-hover", "lqr"},
                                           Case{"small-rov-hover", "pid"}, Case{"small-rov-hover", "fuzzy-pid"},
                                           Case{"small-rov-depth", "mpc"}, Case{"small-rov-depth", "lqr"},
                                           Case{"small-rov-depth", "pid"}, Case{"small-rov-depth", "fuzzy-pid"}),
                         case_name);

ExperimentResult mpc_run(const char* name) {
  return run_experiment(io::load_scenario(test::source_path(std::string("scenarios/") + name + ".toml")), "mpc");
}

TEST(PaperFigures, DefaultMpcMeetsTable1Depth) {
  const ExperimentResult r = mpc_run("depth");
  ASSERT_EQ(r.outputs.size(), 1u);
  const StepMetrics& m = r.outputs[0].m;
  EXPECT_LE(m.overshoot_pct, 3.2);
  EXPECT_LE(*m.rise_time_s, 11.0);
  EXPECT_LE(*m.settling_time_s, 22.0);
  EXPECT_LE(m.steady_state_error_pct, 0.01);  // "0" in the paper
}

TEST(PaperFigures, DefaultMpcMeetsTable2Heading) {
  const ExperimentResult r = mpc_run("heading");
  const StepMetrics& m = r.outputs.at(0).m;
  EXPECT_LE(m.overshoot_pct, 2.8);
  EXPECT_LE(*m.rise_time_s, 39.0);
  EXPECT_LE(*m.settling_time_s, 60.0);
  EXPECT_LE(m.steady_state_error_pct, 0.7);
}

TEST(PaperFigures, DefaultMpcHoversWithAtMostOnePercentOvershootOnEveryAxis) {
  const ExperimentResult r = mpc_run("hover");
  ASSERT_EQ(r.outputs.size(), 4u);
  for (const OutputMetrics& o : r.outputs) {
    EXPECT_LE(o.m.overshoot_pct, 1.0) << kOutputNames[o.output];
    EXPECT_LE(o.m.steady_state_error_pct, 0.01) << kOutputNames[o.output];
  }
}

TEST(Scenario, CurrentNoiseAndFaultAreRead) {
  const std::string path = (std::filesystem::temp_directory_path() / "uuvmpc-scenario-full.toml").string();
  std::ofstream(path) << "name = \"x\"\nvehicle = \"" << test::source_path("vehicles/jiaolong.toml") << "\"\n"
                      << "duration = 30.0\nsample_time = 0.5\n[reference]\n[[reference.step]]\ntime = 1.0\n"
                      << "value = [1.0, 0.0, 0.0, 90.0]\n[disturbance]\ncurrent = [0.1, 0.0, 0.0]\n"
                      << "current_after = [0.2, 0.1, 0.0]\ncurrent_step_time = 10.0\nnoise_std = [0.01, 0.01, 0.01, 0.5]\n"
                      << "seed = 7\n[disturbance.fault]\ndof = \"yaw\"\ntime = 5.0\nefficiency = 0.5\n";
  const Scenario sc = io::load_scenario(path);
  EXPECT_NEAR(sc.reference.steps.at(0).value[3], std::numbers::pi / 2, 1e-15);  // degrees in the file
  EXPECT_NEAR(sc.plant.disturbance.noise_std[3], 0.5 * std::numbers::pi / 180, 1e-15);
  EXPECT_EQ(sc.plant.disturbance.current.at(11.0), Current(0.2, 0.1, 0.0));
  EXPECT_EQ(sc.plant.disturbance.fault.dof, 3);
  EXPECT_EQ(sc.evaluated_outputs, (std::vector<int>{0, 3}));  // the outputs whose reference steps
}

struct BadScenario {
  const char* from;
  const char* to;
  const char* expected;
  const char* name;  // test name suffix
};

class BadScenarioFile : public ::testing::TestWithParam<BadScenario> {};

TEST_P(BadScenarioFile, IsRefusedNamingFileAndKey) {
  std::ifstream in(test::source_path("scenarios/depth.toml"));
  std::string text{std::istreambuf_iterator<char>(in), {}};
  text = std::regex_replace(text, std::regex("\nvehicle = \"\\.\\./"), "\nvehicle = \"" + test::source_path("") + "/");
  const std::string from = GetParam().from;
  const auto pos = text.find(from);
  ASSERT_NE(pos, std::string::npos) << from;
  text.replace(pos, from.size(), GetParam().to);
  // One file per case: ctest runs the tests as parallel processes.
  std::string id = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::replace(id.begin(), id.end(), '/', '_');
  const auto dir = std::filesystem::temp_directory_path() / ("uuvmpc-bad-scenario-" + id);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "uuvmpc-bad-scenario.toml").string();
  std::ofstream(path) << text;
  try {
    (void)io::load_scenario(path);
    FAIL() << "accepted";
  } catch (const io::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("uuvmpc-bad-scenario.toml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(GetParam().expected), std::string::npos) << msg;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadScenarioFile,
    ::testing::Values(BadScenario{"duration = 120.0", "duration = -1.0", "key 'duration': must be in (0, 1e+06]",
                                  "negative_duration"},
                      BadScenario{"duration = 120.0", "", "key 'duration': is required", "missing_duration"},
                      BadScenario{"sample_time = 0.5", "sample_time = 0.0", "key 'sample_time': must be in (0, 60]",
                                  "zero_sample_time"},
                      BadScenario{"controller = \"mpc\"", "controller = \"pd\"", "key 'controller': must be one of mpc",
                                  "unknown_controller"},
                      BadScenario{"final_window = 20.0", "final_window = 20.0\nwindow = 3",
                                  "unknown key 'metrics.window'", "unknown_metrics_key"},
                      BadScenario{"outputs = [\"zeta\"]", "outputs = [\"depth\"]",
                                  "key 'metrics.outputs[0]': must be one of xi, eta, zeta, psi (got \"depth\")",
                                  "unknown_output"},
                      BadScenario{"time = 0.0", "time = nan", "key 'reference.step[0].time': must be a finite number",
                                  "nan_step_time"},
                      BadScenario{"value = [0.0, 0.0, 1.0, 0.0]", "value = [0.0, 1.0]",
                                  "key 'reference.step[0].value': must be an array of 4", "short_step_value"},
                      BadScenario{"[mpc]\n", "[mpc]\nNc = 50\nNp = 10\n", "key 'mpc.Nc': must be <= Np",
                                  "mpc_nc_above_np"},
                      BadScenario{"[metrics]", "[pid]\nkp = [1.0, -1.0, 1.0, 1.0]\n[metrics]",
                                  "key 'pid.kp[1]': must be >= 0", "negative_pid_gain"},
                      BadScenario{"vehicle = \"", "vehicle = \"/nonexistent/", "key 'vehicle': /nonexistent/",
                                  "missing_vehicle_file"}),
    test::NameMemberParamName());

}  // namespace
}  // namespace uuvmpc
