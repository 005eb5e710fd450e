// [sensors] in vehicle and scenario files: read with their keys and ranges (degrees for the
// heading), a vehicle's sensors overridden key by key by the scenario's, refused where they
// clash with the disturbance.noise_std shorthand or would overflow a sample; what the estimator is
// told; and what metrics.json and trajectory.csv record of them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "support/scenario_error.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(SensorsFile, ScenarioKeysWithTheirUnits) {
  toml::table o;
  o.insert("sensors.position.noise_std", 0.2);
  o.insert("sensors.position.rate", 1.0);
  o.insert("sensors.position.latency", 1.5);
  o.insert("sensors.position.outlier_probability", 0.05);
  o.insert("sensors.position.outlier_std", 4.0);
  o.insert("sensors.depth.noise_std", 0.02);
  o.insert("sensors.depth.rate", 10.0);
  o.insert("sensors.heading.noise_std", 0.5);  // deg in files
  o.insert("sensors.dvl.noise_std", toml::array{0.01, 0.02, 0.03});
  o.insert("sensors.dvl.every", 2);
  o.insert("sensors.dvl.dropout_probability", 0.1);
  o.insert("sensors.gyro.noise_std", 1e-3);
  o.insert("sensors.seed", 9);
  const Scenario sc = io::load_scenario(test::source_path("scenarios/hover.toml"), o);
  const SensorSuite& s = sc.plant.sensors;
  EXPECT_TRUE(s.position.enabled && s.depth.enabled && s.heading.enabled && s.dvl.enabled && s.gyro.enabled);
  EXPECT_EQ(s.position.noise_std[0], 0.2);
  EXPECT_EQ(s.position.timing.rate, 1.0);
  EXPECT_EQ(s.position.timing.latency, 1.5);
  EXPECT_EQ(s.position.timing.outlier_probability, 0.05);
  EXPECT_EQ(s.position.outlier_std[0], 4.0);
  EXPECT_EQ(s.depth.timing.rate, 10.0);
  EXPECT_NEAR(s.heading.noise_std[0], 0.5 * kDeg, 1e-15);
  EXPECT_EQ(s.dvl.noise_std, Vec3(0.01, 0.02, 0.03));
  EXPECT_EQ(s.dvl.timing.every, 2);
  EXPECT_EQ(s.gyro.noise_std[0], 1e-3);
  EXPECT_EQ(s.seed, 9u);
  // The estimator is told exactly these (the shorthand serves no output here).
  const EstimatorSettings e = sc.estimator_settings();
  EXPECT_EQ(e.sensors.position.noise_std[0], 0.2);
  EXPECT_EQ(e.sensors.position.timing.latency, 1.5);
  EXPECT_NEAR(e.assumed_noise(SensorKind::kHeading, 0), 0.5 * kDeg, 1e-15);
  EXPECT_EQ(sc.plant.sensors.max_latency(), 1.5);
}

// The shorthand stands for a sensor at every sample with its noise; the estimator is told it.
TEST(SensorsFile, TheShorthandIsWhatTheEstimatorIsToldOfUndeclaredOutputs) {
  toml::table o;
  o.insert("disturbance.noise_std", toml::array{0.1, 0.05, 0.02, 0.0});
  o.insert("sensors.heading.noise_std", 1.0);
  const Scenario sc = io::load_scenario(test::source_path("scenarios/hover.toml"), o);
  const EstimatorSettings e = sc.estimator_settings();
  EXPECT_EQ(e.assumed_noise(SensorKind::kPosition, 0), 0.1);  // the larger of xi and eta
  EXPECT_EQ(e.assumed_noise(SensorKind::kDepth, 0), 0.02);
  EXPECT_NEAR(e.assumed_noise(SensorKind::kHeading, 0), 1.0 * kDeg, 1e-15);
  EXPECT_EQ(e.sensors.timing(SensorKind::kDepth).rate, 0.0);  // every sample
  EXPECT_EQ(e.sensors.timing(SensorKind::kDepth).latency, 0.0);
}

