// Vehicle files: primed and dimensional forms agree; every kind of bad input names file and key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <regex>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "support/test_names.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/model/dynamics.hpp"

namespace uuvmpc {
namespace {

using test::read_file;
using test::write_temp;

std::string jiaolong_text() { return read_file(test::source_path("vehicles/jiaolong.toml")); }

// Replaces the first line starting with `key =` by `replacement` (or deletes it if empty).
std::string replace_line(std::string text, const std::string& key, const std::string& replacement) {
  const std::regex re("(^|\\n)" + key + " = [^\\n]*");
  EXPECT_TRUE(std::regex_search(text, re)) << key;
  return std::regex_replace(text, re, "$1" + replacement, std::regex_constants::format_first_only);
}

std::string load_error(const std::string& text) {
  const std::string path = write_temp("bad.toml", text);
  try {
    io::load_vehicle(path);
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(VehicleFile, ShippedVehiclesLoad) {
  for (const char* f : test::kVehicleFiles) {
    const Vehicle v = io::load_vehicle(test::source_path(f));
    EXPECT_FALSE(v.name.empty());
    EXPECT_TRUE((v.thrusters.max.array() > 0).all());
    EXPECT_TRUE((v.thrusters.min.array() < 0).all());
  }
}

TEST(VehicleFile, JiaolongCarriesTheDataSheetValues) {
  const Vehicle v = io::load_vehicle(test::source_path("vehicles/jiaolong.toml"));
  EXPECT_EQ(v.mass, 22000.0);
  EXPECT_EQ(v.Iz, 9.25e4);
  EXPECT_EQ(v.hydro.Xudot, -6800.0);
  EXPECT_EQ(v.hydro.Nrr, -1.77e5);
  EXPECT_EQ(v.thrusters.max, Vec4(3490, 870, 1750, 2790));
  EXPECT_EQ(v.thrusters.time_constant, 0.3);
  EXPECT_FALSE(v.munk_moment);
  // Every value line carries a provenance tag.
  // (Up to the [[thruster]] entries: tests/io/thruster_file_test.cpp checks their tags.)
  const std::string text = jiaolong_text();
  std::istringstream lines(text.substr(0, text.find("[[thruster]]")));
  std::string line;
  const std::regex value_line("^[A-Za-z_]+ = [-0-9\\[]");
  int tagged = 0;
  while (std::getline(lines, line)) {
    if (std::regex_search(line, value_line) && line.rfind("min", 0) != 0) {
      EXPECT_TRUE(std::regex_search(line, std::regex("\\[(J|D|S|D\\]\\+\\[S)\\]"))) << line;
      ++tagged;
    }
  }
  EXPECT_EQ(tagged, 29);  // body 9, added mass 6, damping 12, thrust limit, lag
}

// The small ROV: its 6-DOF data, asymmetric heave box and declared sensors load in
// SI (the heading's noise in degrees in the file), and every value line before the [[thruster]]
// entries carries a provenance tag.
TEST(VehicleFile, SmallRovCarriesItsSensorsAndEveryValueIsTagged) {
  const Vehicle v = io::load_vehicle(test::source_path("vehicles/small-rov.toml"));
  EXPECT_EQ(v.mass, 30.0);
  EXPECT_LT(v.net_buoyancy, 0.0);  // trimmed slightly buoyant
  EXPECT_GT(v.Ix, 0.0);
  EXPECT_GT(v.Iy, 0.0);
  EXPECT_GT(v.zG, 0.0);
  EXPECT_EQ(v.thrusters.max, Vec4(110, 110, 160, 48));
  EXPECT_EQ(v.thrusters.min, Vec4(-110, -110, -200, -48));
  const SensorSuite& s = v.sensors;
  for (int k = 0; k < kSensorKinds; ++k) {
    EXPECT_TRUE(s.declared(static_cast<SensorKind>(k))) << kSensorNames[static_cast<std::size_t>(k)];
  }
  EXPECT_EQ(s.position.noise_std[0], 0.2);
  EXPECT_EQ(s.position.timing.rate, 1.0);
  EXPECT_EQ(s.position.timing.latency, 1.0);
  EXPECT_NEAR(s.heading.noise_std[0], 0.5 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_EQ(s.dvl.timing.rate, 5.0);
  EXPECT_EQ(s.gyro.noise_std[0], 0.001);
  const std::string text = read_file(test::source_path("vehicles/small-rov.toml"));
  std::istringstream lines(text.substr(0, text.find("[[thruster]]")));
  std::string line;
  const std::regex value_line("^[A-Za-z_]+ = [-0-9\\[]");
  int tagged = 0;
  while (std::getline(lines, line)) {
    if (std::regex_search(line, value_line)) {
      EXPECT_TRUE(std::regex_search(line, std::regex("\\[(P|D|S)\\]"))) << line;
      ++tagged;
    }
  }
  EXPECT_EQ(tagged, 45);  // body 9, added mass 6, damping 12, box 2, lag, sensors 15
}

// body.height (the free surface's hull): the file's value, or 0.5 x length when it gives none;
// `uuvmpc vehicle` prints the value used and whether the file gave it.
TEST(VehicleFile, HeightIsTheFilesOrHalfTheLength) {
  const Vehicle given = io::load_vehicle(test::source_path("vehicles/jiaolong.toml"));
  ASSERT_TRUE(given.height.has_value());
  EXPECT_EQ(given.hull_height(), 3.4);
  const Vehicle derived = io::load_vehicle(write_temp("no_height.toml", replace_line(jiaolong_text(), "height", "")));
  EXPECT_FALSE(derived.height.has_value());
  EXPECT_EQ(derived.hull_height(), 4.1);  // 0.5 x 8.2 m
  const nlohmann::json a = io::vehicle_to_json(given), b = io::vehicle_to_json(derived);
  EXPECT_EQ(a["body"]["height"], 3.4);
  EXPECT_EQ(a["body"]["height_given"], true);
  EXPECT_EQ(b["body"]["height"], 4.1);
  EXPECT_EQ(b["body"]["height_given"], false);
  for (const char* f : test::kVehicleFiles) {
    EXPECT_TRUE(io::load_vehicle(test::source_path(f)).height.has_value()) << f << " gives body.height";
  }
}

TEST(VehicleFile, PrimedAndDimensionalFormsGiveIdenticalDynamics) {
  const Vehicle dim = io::load_vehicle(test::source_path("vehicles/jiaolong.toml"));
  // Write the same vehicle in primed form (value / (1/2 rho L^n)).
  std::string text = replace_line(jiaolong_text(), "coefficients", "coefficients = \"primed\"");
  for (const HydroCoefficientInfo& c : kHydroCoefficients) {
    if (c.length_power == 0) continue;
    const double value = dim.hydro.*c.member;
    if (value == 0.0) continue;
    text = replace_line(text, c.key, fmt::format("{} = {:.17g}", c.key, value / primed_scale(dim, c.length_power)));
  }
  const Vehicle primed = io::load_vehicle(write_temp("primed.toml", text));
  const VehicleModel a(dim), b(primed);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    Vec8 x;
    for (int i = 0; i < 8; ++i) x[i] = U(rng);
    const Vec4 tau(1000 * U(rng), 500 * U(rng), 800 * U(rng), 900 * U(rng));
    const Vec8 fa = a.derivative(x, tau), fb = b.derivative(x, tau);
    ASSERT_LE((fa - fb).norm(), 1e-13 * fa.norm());
  }
}

struct BadCase {
  const char* what;
  const char* key;              // line to replace
  const char* replacement;      // "" deletes it
  const char* expected;         // regex the message must match
};

class BadVehicle : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadVehicle, IsRefusedWithFileKeyAndAllowedRange) {
  const BadCase& c = GetParam();
  const std::string msg = load_error(replace_line(jiaolong_text(), c.key, c.replacement));
  ASSERT_FALSE(msg.empty()) << c.what << " was accepted";
  EXPECT_NE(msg.find("bad.toml"), std::string::npos) << msg;
  EXPECT_TRUE(std::regex_search(msg, std::regex(c.expected))) << c.what << ": " << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadVehicle,
    ::testing::Values(
        BadCase{"zero mass", "mass", "mass = 0.0", "key 'body.mass': must be > 0 \\(got 0\\)"},
        BadCase{"negative mass", "mass", "mass = -5", "key 'body.mass': must be > 0"},
        BadCase{"missing mass", "mass", "", "key 'body.mass': is required"},
        BadCase{"string mass", "mass", "mass = \"heavy\"", "key 'body.mass': must be a number"},
        BadCase{"nan", "Iz", "Iz = nan", "key 'body.Iz': must be a finite number"},
        BadCase{"inf", "length", "length = inf", "key 'body.length': must be a finite number"},
        BadCase{"zero height", "height", "height = 0.0", "key 'body.height': must be > 0 \\(got 0\\)"},
        BadCase{"negative height", "height", "height = -3.4", "key 'body.height': must be > 0 \\(got -3.4\\)"},
        BadCase{"nan height", "height", "height = nan", "key 'body.height': must be a finite number > 0"},
        BadCase{"string height", "height", "height = \"tall\"", "key 'body.height': must be a number"},
        BadCase{"positive damping", "Xuu", "Xuu = 2110.0", "key 'hydrodynamics.Xuu': must be <= 0"},
        BadCase{"positive linear damping", "Zw", "Zw = 900.0", "key 'linear_damping.Zw': must be <= 0"},
        BadCase{"missing added mass", "Nrdot", "", "key 'hydrodynamics.Nrdot': is required"},
        BadCase{"unknown key", "Zww", "Zww = -9000.0\nZwww = 1.0", "unknown key 'hydrodynamics.Zwww'"},
        BadCase{"unknown coefficient form", "coefficients", "coefficients = \"metric\"",
                "must be one of dimensional, primed"},
        BadCase{"zero thrust limit", "max", "max = [3490.0, 0.0, 1750.0, 2790.0]",
                "key 'thrusters.max\\[1\\]': must be > 0"},
        BadCase{"short limit vector", "max", "max = [3490.0, 870.0]", "key 'thrusters.max': must be an array of 4"},
        BadCase{"positive min", "min", "min = [-1.0, 1.0, -1.0, -1.0]", "key 'thrusters.min\\[1\\]': must be < 0"},
        BadCase{"negative time constant", "time_constant", "time_constant = -0.3",
                "key 'thrusters.time_constant': must be in \\[0, 60\\]"},
        BadCase{"syntax error", "Iz", "Iz = = 3", "bad.toml:[0-9]+:[0-9]+: TOML syntax error"},
        BadCase{"asymmetric coupling", "Zwdot", "Zwdot = -34500.0\nYrdot = -10.0\nNvdot = -20.0",
                "key 'hydrodynamics.Nvdot': must equal Yrdot"},
        BadCase{"mass matrix not positive definite", "Zwdot", "Zwdot = -34500.0\nYrdot = -1e7",
                "not positive definite"}),
    [](const ::testing::TestParamInfo<BadCase>& p) { return test::test_name(p.param.what); });

// A missing required key is reported as missing even when an allowed neighbour of it (read
// later) is in the file; a real typo is still named as one.
TEST(VehicleFile, AMissingKeyIsNotTakenForATypoOfANeighbour) {
  const std::string text = jiaolong_text();
  auto error = [](const std::string& t) {
    const std::string path = write_temp("missing.toml", t);
    try {
      io::load_vehicle(path);
    } catch (const io::ConfigError& e) {
      const std::string m = e.what();
      return m.rfind(path + ": ", 0) == 0 ? m.substr(path.size() + 2) : m;
    }
    return std::string("accepted");
  };
  // body.Iz missing beside body.Ix (was: "unknown key 'body.Ix' (did you mean 'Iz'?)").
  EXPECT_EQ(error(replace_line(text, "Iz", "")), "key 'body.Iz': is required (a number > 0)");
  // [thrusters] missing beside [[thruster]] (was: "unknown key 'thruster' (did you mean 'thrusters'?)").
  std::string no_box = text;
  const auto from = no_box.find("\n[thrusters]\n"), to = no_box.find("\n# Thruster layout");
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  no_box.erase(from, to - from);
  EXPECT_EQ(error(no_box), "key 'thrusters': is required (a table)");
  // Yvdot missing beside the optional Yrdot.
  EXPECT_EQ(error(replace_line(text, "Yvdot", "Yrdot = -10.0")), "key 'hydrodynamics.Yvdot': is required (a number <= 0)");
  // A typo of a missing key is still named as the typo.
  EXPECT_EQ(error(replace_line(text, "Iz", "Izz = 9.25e4")), "unknown key 'body.Izz' (did you mean 'Iz'?)");
  // A short array says "1 element", not "1 elements".
  EXPECT_EQ(error(replace_line(text, "max", "max = [3490.0]")),
            "key 'thrusters.max': must be an array of 4 numbers, each > 0 (got 1 element)");
}

TEST(VehicleFile, MissingFileIsNamed) {
  try {
    io::load_vehicle("/nonexistent/vehicle.toml");
    FAIL() << "no error";
  } catch (const io::ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/vehicle.toml: no such file");
  }
}

}  // namespace
}  // namespace uuvmpc
