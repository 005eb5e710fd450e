// Every leg scored: the leg metrics of evaluate_experiment on synthetic logs whose errors are
// known exactly (steps, via-point segments, waypoint legs with cross-track error), and effort
// and thrust total variation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "support/synthetic_run.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

using test::synthetic_base;
using test::synthetic_run;

TEST(LegMetrics, EveryStepIsALegWithItsOwnStepMetrics) {
  Scenario sc = synthetic_base();
  sc.reference.steps = {{0.0, Vec4(0, 0, 1, 0)}, {50.0, Vec4(0, 0, 3, 0)}};
  // First order responses with time constant 5 s to each step.
  const ExperimentResult r = synthetic_run(sc, [](double t) {
    const double z = t < 50.0 ? 1.0 - std::exp(-t / 5.0) : 1.0 - std::exp(-50.0 / 5.0) + 2.0 * (1.0 - std::exp(-(t - 50.0) / 5.0));
    return Vec4(0, 0, z, 0);
  });
  ASSERT_EQ(r.legs.size(), 2u);
  EXPECT_EQ(r.legs[0].kind, "step");
  EXPECT_DOUBLE_EQ(r.legs[0].start, 0.0);
  EXPECT_DOUBLE_EQ(r.legs[0].end, 50.0);
  EXPECT_DOUBLE_EQ(r.legs[1].start, 50.0);
  ASSERT_EQ(r.legs[0].steps.size(), 1u);
  ASSERT_EQ(r.legs[1].steps.size(), 1u);
  // Rise 10 % -> 90 % of a first-order lag: tau ln 9 = 10.99 s on both legs (linear interpolation
  // between 0.5 s samples: within 0.05 s).
  EXPECT_NEAR(*r.legs[0].steps[0].m.rise_time_s, 5.0 * std::log(9.0), 0.05);
  EXPECT_NEAR(*r.legs[1].steps[0].m.rise_time_s, 5.0 * std::log(9.0), 0.05);
  EXPECT_DOUBLE_EQ(r.legs[1].steps[0].y0, 1.0);
  EXPECT_DOUBLE_EQ(r.legs[1].steps[0].y_ref, 3.0);
  // Max error of each leg: the step size at its start (the first leg's from y = 0).
  EXPECT_NEAR(r.legs[0].max_error[2], 1.0, 1e-12);
  EXPECT_NEAR(r.legs[1].max_error[2], 2.0 + std::exp(-10.0), 1e-9);
  // The paper's tables keep scoring the last step of each output.
  ASSERT_EQ(r.outputs.size(), 1u);
  EXPECT_DOUBLE_EQ(r.outputs[0].step_time, 50.0);
}

TEST(LegMetrics, ViaPointSegmentsCarryRmsAndMaxErrors) {
  Scenario sc = synthetic_base();
  sc.reference.points = {{40.0, Vec4(0, 0, 4, 0), Interpolation::kLinear}, {80.0, Vec4(0, 0, 4, 0), Interpolation::kLinear}};
  // The vehicle is 0.1 m above the reference everywhere: rms = max = 0.1 on every leg.
  const ExperimentResult r = synthetic_run(sc, [&](double t) { return Vec4(0, 0, sc.reference.at(t)[2] - 0.1, 0); });
  ASSERT_EQ(r.legs.size(), 3u);  // two segments and the hold after the last point
  EXPECT_EQ(r.legs[0].kind, "segment");
  EXPECT_EQ(r.legs[2].kind, "hold");
  for (const LegMetrics& l : r.legs) {
    EXPECT_NEAR(l.rms_error[2], 0.1, 1e-12);
    EXPECT_NEAR(l.max_error[2], 0.1, 1e-12);
    EXPECT_NEAR(l.rms_error[0], 0.0, 1e-15);
  }
  EXPECT_NEAR(r.rms_error[2], 0.1, 1e-12);
  // IAE of the whole run: 0.1 m for the run's length, nothing on the outputs that are held.
  const double length = r.loop.samples.back().t - r.loop.samples.front().t;
  EXPECT_NEAR(r.iae[2], 0.1 * length, 1e-9 * length);
  EXPECT_EQ(r.iae[0], 0.0);
}

