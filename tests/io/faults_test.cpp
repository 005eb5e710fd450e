// Faults that never leak NaN: scripted sensor faults ([[disturbance.sensor_fault]]) with every
// controller, vehicles and scenarios the plant cannot integrate (refused by key, or stopped with a
// message saying when and why), and runs too large to log (refused before memory is asked for).
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "support/temp_files.hpp"
#include "support/test_names.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

/// scenarios/depth.toml's experiment (0 -> 1 m) over 60 s with extra TOML appended; as that
/// file, in open water ([plant] free_surface = false; extra may add keys to [plant]).
std::string depth_scenario(const std::string& extra, const std::string& vehicle = "") {
  const std::string v = vehicle.empty() ? test::source_path("vehicles/jiaolong.toml") : vehicle;
  const std::string plant = "[plant]\nfree_surface = false\n";
  const bool extra_plant = extra.rfind("[plant]\n", 0) == 0;
  return "name = \"depth-faults\"\nvehicle = \"" + v +
         "\"\nduration = 60.0\nsample_time = 0.5\n" + (extra_plant ? plant + extra.substr(8) : plant) +
         "[reference]\n[[reference.step]]\ntime = 0.0\nvalue = [0.0, 0.0, 1.0, 0.0]\n" + (extra_plant ? "" : extra);
}

struct FaultCase {
  std::string name;
  std::string controller;
  std::string kind;
  std::string output;
};

class SensorFaults : public ::testing::TestWithParam<FaultCase> {};

// A 5 s fault from t = 20 s: ten samples. Every controller predicts or holds through it: the
// plant state and every command stay finite and within the limits, every faulted sample is
// flagged (invalid_outputs, a usable status, never invalid_input), the run counts the samples,
// and the depth step still ends at its target.
TEST_P(SensorFaults, AreFlaggedHeldOrPredictedAndNeverLeakNaN) {
  const FaultCase& c = GetParam();
  const std::string value = c.kind == "jump" ? "value = 10.0\n" : "";
  const std::string path = test::write_temp(
      "scenario.toml", depth_scenario("[[disturbance.sensor_fault]]\nkind = \"" + c.kind + "\"\ntime = 20.0\n"
                                      "duration = 5.0\noutput = \"" + c.output + "\"\n" + value));
  const Scenario sc = io::load_scenario(path);
  ASSERT_EQ(sc.plant.disturbance.sensor_faults.size(), 1u);
  const ExperimentResult r = run_experiment(sc, c.controller);
  const ThrusterLimits& lim = sc.vehicle.thrusters;
  int faulted = 0;
  for (const LoggedSample& s : r.loop.samples) {
    ASSERT_TRUE(s.x.allFinite()) << "t = " << s.t;
    ASSERT_TRUE(s.command.allFinite()) << "t = " << s.t;
    ASSERT_TRUE((s.command.array() <= lim.max.array() + 1e-6).all() &&
                (s.command.array() >= lim.min.array() - 1e-6).all())
        << "t = " << s.t;
    const bool in_window = s.t >= 20.0 - 1e-9 && s.t < 25.0 - 1e-9;
    EXPECT_EQ(s.sensor_fault != 0, in_window && &s != &r.loop.samples.back()) << "t = " << s.t;
    if (s.sensor_fault != 0) {
      ++faulted;
      EXPECT_NE(s.info.invalid_outputs, 0) << "t = " << s.t;
      EXPECT_TRUE(usable(s.info.status)) << "t = " << s.t << ": " << to_string(s.info.status);
    }
  }
  EXPECT_EQ(faulted, 10);
  EXPECT_EQ(r.loop.sensor_fault_samples, 10);
  EXPECT_EQ(r.loop.sensor_fault_samples_by_output[2], 10);
  EXPECT_EQ(r.loop.count(StepStatus::kInvalidInput), 0);
  EXPECT_GT(r.loop.count(StepStatus::kMeasurementFault), 0);
  const nlohmann::json j = io::experiment_to_json(r);
  EXPECT_EQ(j["sensor_faults"]["samples"], 10);
  EXPECT_EQ(j["step_status"]["measurement_fault"], r.loop.count(StepStatus::kMeasurementFault));
  const auto samples = io::trajectory_samples(r.loop);
  int flagged = 0;
  for (const auto& s : samples) flagged += s.sensor_fault != 0;
  EXPECT_EQ(flagged, 10);
  // Still at the target: within 2 % of the 1 m step at the end.
  EXPECT_NEAR(r.loop.samples.back().x[6], 1.0, 0.02);
}

