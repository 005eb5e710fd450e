// metrics.json's "warnings": a run whose steps are mostly numerical_error or qp_fallback says so.
#include <array>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <regex>
#include <string>

#include "support/cli.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/report.hpp"

namespace uuvmpc {
namespace {

ExperimentResult run_with(int ok, int fallback, int numerical) {
  ExperimentResult r;
  r.scenario = "depth";
  r.controller = "mpc";
  r.loop.status_counts[static_cast<int>(StepStatus::kOk)] = ok;
  r.loop.status_counts[static_cast<int>(StepStatus::kQpFallback)] = fallback;
  r.loop.status_counts[static_cast<int>(StepStatus::kNumericalError)] = numerical;
  return r;
}

TEST(RunWarnings, HealthyRunHasAnEmptyWarningsArray) {
  const ExperimentResult r = run_with(90, 5, 5);
  EXPECT_TRUE(io::experiment_warnings(r).empty());
  const nlohmann::json j = io::experiment_to_json(r);
  ASSERT_TRUE(j.contains("warnings"));
  EXPECT_TRUE(j["warnings"].is_array());
  EXPECT_TRUE(j["warnings"].empty());
}

TEST(RunWarnings, MostStepsNumericalErrorOrFallbackIsAWarning) {
  const ExperimentResult r = run_with(40, 30, 31);
  const auto w = io::experiment_warnings(r);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("numerical_error or qp_fallback in 61 of 101 steps"), std::string::npos) << w[0];
  const nlohmann::json j = io::experiment_to_json(r);
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_EQ(j["warnings"][0], w[0]);
}

TEST(RunWarnings, ExactlyHalfIsNotMost) {
  // Half the steps falling back is not "most", but it is more than 5 %: that warning, with its cause.
  const auto w = io::experiment_warnings(run_with(50, 50, 0));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("fell back to the exact solver in 50 of 100 steps (50 %)"), std::string::npos) << w[0];
  EXPECT_EQ(io::experiment_warnings(run_with(49, 0, 51)).size(), 1u);
}

// More than 5 % of the steps falling back names the likely cause: a DOF at its limit, or the
// sensor noise in the thrust; up to 5 % is quiet.
TEST(RunWarnings, FallbacksBeyondFivePercentNameTheLikelyCause) {
  EXPECT_TRUE(io::experiment_warnings(run_with(95, 5, 0)).empty());
  ExperimentResult saturated = run_with(90, 10, 0);
  saturated.dof[1].saturated = true;
  const auto w1 = io::experiment_warnings(saturated);
  ASSERT_GE(w1.size(), 1u);
  EXPECT_NE(w1[0].find("sway thrust Ty sits at its limit"), std::string::npos) << w1[0];
  ExperimentResult noisy = run_with(90, 10, 0);
  noisy.final_window_s = 20.0;
  noisy.dof_limit = Vec4(1000.0, 1000.0, 1000.0, 1000.0);
  for (int k = 0; k < 100; ++k) {
    LoggedSample s;
    s.t = 0.5 * k;
    s.command = Vec4(0.0, 0.0, k % 2 == 0 ? 300.0 : -300.0, 0.0);  // 30 % of the limit
    noisy.loop.samples.push_back(s);
  }
  const auto w2 = io::experiment_warnings(noisy);
  ASSERT_EQ(w2.size(), 1u);
  EXPECT_NE(w2[0].find("the sensor noise reaches the thrust (Tz varies by 30 %"), std::string::npos) << w2[0];
}

