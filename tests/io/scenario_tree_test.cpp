// The scenario as one typed settings tree (study/scenario.hpp, io/scenario_file.hpp): an override
// sets a key on the tree read from the file, what follows that key is derived again, and the
// rules between keys are Scenario::validate()'s, for a file and for a scenario built in code.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/temp_files.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/io/settings_json.hpp"

namespace uuvmpc {
namespace {

std::string scenario(const char* name) { return test::source_path(std::string("scenarios/") + name); }

Scenario load(const char* name, const toml::table& overrides = {}) { return io::load_scenario(scenario(name), overrides); }

/// The SettingError of sc.validate() ("" when it passes).
SettingError validation_error(const Scenario& sc) {
  try {
    sc.validate();
  } catch (const SettingError& e) {
    return e;
  }
  return {"", ""};
}

// The vehicle's sensors, overridden key by key by the scenario's [sensors]: a vehicle set by an
// override brings its own sensors under the scenario's keys, exactly as the file written with
// that vehicle would.
TEST(ScenarioTree, AVehicleSetByAnOverrideBringsItsSensorsUnderTheScenariosKeys) {
  const std::string small_rov = test::source_path("vehicles/small-rov.toml");
  toml::table o;
  o.insert("vehicle", small_rov);
  const Scenario base = load("station-hold-sensors.toml");
  const Scenario sc = load("station-hold-sensors.toml", o);

  std::string text = test::read_file(scenario("station-hold-sensors.toml"));
  const std::string line = "vehicle = \"../vehicles/jiaolong.toml\"";
  ASSERT_NE(text.find(line), std::string::npos);
  text.replace(text.find(line), line.size(), "vehicle = \"" + small_rov + "\"");
  const Scenario written = io::load_scenario(test::write_temp("station-hold-small-rov.toml", text));

  EXPECT_EQ(io::settings_json(sc.plant.sensors), io::settings_json(written.plant.sensors));
  EXPECT_NE(io::settings_json(sc.plant.sensors), io::settings_json(base.plant.sensors));
  // The scenario's keys stay; what it does not give is the new vehicle's.
  EXPECT_DOUBLE_EQ(sc.plant.sensors.position.timing.latency, 1.0);
  EXPECT_DOUBLE_EQ(sc.plant.sensors.position.timing.outlier_probability, 0.01);
  EXPECT_DOUBLE_EQ(sc.plant.sensors.dvl.timing.dropout_probability, 0.02);
  EXPECT_EQ(sc.vehicle.name, written.vehicle.name);
}

// An override of one key of a sensor's table keeps the table's other keys, `enabled = false` too.
TEST(ScenarioTree, AnOverrideOfASensorKeyKeepsTheTablesOtherKeys) {
  std::string text = test::read_file(scenario("station-hold-sensors.toml"));
  const std::string vehicle = "vehicle = \"../vehicles/jiaolong.toml\"";
  ASSERT_NE(text.find(vehicle), std::string::npos);
  text.replace(text.find(vehicle), vehicle.size(), "vehicle = \"" + test::source_path("vehicles/jiaolong.toml") + "\"");
  const std::string gyro = "[sensors.gyro]\n";
  ASSERT_NE(text.find(gyro), std::string::npos);
  text.replace(text.find(gyro), gyro.size(), gyro + "enabled = false\n");
  const std::string path = test::write_temp("gyro-off.toml", text);
  EXPECT_FALSE(io::load_scenario(path).plant.sensors.gyro.enabled);
  toml::table o;
  o.insert("sensors.gyro.rate", 5.0);
  o.insert("sensors.dvl.rate", 2.0);
  const Scenario sc = io::load_scenario(path, o);
  EXPECT_FALSE(sc.plant.sensors.gyro.enabled);
  EXPECT_DOUBLE_EQ(sc.plant.sensors.gyro.timing.rate, 5.0);
  EXPECT_TRUE(sc.plant.sensors.dvl.enabled);
  EXPECT_DOUBLE_EQ(sc.plant.sensors.dvl.timing.rate, 2.0);
  EXPECT_DOUBLE_EQ(sc.plant.sensors.dvl.noise_std[0], 0.01);
}

TEST(ScenarioTree, DefaultsFollowTheKeyTheyDeriveFrom) {
  // A waypoint's speed is the guidance's unless the waypoint gives its own (0.3 m/s).
  toml::table speed;
  speed.insert("reference.guidance.speed", 0.7);
  const Scenario base = load("mission-lawnmower.toml");
  const Scenario faster = load("mission-lawnmower.toml", speed);
  ASSERT_EQ(base.reference.waypoints.size(), faster.reference.waypoints.size());
  int followed = 0;
  for (std::size_t i = 0; i < base.reference.waypoints.size(); ++i) {
    const double b = base.reference.waypoints[i].speed;
    EXPECT_EQ(faster.reference.waypoints[i].speed, b == 0.5 ? 0.7 : b) << i;
    followed += b == 0.5 ? 1 : 0;
  }
  EXPECT_GT(followed, 0);

  // The fuzzy PID's base is the PID's, key by key, unless [fuzzy_pid.pid] gives the key.
  toml::table kp;
  kp.insert("pid.kp", toml::array{1.0, 2.0, 3.0, 4.0});
  const Scenario pid = load("depth.toml", kp);
  ASSERT_TRUE(pid.fuzzy_pid.pid.kp.has_value());
  EXPECT_EQ(*pid.fuzzy_pid.pid.kp, Vec4(1, 2, 3, 4));
  kp.insert("fuzzy_pid.pid.kp", toml::array{5.0, 6.0, 7.0, 8.0});
  const Scenario own = load("depth.toml", kp);
  EXPECT_EQ(*own.fuzzy_pid.pid.kp, Vec4(5, 6, 7, 8));
  EXPECT_EQ(*own.pid.kp, Vec4(1, 2, 3, 4));

  // A thruster fault is detected after [actuation]'s delay unless it gives its own.
  toml::table late;
  late.insert("actuation.detect_after", 2.5);
  const Scenario fault = load("hover-thruster-fault.toml", late);
  ASSERT_EQ(fault.plant.disturbance.thruster_faults.size(), 1u);
  EXPECT_DOUBLE_EQ(fault.plant.disturbance.thruster_faults[0].detect_after, 2.5);
  late.insert("disturbance.thruster_fault", toml::array{toml::table{
                                                 {"name", "stern_stbd_upper"}, {"time", 5.0}, {"efficiency", 0.0},
                                                 {"detect_after", 1.0}}});
  EXPECT_DOUBLE_EQ(load("hover-thruster-fault.toml", late).plant.disturbance.thruster_faults[0].detect_after, 1.0);
}

TEST(ScenarioTree, TheKeysGivenAreRememberedAndAnArrayReplacedForgetsItsElements) {
  const Scenario sc = load("mission-lawnmower.toml");
  EXPECT_TRUE(sc.gives("duration"));
  EXPECT_TRUE(sc.gives("reference.waypoint[1].speed"));
  EXPECT_FALSE(sc.gives("reference.waypoint[0].speed"));
  EXPECT_FALSE(sc.gives("plant.dt"));
  toml::table one;
  one.insert("reference.waypoint", toml::array{toml::table{{"xi", 10.0}, {"eta", 0.0}, {"zeta", 3.0}}});
  const Scenario replaced = load("mission-lawnmower.toml", one);
  ASSERT_EQ(replaced.reference.waypoints.size(), 1u);
  EXPECT_FALSE(replaced.gives("reference.waypoint[1].speed"));
  EXPECT_DOUBLE_EQ(replaced.reference.waypoints[0].speed, replaced.reference.guidance.speed);
}

// The rules between keys hold for a scenario built (or changed) in code as for a file.
TEST(ScenarioTree, ValidateChecksTheRulesBetweenKeysOfAScenarioBuiltInCode) {
  const Scenario depth = load("depth.toml");
  EXPECT_EQ(validation_error(depth).key(), "");

  Scenario long_sample = depth;
  long_sample.sample_time = 50.0;
  long_sample.duration = 40.0;
  EXPECT_EQ(validation_error(long_sample).key(), "sample_time");
  EXPECT_EQ(validation_error(long_sample).problem(), "must not exceed duration");

  Scenario late_step = depth;
  ASSERT_FALSE(late_step.reference.steps.empty());
  late_step.reference.steps.back().time = depth.duration + 1.0;
  EXPECT_EQ(validation_error(late_step).key(),
            "reference.step[" + std::to_string(depth.reference.steps.size() - 1) + "].time");

  Scenario fault = load("hover-thruster-fault.toml");
  EXPECT_EQ(validation_error(fault).key(), "");
  fault.plant.disturbance.thruster_faults[0].name = "propeller";
  EXPECT_EQ(validation_error(fault).key(), "disturbance.thruster_fault[0].name");
  EXPECT_NE(validation_error(fault).problem().find("(got \"propeller\")"), std::string::npos);

  // Nc <= Np for every MPC: the thruster-level MPC's control horizon is [actuation]'s key.
  Scenario thruster_mpc = load("hover-thruster-fault.toml");
  thruster_mpc.actuation.mode = ActuationMode::kThrusterMpc;
  thruster_mpc.mpc.Np = 5;
  thruster_mpc.mpc.Nc = 2;
  thruster_mpc.actuation.thruster_mpc_Nc = 6;
  EXPECT_EQ(validation_error(thruster_mpc).key(), "actuation.thruster_mpc_Nc");
  EXPECT_EQ(validation_error(thruster_mpc).problem(), "must be <= Np = 5 (got 6)");
  thruster_mpc.actuation.thruster_mpc_Nc = 5;
  EXPECT_EQ(validation_error(thruster_mpc).key(), "");
}

TEST(ScenarioTree, AFileErrorBetweenKeysNamesTheFileAndTheKeyWritten) {
  toml::table o;
  o.insert("actuation.mode", "thruster-mpc");
  o.insert("mpc.Np", 5);
  o.insert("mpc.Nc", 2);
  o.insert("actuation.thruster_mpc_Nc", 6);
  try {
    (void)load("hover-thruster-fault.toml", o);
    FAIL() << "accepted";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.file(), scenario("hover-thruster-fault.toml"));
    EXPECT_EQ(e.key(), "actuation.thruster_mpc_Nc");
    EXPECT_EQ(e.problem(), "must be <= Np = 5 (got 6)");
  }
}

// A file that is not a scenario on its own (a required key missing) is one with its overrides.
TEST(ScenarioTree, AnOverrideMayCompleteAFile) {
  std::string text = test::read_file(scenario("depth.toml"));
  const auto at = text.find("\nduration");
  ASSERT_NE(at, std::string::npos);
  text.erase(at + 1, text.find('\n', at + 1) - at);
  text = "# the vehicle relative to the scenarios folder\n" + text;
  const std::string vehicle = "vehicle = \"../vehicles/jiaolong.toml\"";
  text.replace(text.find(vehicle), vehicle.size(), "vehicle = \"" + test::source_path("vehicles/jiaolong.toml") + "\"");
  const std::string path = test::write_temp("no-duration.toml", text);
  try {
    (void)io::load_scenario(path);
    FAIL() << "accepted without duration";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.key(), "duration");
  }
  toml::table o;
  o.insert("duration", 40.0);
  const io::ScenarioSource source(path);
  EXPECT_DOUBLE_EQ(source.load(o).duration, 40.0);
  EXPECT_DOUBLE_EQ(io::load_scenario(path, o).duration, 40.0);
}

}  // namespace
}  // namespace uuvmpc