// The whole run's IAE is the integral of |r - y| over every sample: for a step at t = 0 it is
// the step metrics' IAE (from the step to the end), e^-t/5 integrated exactly for the piecewise
// linear signal, and a heading error counts wrapped (a vehicle at 359 deg holding 1 deg is 2 deg off).
TEST(LegMetrics, TheRunsIaeIsTheIntegralOfTheAbsoluteErrorWithTheHeadingWrapped) {
  Scenario sc = synthetic_base();
  sc.reference.steps = {{0.0, Vec4(0, 0, 1, 0)}};
  const double off = 2.0 * std::numbers::pi / 180.0;
  const ExperimentResult r = synthetic_run(sc, [&](double t) {
    return Vec4(0, 0, 1.0 - std::exp(-t / 5.0), 2.0 * std::numbers::pi - off);
  });
  ASSERT_EQ(r.outputs.size(), 1u);
  EXPECT_NEAR(r.iae[2], r.outputs[0].m.iae, 1e-12);
  const double length = r.loop.samples.back().t;
  double trapezoid = 0.0;  // of e^-t/5 on the 0.5 s grid
  for (std::size_t k = 1; k < r.loop.samples.size(); ++k) {
    const double a = r.loop.samples[k - 1].t, b = r.loop.samples[k].t;
    trapezoid += 0.5 * (b - a) * (std::exp(-a / 5.0) + std::exp(-b / 5.0));
  }
  EXPECT_NEAR(r.iae[2], trapezoid, 1e-12);
  EXPECT_NEAR(r.iae[2], 5.0 * (1.0 - std::exp(-length / 5.0)), 0.01);  // the integral itself
  EXPECT_NEAR(r.iae[3], off * length, 1e-9);
}

TEST(LegMetrics, WaypointLegsHaveArrivalAndCrossTrackError) {
  Scenario sc = synthetic_base();
  sc.reference.initial = Vec4::Zero();
  sc.reference.waypoints = {{Vec3(30, 0, 0), 0.5, 0.0}, {Vec3(30, 30, 0), 0.5, 0.0}};
  ExperimentResult r;
  // A hand-made log: leg 0 for t < 60 at eta = 0.3 (cross-track e = +0.3), then leg 1 at
  // xi = 29.6 (e = -(29.6 - 30) sin 90 = +0.4) until the end, never arriving.
  for (int k = 0; k <= 200; ++k) {
    LoggedSample s;
    s.t = 0.5 * k;
    s.leg = s.t < 60.0 ? 0 : 1;
    s.x.tail<4>() = s.leg == 0 ? Vec4(0.5 * s.t, 0.3, 0, 0) : Vec4(29.6, 0.5 * (s.t - 60.0), 0, std::numbers::pi / 2);
    s.reference = s.x.tail<4>();
    r.loop.samples.push_back(s);
  }
  evaluate_experiment(sc, r);
  ASSERT_EQ(r.legs.size(), 2u);
  EXPECT_EQ(r.legs[0].kind, "waypoint");
  EXPECT_TRUE(r.legs[0].arrived);
  EXPECT_DOUBLE_EQ(r.legs[0].end, 60.0);
  EXPECT_FALSE(r.legs[1].arrived);
  EXPECT_NEAR(*r.legs[0].cross_track_rms, 0.3, 1e-12);
  EXPECT_NEAR(*r.legs[1].cross_track_max, 0.4, 1e-12);
  EXPECT_NEAR(*r.cross_track_max, 0.4, 1e-12);
  EXPECT_NEAR(*r.cross_track_rms, std::sqrt((120 * 0.09 + 81 * 0.16) / 201.0), 1e-12);
}

TEST(LegMetrics, EffortAndTotalVariationOfTheThrust) {
  Scenario sc = synthetic_base();
  sc.reference.steps = {{0.0, Vec4(0, 0, 1, 0)}};
  // Tz alternates +-100 N every sample: total variation 200 N per sample change, effort 100 N x 100 s.
  const ExperimentResult r = synthetic_run(
      sc, [](double) { return Vec4(0, 0, 1, 0); },
      [](double t) { return Vec4(0, 0, (static_cast<int>(std::lround(2 * t)) % 2 == 0) ? 100.0 : -100.0, 0); });
  EXPECT_NEAR(r.dof[2].total_variation, 199 * 200.0, 1e-9);  // the final sample repeats the last command
  EXPECT_NEAR(r.dof[0].total_variation, 0.0, 1e-15);
  EXPECT_NEAR(r.total_effort(), r.dof[2].effort, 1e-12);
  EXPECT_GT(r.dof[2].effort, 0.0);
}

}  // namespace
}  // namespace uuvmpc
