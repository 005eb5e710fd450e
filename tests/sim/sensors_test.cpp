// The plant's sensors (sim/sensor_simulator.hpp): the disturbance.noise_std shorthand drawn as it
// always was, each declared sensor at its rate, late by its latency, with its noise, outliers and
// dropouts, each from its own generator, and [plant.scale] sensor_noise on the true noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "support/vehicles.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {
namespace {

Vec8 moving() {
  Vec8 x0 = Vec8::Zero();
  x0.head<4>() << 0.5, 0.1, -0.05, 0.02;
  return x0;
}

const Vec4 kThrust(200.0, 50.0, 100.0, 100.0);

/// The readings of kind k in a measurement.
std::vector<SensorReading> of(const Measurement& m, SensorKind k) {
  std::vector<SensorReading> out;
  for (int i = 0; i < m.reading_count; ++i) {
    if (m.readings[static_cast<std::size_t>(i)].sensor == k) out.push_back(m.readings[static_cast<std::size_t>(i)]);
  }
  return out;
}

// Without [sensors] the measurement is the paper's: y = the true outputs plus N(0, noise_std^2)
// drawn in the order xi eta zeta psi from one generator seeded with disturbance.seed (as before
// the sensors existed), one reading of each output at every sample, no velocities.
TEST(PlantSensors, ShorthandIsThePapersMeasurementDrawnAsBefore) {
  PlantSettings ps;
  ps.disturbance.noise_std << 0.05, 0.0, 0.02, 0.01;
  ps.disturbance.seed = 11;
  Plant plant(test::jiaolong_model(), ps, moving());
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const Measurement m = plant.measure();
    Vec4 expected = plant.state().tail<4>();
    for (int i = 0; i < 4; ++i) {
      if (ps.disturbance.noise_std[i] > 0.0) expected[i] += ps.disturbance.noise_std[i] * normal(rng);
    }
    ASSERT_EQ(m.y, expected) << k;  // bit for bit
    EXPECT_EQ(m.updated, 0x0F);
    EXPECT_EQ(m.measured_velocities, 0);
    ASSERT_EQ(of(m, SensorKind::kPosition).size(), 1u);
    EXPECT_EQ(of(m, SensorKind::kPosition)[0].value.head<2>(), expected.head<2>());
    EXPECT_EQ(of(m, SensorKind::kDepth)[0].value[0], expected[2]);
    EXPECT_EQ(of(m, SensorKind::kHeading)[0].value[0], expected[3]);
    EXPECT_EQ(of(m, SensorKind::kDepth)[0].time, m.t);
    plant.advance(kThrust, 0.5);
  }
}

// A 10 Hz depth sensor sampled by a 2 Hz controller: five readings per sample, at the plant's
// steps 0.1 s apart, each the true depth then (noise-free); y holds the latest.
TEST(PlantSensors, RateGivesReadingsBetweenSamplesOfTheStateThen) {
  PlantSettings ps;
  ps.sensors.depth.enabled = true;
  ps.sensors.depth.timing.rate = 10.0;
  Plant plant(test::jiaolong_model(), ps, moving());
  (void)plant.measure();  // t = 0: the first reading
  for (int k = 1; k <= 6; ++k) {
    std::vector<double> truth;
    for (int s = 0; s < 5; ++s) {
      plant.advance(kThrust, 0.1);
      truth.push_back(plant.state()[kZeta]);
    }
    const Measurement m = plant.measure();
    const auto depth = of(m, SensorKind::kDepth);
    ASSERT_EQ(depth.size(), 5u) << k;
    for (int s = 0; s < 5; ++s) {
      EXPECT_NEAR(depth[static_cast<std::size_t>(s)].time, m.t - 0.4 + 0.1 * s, 1e-9) << k << " " << s;
      EXPECT_EQ(depth[static_cast<std::size_t>(s)].value[0], truth[static_cast<std::size_t>(s)]);
    }
    EXPECT_EQ(m.y[2], truth.back());
    EXPECT_TRUE(m.updated & 0x04);
  }
}

// A 1 Hz USBL fix 1.5 s late: it describes the vehicle 1.5 s before it arrives; the controller's
// y keeps the last fix between arrivals (updated says which samples brought one).
TEST(PlantSensors, LatencyDelaysEachFixByItsOwnTime) {
  PlantSettings ps;
  ps.sensors.position.enabled = true;
  ps.sensors.position.timing.rate = 1.0;
  ps.sensors.position.timing.latency = 1.5;
  const Vec8 x0 = moving();
  Plant plant(test::jiaolong_model(), ps, x0);
  std::vector<Eigen::Vector2d> truth;  // xi eta at t = 0, 0.5, 1.0, ...
  int fixes = 0;
  for (int k = 0; k < 20; ++k) {
    truth.push_back(plant.state().segment<2>(kXi));
    const Measurement m = plant.measure();
    const auto fix = of(m, SensorKind::kPosition);
    if (k < 3) {
      EXPECT_TRUE(fix.empty()) << k;
      EXPECT_EQ(m.y.head<2>(), x0.segment<2>(kXi)) << k;  // the initial state until the first fix
    }
    for (const SensorReading& r : fix) {
      ++fixes;
      EXPECT_NEAR(m.t - r.time, 1.5, 1e-9);
      const auto j = static_cast<std::size_t>(std::lround(r.time / 0.5));
      EXPECT_EQ(r.value.head<2>(), truth[j]) << k;
      EXPECT_EQ(m.y.head<2>(), r.value.head<2>());
    }
    EXPECT_EQ((m.updated & 0x03) != 0, !fix.empty()) << k;
    plant.advance(kThrust, 0.5);
  }
  EXPECT_EQ(fixes, 9);  // fixes of t = 0 .. 8 s have arrived by t = 9.5 s
}

