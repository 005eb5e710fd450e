// The estimator of the model-based controllers (control/estimator.hpp): checked against an
// independent Kalman filter written here in its textbook joint form, and for what it adds to it:
// late readings fused at the time they describe, readings between samples, the gate, the
// disturbance states' offset-free estimate, heading wrap, and no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Cholesky>

#include "support/open_water.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/estimator.hpp"
#include "uuvmpc/model/kinematics.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.5;
constexpr double kDeg = std::numbers::pi / 180.0;

/// Position, depth and heading every sample with the given noise; optionally a DVL and a gyro.
EstimatorSettings settings(double position, double depth, double heading_deg, bool velocities = false) {
  EstimatorSettings s;
  SensorSuite suite;
  suite.position.enabled = suite.depth.enabled = suite.heading.enabled = true;
  suite.position.noise_std[0] = position;
  suite.depth.noise_std[0] = depth;
  suite.heading.noise_std[0] = heading_deg * kDeg;
  if (velocities) {
    suite.dvl.enabled = suite.gyro.enabled = true;
    suite.dvl.noise_std << 0.01, 0.01, 0.01;
    suite.gyro.noise_std[0] = 0.05 * kDeg;
  }
  s.sensors = suite;
  return s;
}

Measurement outputs(double t, const Vec4& y) {
  Measurement m;
  m.t = t;
  m.y = y;
  return m;
}

SensorReading reading(SensorKind k, double time, const Vec3& value) {
  SensorReading r;
  r.sensor = k;
  r.time = time;
  r.value = value;
  return r;
}

// Every sample, every output, no delay: the filter is the textbook Kalman filter (joint update
// with the gain P H^T (H P H^T + R)^-1, then the time update with the same A, B, Q), to round-off.
TEST(Estimator, EqualsTheTextbookKalmanFilterForReadingsEverySample) {
  EstimatorSettings s = settings(0.1, 0.02, 0.5);
  s.gate_sigma = 1e3;  // the textbook filter has no gate
  Estimator est(s, test::jiaolong_model().vehicle().thrusters, kTs);
  const ActuatedModel model = discretise_actuated(test::jiaolong_model(), Vec8::Zero(), kTs, true);
  est.reset(Vec8::Zero(), Vec4::Zero(), model);
  Vec16 z = est.estimate();
  Mat16 P = est.covariance();
  Eigen::Matrix<double, 4, 16> H = Eigen::Matrix<double, 4, 16>::Zero();
  for (int i = 0; i < 4; ++i) H(i, kXi + i) = 1.0;
  const Vec4 r(0.01, 0.01, 4e-4, std::pow(0.5 * kDeg, 2));
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 60; ++k) {
    const Vec4 y(0.3 * n(rng), 0.3 * n(rng), 0.05 * n(rng), 0.02 * n(rng));
    const Vec4 u(200.0 * n(rng), 100.0 * n(rng), 50.0 * n(rng), 80.0 * n(rng));
    ASSERT_EQ(est.correct(outputs(kTs * k, y)), EstimatorStatus::kOk);
    // The textbook update.
    const Mat4 S = H * P * H.transpose() + Mat4(r.asDiagonal());
    const Eigen::Matrix<double, 16, 4> K = P * H.transpose() * S.inverse();
    Vec4 e = y - H * z;
    e[3] = wrap_angle(e[3]);
    z += K * e;
    P = (Mat16::Identity() - K * H) * P;
    EXPECT_LE((est.estimate() - z).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + z.cwiseAbs().maxCoeff())) << k;
    EXPECT_LE((est.covariance() - P).cwiseAbs().maxCoeff(), 1e-8 * P.cwiseAbs().maxCoeff()) << k;
    // The time update with the filter's own matrices.
    Mat16 A, Q;
    Mat16x4 B;
    Vec16 c;
    const Vec4 applied = u.cwiseAbs().cwiseMax(z.segment<4>(kThrustStates).cwiseAbs());
    est.transition(model, z[kPsi], applied, A, B, c, Q);
    ASSERT_EQ(est.predict(model, u), EstimatorStatus::kOk);
    z = A * z + B * u + c;
    P = A * P * A.transpose() + Q;
    EXPECT_LE((est.estimate() - z).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + z.cwiseAbs().maxCoeff())) << k;
  }
}

