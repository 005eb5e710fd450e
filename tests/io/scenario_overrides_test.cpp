// load_scenario(path, overrides): dotted keys edit the file's table before the strict reader runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/temp_files.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/campaign_file.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/scenario_file.hpp"

namespace uuvmpc {
namespace {

std::string message(const toml::table& overrides) {
  try {
    (void)io::load_scenario(test::source_path("scenarios/depth.toml"), overrides);
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioOverrides, ReplaceAndAddNestedKeys) {
  const std::string path = test::source_path("scenarios/depth.toml");
  const Scenario plain = io::load_scenario(path);
  toml::table o;
  o.insert("mpc.Np", 60);
  o.insert("duration", 30.0);
  o.insert("pid.kp", toml::array{1.0, 2.0, 3.0, 4.0});
  o.insert("plant.dt", 0.05);
  const Scenario sc = io::load_scenario(path, o);
  EXPECT_EQ(sc.mpc.Np, 60);
  EXPECT_EQ(sc.mpc.Nc, plain.mpc.Nc);
  EXPECT_DOUBLE_EQ(sc.duration, 30.0);
  ASSERT_TRUE(sc.pid.kp.has_value());
  EXPECT_DOUBLE_EQ((*sc.pid.kp)[3], 4.0);
  EXPECT_DOUBLE_EQ(sc.plant.dt, 0.05);
  EXPECT_EQ(sc.name, plain.name);
  // No overrides: the same as the file.
  EXPECT_EQ(io::load_scenario(path, toml::table{}).mpc.Np, plain.mpc.Np);
}

TEST(ScenarioOverrides, UnknownOrBadKeysAreRefusedByTheReader) {
  const std::string file = test::source_path("scenarios/depth.toml");
  toml::table typo;
  typo.insert("mpc.Npp", 60);
  EXPECT_EQ(message(typo), file + ": unknown key 'mpc.Npp' (did you mean 'Np'?)");
  toml::table range;
  range.insert("mpc.Np", 401);
  EXPECT_EQ(message(range), file + ": key 'mpc.Np': must be an integer in [0, 400] (got 401)");
  toml::table not_table;
  not_table.insert("duration.x", 1);
  EXPECT_EQ(message(not_table), file + ": override 'duration.x': 'duration' is not a table");
  toml::table empty;
  empty.insert("mpc..Np", 1);
  EXPECT_EQ(message(empty), file + ": override 'mpc..Np': empty key part");
}

// The error keeps its file, key and problem as data, and what() is made of them: a caller (a
// campaign naming its own key) never reads them back out of the message.
TEST(ScenarioOverrides, AnErrorKeepsItsFileKeyAndProblem) {
  const std::string file = test::source_path("scenarios/depth.toml");
  toml::table range;
  range.insert("mpc.Np", 401);
  try {
    (void)io::load_scenario(file, range);
    FAIL() << "mpc.Np = 401 was accepted";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.key(), "mpc.Np");
    EXPECT_EQ(e.problem(), "must be an integer in [0, 400] (got 401)");
    EXPECT_EQ(std::string(e.what()), e.file() + ": key '" + e.key() + "': " + e.problem());
  }
  toml::table typo;
  typo.insert("mpc.Npp", 60);
  try {
    (void)io::load_scenario(file, typo);
    FAIL() << "mpc.Npp was accepted";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.key(), "mpc.Npp");  // the unknown key itself, though the message is its own
    EXPECT_EQ(e.file(), file);
  }
}

/// Every field a campaign varies or a test below changes, compared exactly.
void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.vehicle_file, b.vehicle_file);
  EXPECT_EQ(a.vehicle.name, b.vehicle.name);
  EXPECT_EQ(a.vehicle.mass, b.vehicle.mass);
  EXPECT_EQ(a.vehicle.hydro.Zwdot, b.vehicle.hydro.Zwdot);
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.sample_time, b.sample_time);
  EXPECT_EQ(a.mpc.Np, b.mpc.Np);
  EXPECT_EQ(a.mpc.Nc, b.mpc.Nc);
  EXPECT_EQ(a.plant.dt, b.plant.dt);
  EXPECT_EQ(a.plant.scale.added_mass, b.plant.scale.added_mass);
  EXPECT_EQ(a.plant.disturbance.current.before, b.plant.disturbance.current.before);
  EXPECT_EQ(a.reference.steps.size(), b.reference.steps.size());
  EXPECT_EQ(a.evaluated_outputs, b.evaluated_outputs);
}

