// Each setting is described once (core/settings.hpp): validate() and the file reader give the
// same dotted key and range, and a misspelt key is named with the nearest allowed one.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "support/temp_files.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"

namespace uuvmpc {
namespace {

using test::read_file;
using test::write_temp;

/// A scenario: depth.toml with its vehicle path made absolute and `from` replaced by `to`.
std::string scenario_with(const std::string& from, const std::string& to) {
  std::string text = read_file(test::source_path("scenarios/depth.toml"));
  text = std::regex_replace(text, std::regex("\nvehicle = \"\\.\\./"), "\nvehicle = \"" + test::source_path("") + "/");
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return write_temp("scenario.toml", text);
}

std::string scenario_error(const std::string& from, const std::string& to) {
  try {
    (void)io::load_scenario(scenario_with(from, to));
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Settings, NearestNameFindsTyposOnly) {
  const std::vector<std::string> keys = {"Xudot", "Yvdot", "Zwdot", "Nrdot", "Xuu"};
  EXPECT_EQ(nearest_name("X_udot", keys), "Xudot");
  EXPECT_EQ(nearest_name("xudot", keys), "Xudot");  // case does not count
  EXPECT_EQ(nearest_name("Zwdott", keys), "Zwdot");
  EXPECT_FALSE(nearest_name("mass", keys).has_value());
  EXPECT_FALSE(nearest_name("anything", {}).has_value());
}

TEST(Settings, ValidatorNamesTheDottedKeyAndRange) {
  MpcSettings s;
  s.saturation_priority.time_constant = 0.0;
  try {
    s.validate();
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "saturation_priority.time_constant");
    EXPECT_EQ(e.problem(), "must be in (0, 10000] (got 0)");
    EXPECT_EQ(e.prefixed("mpc").key(), "mpc.saturation_priority.time_constant");
  }
}

TEST(Settings, QpSolverSettingsValidate) {
  qp::HildrethSettings h;
  h.max_sweeps = 0;
  EXPECT_THROW(h.validate(), SettingError);
  EXPECT_THROW(qp::HildrethSolver(4, 8, h), SettingError);
  h = {};
  h.primal_tolerance = std::nan("");
  EXPECT_THROW(qp::HildrethSolver(4, 8, h), SettingError);
  qp::ActiveSetSettings a;
  a.dependency_tolerance = -1.0;
  try {
    qp::ActiveSetSolver solver(4, 8, a);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "dependency_tolerance");
  }
  EXPECT_NO_THROW(qp::HildrethSettings::textbook().validate());
}

TEST(Settings, FileAndValidateGiveTheSameMessage) {
  // The same bad value through the file and through validate(): one format, one range.
  const std::string file = scenario_error("[metrics]", "[estimator]\nforce_std = [1, 1, -1, 1]\n[metrics]");
  EXPECT_NE(file.find("scenario.toml: key 'estimator.force_std[2]': must be >= 0 (got -1)"), std::string::npos)
      << file;
  EstimatorSettings s;
  s.force_std[2] = -1.0;
  try {
    s.validate();
  } catch (const SettingError& e) {
    EXPECT_NE(file.find(e.problem()), std::string::npos) << file << " vs " << e.what();
  }
}

TEST(Settings, MisspeltScenarioKeySuggestsTheAllowedOne) {
  const std::string msg = scenario_error("[mpc]\n", "[mpc]\nNpp = 30\n");
  EXPECT_NE(msg.find("unknown key 'mpc.Npp' (did you mean 'Np'?)"), std::string::npos) << msg;
  const std::string nested = scenario_error("[metrics]", "[mpc.hildreth]\nmax_sweep = 30\n[metrics]");
  EXPECT_NE(nested.find("unknown key 'mpc.hildreth.max_sweep' (did you mean 'max_sweeps'?)"), std::string::npos)
      << nested;
  const std::string far = scenario_error("[metrics]", "[pid]\nzzzz = 1\n[metrics]");
  EXPECT_NE(far.find("unknown key 'pid.zzzz' (allowed here: "), std::string::npos) << far;
  EXPECT_NE(far.find("kp"), std::string::npos) << far;
}

TEST(Settings, MisspeltVehicleKeyIsNamedNotTheMissingOne) {
  std::string text = read_file(test::source_path("vehicles/jiaolong.toml"));
  text = std::regex_replace(text, std::regex("\nXudot ="), "\nX_udot =");
  try {
    (void)io::load_vehicle(write_temp("typo.toml", text));
    FAIL();
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'hydrodynamics.X_udot' (did you mean 'Xudot'?)"),
              std::string::npos)
        << e.what();
  }
}