// A sensor that does not report leaves the estimate at the model's prediction exactly.
TEST(Estimator, NoReadingNoUpdate) {
  Estimator est(settings(0.1, 0.02, 0.5), test::jiaolong_model().vehicle().thrusters, kTs);
  const ActuatedModel model = discretise_actuated(test::jiaolong_model(), Vec8::Zero(), kTs, true);
  est.reset(Vec8::Zero(), Vec4::Zero(), model);
  ASSERT_EQ(est.predict(model, Vec4(500.0, 0.0, 0.0, 0.0)), EstimatorStatus::kOk);
  const Vec16 prior = est.estimate();
  const Mat16 prior_P = est.covariance();
  Measurement none;
  none.t = kTs;
  none.has_readings = true;  // an empty list: nothing reported
  ASSERT_EQ(est.correct(none), EstimatorStatus::kOk);
  EXPECT_EQ(est.estimate(), prior);
  EXPECT_EQ(est.covariance(), prior_P);
}

// A fix that arrives 1.5 s late, fused at the time it describes: after it, the estimate is the
// one of a filter that got the same fix in time, and not the one of fusing it as if it were new.
// The re-run keeps each sample's transition as it was (built at the estimate of then, which the
// fix moves only through the disturbance force's heading rotation here): equal to 1e-6, against a
// difference of more than 1e-3 for the naive filter. model_error 0, so that the process noise does
// not depend on the estimate either.
TEST(Estimator, ALateFixIsFusedAtTheTimeItDescribes) {
  EstimatorSettings s = settings(0.2, 0.02, 0.5);
  s.model_error = 0.0;
  s.sensors.position.timing.latency = 1.5;
  Estimator late(s, test::jiaolong_model().vehicle().thrusters, kTs), on_time(s, test::jiaolong_model().vehicle().thrusters, kTs),
      naive(s, test::jiaolong_model().vehicle().thrusters, kTs);
  EXPECT_GE(late.buffer_samples(), 4);
  const ActuatedModel model = discretise_actuated(test::jiaolong_model(), Vec8::Zero(), kTs, true);
  for (Estimator* e : {&late, &on_time, &naive}) e->reset(Vec8::Zero(), Vec4::Zero(), model);
  const Vec3 fix(0.4, -0.3, 0.0);
  for (int k = 0; k <= 6; ++k) {
    const double t = kTs * k;
    Measurement ml, mo, mn;
    ml.t = mo.t = mn.t = t;
    for (Measurement* m : {&ml, &mo, &mn}) {
      (void)m->add(reading(SensorKind::kDepth, t, Vec3(0.01 * k, 0, 0)));
      (void)m->add(reading(SensorKind::kHeading, t, Vec3(0.001 * k, 0, 0)));
    }
    if (k == 1) (void)mo.add(reading(SensorKind::kPosition, t, fix));                  // in time
    if (k == 4) (void)ml.add(reading(SensorKind::kPosition, t - 1.5, fix));            // 1.5 s late
    if (k == 4) (void)mn.add(reading(SensorKind::kPosition, t, fix));                  // as if new
    ASSERT_EQ(late.correct(ml), EstimatorStatus::kOk);
    ASSERT_EQ(on_time.correct(mo), EstimatorStatus::kOk);
    ASSERT_EQ(naive.correct(mn), EstimatorStatus::kOk);
    if (k >= 4) {
      EXPECT_LE((late.estimate() - on_time.estimate()).head<12>().cwiseAbs().maxCoeff(), 1e-6) << k;
      EXPECT_LE((late.covariance() - on_time.covariance()).cwiseAbs().maxCoeff(), 1e-6 * on_time.covariance().norm());
      EXPECT_GT((naive.estimate() - on_time.estimate()).segment<2>(kXi).norm(), 1e-3) << k;
    }
    const Vec4 u(300.0, -100.0, 0.0, 50.0);
    for (Estimator* e : {&late, &on_time, &naive}) ASSERT_EQ(e->predict(model, u), EstimatorStatus::kOk);
  }
  EXPECT_EQ(late.counts(SensorKind::kPosition).fused, 1);
  // Older than the buffer: counted, not fused.
  Measurement old;
  old.t = kTs * 7;
  (void)old.add(reading(SensorKind::kPosition, old.t - 10.0, fix));
  ASSERT_EQ(late.correct(old), EstimatorStatus::kOk);
  EXPECT_EQ(late.counts(SensorKind::kPosition).too_old, 1);
}

