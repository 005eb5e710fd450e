// One error class for every bad input: malformed vehicle and scenario files (wrong types, NaN and
// infinity, number overflow, sizes, empty files, binary garbage, keys with control characters,
// dynamics the plant cannot integrate, runs too large to log) exit with status 2 and one line
// that names the file; exit status 1 is reserved for internal errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/temp_files.hpp"
#include "support/test_names.hpp"
#include "support/test_paths.hpp"

namespace uuvmpc {
namespace {

struct BadText {
  std::string name;
  std::string text;      ///< the file's text, or a substitution "KEY=>VALUE" on the shipped file
  std::string expected;  ///< regex the message must match
};

/// Replaces the first `key = ...` line of `base` by `key = value`.
std::string with_value(std::string base, const std::string& key, const std::string& value) {
  return std::regex_replace(base, std::regex("\n" + key + " = [^\n#]*"), "\n" + key + " = " + value,
                            std::regex_constants::format_first_only);
}

void expect_one_line_exit_2(const test::CliRun& r, const std::string& file, const std::string& expected) {
  EXPECT_EQ(r.status, 2) << r.out;
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "not one line: " << r.out;
  EXPECT_NE(r.out.find(file), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("internal error"), std::string::npos) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(expected))) << r.out << "  expected /" << expected << "/";
}

std::string jiaolong() { return test::read_file(test::source_path("vehicles/jiaolong.toml")); }

class BadVehicleFile : public ::testing::TestWithParam<BadText> {};

TEST_P(BadVehicleFile, ExitsTwoWithOneLineNamingTheFile) {
  const std::string path = test::write_temp("vehicle.toml", GetParam().text);
  expect_one_line_exit_2(test::run("vehicle " + path), path, GetParam().expected);
}

std::vector<BadText> bad_vehicles() {
  const std::string j = jiaolong();
  return {
      {"empty", "", "key 'name'"},
      {"binary", std::string("\x00\xff\xfe\x01\x02name", 9), "TOML syntax error"},
      {"wrong_type", with_value(j, "length", "\"long\""), "key 'body.length'"},
      {"nan", with_value(j, "length", "nan"), "key 'body.length'"},
      {"inf", with_value(j, "mass", "inf"), "key 'body.mass'"},
      {"float_overflow", with_value(j, "mass", "1e400"), "body.mass|TOML syntax error"},
      {"integer_overflow", with_value(j, "mass", "99999999999999999999999"), "TOML syntax error|body.mass"},
      {"size", with_value(j, "max", "[3490.0, 870.0]"), "key 'thrusters.max'"},
      {"duplicate", j + "\n[body]\nmass = 1.0\n", "TOML syntax error"},
      {"newline_in_key", j + "\n\"bad\\nkey\" = 1\n", "unknown key 'thruster\\[6\\]\\.bad\\?key'"},  // the file ends with its 7th [[thruster]]
      {"negative_added_mass", with_value(j, "Xudot", "6800.0"), "key 'hydrodynamics.Xudot'"},
      {"height_zero", with_value(j, "height", "0.0"), "key 'body.height': must be > 0 \\(got 0\\)"},
      {"height_nan", with_value(j, "height", "nan"), "key 'body.height': must be a finite number > 0"},
  };
}

INSTANTIATE_TEST_SUITE_P(Cases, BadVehicleFile, ::testing::ValuesIn(bad_vehicles()), test::NameMemberParamName{});

/// scenarios/depth.toml with its vehicle given absolutely, optionally another vehicle, plus text.
std::string depth(const std::string& replace_from = "", const std::string& replace_to = "",
                  const std::string& vehicle = "") {
  std::string s = test::read_file(test::source_path("scenarios/depth.toml"));
  const std::string v = vehicle.empty() ? test::source_path("vehicles/jiaolong.toml") : vehicle;
  s = std::regex_replace(s, std::regex("vehicle = \"[^\"]*\""), "vehicle = \"" + v + "\"");
  if (!replace_from.empty()) s = std::regex_replace(s, std::regex(replace_from), replace_to);
  return s;
}

class BadScenarioFile : public ::testing::TestWithParam<BadText> {};

TEST_P(BadScenarioFile, ExitsTwoWithOneLineNamingTheFile) {
  std::string text = GetParam().text;
  // Vehicles made on the fly: "VEHICLE:key=value" puts a modified Jiao-long beside the scenario.
  if (text.rfind("VEHICLE:", 0) == 0) {
    const auto eq = text.find('=');
    const std::string key = text.substr(8, eq - 8), value = text.substr(eq + 1);
    const std::string vehicle = test::write_temp("vehicle.toml", with_value(jiaolong(), key, value));
    text = depth("", "", vehicle);
  }
  const std::string path = test::write_temp("scenario.toml", text);
  const std::string out = (std::filesystem::path(path).parent_path() / "out").string();
  expect_one_line_exit_2(test::run("run " + path + " --no-plots --out " + out), path, GetParam().expected);
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(out) / "trajectory.csv"));  // no partial output
}

