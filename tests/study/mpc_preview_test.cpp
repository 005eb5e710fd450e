// The MPC's reference preview ([mpc] preview): with the schedule known ahead, Rs stacks
// r(k+1..k+Np). Measured on the closed loop: on a scheduled step and on a ramp the IAE with
// preview is at most 0.7 x without; on a step at t = 0 preview changes nothing; no allocation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "support/open_water.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/study/closed_loop.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.5;

ClosedLoopResult run(const ReferenceSchedule& ref, const MpcSettings& s, double duration, const Vec8& x0 = Vec8::Zero()) {
  MpcController mpc(test::jiaolong_model(), kTs, s);
  mpc.reset(x0, Vec4::Zero());
  Plant plant(test::jiaolong_model(), test::open_water(), x0);
  return run_closed_loop(plant, mpc, ref, duration);
}

ClosedLoopResult run(const ReferenceSchedule& ref, bool preview, double duration) {
  MpcSettings s;
  s.preview = preview;
  return run(ref, s, duration);
}

double max_depth(const ClosedLoopResult& r) {
  double z = -1e9;
  for (const LoggedSample& s : r.samples) z = std::max(z, s.x[kZeta]);
  return z;
}

/// Integral of |r - y| of output `out` over the run (trapezoidal rule on the samples).
double iae(const ClosedLoopResult& r, int out) {
  double s = 0.0;
  for (std::size_t k = 1; k < r.samples.size(); ++k) {
    const double e0 = std::abs(r.samples[k - 1].reference[out] - r.samples[k - 1].x[4 + out]);
    const double e1 = std::abs(r.samples[k].reference[out] - r.samples[k].x[4 + out]);
    s += 0.5 * (e0 + e1) * (r.samples[k].t - r.samples[k - 1].t);
  }
  return s;
}

TEST(MpcPreview, ScheduledStepIaeAtMostSevenTenthsOfWithout) {
  ReferenceSchedule ref;
  ref.steps.push_back({30.0, Vec4(0.0, 0.0, 1.0, 0.0)});
  const double with = iae(run(ref, true, 100.0), 2), without = iae(run(ref, false, 100.0), 2);
  RecordProperty("iae_ratio", std::to_string(with / without));
  EXPECT_LE(with, 0.7 * without) << "with " << with << " without " << without;
}

TEST(MpcPreview, RampIaeAtMostSevenTenthsOfWithout) {
  ReferenceSchedule ref;  // depth 0 -> 5 m at 0.1 m/s from t = 10 s, then held
  ref.points.push_back({10.0, Vec4::Zero(), Interpolation::kLinear});
  ref.points.push_back({60.0, Vec4(0.0, 0.0, 5.0, 0.0), Interpolation::kLinear});
  const double with = iae(run(ref, true, 120.0), 2), without = iae(run(ref, false, 120.0), 2);
  RecordProperty("iae_ratio", std::to_string(with / without));
  EXPECT_LE(with, 0.7 * without) << "with " << with << " without " << without;
}

/// The largest move of output `out` away from the next target `to`, beyond `from`, before `t_step`.
double wrong_way(const ClosedLoopResult& r, int out, double from, double to, double t_step) {
  double worst = 0.0;
  const double sign = to > from ? 1.0 : -1.0;
  for (const LoggedSample& s : r.samples) {
    if (s.t < t_step) worst = std::max(worst, sign * (from - s.x[4 + out]));
  }
  return worst;
}

// A previewed step never moves the output the wrong way by more than 0.5 % of the step:
// a dive 0 -> 5 m with the step back to 2 m at 90 s, a turn 0 -> 30 deg with the turn
// back at 70 s. With the whole horizon previewed (preview_time = Np Ts, as before) the dive went
// 27 cm (9.5 %) and the turn 5.4 deg (18 %) the wrong way first; with the fitted preview_time
// 0.01 % and 0.05 %. The preview still pays (the IAE tests above).
TEST(MpcPreview, APreviewedStepNeverMovesTheWrongWay) {
  struct Case {
    int out;
    double first, back, t_back, duration;
  };
  for (const Case c : {Case{2, 5.0, 2.0, 90.0, 120.0}, Case{3, 30.0 * std::numbers::pi / 180.0, 0.0, 70.0, 100.0}}) {
    ReferenceSchedule ref;
    Vec4 a = Vec4::Zero(), b = Vec4::Zero();
    a[c.out] = c.first;
    b[c.out] = c.back;
    ref.steps.push_back({0.0, a});
    ref.steps.push_back({c.t_back, b});
    const double step = std::abs(c.first - c.back);
    const ClosedLoopResult fitted = run(ref, MpcSettings{}, c.duration);
    EXPECT_LE(wrong_way(fitted, c.out, c.first, c.back, c.t_back), 0.005 * step) << "output " << c.out;
    EXPECT_EQ(fitted.unusable_steps(), 0);
    MpcSettings whole;
    whole.preview_time = Vec4::Constant(1e4);  // clamped to the horizon
    EXPECT_GT(wrong_way(run(ref, whole, c.duration), c.out, c.first, c.back, c.t_back), 0.05 * step) << "output " << c.out;
  }
}