// Q = 1e308 makes every QP non-finite; the run still ends (exit 0) but says
// so on a WARNING line and in metrics.json.
TEST(RunWarnings, HugeOutputWeightEndsWithAWarning) {
  std::string s = test::read_file(test::source_path("scenarios/depth.toml"));
  s = std::regex_replace(s, std::regex("vehicle = \"[^\"]*\""),
                         "vehicle = \"" + test::source_path("vehicles/jiaolong.toml") + "\"");
  s = std::regex_replace(s, std::regex("duration = 120.0"), "duration = 20.0");
  s = std::regex_replace(s, std::regex("\n\\[mpc\\]\n"), "\n[mpc]\nQ = [1e308, 1e308, 1e308, 1e308]\n");
  const std::string path = test::write_temp("q-huge.toml", s);
  const std::string out = (std::filesystem::path(path).parent_path() / "out").string();
  const test::CliRun r = test::run("run " + path + " --no-plots --controller mpc --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("WARNING: numerical_error or qp_fallback in 40 of 40 steps"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(test::read_file(out + "/metrics.json"));
  ASSERT_FALSE(j["warnings"].empty());
  EXPECT_EQ(j["step_status"]["ok"], 0);
}

// A sustained demand beyond a limit and chatter are different warnings: the
// PID on the raw readings, held at one point with 0.2 m fixes, hits the sway limit 57 % of the
// time with a mean of a few newtons (chatter); the beam current holds the sway thrust at -870 N
// (sustained).
TEST(RunWarnings, ChatterIsNotASustainedDemand) {
  const std::string out = (std::filesystem::path(test::write_temp(".keep", "")).parent_path() / "warn-chatter").string();
  const test::CliRun chatter = test::run("run " + test::source_path("scenarios/station-hold-sensors.toml") +
                                         " --controller pid --set pid.navigation=raw --no-plots --out " + out);
  ASSERT_EQ(chatter.status, 0) << chatter.out;
  EXPECT_NE(chatter.out.find("WARNING: sway thrust Ty chatters"), std::string::npos) << chatter.out;
  EXPECT_EQ(chatter.out.find("sustained demand"), std::string::npos) << chatter.out;
  const nlohmann::json j = nlohmann::json::parse(test::read_file(out + "/metrics.json"));
  EXPECT_TRUE(j["thrust"]["Ty"]["chattering"].get<bool>());
  EXPECT_FALSE(j["thrust"]["Ty"]["saturated"].get<bool>());
  EXPECT_LT(std::abs(j["thrust"]["Ty"]["final_window_mean_command"].get<double>()), 0.1 * 870.0);
  const test::CliRun sustained = test::run("run " + test::source_path("scenarios/hover-beam-current.toml") +
                                           " --controller mpc --no-plots --out " + out + "-beam");
  ASSERT_EQ(sustained.status, 0) << sustained.out;
  EXPECT_NE(sustained.out.find("a sustained demand the thrust limits cannot meet"), std::string::npos) << sustained.out;
  EXPECT_EQ(sustained.out.find("chatters"), std::string::npos) << sustained.out;
}

// The same hold with the PID at its default, which reads the navigation filter once sensors are
// declared (pid.navigation = "auto"): no thrust chatters or sits at a limit, and the thrust's
// spread is a tenth of the raw readings' (measured: 50-82 N against 730-960 N per DOF).
TEST(RunWarnings, PidOnTheNavigationFilterDoesNotChatter) {
  const std::string dir = std::filesystem::path(test::write_temp(".keep", "")).parent_path().string();
  std::array<nlohmann::json, 2> j;
  for (int raw = 0; raw < 2; ++raw) {
    const std::string out = dir + (raw ? "/pid-raw" : "/pid-filter");
    const test::CliRun r = test::run("run " + test::source_path("scenarios/station-hold-sensors.toml") +
                                     " --controller pid --no-plots --out " + out + (raw ? " --set pid.navigation=raw" : ""));
    ASSERT_EQ(r.status, 0) << r.out;
    if (!raw) {
      EXPECT_EQ(r.out.find("WARNING"), std::string::npos) << r.out;
    }
    j[raw] = nlohmann::json::parse(test::read_file(out + "/metrics.json"));
  }
  for (const char* t : {"Tx", "Ty", "Tz", "Mz"}) {
    const auto& f = j[0]["thrust"][t];
    EXPECT_FALSE(f["chattering"].get<bool>()) << t;
    EXPECT_EQ(f["final_window_at_limit_pct"].get<double>(), 0.0) << t;
    EXPECT_LT(f["final_window_command_std"].get<double>(), 0.2 * j[1]["thrust"][t]["final_window_command_std"].get<double>()) << t;
  }
  ASSERT_TRUE(j[0].contains("estimation")) << "the filter's error is reported for the PID too";
  EXPECT_LT(j[0]["estimation"]["rms_error"]["xi"].get<double>(), 0.1);  // against 0.2 m fixes
  EXPECT_FALSE(j[1].contains("estimation"));
}

// Violations are counted against the limits the run uses: the thruster-level
// MPC on the small ROV drives its wrench beyond the per-DOF box (Tx peaks at 128 N against the
// box's 110 N, which its eight thrusters can deliver) while every thruster stays within its own
// limits: no violation and no warning (it reported 34 against the box before).
TEST(RunWarnings, ThrusterModesCountViolationsPerThruster) {
  const std::string out = (std::filesystem::path(test::write_temp(".keep", "")).parent_path() / "warn-thruster-mpc").string();
  const test::CliRun r = test::run("run " + test::source_path("scenarios/small-rov-hover.toml") +
                                   " --set actuation.mode=thruster-mpc --no-plots --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("violations\n"), std::string::npos);
  EXPECT_EQ(r.out.find("thrust-limit violations"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(test::read_file(out + "/metrics.json"));
  EXPECT_GT(j["thrust"]["Tx"]["peak"].get<double>(), 110.0);  // beyond the box, within the thrusters
  int thrusters = 0;
  for (const auto& [name, t] : j["actuation"]["thrusters"].items()) {
    EXPECT_EQ(t["limit_violations"], 0) << name;
    ++thrusters;
  }
  EXPECT_EQ(thrusters, 8);
  for (const char* d : {"Tx", "Ty", "Tz", "Mz"}) EXPECT_EQ(j["thrust"][d]["limit_violations"], 0) << d;
}

}  // namespace
}  // namespace uuvmpc