// Settings read from a field list (read_settings) declare every key first: a required key that
// is missing is reported as missing even when an allowed neighbour read after it is given.
struct NeighbourKeys {
  double Iz = 0.0, Ix = 0.0;
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.required_number("Iz", s.Iz, Range::positive(), "kg*m^2");
    v.number("Ix", s.Ix, Range::non_negative(), "kg*m^2");
  }
  void validate() const { validate_fields(*this); }
};

TEST(Settings, AMissingRequiredFieldIsNotTakenForATypoOfANeighbour) {
  auto error = [](const char* text) {
    const toml::table t = toml::parse(text);
    io::TableReader r(t, "f.toml", "body");
    NeighbourKeys s;
    try {
      io::read_settings(r, s);
    } catch (const io::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error("Ix = 1.0"), "f.toml: key 'body.Iz': is required (a number > 0)");
  EXPECT_EQ(error("Izz = 1.0"), "f.toml: unknown key 'body.Izz' (did you mean 'Iz'?)");
  EXPECT_EQ(error("Iz = 1.0\nIy = 1.0"), "f.toml: unknown key 'body.Iy' (did you mean 'Ix'?)");
}

TEST(Settings, SampleTimeBelowThePlantStepNamesTheKeyWritten) {
  const std::string msg = scenario_error("sample_time = 0.5", "sample_time = 0.003");
  EXPECT_NE(msg.find("key 'sample_time': must be >= plant.dt = 0.01 s"), std::string::npos) << msg;
  const std::string with_dt = scenario_error("free_surface = false", "free_surface = false\ndt = 0.6");
  EXPECT_NE(with_dt.find("key 'plant.dt': must not exceed sample_time = 0.5 s"), std::string::npos) << with_dt;
}

TEST(Settings, UnknownWarmStartNamesTheChoices) {
  const std::string msg = scenario_error("[mpc]\n", "[mpc]\nwarm_start = \"sideways\"\n");
  EXPECT_NE(msg.find("key 'mpc.warm_start': must be one of previous, shifted, none (got \"sideways\")"), std::string::npos)
      << msg;
  // Not a string at all: the choices still, not only the type.
  const std::string number = scenario_error("[mpc]\n", "[mpc]\nsolver = 3\n");
  EXPECT_NE(number.find("key 'mpc.solver': must be one of hildreth, active-set (a quoted string)"), std::string::npos)
      << number;
}

TEST(Settings, ControllerSettingsReadFromTheirTables) {
  // depth.toml has an [mpc] table (the paper's reference_time): the keys go into it.
  std::string text = read_file(scenario_with(
      "[metrics]",
      "[mpc.hildreth]\nmax_sweeps = 77\nstop_rule = \"multiplier_change\"\n"
      "[lqr]\ninput_weight = [1, 2, 3, 4]\n[pid]\nkp = [1, 2, 3, 4]\n[fuzzy_pid.pid]\nkd = [5, 6, 7, 8]\n[metrics]"));
  const std::string mpc = "[mpc]\n";
  ASSERT_NE(text.find(mpc), std::string::npos);
  text.replace(text.find(mpc), mpc.size(), "[mpc]\nNp = 30\nsolver = \"active-set\"\nwarm_start = \"shifted\"\n");
  const Scenario sc = io::load_scenario(write_temp("scenario.toml", text));
  EXPECT_EQ(sc.mpc.Np, 30);
  EXPECT_EQ(sc.mpc.solver, QpSolverChoice::kActiveSet);
  EXPECT_EQ(sc.mpc.warm_start, WarmStart::kShifted);
  EXPECT_EQ(sc.mpc.hildreth.max_sweeps, 77);
  EXPECT_EQ(sc.mpc.hildreth.stop_rule, qp::HildrethStopRule::kMultiplierChange);
  ASSERT_TRUE(sc.lqr.input_weight.has_value());
  EXPECT_EQ(*sc.lqr.input_weight, Vec4(1, 2, 3, 4));
  ASSERT_TRUE(sc.pid.kp.has_value());
  EXPECT_FALSE(sc.pid.ki.has_value());  // absent: the vehicle's default
  EXPECT_EQ(*sc.fuzzy_pid.pid.kp, Vec4(1, 2, 3, 4));  // the fuzzy PID's base is the PID's ...
  EXPECT_EQ(*sc.fuzzy_pid.pid.kd, Vec4(5, 6, 7, 8));  // ... unless [fuzzy_pid.pid] says otherwise
}

}  // namespace
}  // namespace uuvmpc