// A reading between two samples is taken on the state interpolated along the model: a vehicle
// gliding at 0.5 m/s without thrust, read exactly at t_j + 0.3 Ts, gives almost no innovation (the
// curvature of its slowing-down over the sample, under 1 mm), while taking the reading as one of
// t_j contradicts the estimate by the 7.5 cm travelled.
TEST(Estimator, AReadingBetweenSamplesIsTakenAtItsTime) {
  EstimatorSettings s = settings(0.01, 0.01, 0.1);
  Estimator est(s, test::jiaolong_model().vehicle().thrusters, kTs);
  Vec8 x0 = Vec8::Zero();
  x0[kU] = 0.5;
  const ActuatedModel model = discretise_actuated(test::jiaolong_model(), x0, kTs, true);
  est.reset(x0, Vec4::Zero(), model);
  Measurement m0 = outputs(0.0, x0.tail<4>());
  ASSERT_EQ(est.correct(m0), EstimatorStatus::kOk);
  ASSERT_EQ(est.predict(model, Vec4::Zero()), EstimatorStatus::kOk);
  // The model's own motion from 0 to 0.3 Ts, the reading's truth.
  const ActuatedModel part = discretise_actuated(test::jiaolong_model(), x0, 0.3 * kTs, true);
  Vec12 z0 = Vec12::Zero();
  z0.head<8>() = x0;
  const Vec12 z_at = part.Ad * z0 + part.dd;
  const Vec16 prior = est.estimate();
  Measurement m1;
  m1.t = kTs;
  (void)m1.add(reading(SensorKind::kPosition, 0.3 * kTs, Vec3(z_at[kXi], z_at[kEta], 0.0)));
  ASSERT_EQ(est.correct(m1), EstimatorStatus::kOk);
  const double moved = (est.estimate() - prior).segment<2>(kXi).norm();
  EXPECT_LT(moved, 1e-3);
  // The same value as a reading of t = 0 contradicts the estimate by 0.075 m (beyond the gate of
  // 1 cm fixes: opened here, so that the fix is taken).
  s.gate_sigma = 1e3;
  Estimator est2(s, test::jiaolong_model().vehicle().thrusters, kTs);
  est2.reset(x0, Vec4::Zero(), model);
  ASSERT_EQ(est2.correct(m0), EstimatorStatus::kOk);
  ASSERT_EQ(est2.predict(model, Vec4::Zero()), EstimatorStatus::kOk);
  Measurement m2;
  m2.t = kTs;
  (void)m2.add(reading(SensorKind::kPosition, 0.0, Vec3(z_at[kXi], z_at[kEta], 0.0)));
  ASSERT_EQ(est2.correct(m2), EstimatorStatus::kOk);
  EXPECT_GT((est2.estimate() - prior).segment<2>(kXi).norm(), 20.0 * moved);
}

