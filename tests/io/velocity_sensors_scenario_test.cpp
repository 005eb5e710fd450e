// [sensors] in a scenario: a DVL and a yaw-rate gyro beside the noisy positions and heading. The
// observers of the MPC (control/extended_observer.hpp) and of the LQR (control/observer.hpp) use
// them: their velocity estimates get markedly better; metrics.json records the sensors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/test_names.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/controller_factory.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr const char* kNames[4] = {"u", "v", "w", "r"};

/// scenarios/hover.toml with noisy positions (5 cm, an acoustic position fix) and heading (0.5 deg),
/// plus the sensors given.
Scenario noisy_hover(bool velocity_sensors) {
  Scenario sc = io::load_scenario(test::source_path("scenarios/hover.toml"));
  sc.plant.disturbance.noise_std << 0.05, 0.05, 0.05, 0.5 * kDeg;
  if (velocity_sensors) {
    // The noise the observers' default velocity_measurement_weight assumes: 0.01 m/s, 0.05 deg/s.
    sc.plant.sensors.dvl.enabled = true;
    sc.plant.sensors.dvl.noise_std << 0.01, 0.01, 0.01;
    sc.plant.sensors.gyro.enabled = true;
    sc.plant.sensors.gyro.noise_std = 0.05 * kDeg;
  }
  return sc;
}

/// RMS over t >= 10 s of the one-step prediction error x^(k+1|k) - x(k+1) of [u v w r].
Vec4 velocity_estimate_rms(const Scenario& sc, const std::string& controller) {
  const auto model = std::make_shared<const VehicleModel>(sc.vehicle);
  std::unique_ptr<Controller> ctl = make_controller(controller, sc, model);
  std::vector<Vec4> predicted;
  ClosedLoopOptions opt;
  opt.on_sample = [&](const Measurement&, const StepResult&, const Controller& c) {
    if (const auto* mpc = dynamic_cast<const MpcController*>(&c)) predicted.push_back(mpc->estimate().head<4>());
    if (const auto* lqr = dynamic_cast<const LqrController*>(&c)) predicted.push_back(lqr->observer().estimate().head<4>());
  };
  const ExperimentResult r = run_experiment(sc, *ctl, opt);
  Vec4 sq = Vec4::Zero();
  int n = 0;
  for (std::size_t k = 0; k + 1 < r.loop.samples.size() && k < predicted.size(); ++k) {
    if (r.loop.samples[k + 1].t < 10.0) continue;
    const Vec4 e = predicted[k] - r.loop.samples[k + 1].x.head<4>();
    sq += e.cwiseProduct(e);
    ++n;
  }
  EXPECT_GT(n, 100);
  return (sq / n).cwiseSqrt();
}

class Observers : public ::testing::TestWithParam<const char*> {};

// With noisy positions the velocities are estimated from differences of noisy samples; a DVL and a
// gyro (matched to the observer's V) cut the RMS error of the velocity estimates. Measured factors
// (MPC, LQR): u 3.03, 2.96; v 1.20, 1.21; w 3.06, 3.03; r 4.39, 4.40. Sway gains least: the
// observer's eta measurement weight (1e-5 m^2, 10 x below xi and zeta's) already trusts the eta
// fix more. Asserted: u, w >= 2.5, v >= 1.1, r >= 3.5. (With 1 cm position noise the
// position-derived u v w are already as good as a 0.01 m/s DVL: factors 1.2 / 1.2 / 0.95, r 3.0.)
TEST_P(Observers, DvlAndGyroLowerTheVelocityEstimateError) {
  const Vec4 without = velocity_estimate_rms(noisy_hover(false), GetParam());
  const Vec4 with = velocity_estimate_rms(noisy_hover(true), GetParam());
  for (int i = 0; i < 4; ++i) {
    std::printf("%s %s: velocity estimate RMS %.3g -> %.3g (factor %.2f)\n", GetParam(), kNames[i],
                without[i], with[i], without[i] / with[i]);
    constexpr double kFactor[4] = {2.5, 1.1, 2.5, 3.5};
    EXPECT_GE(without[i] / with[i], kFactor[i]) << GetParam() << " " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Controllers, Observers, ::testing::Values("mpc", "lqr"), test::StringParamName{});

// Without [sensors] no measurement carries a velocity (the paper's outputs), and metrics.json says so.
TEST(Sensors, DefaultIsPositionsAndHeadingOnlyAndMetricsRecordTheSensors) {
  Scenario sc = noisy_hover(false);
  sc.duration = 30.0;
  ClosedLoopOptions opt;
  int with_velocities = 0;
  opt.on_sample = [&](const Measurement& m, const StepResult&, const Controller&) {
    with_velocities += m.measured_velocities != 0;
  };
  const auto model = std::make_shared<const VehicleModel>(sc.vehicle);
  std::unique_ptr<Controller> ctl = make_controller("mpc", sc, model);
  const ExperimentResult r = run_experiment(sc, *ctl, opt);
  EXPECT_EQ(with_velocities, 0);
  const nlohmann::json j = io::experiment_to_json(r);
  EXPECT_EQ(j.at("sensors").at("dvl").at("enabled"), false);
  EXPECT_EQ(j.at("sensors").at("gyro").at("enabled"), false);

  Scenario s2 = noisy_hover(true);
  s2.duration = 30.0;
  s2.plant.sensors.dvl.every = 4;
  const nlohmann::json j2 = io::experiment_to_json(run_experiment(s2, "lqr"));
  EXPECT_EQ(j2.at("sensors").at("dvl").at("enabled"), true);
  EXPECT_EQ(j2.at("sensors").at("dvl").at("every"), 4);
  EXPECT_DOUBLE_EQ(j2.at("sensors").at("dvl").at("noise_std_m_s").at(1).get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(j2.at("sensors").at("gyro").at("noise_std_rad_s").get<double>(), 0.05 * kDeg);
}

// The keys are read from the file with their ranges: [sensors.dvl] / [sensors.gyro].
TEST(Sensors, ReadFromTheScenarioFile) {
  toml::table o;
  o.insert("sensors.dvl.enabled", true);
  o.insert("sensors.dvl.noise_std", toml::array{0.01, 0.02, 0.03});
  o.insert("sensors.dvl.every", 2);
  o.insert("sensors.gyro.enabled", true);
  o.insert("sensors.gyro.noise_std", 1e-3);
  o.insert("sensors.seed", 9);
  const Scenario sc = io::load_scenario(test::source_path("scenarios/hover.toml"), o);
  EXPECT_TRUE(sc.plant.sensors.dvl.enabled);
  EXPECT_EQ(sc.plant.sensors.dvl.noise_std, Vec3(0.01, 0.02, 0.03));
  EXPECT_EQ(sc.plant.sensors.dvl.every, 2);
  EXPECT_TRUE(sc.plant.sensors.gyro.enabled);
  EXPECT_EQ(sc.plant.sensors.gyro.noise_std, 1e-3);
  EXPECT_EQ(sc.plant.sensors.seed, 9u);
}

}  // namespace
}  // namespace uuvmpc