// A ScenarioSource gives what load_scenario gives, with the same overrides and the same errors,
// and reads its files once: with the scenario and vehicle files gone, it still builds variants.
TEST(ScenarioSource, GivesWhatLoadScenarioGivesWithoutReadingTheFilesAgain) {
  namespace fs = std::filesystem;
  const fs::path dir = test::fresh_dir("uuvmpc-io-test", "source");
  fs::create_directories(dir / "scenarios");
  fs::create_directories(dir / "vehicles");
  fs::copy_file(test::source_path("scenarios/depth.toml"), dir / "scenarios" / "depth.toml");
  fs::copy_file(test::source_path("vehicles/jiaolong.toml"), dir / "vehicles" / "jiaolong.toml");
  const std::string path = (dir / "scenarios" / "depth.toml").string();

  toml::table o;
  o.insert("mpc.Np", 60);
  o.insert("duration", 30.0);
  o.insert("plant.scale.added_mass", 1.2);
  o.insert("disturbance.current", toml::array{0.1, 0.0, 0.02});
  toml::table bad;
  bad.insert("mpc.Np", 401);
  const Scenario expected_plain = io::load_scenario(path);
  const Scenario expected = io::load_scenario(path, o);
  std::string expected_error;
  try {
    (void)io::load_scenario(path, bad);
  } catch (const io::ConfigError& e) {
    expected_error = e.what();
  }
  ASSERT_FALSE(expected_error.empty());

  const io::ScenarioSource source(path);
  expect_same(source.load({}), expected_plain);  // the first load reads the vehicle file
  fs::remove(dir / "scenarios" / "depth.toml");
  fs::remove(dir / "vehicles" / "jiaolong.toml");
  expect_same(source.load(o), expected);
  expect_same(source.load({}), expected_plain);  // an override changes the run, not the source
  try {
    (void)source.load(bad);
    FAIL() << "mpc.Np = 401 was accepted";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), expected_error);
  }
}

// A campaign's values become the nodes that `uuvmpc run --set key=<literal>` parses to, so the
// run a campaign reports is the one its reproducing command repeats.
TEST(ScenarioSource, CampaignValuesAreTheNodesOfTheirLiterals) {
  const std::vector<Override> values = {{"mpc.Np", {30LL}},
                                        {"duration", {40.0}},
                                        {"plant.scale.mass", {0.1 + 0.2}},  // no short decimal form
                                        {"plant.scale.damping", {-0.0}},
                                        {"mpc.solver", {std::string("hildreth")}},
                                        {"plant.thruster_lag", {false}},
                                        {"disturbance.current", {std::vector<double>{0.1, 0.0, -1e-7}}}};
  std::vector<std::string> assignments;
  for (const auto& [key, value] : values) assignments.push_back(key + "=" + value.literal());
  const toml::table direct = io::override_table(values);
  EXPECT_EQ(direct, io::parse_overrides(assignments));
  // Equal nodes of the same type, not only equal values.
  EXPECT_TRUE(direct.get("mpc.Np")->is_integer());
  EXPECT_TRUE(direct.get("duration")->is_floating_point());
  EXPECT_EQ(direct.get("plant.scale.mass")->value_exact<double>(), 0.1 + 0.2);
}

}  // namespace
}  // namespace uuvmpc
