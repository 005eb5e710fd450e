// metrics.json records the settings a run used: the controller's as it resolved them (defaults,
// weights fitted to the noise budget, preview times) and the world's. Read back through the
// scenario file's own readers, they repeat the run bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/io/settings_json.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

// A JSON value as TOML, the way a user would copy it into a file ("inf" as the number).
toml::array to_toml_array(const nlohmann::json& a);
toml::table to_toml_table(const nlohmann::json& j) {
  toml::table t;
  for (const auto& [key, value] : j.items()) {
    if (value.is_object()) t.insert(key, to_toml_table(value));
    else if (value.is_array()) t.insert(key, to_toml_array(value));
    else if (value.is_boolean()) t.insert(key, value.get<bool>());
    else if (value.is_number_integer()) t.insert(key, value.get<std::int64_t>());
    else if (value.is_number()) t.insert(key, value.get<double>());
    else if (value == "inf") t.insert(key, std::numeric_limits<double>::infinity());
    else if (value == "-inf") t.insert(key, -std::numeric_limits<double>::infinity());
    else t.insert(key, value.get<std::string>());
  }
  return t;
}
toml::array to_toml_array(const nlohmann::json& a) {
  toml::array out;
  for (const auto& v : a) {
    if (v.is_object()) out.push_back(to_toml_table(v));
    else if (v.is_number_integer()) out.push_back(static_cast<double>(v.get<std::int64_t>()));
    else if (v.is_number()) out.push_back(v.get<double>());
    else if (v == "inf") out.push_back(std::numeric_limits<double>::infinity());
    else out.push_back(-std::numeric_limits<double>::infinity());
  }
  return out;
}

// Reads `table` of the record into `s` with the file reader (read_settings), as a file would.
template <class S>
void read_back(const nlohmann::json& record, const char* table, S& s) {
  ASSERT_TRUE(record.contains(table)) << table;
  const toml::table t = to_toml_table(record[table]);
  io::TableReader reader(t, "metrics.json", table);
  io::read_settings(reader, s);
}

Scenario short_scenario(const char* file, double duration) {
  Scenario sc = io::load_scenario(test::source_path(std::string("scenarios/") + file));
  sc.duration = duration;
  return sc;
}

void expect_same_trajectory(const ExperimentResult& a, const ExperimentResult& b) {
  ASSERT_EQ(a.loop.samples.size(), b.loop.samples.size());
  for (std::size_t k = 0; k < a.loop.samples.size(); ++k) {
    ASSERT_EQ(a.loop.samples[k].x, b.loop.samples[k].x) << "sample " << k;
    ASSERT_EQ(a.loop.samples[k].thrust, b.loop.samples[k].thrust) << "sample " << k;
  }
}

// On a noisy scenario the MPC fits its output weights to the noise budget and its preview times:
// the record holds the fitted values, and a scenario given them repeats the run.
TEST(RunSettings, TheMpcsResolvedSettingsRepeatTheRun) {
  const Scenario sc = short_scenario("station-hold-sensors.toml", 20.0);
  ASSERT_FALSE(sc.mpc.Q.has_value()) << "the scenario must leave Q to the noise fit";
  const ExperimentResult r = run_experiment(sc, "mpc");
  const nlohmann::json rec = io::experiment_to_json(r)["settings"];

  ASSERT_TRUE(rec["mpc"].contains("Q"));
  const auto* resolved = std::get_if<MpcSettings>(&r.settings.controller.settings);
  ASSERT_NE(resolved, nullptr);
  ASSERT_TRUE(resolved->Q.has_value());
  for (int i = 0; i < 4; ++i) EXPECT_EQ(rec["mpc"]["Q"][i].get<double>(), (*resolved->Q)[i]);
  EXPECT_EQ(rec["mpc"]["Np"].get<int>(), resolved->Np);
  EXPECT_EQ(rec["mpc"]["Nc"].get<int>(), resolved->Nc);
  EXPECT_EQ(rec["sample_time"].get<double>(), sc.sample_time);
  EXPECT_EQ(rec["plant"]["dt"].get<double>(), sc.plant.dt);

  // The noise fit lowered a weight: the record is not merely the vehicle's rule.
  const MpcSettings rule = sc.mpc.resolved(VehicleModel(sc.vehicle), sc.sample_time);
  EXPECT_NE(*resolved->Q, *rule.Q);

  Scenario again = sc;
  again.mpc = MpcSettings{};
  read_back(rec, "mpc", again.mpc);
  ASSERT_TRUE(again.mpc.Q.has_value());
  EXPECT_EQ(*again.mpc.Q, *resolved->Q);
  expect_same_trajectory(r, run_experiment(again, "mpc"));
}

// The world's tables read back to the same settings (the same JSON again), angles in degrees.
TEST(RunSettings, TheWorldsTablesReadBackToTheSameSettings) {
  const Scenario sc = short_scenario("station-hold-sensors.toml", 5.0);
  const ExperimentResult r = run_experiment(sc, "lqr");
  const nlohmann::json rec = io::experiment_to_json(r)["settings"];
  ASSERT_TRUE(sc.plant.sensors.any_declared());

  SensorSuite sensors;
  read_back(rec, "sensors", sensors);
  EXPECT_EQ(io::settings_json(sensors), rec["sensors"]);
  PlantSettings plant;
  read_back(rec, "plant", plant);
  EXPECT_EQ(io::settings_json(plant), rec["plant"]);
  EXPECT_EQ(rec["plant"]["dt"].get<double>(), sc.plant.dt);
  if (sc.plant.sensors.heading.enabled) {
    // The heading sensor's noise is written in degrees, as files give it.
    EXPECT_NEAR(rec["sensors"]["heading"]["noise_std"].get<double>() * std::numbers::pi / 180.0,
                sc.plant.sensors.heading.noise_std[0], 1e-15);
  }
  // The estimator's table is the one the LQR ran with, and reads back to it.
  ASSERT_TRUE(rec.contains("estimator"));
  EstimatorSettings est;
  read_back(rec, "estimator", est);
  EXPECT_EQ(io::settings_json(est), io::settings_json(r.settings.controller.estimator.value()));
  LqrSettings lqr;
  read_back(rec, "lqr", lqr);
  EXPECT_EQ(io::settings_json(lqr), rec["lqr"]);
}

// Every built-in controller records its table; the PID's navigation "auto" is decided.
TEST(RunSettings, EveryControllerRecordsItsTable) {
  const Scenario sc = short_scenario("depth.toml", 25.0);
  for (const char* name : {"mpc", "pid", "fuzzy-pid", "lqr"}) {
    const ExperimentResult r = run_experiment(sc, name);
    const nlohmann::json rec = io::experiment_to_json(r)["settings"];
    const std::string table = std::string(name) == "fuzzy-pid" ? "fuzzy_pid" : name;
    EXPECT_EQ(r.settings.controller.table, table);
    EXPECT_TRUE(rec.contains(table)) << name;
    EXPECT_EQ(rec["duration"].get<double>(), 25.0);
  }
  const ExperimentResult pid = run_experiment(sc, "pid");
  const nlohmann::json rec = io::experiment_to_json(pid)["settings"];
  ASSERT_TRUE(rec["pid"].contains("navigation"));
  EXPECT_NE(rec["pid"]["navigation"].get<std::string>(), "auto");
}

}  // namespace
}  // namespace uuvmpc