// The fitted preview lead: shorter than the horizon, at least the control horizon, and given
// back as MpcSettings::preview_time; a given preview_time is kept.
TEST(MpcPreview, PreviewTimeIsFittedWithinTheHorizon) {
  const MpcController mpc(test::jiaolong_model(), kTs, MpcSettings{});
  const MpcSettings& s = mpc.settings();
  ASSERT_TRUE(s.preview_time.has_value());
  for (int d = 0; d < 4; ++d) {
    EXPECT_LT((*s.preview_time)[d], s.Np * kTs) << d;
    EXPECT_GE((*s.preview_time)[d], s.Nc * kTs) << d;
  }
  MpcSettings given;
  given.preview_time = Vec4(1.0, 2.0, 3.0, 4.0);
  EXPECT_EQ(*MpcController(test::jiaolong_model(), kTs, given).settings().preview_time, Vec4(1.0, 2.0, 3.0, 4.0));
}

TEST(MpcPreview, AConstantReferenceGivesTheSameCommandsAsWithout) {
  ReferenceSchedule ref;  // the paper's steps: at t = 0, constant afterwards
  ref.steps.push_back({0.0, Vec4(2.0, 1.0, 1.0, 0.2)});
  const ClosedLoopResult a = run(ref, true, 40.0), b = run(ref, false, 40.0);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) ASSERT_EQ(a.samples[k].command, b.samples[k].command) << k;
}

TEST(MpcPreview, StepWithPreviewAllocatesNothingAndRefusesShortOrNonFinitePreviews) {
  MpcController mpc(test::jiaolong_model(), kTs, MpcSettings{});
  mpc.reset(Vec8::Zero(), Vec4::Zero());
  ASSERT_EQ(mpc.preview_samples(), mpc.settings().Np);  // the horizon from the vehicle's braking time
  ReferencePreview preview(4, mpc.preview_samples());
  for (int j = 0; j < preview.cols(); ++j) preview.col(j) = Vec4(0.0, 0.0, 0.05 * j, 0.01 * j);
  Measurement m;
  Eigen::internal::set_is_malloc_allowed(false);
  int unusable = 0;
  for (int k = 0; k < 20; ++k) {
    m.t = kTs * k;
    const StepResult res = mpc.step(m, Vec4::Zero(), preview);
    unusable += usable(res.info.status) ? 0 : 1;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(unusable, 0);
  preview(2, 3) = std::nan("");
  EXPECT_EQ(mpc.step(m, Vec4::Zero(), preview).info.status, StepStatus::kInvalidInput);
  const ReferencePreview too_short(4, 3);
  EXPECT_EQ(mpc.step(m, Vec4::Zero(), too_short).info.status, StepStatus::kInvalidInput);
}

// ---- soft output limits ([mpc.output_limits]) ----------------------------------------------

ReferenceSchedule dive(double depth) {
  ReferenceSchedule ref;
  ref.steps.push_back({0.0, Vec4(0.0, 0.0, depth, 0.0)});
  return ref;
}

TEST(MpcOutputLimits, AFiveMetreDiveWithZetaMaxFiveOhFiveStaysAboveFiveOhSix) {
  // The default tuning does not overshoot a 5 m dive; the paper's weights (Q = I with its Rbar)
  // overshoot it by about 24 cm (measured): with zeta_max = 5.05 both stay above 5.06 m and still
  // reach 5 m.
  for (const bool paper_q : {false, true}) {
    MpcSettings s;
    if (paper_q) {
      s.Q = Vec4::Ones();
      s.R = Vec4(3e-5, 1e-5, 5e-6, 3e-5);
      s.Np = 40;
    }
    const ClosedLoopResult without = run(dive(5.0), s, 120.0);
    s.output_limits.zeta_max = 5.05;
    const ClosedLoopResult with = run(dive(5.0), s, 120.0);
    RecordProperty(paper_q ? "max_depth_paper_q_with" : "max_depth_with", std::to_string(max_depth(with)));
    RecordProperty(paper_q ? "max_depth_paper_q_without" : "max_depth_without", std::to_string(max_depth(without)));
    EXPECT_LE(max_depth(with), 5.06) << paper_q;
    EXPECT_EQ(with.unusable_steps(), 0);
    EXPECT_EQ(with.count(StepStatus::kQpInfeasible), 0);
    EXPECT_NEAR(with.samples.back().x[kZeta], 5.0, 0.01);  // and it still gets there
    if (paper_q) {
      EXPECT_GT(max_depth(without), max_depth(with));  // the limit is what holds it
      EXPECT_GT(max_depth(without), 5.15);             // a case where it matters
    }
  }
}

TEST(MpcOutputLimits, SlacksKeepTheQpFeasibleWhenTheVehicleStartsBeyondTheLimit) {
  MpcSettings s;
  s.output_limits.seabed_depth = 5.5;  // altitude form: zeta <= 5.5 - 0.45 = 5.05
  s.output_limits.min_altitude = 0.45;
  s.output_limits.zeta_min = 1.0;
  EXPECT_NEAR(s.output_limits.upper(), 5.05, 1e-12);
  Vec8 x0 = Vec8::Zero();
  x0[kZeta] = 6.0;  // already 0.95 m below the limit: no move sequence meets it at once
  const ClosedLoopResult r = run(dive(5.0), s, 80.0, x0);
  EXPECT_EQ(r.count(StepStatus::kQpInfeasible), 0);
  EXPECT_EQ(r.unusable_steps(), 0);
  EXPECT_LE(r.samples.back().x[kZeta], 5.06);
  EXPECT_GE(r.samples.back().x[kZeta], 1.0);
}

TEST(MpcOutputLimits, BadLimitsAreRefusedNamingTheKey) {
  MpcSettings s;
  s.output_limits.zeta_max = 2.0;
  s.output_limits.zeta_min = 3.0;
  try {
    s.validate();
    ADD_FAILURE() << "no error";
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "output_limits.zeta_min");
  }
}

}  // namespace
}  // namespace uuvmpc
