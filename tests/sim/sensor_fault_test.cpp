// Scripted sensor faults in SI: a jump on psi is radians inside (degrees only in files), and the
// one number of output "all" is metres on xi, eta, zeta and degrees on psi.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "uuvmpc/sim/sensor_fault.hpp"

namespace uuvmpc {
namespace {

Measurement clean_measurement(double t) {
  Measurement m;
  m.t = t;
  m.y = Vec4(1.0, 2.0, 3.0, 0.5);
  return m;
}

SensorFault jump(int output, double value) {
  SensorFault f;
  f.kind = SensorFaultKind::kJump;
  f.time = 1.0;
  f.duration = 2.0;
  f.output = output;
  f.value = value;
  return f;
}

TEST(SensorFaultJump, OnPsiIsInRadians) {
  SensorFaultInjector inject({jump(3, 0.25)});
  Measurement before = clean_measurement(0.5);
  EXPECT_EQ(inject.apply(before), 0);
  Measurement m = clean_measurement(1.5);
  EXPECT_EQ(inject.apply(m), 1U << 3);
  EXPECT_DOUBLE_EQ(m.y[3], 0.5 + 0.25);
  EXPECT_FALSE(m.valid[3]);
  EXPECT_DOUBLE_EQ(m.y[0], 1.0);
  EXPECT_TRUE(m.valid[0]);
}

TEST(SensorFaultJump, OfAllIsMetresOnPositionsAndDegreesOnPsi) {
  const SensorFault f = jump(-1, 2.0);
  const Vec4 o = f.offset();
  EXPECT_DOUBLE_EQ(o[0], 2.0);
  EXPECT_DOUBLE_EQ(o[1], 2.0);
  EXPECT_DOUBLE_EQ(o[2], 2.0);
  EXPECT_NEAR(o[3], 2.0 * std::numbers::pi / 180.0, 1e-15);
  SensorFaultInjector inject({f});
  Measurement m = clean_measurement(2.0);
  EXPECT_EQ(inject.apply(m), 0b1111);
  EXPECT_DOUBLE_EQ(m.y[2], 5.0);
  EXPECT_NEAR(m.y[3], 0.5 + 2.0 * std::numbers::pi / 180.0, 1e-15);
}

TEST(SensorFaultJump, OffsetIsZeroOnOutputsNotAffected) {
  const Vec4 o = jump(1, -0.7).offset();
  EXPECT_EQ(o, Vec4(0.0, -0.7, 0.0, 0.0));
}

}  // namespace
}  // namespace uuvmpc