// The gate: a 5 m outlier on 0.1 m fixes is rejected and counted, ordinary fixes pass, and after
// reacquire_after rejections in a row the next fix is fused whatever it says.
TEST(Estimator, TheGateRejectsOutliersAndReacquiresALostVehicle) {
  EstimatorSettings s = settings(0.1, 0.02, 0.5);
  s.reacquire_after = 3;
  Estimator est(s, test::jiaolong_model().vehicle().thrusters, kTs);
  const ActuatedModel model = discretise_actuated(test::jiaolong_model(), Vec8::Zero(), kTs, true);
  est.reset(Vec8::Zero(), Vec4::Zero(), model);
  EXPECT_DOUBLE_EQ(est.gate(1), 25.0);
  EXPECT_NEAR(est.gate(2), -2.0 * std::log(std::erfc(5.0 / std::sqrt(2.0))), 1e-9);
  EXPECT_GT(est.gate(3), est.gate(2));
  auto step = [&](int k, const Vec3& fix) {
    Measurement m;
    m.t = kTs * k;
    (void)m.add(reading(SensorKind::kPosition, m.t, fix));
    (void)m.add(reading(SensorKind::kDepth, m.t, Vec3::Zero()));
    (void)m.add(reading(SensorKind::kHeading, m.t, Vec3::Zero()));
    ASSERT_EQ(est.correct(m), EstimatorStatus::kOk);
    ASSERT_EQ(est.predict(model, Vec4::Zero()), EstimatorStatus::kOk);
  };
  for (int k = 0; k < 20; ++k) step(k, Vec3(0.05 * ((k % 3) - 1), 0.0, 0.0));
  EXPECT_EQ(est.counts(SensorKind::kPosition).rejected, 0);
  step(20, Vec3(5.0, 0.0, 0.0));
  EXPECT_EQ(est.counts(SensorKind::kPosition).rejected, 1);
  EXPECT_LT(std::abs(est.estimate()[kXi]), 0.05);
  // The vehicle "is" 5 m away from now on: three rejections, then the fix is taken.
  for (int k = 21; k < 24; ++k) step(k, Vec3(5.0, 0.0, 0.0));
  EXPECT_EQ(est.counts(SensorKind::kPosition).rejected, 3);
  EXPECT_GT(est.estimate()[kXi], 0.5);
}

// A constant unknown force (a current's drag, a trim error) on the plant: the estimate stays
// offset-free and the disturbance states take it up.
TEST(Estimator, TheDisturbanceStatesMakeTheEstimateOffsetFree) {
  const EstimatorSettings s = settings(0.001, 0.001, 0.01);
  Estimator est(s, test::jiaolong_model().vehicle().thrusters, kTs);
  PlantSettings ps = test::open_water();
  ps.scale.net_buoyancy = 300.0;  // 300 N heavy: the model thinks it is neutral
  Plant plant(test::jiaolong_model(), ps, Vec8::Zero());
  const ActuatedModel model = discretise_actuated(test::jiaolong_model(), Vec8::Zero(), kTs, true);
  est.reset(Vec8::Zero(), Vec4::Zero(), model);
  const Vec4 u(0.0, 0.0, -300.0, 0.0);  // holds it: the plant stays put
  for (int k = 0; k < 1200; ++k) {
    ASSERT_EQ(est.correct(plant.measure()), EstimatorStatus::kOk);
    ASSERT_EQ(est.predict(discretise_actuated(test::jiaolong_model(), est.vehicle_state(), kTs, true), u), EstimatorStatus::kOk);
    plant.advance(u, kTs);
  }
  EXPECT_NEAR(est.disturbance()[2], 300.0, 10.0);
  EXPECT_NEAR(est.vehicle_state()[kZeta], plant.state()[kZeta], 1e-3);
  EXPECT_NEAR(est.vehicle_state()[kW], plant.state()[kW], 1e-4);
}

// The heading's innovation is wrapped: a compass at +179 deg with the estimate at -179 deg is 2 deg
// away, not 358.
TEST(Estimator, HeadingInnovationIsWrapped) {
  Estimator est(settings(0.1, 0.02, 0.5), test::jiaolong_model().vehicle().thrusters, kTs);
  Vec8 x0 = Vec8::Zero();
  x0[kPsi] = -179.0 * kDeg;
  est.reset(x0, Vec4::Zero(), discretise_actuated(test::jiaolong_model(), x0, kTs, true));
  Vec4 y = x0.tail<4>();
  y[3] = 179.0 * kDeg;
  ASSERT_EQ(est.correct(outputs(0.0, y)), EstimatorStatus::kOk);
  const double moved = est.estimate()[kPsi] - x0[kPsi];
  EXPECT_LT(moved, 0.0);
  EXPECT_GT(moved, -2.0 * kDeg);
}

