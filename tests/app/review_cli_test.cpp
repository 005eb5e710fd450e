// `uuvmpc review SCENARIO [--controller C] [--json]`: the JSON it promises, its prediction of the
// thrust noise against `uuvmpc run` of the same scenario held at one point (within x 1.5), its
// warnings, and its refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/csv_columns.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"

namespace uuvmpc {
namespace {

/// Jiao-long held at (0, 0, 10 m, 0) for 600 s with the sensors of a real vehicle: USBL fixes at
/// 1 Hz, 1 s late, a 10 Hz pressure depth and compass, a 5 Hz DVL and a gyro (the shipped
/// scenarios/station-hold-sensors.toml).
std::string held_scenario() { return test::source_path("scenarios/station-hold-sensors.toml"); }

nlohmann::json review_json(const std::string& args) {
  const test::CliRun r = test::run("review " + args + " --json");
  EXPECT_EQ(r.status, 0) << r.out;
  return nlohmann::json::parse(r.out);
}

TEST(ReviewCli, JsonHasThePromisedFields) {
  const nlohmann::json j = review_json(test::source_path("scenarios/hover.toml"));
  ASSERT_TRUE(j.contains("closed_loop"));
  EXPECT_LT(j["closed_loop"]["max_pole_magnitude"].get<double>(), 1.0);
  ASSERT_GT(j["closed_loop"]["poles"].size(), 8u);
  for (const auto& p : j["closed_loop"]["poles"]) {
    ASSERT_EQ(p.size(), 2u);
    EXPECT_LE(std::hypot(p[0].get<double>(), p[1].get<double>()), j["closed_loop"]["max_pole_magnitude"].get<double>() + 1e-12);
  }
  for (const char* t : {"Tx", "Ty", "Tz", "Mz"}) {
    ASSERT_TRUE(j["thrust_noise_std"].contains(t)) << t;
    EXPECT_GE(j["thrust_noise_std"][t].get<double>(), 0.0) << t;
    EXPECT_TRUE(j["thrust_noise_fraction_of_range"].contains(t)) << t;
  }
  EXPECT_TRUE(j["warnings"].is_array());
  for (const char* d : {"surge", "sway", "heave", "yaw"}) EXPECT_TRUE(j["margins"].contains(d)) << d;
  EXPECT_EQ(j["mpc"]["Np"].get<int>(), 40);
}

class ReviewAgainstRun : public ::testing::TestWithParam<const char*> {};

// The predicted thrust noise against the run of the same scenario (delivered thrust, from 100 s
// on): within x 1.5 either way on every DOF, for both model-based controllers.
TEST_P(ReviewAgainstRun, PredictedThrustNoiseWithinOneAndAHalf) {
  const std::string scenario = held_scenario();
  const nlohmann::json j = review_json(scenario + " --controller " + GetParam());
  const std::string out =
      (std::filesystem::path(test::write_temp(".keep", "")).parent_path() / (std::string("held-") + GetParam())).string();
  const test::CliRun r = test::run("run " + scenario + " --controller " + GetParam() + " --no-plots --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto columns = test::read_csv_columns(out + "/trajectory.csv");
  const auto& t = columns.at("t");
  for (const char* name : {"Tx", "Ty", "Tz", "Mz"}) {
    const auto& y = columns.at(name);
    double sum = 0.0, sq = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] < 100.0) continue;
      sum += y[k];
      sq += y[k] * y[k];
      ++n;
    }
    const double sd = std::sqrt(sq / n - (sum / n) * (sum / n));
    const double predicted = j["thrust_noise_std"][name].get<double>();
    std::printf("%s %s: predicted %.3g, simulated %.3g\n", GetParam(), name, predicted, sd);
    EXPECT_LT(predicted / sd, 1.5) << name;
    EXPECT_GT(predicted / sd, 1.0 / 1.5) << name;
  }
  // Held at one point, the noise alone drives no thruster near its limit: every delivered thrust
  // of the holding phase within half the limit (vehicles/jiaolong.toml: 3490 N, 870 N, 1750 N,
  // 2790 N m; measured peaks are below 15 % of it).
  const double limit[] = {3490.0, 870.0, 1750.0, 2790.0};
  int i = 0;
  for (const char* name : {"Tx", "Ty", "Tz", "Mz"}) {
    const auto& y = columns.at(name);
    double peak = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] >= 100.0) peak = std::max(peak, std::abs(y[k]));
    }
    EXPECT_LT(peak, 0.5 * limit[i++]) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(Controllers, ReviewAgainstRun, ::testing::Values("mpc", "lqr"),
                         [](const ::testing::TestParamInfo<const char*>& p) { return std::string(p.param); });