// A vehicle file's [sensors] are the default; the scenario overrides them key by key and may turn
// one off again.
TEST(SensorsFile, VehicleSensorsAreOverriddenKeyByKey) {
  const auto dir = std::filesystem::temp_directory_path() / "uuvmpc-sensors-vehicle";
  std::filesystem::create_directories(dir);
  std::ifstream in(test::source_path("vehicles/jiaolong.toml"));
  std::string text{std::istreambuf_iterator<char>(in), {}};
  text += "\n[sensors.depth]\nnoise_std = 0.03\nrate = 5.0\n[sensors.dvl]\nnoise_std = [0.01, 0.01, 0.01]\n";
  std::ofstream(dir / "v.toml") << text;
  std::ifstream sin(test::source_path("scenarios/depth.toml"));
  std::string scn{std::istreambuf_iterator<char>(sin), {}};
  const auto at = scn.find("vehicle = ");
  scn.replace(at, scn.find('\n', at) - at, "vehicle = \"" + (dir / "v.toml").string() + "\"");
  std::ofstream(dir / "s.toml") << scn;
  const Vehicle v = io::load_vehicle((dir / "v.toml").string());
  EXPECT_TRUE(v.sensors.depth.enabled);
  EXPECT_EQ(v.sensors.depth.timing.rate, 5.0);
  toml::table o;
  o.insert("sensors.depth.rate", 20.0);
  o.insert("sensors.dvl.enabled", false);
  const Scenario sc = io::load_scenario((dir / "s.toml").string(), o);
  EXPECT_EQ(sc.plant.sensors.depth.noise_std[0], 0.03);  // the vehicle's
  EXPECT_EQ(sc.plant.sensors.depth.timing.rate, 20.0);   // the scenario's
  EXPECT_FALSE(sc.plant.sensors.dvl.enabled);
}

TEST(SensorsFile, BadSensorsNameTheirKey) {
  const std::string path = test::source_path("scenarios/hover.toml");
  toml::table a;
  a.insert("sensors.position.rate", -1.0);
  EXPECT_NE(test::scenario_error(path, a).find("key 'sensors.position.rate': must be in [0, 1000]"), std::string::npos)
      << test::scenario_error(path, a);
  toml::table b;
  b.insert("sensors.depth.noise_std", 0.01);
  b.insert("disturbance.noise_std", toml::array{0.0, 0.0, 0.01, 0.0});
  EXPECT_NE(test::scenario_error(path, b).find("key 'disturbance.noise_std[2]': must be 0 when [sensors.depth] measures zeta"),
            std::string::npos)
      << test::scenario_error(path, b);
  toml::table c;
  c.insert("sensors.depth.rate", 1000.0);  // 500 readings in a 0.5 s sample
  EXPECT_NE(test::scenario_error(path, c).find("key 'sensors.depth.rate'"), std::string::npos) << test::scenario_error(path, c);
  EXPECT_NE(test::scenario_error(path, c).find("at most 48"), std::string::npos) << test::scenario_error(path, c);
  toml::table d;
  d.insert("sensors.heading.latency", std::nan(""));
  EXPECT_NE(test::scenario_error(path, d).find("sensors.heading.latency"), std::string::npos) << test::scenario_error(path, d);
  toml::table e;
  e.insert("sensors.gps", true);
  EXPECT_NE(test::scenario_error(path, e).find("unknown key 'sensors.gps'"), std::string::npos) << test::scenario_error(path, e);
}

// metrics.json: every sensor, where its readings came from, and what the estimator did with them;
// the estimate's error per state. trajectory.csv carries the error at every sample.
TEST(SensorsFile, MetricsRecordTheSensorsAndTheEstimateError) {
  toml::table o;
  o.insert("duration", 40.0);
  o.insert("sensors.position.noise_std", 0.1);
  o.insert("sensors.position.rate", 1.0);
  o.insert("sensors.position.latency", 1.0);
  o.insert("sensors.position.outlier_probability", 0.1);
  o.insert("sensors.dvl.noise_std", toml::array{0.01, 0.01, 0.01});
  const Scenario sc = io::load_scenario(test::source_path("scenarios/hover.toml"), o);
  const ExperimentResult r = run_experiment(sc, "mpc");
  const nlohmann::json j = io::experiment_to_json(r);
  const auto& pos = j.at("sensors").at("position");
  EXPECT_EQ(pos.at("source"), "declared");
  EXPECT_EQ(pos.at("latency_s").get<double>(), 1.0);
  const long fused = pos.at("readings").at("fused"), rejected = pos.at("readings").at("rejected");
  EXPECT_EQ(fused + rejected, 39);  // fixes of t = 0 .. 38 s have arrived by 39.5 s
  EXPECT_GE(rejected, 1);           // about one in ten is an outlier of 5 m
  EXPECT_EQ(j.at("sensors").at("depth").at("source"), "shorthand");
  EXPECT_EQ(j.at("sensors").at("gyro").at("source"), "none");
  const auto& err = j.at("estimation").at("rms_error");
  for (const char* s : {"u", "v", "w", "r", "xi", "eta", "zeta", "psi"}) {
    ASSERT_TRUE(err.contains(s)) << s;
    EXPECT_TRUE(std::isfinite(err.at(s).get<double>())) << s;
  }
  EXPECT_LT(err.at("xi").get<double>(), 0.1);  // better than one fix
  EXPECT_LT(err.at("u").get<double>(), 0.01);  // the DVL's noise
}

}  // namespace
}  // namespace uuvmpc