std::vector<BadText> bad_scenarios() {
  return {
      {"empty", "", "key 'name'"},
      {"binary", std::string("\x01\x02\xff\xfe", 4), "TOML syntax error"},
      {"duration_nan", depth("duration = 120.0", "duration = nan"), "key 'duration'"},
      {"duration_overflow", depth("duration = 120.0", "duration = 1e400"), "key 'duration'|TOML syntax error"},
      {"duration_type", depth("duration = 120.0", "duration = \"long\""), "key 'duration'"},
      {"tiny_sample_time", std::regex_replace(depth("sample_time = 0.5", "sample_time = 1e-9"),
                                              std::regex("free_surface = false"), "free_surface = false\ndt = 1e-9"),
       "key 'duration': duration / sample_time = 120 / 1e-09 s = 1.2e\\+11 samples"},
      {"reference_size", depth("value = \\[0.0, 0.0, 1.0, 0.0\\]", "value = [0.0, 1.0]"), "reference.step\\[0\\].value"},
      {"current", depth("\\[metrics\\]", "[disturbance]\ncurrent = [1e6, 0.0, 0.0]\n[metrics]"),
       "key 'disturbance.current': must be finite and in \\[-20, 20\\] m/s"},
      {"thruster_lag", "VEHICLE:time_constant=0.003", "key 'plant.dt': must be <= 2.5 x"},
      {"height_negative", "VEHICLE:height=-1.0", "key 'body.height': must be > 0 \\(got -1\\)"},
      {"free_surface_type", depth("free_surface = false", "free_surface = 0"),
       "key 'plant.free_surface': must be true or false"},
      {"sensors_key", depth("\\[metrics\\]", "[sensors.dvl]\nenabeld = true\n[metrics]"), "sensors\\.dvl\\.enabeld"},
      {"sensors_noise_range", depth("\\[metrics\\]", "[sensors.dvl]\nenabled = true\nnoise_std = [0.01, -0.01, 0.01]\n[metrics]"),
       "key 'sensors\\.dvl\\.noise_std"},
      {"sensors_every", depth("\\[metrics\\]", "[sensors.gyro]\nenabled = true\nevery = 0\n[metrics]"),
       "key 'sensors\\.gyro\\.every'"},
      {"band_negative", depth("final_window = 20.0", "final_window = 20.0\nband = {zeta = -0.03}"),
       "key 'metrics\\.band\\.zeta': must be > 0 \\(got -0\\.03\\)"},
      {"band_nan", depth("final_window = 20.0", "final_window = 20.0\nband = {psi_deg = nan}"),
       "key 'metrics\\.band\\.psi_deg': must be a finite number"},
      {"band_unknown_key", depth("final_window = 20.0", "final_window = 20.0\nband = {zeta_m = 0.03}"),
       "unknown key 'metrics\\.band\\.zeta_m' \\(did you mean 'zeta'\\?\\)"},
  };
}

INSTANTIATE_TEST_SUITE_P(Cases, BadScenarioFile, ::testing::ValuesIn(bad_scenarios()), test::NameMemberParamName{});

// Yvv = -1e308 with some initial sway: the plant diverges in the first sample. Exit 2, saying
// when and why (it was exit 1, "y[1] is not finite"), for every controller.
TEST(StiffVehicle, DivergingPlantExitsTwoSayingWhenAndWhy) {
  const std::string vehicle = test::write_temp("stiff.toml", with_value(jiaolong(), "Yvv", "-1e308"));
  const std::string path = test::write_temp(
      "scenario.toml", depth("\\[initial\\]", "[initial]\nvelocity = [0.0, 0.1, 0.0, 0.0]", vehicle));
  for (const char* ctl : {"mpc", "pid", "fuzzy-pid", "lqr"}) {
    const std::string out = (std::filesystem::path(path).parent_path() / ctl).string();
    const test::CliRun r = test::run("run " + path + " --no-plots --controller " + ctl + " --out " + out);
    expect_one_line_exit_2(r, path, "(key 'plant.dt': the vehicle's damping became too stiff to integrate at "
                                    "t = 0 s .*more than 1000 RK4 sub-steps|key 'vehicle': the [a-z-]+ controller cannot)");
  }
}

}  // namespace
}  // namespace uuvmpc