// The noise has the declared standard deviation times sensor_noise; outliers and dropouts come at
// their probabilities. Samples of 4000: the standard deviation within 5 % of sigma, a rate within
// 4 binomial standard deviations.
TEST(PlantSensors, NoiseOutliersAndDropoutsHaveTheirStatistics) {
  PlantSettings ps;
  ps.sensors.heading.enabled = true;
  ps.sensors.heading.noise_std[0] = 0.01;
  ps.sensors.dvl.enabled = true;
  ps.sensors.dvl.noise_std << 0.01, 0.02, 0.005;
  ps.sensors.dvl.timing.dropout_probability = 0.2;
  ps.sensors.depth.enabled = true;
  ps.sensors.depth.noise_std[0] = 0.001;
  ps.sensors.depth.outlier_std[0] = 1.0;
  ps.sensors.depth.timing.outlier_probability = 0.1;
  ps.scale.sensor_noise = 2.0;
  Plant plant(test::jiaolong_model(), ps, moving());
  constexpr int n = 4000;
  double head_sq = 0.0;
  Vec3 dvl_sq = Vec3::Zero();
  int dvl = 0, outliers = 0;
  for (int k = 0; k < n; ++k) {
    const Measurement m = plant.measure();
    const double e = of(m, SensorKind::kHeading).at(0).value[0] - plant.state()[kPsi];
    head_sq += e * e;
    for (const SensorReading& r : of(m, SensorKind::kDvl)) {
      ++dvl;
      const Vec3 d = r.value - plant.state().head<3>();
      dvl_sq += d.cwiseProduct(d);
    }
    outliers += std::abs(of(m, SensorKind::kDepth).at(0).value[0] - plant.state()[kZeta]) > 0.02;  // > 10 sigma
  }
  EXPECT_NEAR(std::sqrt(head_sq / n) / (2.0 * 0.01), 1.0, 0.05);
  const Vec3 sigma(0.01, 0.02, 0.005);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::sqrt(dvl_sq[i] / dvl) / (2.0 * sigma[i]), 1.0, 0.06) << i;
  EXPECT_NEAR(dvl, 0.8 * n, 4.0 * std::sqrt(n * 0.8 * 0.2));
  // An outlier of 1 m sigma is beyond 2 cm with probability 0.984.
  EXPECT_NEAR(outliers, 0.1 * 0.984 * n, 4.0 * std::sqrt(n * 0.1 * 0.9));
}

// Each sensor has its own generator: declaring a DVL leaves the heading's readings and the
// shorthand's position draws bit for bit as they were.
TEST(PlantSensors, DeclaringOneSensorLeavesTheOthersUnchanged) {
  PlantSettings a;
  a.disturbance.noise_std << 0.05, 0.05, 0.0, 0.0;
  a.sensors.heading.enabled = true;
  a.sensors.heading.noise_std[0] = 0.01;
  PlantSettings b = a;
  b.sensors.dvl.enabled = true;
  b.sensors.dvl.noise_std << 0.01, 0.02, 0.03;
  Plant pa(test::jiaolong_model(), a, moving()), pb(test::jiaolong_model(), b, moving());
  for (int k = 0; k < 100; ++k) {
    const Measurement ma = pa.measure(), mb = pb.measure();
    ASSERT_EQ(ma.y, mb.y) << k;
    ASSERT_EQ(of(ma, SensorKind::kHeading).at(0).value, of(mb, SensorKind::kHeading).at(0).value) << k;
    EXPECT_EQ(of(mb, SensorKind::kDvl).size(), 1u);
    EXPECT_EQ(mb.measured_velocities, 0x07);
    pa.advance(kThrust, 0.5);
    pb.advance(kThrust, 0.5);
  }
}

// The DVL's and gyro's `every`: the k-th sample carries them when k % every == 0.
TEST(PlantSensors, EveryKthSampleForTheOlderKey) {
  PlantSettings ps;
  ps.sensors.dvl.enabled = true;
  ps.sensors.dvl.timing.every = 3;
  ps.sensors.gyro.enabled = true;
  ps.sensors.gyro.timing.every = 2;
  Plant plant(test::jiaolong_model(), ps, moving());
  for (int k = 0; k < 30; ++k) {
    const Measurement m = plant.measure();
    EXPECT_EQ(m.velocity_measured(0), k % 3 == 0) << k;
    EXPECT_EQ(m.velocity_measured(3), k % 2 == 0) << k;
    if (m.velocity_measured(0)) {
      EXPECT_EQ(m.nu.head<3>(), plant.state().head<3>()) << k;
    }
    if (m.velocity_measured(3)) {
      EXPECT_EQ(m.nu[3], plant.state()[kR]) << k;
    }
    plant.advance(kThrust, 0.5);
  }
}

TEST(PlantSensors, SettingsRefuseBadValuesAndTheShorthandOnADeclaredOutput) {
  PlantSettings ps;
  ps.sensors.dvl.timing.every = 0;
  EXPECT_THROW(ps.validate(), SettingError);
  ps = PlantSettings{};
  ps.sensors.gyro.noise_std[0] = -1.0;
  EXPECT_THROW(ps.validate(), SettingError);
  ps = PlantSettings{};
  ps.sensors.dvl.noise_std[1] = std::nan("");
  EXPECT_THROW(ps.validate(), SettingError);
  ps = PlantSettings{};
  ps.sensors.depth.enabled = true;
  ps.disturbance.noise_std[2] = 0.01;
  try {
    ps.validate();
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "disturbance.noise_std[2]");
    EXPECT_NE(e.problem().find("sensors.depth.noise_std"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uuvmpc