std::vector<FaultCase> fault_cases() {
  std::vector<FaultCase> out;
  for (const char* ctl : {"mpc", "pid", "fuzzy-pid", "lqr"}) {
    for (const char* kind : {"nan", "dropout", "frozen", "jump"}) {
      out.push_back({test::test_name(std::string(ctl) + "_" + kind + "_zeta"), ctl, kind, "zeta"});
    }
    out.push_back({test::test_name(std::string(ctl) + "_dropout_all"), ctl, "dropout", "all"});
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(EveryControllerAndKind, SensorFaults, ::testing::ValuesIn(fault_cases()),
                         test::NameMemberParamName{});

void expect_refused(const std::string& text, const std::string& pattern) {
  const std::string path = test::write_temp("scenario.toml", text);
  try {
    (void)io::load_scenario(path);
    ADD_FAILURE() << "accepted; expected /" << pattern << "/";
  } catch (const io::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_TRUE(std::regex_search(what, std::regex(pattern))) << what << "\n  expected /" << pattern << "/";
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(SensorFaultFile, BadTablesAreRefusedByKey) {
  const std::string f = "[[disturbance.sensor_fault]]\n";
  expect_refused(depth_scenario(f + "kind = \"glitch\"\ntime = 1.0\nduration = 1.0\n"),
                 R"(key 'disturbance\.sensor_fault\[0\]\.kind')");
  expect_refused(depth_scenario(f + "kind = \"nan\"\nduration = 1.0\n"), R"(disturbance\.sensor_fault\[0\]\.time)");
  expect_refused(depth_scenario(f + "kind = \"nan\"\ntime = 1.0\nduration = 0.0\n"),
                 R"(key 'disturbance\.sensor_fault\[0\]\.duration': must be in \(0, 1e\+09\])");
  expect_refused(depth_scenario(f + "kind = \"jump\"\ntime = 1.0\nduration = 1.0\n"),
                 R"(key 'disturbance\.sensor_fault\[0\]\.value': must be a non-zero offset)");
  expect_refused(depth_scenario(f + "kind = \"nan\"\ntime = 1.0\nduration = 1.0\noutput = \"depth\"\n"),
                 R"(sensor_fault\[0\]\.output)");
  expect_refused(depth_scenario(f + "kind = \"nan\"\ntime = 70.0\nduration = 1.0\n"),
                 R"(sensor_fault\[0\]\.time': must be < duration)");
  expect_refused(depth_scenario(f + "kind = \"nan\"\ntime = 1.0\nduration = 1.0\nvalu = 2\n"),
                 R"(did you mean 'value')");
}

// A thruster lag faster than the plant's RK4 can integrate at its dt: refused, the limit named.
TEST(PlantLimits, ThrusterTimeConstantBelowTheStabilityLimitIsRefused) {
  std::string v = test::read_file(test::source_path("vehicles/jiaolong.toml"));
  v = std::regex_replace(v, std::regex(R"(time_constant = [0-9.]+)"), "time_constant = 0.003");
  const std::string vehicle = test::write_temp("fast-thrusters.toml", v);
  expect_refused(depth_scenario("", vehicle), R"(key 'plant\.dt': must be <= 2\.5 x .*time_constant = 0\.003 s)");
  // A smaller dt, or no lag, is fine.
  const std::string ok = test::write_temp("ok.toml", depth_scenario("[plant]\ndt = 0.005\n", vehicle));
  EXPECT_NO_THROW((void)io::load_scenario(ok));
  const std::string no_lag = test::write_temp("no-lag.toml", depth_scenario("[plant]\nthruster_lag = false\n", vehicle));
  EXPECT_NO_THROW((void)io::load_scenario(no_lag));
}

TEST(PlantLimits, ExtremeCurrentIsRefused) {
  expect_refused(depth_scenario("[disturbance]\ncurrent = [1e6, 0.0, 0.0]\n"),
                 R"(key 'disturbance\.current': must be finite and in \[-20, 20\] m/s)");
}

// Stiff damping (Yvv = -1e308) with some sway would need more RK4 sub-steps than the plant takes:
// the run stops at that step with a SettingError (exit 2 of `uuvmpc run`) that says when and why.
TEST(PlantLimits, DivergingPlantStopsTheRunSayingWhenAndWhy) {
  std::string v = test::read_file(test::source_path("vehicles/jiaolong.toml"));
  v = std::regex_replace(v, std::regex(R"(\nYvv = [-0-9.e]+)"), "\nYvv = -1e308");
  const std::string vehicle = test::write_temp("stiff.toml", v);
  const std::string path =
      test::write_temp("scenario.toml", depth_scenario("[initial]\nvelocity = [0.0, 0.1, 0.0, 0.0]\n", vehicle));
  const Scenario sc = io::load_scenario(path);
  for (const char* ctl : {"mpc", "pid", "fuzzy-pid", "lqr"}) {
    try {
      (void)run_experiment(sc, ctl);
      ADD_FAILURE() << ctl << ": the run did not stop";
    } catch (const SettingError& e) {
      EXPECT_EQ(e.key(), "plant.dt") << ctl;
      // The plant refuses the step that would need more than 1000 RK4 sub-steps, at its time.
      EXPECT_NE(std::string(e.what()).find("became too stiff to integrate at t = 0 s"), std::string::npos)
          << ctl << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("more than 1000 RK4 sub-steps of dt = 0.01 s"), std::string::npos)
          << ctl << ": " << e.what();
    }
  }
}

// Memory a run needs is checked before it is asked for: 1.2e11 samples are refused by key.
TEST(RunSize, RunsTooLargeToLogAreRefusedBeforeAllocating) {
  expect_refused(std::regex_replace(depth_scenario("[plant]\ndt = 1e-9\n"), std::regex("sample_time = 0.5"),
                                    "sample_time = 1e-9"),
                 R"(key 'duration': duration / sample_time = 60 / 1e-09 s = 6e\+10 samples: at most 2e\+06)");
  // 10^6 s at Ts = 0.5 s is 2e6 samples: the largest run accepted.
  const std::string ok = test::write_temp(
      "long.toml", std::regex_replace(depth_scenario(""), std::regex("duration = 60.0"), "duration = 1e6"));
  EXPECT_NO_THROW((void)io::load_scenario(ok));
  EXPECT_THROW(check_run_size(1e6, 0.4, 0.01), SettingError);
  EXPECT_THROW(check_run_size(1e6, 1.0, 1e-4), SettingError);  // 1e10 plant steps
  EXPECT_NO_THROW(check_run_size(120.0, 0.5, 0.01));
}

}  // namespace
}  // namespace uuvmpc