TEST(Estimator, InvalidAndNonFiniteReadingsAreCountedNotFused) {
  Estimator est(settings(0.1, 0.02, 0.5), test::jiaolong_model().vehicle().thrusters, kTs);
  est.reset(Vec8::Zero(), Vec4::Zero(), discretise_actuated(test::jiaolong_model(), Vec8::Zero(), kTs, true));
  const Vec16 before = est.estimate();
  Measurement m;
  m.t = 0.0;
  SensorReading bad = reading(SensorKind::kDepth, 0.0, Vec3(1.0, 0, 0));
  bad.valid = false;
  (void)m.add(bad);
  (void)m.add(reading(SensorKind::kHeading, 0.0, Vec3(std::nan(""), 0, 0)));
  ASSERT_EQ(est.correct(m), EstimatorStatus::kOk);
  EXPECT_EQ(est.estimate(), before);
  EXPECT_EQ(est.counts(SensorKind::kDepth).invalid, 1);
  EXPECT_EQ(est.counts(SensorKind::kHeading).invalid, 1);
  // The legacy form: an invalid output channel is left out.
  Measurement legacy = outputs(0.0, Vec4(0.0, 0.0, 5.0, 0.0));
  legacy.valid[2] = false;
  ASSERT_EQ(est.correct(legacy), EstimatorStatus::kOk);
  EXPECT_LT(std::abs(est.estimate()[kZeta]), 1e-12);
}

TEST(Estimator, SettingsAreCheckedByKey) {
  EstimatorSettings s;
  s.gate_sigma = 0.0;
  try {
    Estimator est(s, test::jiaolong_model().vehicle().thrusters, kTs);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "estimator.gate_sigma") << e.what();
  }
  // Noise: the override, else the declared value, never below the floor.
  EstimatorSettings t = settings(0.0, 0.05, 0.0);
  EXPECT_EQ(t.assumed_noise(SensorKind::kPosition, 0), EstimatorSettings::kNoiseFloor[0]);
  EXPECT_EQ(t.assumed_noise(SensorKind::kDepth, 0), 0.05);
  t.depth_std = 0.2;
  EXPECT_EQ(t.assumed_noise(SensorKind::kDepth, 0), 0.2);
}

TEST(Estimator, StateRestoresBitForBit) {
  Estimator est(settings(0.1, 0.02, 0.5, true), test::jiaolong_model().vehicle().thrusters, kTs);
  const ActuatedModel model = discretise_actuated(test::jiaolong_model(), Vec8::Zero(), kTs, true);
  est.reset(Vec8::Zero(), Vec4::Zero(), model);
  const Estimator::State saved = est.state();
  auto run = [&] {
    for (int k = 0; k < 5; ++k) {
      Measurement m = outputs(kTs * k, Vec4(0.1 * k, 0.0, 0.05, 0.0));
      m.nu = Vec4(0.1, 0.0, 0.0, 0.0);
      m.measured_velocities = 0x0F;
      (void)est.correct(m);
      (void)est.predict(model, Vec4(100.0, 0.0, 0.0, 0.0));
    }
    return est.estimate();
  };
  const Vec16 a = run();
  ASSERT_TRUE(est.restore(saved));
  EXPECT_EQ(run(), a);
}

// correct() and predict() allocate nothing, with a late reading's re-run included.
TEST(Estimator, UpdatesDoNotAllocate) {
  EstimatorSettings s = settings(0.2, 0.02, 0.5, true);
  s.sensors.position.timing.latency = 1.0;
  Estimator est(s, test::jiaolong_model().vehicle().thrusters, kTs);
  const ActuatedModel model = discretise_actuated(test::jiaolong_model(), Vec8::Zero(), kTs, true);
  est.reset(Vec8::Zero(), Vec4::Zero(), model);
  Measurement m;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 10; ++k) {
    m.reading_count = 0;
    m.t = kTs * k;
    (void)m.add(reading(SensorKind::kDepth, m.t - 0.2, Vec3(0.01, 0, 0)));
    (void)m.add(reading(SensorKind::kDvl, m.t, Vec3(0.01, 0, 0)));
    if (k >= 2) (void)m.add(reading(SensorKind::kPosition, m.t - 1.0, Vec3(0.1, 0.1, 0)));
    (void)est.correct(m);
    (void)est.predict(model, Vec4(100.0, 0.0, 0.0, 0.0));
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(est.counts(SensorKind::kPosition).fused, 8);
}

}  // namespace
}  // namespace uuvmpc