TEST(ReviewCli, WarnsInPlainWords) {
  // A horizon shorter than the braking time.
  const nlohmann::json a = review_json(test::source_path("scenarios/hover.toml") + " --set mpc.Np=10");
  bool horizon = false;
  for (const auto& w : a["warnings"]) horizon = horizon || w.get<std::string>().find("braking time") != std::string::npos;
  EXPECT_TRUE(horizon) << a["warnings"].dump();
  // Noisy fixes with the output weights given (no noise budget): the thrust chatters.
  const nlohmann::json b = review_json(test::source_path("scenarios/hover.toml") +
                                       " --set 'disturbance.noise_std=[0.2,0.2,0.02,0.5]' --set 'mpc.Q=[1,1,1,16]'");
  bool noise = false;
  for (const auto& w : b["warnings"]) noise = noise || w.get<std::string>().find("the sensor noise makes") != std::string::npos;
  EXPECT_TRUE(noise) << b["warnings"].dump();
  EXPECT_GT(b["thrust_noise_fraction_of_range"]["Tx"].get<double>(), 0.1);
  // The text form prints the same warnings.
  const test::CliRun text = test::run("review " + test::source_path("scenarios/hover.toml") + " --set mpc.Np=10");
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("WARNING: the horizon Np Ts = 5 s"), std::string::npos) << text.out;
}

TEST(ReviewCli, RefusesWhatItCannotReview) {
  const test::CliRun pid = test::run("review " + test::source_path("scenarios/hover.toml") + " --controller pid");
  EXPECT_EQ(pid.status, 2);
  EXPECT_NE(pid.out.find("uuvmpc: error: --controller: \"pid\" has neither a model nor an estimator to review (use mpc or lqr)"),
            std::string::npos)
      << pid.out;
  // The help lists only what review takes (it listed pid and fuzzy-pid, then refused them).
  const test::CliRun help = test::run("review --help");
  EXPECT_NE(help.out.find("--controller TEXT:{mpc,lqr}"), std::string::npos) << help.out;
  const test::CliRun other = test::run("review " + test::source_path("scenarios/hover.toml") + " --controller foo");
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.out.find("uuvmpc: error: --controller: must be mpc or lqr (got \"foo\")"), std::string::npos) << other.out;
  // The scenario's own controller (no --controller): the file's key is named, and the option.
  const std::string hover = test::source_path("scenarios/hover.toml");
  const test::CliRun own = test::run("review " + hover + " --set controller=pid");
  EXPECT_EQ(own.status, 2);
  EXPECT_NE(own.out.find(hover + ": key 'controller': review looks at a model-based controller and its estimator; "
                                 "\"pid\" has neither (give --controller mpc or --controller lqr)"),
            std::string::npos)
      << own.out;
  const test::CliRun missing = test::run("review /nonexistent.toml");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.out.find("/nonexistent.toml: no such file"), std::string::npos) << missing.out;
  const test::CliRun bad = test::run("review " + test::source_path("scenarios/hover.toml") + " --set mpc.Np=401");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("key 'mpc.Np'"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace uuvmpc
