// The plant's optional velocity sensors ([sensors]): a DVL's [u v w] and a gyro's r, each with its
// own seeded noise and rate; the position and heading noise is untouched by them.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "support/test_paths.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {
namespace {

VehicleModel jiaolong() { return VehicleModel(io::load_vehicle(test::source_path("vehicles/jiaolong.toml"))); }

Vec8 moving() {
  Vec8 x0 = Vec8::Zero();
  x0.head<4>() << 0.5, 0.1, -0.05, 0.02;
  return x0;
}

TEST(VelocitySensors, NoneByDefault) {
  PlantSettings ps;
  Plant plant(jiaolong(), ps, moving());
  for (int k = 0; k < 10; ++k) {
    const Measurement m = plant.measure();
    EXPECT_EQ(m.measured_velocities, 0);
    EXPECT_EQ(m.nu, Vec4::Zero());
    plant.advance(Vec4::Zero(), 0.5);
  }
}

// Enabling the velocity sensors leaves every position and heading sample bit-identical: their
// noise has its own generator.
TEST(VelocitySensors, PositionNoiseUnchangedByThem) {
  PlantSettings a;
  a.disturbance.noise_std << 0.05, 0.05, 0.05, 0.01;
  PlantSettings b = a;
  b.sensors.dvl.enabled = true;
  b.sensors.dvl.noise_std << 0.01, 0.02, 0.03;
  b.sensors.gyro.enabled = true;
  b.sensors.gyro.noise_std = 1e-3;
  Plant pa(jiaolong(), a, moving()), pb(jiaolong(), b, moving());
  for (int k = 0; k < 200; ++k) {
    const Measurement ma = pa.measure(), mb = pb.measure();
    ASSERT_EQ(ma.y, mb.y) << k;
    ASSERT_EQ(mb.measured_velocities, 0x0F);
    pa.advance(Vec4(100.0, 0.0, 50.0, 0.0), 0.5);
    pb.advance(Vec4(100.0, 0.0, 50.0, 0.0), 0.5);
  }
}

// The k-th measurement carries the DVL when k % dvl.every == 0 and the gyro when k % gyro.every
// == 0; noise-free they give the plant's body velocities exactly.
TEST(VelocitySensors, RatesAndExactValuesWithoutNoise) {
  PlantSettings ps;
  ps.sensors.dvl.enabled = true;
  ps.sensors.dvl.every = 3;
  ps.sensors.gyro.enabled = true;
  ps.sensors.gyro.every = 2;
  Plant plant(jiaolong(), ps, moving());
  for (int k = 0; k < 30; ++k) {
    const Measurement m = plant.measure();
    EXPECT_EQ(m.velocity_measured(0), k % 3 == 0) << k;
    EXPECT_EQ(m.velocity_measured(1), k % 3 == 0) << k;
    EXPECT_EQ(m.velocity_measured(2), k % 3 == 0) << k;
    EXPECT_EQ(m.velocity_measured(3), k % 2 == 0) << k;
    for (int i = 0; i < 4; ++i) {
      if (m.velocity_measured(i)) {
        EXPECT_EQ(m.nu[i], plant.state()[i]) << k << " " << i;
      }
    }
    plant.advance(Vec4(200.0, 50.0, 0.0, 100.0), 0.5);
  }
}

// The noise has the stated standard deviation per channel (4000 samples: the sample standard
// deviation is within 5 % of sigma with probability > 0.999) and zero mean (|mean| < 4 sigma/sqrt(n)).
TEST(VelocitySensors, NoiseHasTheStatedStandardDeviation) {
  PlantSettings ps;
  ps.sensors.dvl.enabled = true;
  ps.sensors.dvl.noise_std << 0.01, 0.02, 0.005;
  ps.sensors.gyro.enabled = true;
  ps.sensors.gyro.noise_std = 2e-3;
  const Vec4 sigma(0.01, 0.02, 0.005, 2e-3);
  Plant plant(jiaolong(), ps, moving());
  constexpr int n = 4000;
  Vec4 sum = Vec4::Zero(), sq = Vec4::Zero();
  for (int k = 0; k < n; ++k) {
    const Measurement m = plant.measure();
    const Vec4 e = m.nu - plant.state().head<4>();
    sum += e;
    sq += e.cwiseProduct(e);
  }
  for (int i = 0; i < 4; ++i) {
    const double mean = sum[i] / n;
    const double sd = std::sqrt(sq[i] / n - mean * mean);
    EXPECT_NEAR(sd / sigma[i], 1.0, 0.05) << i;
    EXPECT_LT(std::abs(mean), 4.0 * sigma[i] / std::sqrt(n)) << i;
  }
}

TEST(VelocitySensors, SettingsRefuseBadValues) {
  PlantSettings ps;
  ps.sensors.dvl.every = 0;
  EXPECT_THROW(ps.validate(), SettingError);
  ps = PlantSettings{};
  ps.sensors.gyro.noise_std = -1.0;
  EXPECT_THROW(ps.validate(), SettingError);
  ps = PlantSettings{};
  ps.sensors.dvl.noise_std[1] = std::nan("");
  EXPECT_THROW(ps.validate(), SettingError);
}

}  // namespace
}  // namespace uuvmpc
