#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "support/open_water.hpp"

#include "support/test_names.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/analysis/step_metrics.hpp"
#include "uuvmpc/control/fuzzy_pid.hpp"
#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/pid.hpp"
#include "uuvmpc/study/closed_loop.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.2;

std::unique_ptr<Controller> make(const std::string& kind) {
  if (kind == "pid") return std::make_unique<PidController>(test::jiaolong_model(), kTs);
  if (kind == "fuzzy-pid") return std::make_unique<FuzzyPidController>(test::jiaolong_model(), kTs);
  return std::make_unique<LqrController>(test::jiaolong_model(), kTs);
}

struct RunLog {
  ClosedLoopResult result;
  bool within_limits = true;
};

RunLog run(Controller& c, const Vec4& target, double duration, const PlantSettings& ps) {
  Plant plant(test::jiaolong_model(), ps, Vec8::Zero());
  c.reset(Vec8::Zero(), Vec4::Zero());
  ReferenceSchedule ref;
  ref.steps.push_back({0.0, target});
  RunLog r{run_closed_loop(plant, c, ref, duration), true};
  const ThrusterLimits& lim = test::jiaolong_model().vehicle().thrusters;
  for (const LoggedSample& s : r.result.samples) {
    for (int i = 0; i < 4; ++i) {
      if (s.command(i) > lim.max(i) || s.command(i) < lim.min(i)) r.within_limits = false;
    }
  }
  return r;
}

RunLog run(Controller& c, const Vec4& target, double duration, const Vec4& noise = Vec4::Zero()) {
  PlantSettings ps = test::open_water();
  ps.disturbance.noise_std = noise;
  return run(c, target, duration, ps);
}

StepMetrics metrics(const RunLog& r, int out, double target) {
  std::vector<double> t, y;
  for (const LoggedSample& s : r.result.samples) {
    t.push_back(s.t);
    y.push_back(s.x(4 + out));
  }
  StepMetricsSettings ms;
  ms.final_window_s = 20.0;
  return compute_step_metrics(t, y, 0.0, 0.0, target, ms);
}

class Baseline : public ::testing::TestWithParam<std::string> {};

TEST_P(Baseline, NameMatches) { EXPECT_EQ(make(GetParam())->name(), GetParam()); }

TEST_P(Baseline, DepthStep) {
  auto c = make(GetParam());
  Vec4 target = Vec4::Zero();
  target(2) = 1.0;
  const RunLog r = run(*c, target, 120.0);
  EXPECT_TRUE(r.within_limits);
  EXPECT_EQ(r.result.count(StepStatus::kOk), static_cast<int>(r.result.samples.size()) - 1);
  const StepMetrics m = metrics(r, 2, 1.0);
  EXPECT_LT(m.steady_state_error_pct, 1.0);
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_LT(m.overshoot_pct, 5.0);
  EXPECT_LT(*m.settling_time_s, GetParam() == "lqr" ? 40.0 : 60.0);
}

TEST_P(Baseline, HeadingStep) {
  auto c = make(GetParam());
  Vec4 target = Vec4::Zero();
  target(3) = 20.0 * std::numbers::pi / 180.0;
  const RunLog r = run(*c, target, 120.0);
  EXPECT_TRUE(r.within_limits);
  const StepMetrics m = metrics(r, 3, target(3));
  EXPECT_LT(m.steady_state_error_pct, 1.0);
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_LT(m.overshoot_pct, 5.0);
  EXPECT_LT(*m.settling_time_s, GetParam() == "lqr" ? 40.0 : 60.0);
}

TEST_P(Baseline, NoisyDepthStepStaysWithinLimits) {
  auto c = make(GetParam());
  Vec4 target = Vec4::Zero();
  target(2) = 1.0;
  const RunLog r = run(*c, target, 120.0, Vec4(0.01, 0.003, 0.01, 0.001));
  EXPECT_TRUE(r.within_limits);
  EXPECT_LT(metrics(r, 2, 1.0).steady_state_error_pct, 1.0);
}

TEST_P(Baseline, NanMeasurementIsFlaggedAndNonFiniteReferenceHolds) {
  auto c = make(GetParam());
  c->reset(Vec8::Zero(), Vec4::Zero());
  Measurement m;
  Vec4 ref(0.0, 0.0, 1.0, 0.2);
  StepResult last;
  for (int k = 0; k < 5; ++k) {
    m.t = k * kTs;
    last = c->step(m, ref);
  }
  ASSERT_EQ(last.info.status, StepStatus::kOk);
  m.t += kTs;
  m.y(2) = std::nan("");
  const StepResult bad = c->step(m, ref);
  EXPECT_EQ(bad.info.status, StepStatus::kMeasurementFault);  // predicted or held, still usable
  EXPECT_EQ(bad.info.invalid_outputs, 1u << 2);
  EXPECT_TRUE(bad.command.allFinite());
  m.y(2) = 0.0;
  ref(0) = INFINITY;
  const StepResult bad2 = c->step(m, ref);
  EXPECT_EQ(bad2.info.status, StepStatus::kInvalidInput);
  EXPECT_EQ(bad2.command, bad.command);
}

// Every channel invalid (a total dropout) with a steady reference: a PID holds its action
// exactly (no integration, no derivative update); the observer-based controllers predict through.
// Either way the commands stay finite and within the limits, and the status says so.
TEST_P(Baseline, TotalDropoutIsHeldOrPredicted) {
  auto c = make(GetParam());
  c->reset(Vec8::Zero(), Vec4::Zero());
  const ThrusterLimits& lim = c->model().vehicle().thrusters;
  Measurement m;
  m.y << 0.0, 0.0, 0.5, 0.0;  // half a metre deep, the reference at the surface
  const Vec4 ref = Vec4::Zero();
  for (int k = 0; k < 40; ++k) {
    m.t = k * kTs;
    (void)c->step(m, ref);
  }
  m.valid = {false, false, false, false};
  StepResult prev;
  for (int k = 0; k < 20; ++k) {
    m.t += kTs;
    const StepResult r = c->step(m, ref);
    EXPECT_EQ(r.info.status, StepStatus::kMeasurementFault) << "step " << k;
    EXPECT_EQ(r.info.invalid_outputs, 0xF);
    ASSERT_TRUE(r.command.allFinite());
    EXPECT_TRUE((r.command.array() <= lim.max.array() + 1e-9).all() &&
                (r.command.array() >= lim.min.array() - 1e-9).all());
    if (k > 0 && GetParam() != "lqr") {
      EXPECT_EQ(r.command, prev.command) << "step " << k;  // a held action
    }
    prev = r;
  }
}

/// Two samples of `c` from rest under Eigen's malloc guard (an allocation aborts the test); their
/// results.
std::pair<StepResult, StepResult> two_steps_without_allocation(Controller& c) {
  c.reset(Vec8::Zero(), Vec4::Zero());
  Measurement m;
  m.y << 0.1, -0.1, 0.2, 0.05;
  const Vec4 ref(1.0, 1.0, 1.0, 0.3);
  StepResult r1, r2;
  Eigen::internal::set_is_malloc_allowed(false);
  r1 = c.step(m, ref);
  m.t += kTs;
  r2 = c.step(m, ref);
  Eigen::internal::set_is_malloc_allowed(true);
  return {r1, r2};
}

TEST_P(Baseline, StepDoesNotAllocate) {
  auto c = make(GetParam());
  const auto [r1, r2] = two_steps_without_allocation(*c);
  EXPECT_EQ(r1.info.status, StepStatus::kOk);
  EXPECT_EQ(r2.info.status, StepStatus::kOk);
}

INSTANTIATE_TEST_SUITE_P(All, Baseline, ::testing::Values("pid", "fuzzy-pid", "lqr"), test::StringParamName());

// The PIDs' navigation (pid.hpp): "auto" reads the estimator once a sensor is declared, with no
// measurement delay to allow for; "raw" keeps the readings and allows for their age; "filter"
// without the filter's settings is refused naming the key. The step on the filter allocates
// nothing, and the filter is the controller's state_estimator (metrics.json reports its error).
TEST(PidNavigation, AutoReadsTheFilterOnceASensorIsDeclared) {
  SensorSuite declared;
  declared.position.enabled = true;
  declared.position.noise_std[0] = 0.2;
  declared.position.timing.rate = 1.0;
  declared.position.timing.latency = 1.0;
  declared.dvl.enabled = true;
  EstimatorSettings est;
  est.sensors = with_shorthand(declared, Vec4::Zero());
  const PidSettings none = with_navigation(PidSettings{}, SensorSuite{}, est, kTs);
  EXPECT_EQ(none.navigation, PidNavigation::kRaw);
  EXPECT_FALSE(none.navigation_filter.has_value());
  const PidSettings filter = with_navigation(PidSettings{}, declared, est, kTs);
  EXPECT_EQ(filter.navigation, PidNavigation::kFilter);
  ASSERT_TRUE(filter.navigation_filter.has_value());
  EXPECT_EQ(filter.measurement_delay, Vec4::Zero());
  PidSettings raw_choice;
  raw_choice.navigation = PidNavigation::kRaw;
  const PidSettings raw = with_navigation(raw_choice, declared, est, kTs);
  EXPECT_FALSE(raw.uses_filter());
  EXPECT_EQ(raw.measurement_delay, declared.output_delay(kTs));
  EXPECT_GT(raw.measurement_delay[0], 1.0);
  PidSettings orphan;
  orphan.navigation = PidNavigation::kFilter;
  EXPECT_NO_THROW(orphan.validate());  // a file's "filter" is valid: the run gives it the filter
  EXPECT_TRUE(with_navigation(orphan, SensorSuite{}, est, kTs).navigation_filter.has_value());
  try {
    PidController bare(test::jiaolong_model(), kTs, orphan);
    FAIL() << "navigation = filter without the filter's settings";
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "navigation");
  }

  PidController pid(test::jiaolong_model(), kTs, filter);
  FuzzyPidSettings fs;
  fs.pid = filter;
  FuzzyPidController fuzzy(test::jiaolong_model(), kTs, fs);
  for (Controller* c : std::initializer_list<Controller*>{&pid, &fuzzy}) {
    ASSERT_NE(c->state_estimator(), nullptr) << c->name();
    const auto [r1, r2] = two_steps_without_allocation(*c);
    EXPECT_EQ(r1.info.status, StepStatus::kOk) << c->name();
    EXPECT_EQ(r2.info.status, StepStatus::kOk) << c->name();
    EXPECT_TRUE(r2.command.allFinite());
  }
  EXPECT_EQ(PidController(test::jiaolong_model(), kTs).state_estimator(), nullptr);
}

// The LQR's targets (docs/baselines.md): <= 5 % overshoot and <= 40 s settling on every axis,
// zero steady-state error, no limit violation, at Ts = 0.2 s and at the scenarios' 0.5 s.
void expect_lqr_hover(double Ts, const Vec4& target) {
  LqrController c(test::jiaolong_model(), Ts);
  const RunLog r = run(c, target, 150.0);
  EXPECT_TRUE(r.within_limits);
  EXPECT_EQ(r.result.count(StepStatus::kOk), static_cast<int>(r.result.samples.size()) - 1);
  for (int i = 0; i < 4; ++i) {
    const StepMetrics m = metrics(r, i, target(i));
    EXPECT_LT(m.steady_state_error_pct, 0.1) << kOutputNames[i];
    EXPECT_LE(m.overshoot_pct, 5.0) << kOutputNames[i];
    ASSERT_TRUE(m.settling_time_s.has_value()) << kOutputNames[i];
    EXPECT_LE(*m.settling_time_s, 40.0) << kOutputNames[i];
  }
  EXPECT_TRUE(c.last_riccati().converged);
}

TEST(Lqr, ReachesHoverOffset) { expect_lqr_hover(kTs, Vec4(2.0, 1.0, 1.0, 20.0 * std::numbers::pi / 180.0)); }

TEST(Lqr, ReachesHoverOffsetAtHalfSecondSample) {
  expect_lqr_hover(0.5, Vec4(2.0, 1.0, 1.0, 10.0 * std::numbers::pi / 180.0));  // scenarios/hover.toml
}

TEST(Lqr, DepthAndHeadingAtHalfSecondSample) {  // scenarios/depth.toml, heading.toml
  for (int out : {2, 3}) {
    LqrController c(test::jiaolong_model(), 0.5);
    Vec4 target = Vec4::Zero();
    target(out) = out == 2 ? 1.0 : 20.0 * std::numbers::pi / 180.0;
    const RunLog r = run(c, target, 120.0);
    EXPECT_TRUE(r.within_limits);
    const StepMetrics m = metrics(r, out, target(out));
    EXPECT_LT(m.steady_state_error_pct, 0.1) << kOutputNames[out];
    EXPECT_LE(m.overshoot_pct, 5.0) << kOutputNames[out];
    ASSERT_TRUE(m.settling_time_s.has_value()) << kOutputNames[out];
    EXPECT_LE(*m.settling_time_s, 40.0) << kOutputNames[out];
  }
}

TEST(Lqr, DefaultIntegralWeightIsBrysonOnTheIntegratedError) {
  const LqrSettings s;
  const Vec4 w = s.state_weight.tail<4>() / (LqrSettings::kIntegralTime * LqrSettings::kIntegralTime);
  EXPECT_EQ(s.integral_weight, w);
  EXPECT_NEAR(s.integral_weight(0), 0.02, 1e-15);
  EXPECT_NEAR(s.integral_weight(3), 0.2, 1e-15);
}

// 2-DOF structure: the plant follows the reference model, so the integral (of y - C x_m) stays
// near zero on a nominal step and only takes up what the model does not explain (a current).
TEST(Lqr, IntegralActsOnlyOnTheResidual) {
  const Vec4 target(2.0, 1.0, 1.0, 20.0 * std::numbers::pi / 180.0);
  LqrController nominal(test::jiaolong_model(), kTs);
  Plant plant(test::jiaolong_model(), test::open_water(), Vec8::Zero());
  nominal.reset(Vec8::Zero(), Vec4::Zero());
  Vec4 q_max = Vec4::Zero();
  for (int k = 0; k < 750; ++k) {  // 150 s
    const StepResult s = nominal.step(plant.measure(), target);
    ASSERT_EQ(s.info.status, StepStatus::kOk);
    q_max = q_max.cwiseMax(nominal.integral().cwiseAbs());
    plant.advance(s.command, kTs);
  }
  // Measured ~0.02-0.06 s x step; the one-DOF law integrated the whole lag behind r_f instead and
  // paid it back as overshoot.
  for (int i = 0; i < 4; ++i) EXPECT_LT(q_max(i), 0.1 * std::abs(target(i))) << kOutputNames[i];  // s x step
  const Vec8& xm = nominal.reference_state();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(xm(4 + i), target(i), 1e-3 * std::abs(target(i))) << kOutputNames[i];

  LqrController drifting(test::jiaolong_model(), kTs);
  PlantSettings current = test::open_water();
  current.disturbance.current.before = Current(0.05, -0.05, 0.02);
  current.disturbance.current.after = current.disturbance.current.before;
  const RunLog r1 = run(drifting, target, 150.0, current);
  EXPECT_TRUE(r1.within_limits);
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(metrics(r1, i, target(i)).steady_state_error_pct, 0.5) << kOutputNames[i];
  }
  // The current is held off by q (the estimator's disturbance states keep x^ unbiased, but the
  // law does not use them): measured 0.86 m s in sway.
  EXPECT_GT(drifting.integral().head<3>().cwiseAbs().maxCoeff(), 0.5);
}

TEST(FuzzyPid, GainsStayWithinDocumentedBounds) {
  FuzzyPidController c(test::jiaolong_model(), kTs);
  const PidGains lo = c.gain_lower_bound(), hi = c.gain_upper_bound();
  PlantSettings ps = test::open_water();
  ps.disturbance.noise_std << 0.01, 0.003, 0.01, 0.001;
  Plant plant(test::jiaolong_model(), ps, Vec8::Zero());
  c.reset(Vec8::Zero(), Vec4::Zero());
  const Vec4 ref(1.0, -1.0, 1.0, 0.35);
  bool varied = false;
  for (int k = 0; k < 400; ++k) {
    const StepResult s = c.step(plant.measure(), ref);
    ASSERT_EQ(s.info.status, StepStatus::kOk);
    const PidGains& g = c.current_gains();
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(g.kp(i), lo.kp(i) - 1e-9);
      EXPECT_LE(g.kp(i), hi.kp(i) + 1e-9);
      EXPECT_GE(g.ki(i), lo.ki(i) - 1e-9);
      EXPECT_LE(g.ki(i), hi.ki(i) + 1e-9);
      EXPECT_GE(g.kd(i), lo.kd(i) - 1e-9);
      EXPECT_LE(g.kd(i), hi.kd(i) + 1e-9);
    }
    if ((g.kp - c.base_gains().kp).norm() > 1.0) varied = true;
    plant.advance(s.command, kTs);
  }
  EXPECT_TRUE(varied);
}

TEST(FuzzyPid, InferenceAtCornersAndCentre) {
  EXPECT_NEAR(fuzzy_infer(kFuzzyRulesKp, 0.0, 0.0, FuzzyAnd::kMin), 0.0, 1e-12);   // ZO/ZO -> ZO
  EXPECT_NEAR(fuzzy_infer(kFuzzyRulesKp, -5.0, -5.0, FuzzyAnd::kMin), 1.0, 1e-12); // NB/NB -> PB
  EXPECT_NEAR(fuzzy_infer(kFuzzyRulesKi, -1.0, -1.0, FuzzyAnd::kProduct), -1.0, 1e-12);
  const auto mu = fuzzy_memberships(0.5);
  double sum = 0.0;
  for (double v : mu) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(Baselines, SettingsValidationNamesField) {
  PidSettings p;
  p.kd = Vec4(1.0, 1.0, -1.0, 1.0);
  try {
    PidController c(test::jiaolong_model(), kTs, p);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "kd[2]") << e.what();
  }
  LqrSettings l;
  l.input_weight = Vec4(1.0, 0.0, 1.0, 1.0);
  try {
    LqrController c(test::jiaolong_model(), kTs, l);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "input_weight[1]") << e.what();
  }
  l = LqrSettings{};
  l.estimator.force_fraction = -1.0;
  try {
    LqrController c(test::jiaolong_model(), kTs, l);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "estimator.force_fraction") << e.what();
  }
  FuzzyPidSettings f;
  f.kp_scale_fraction = 2.0;
  EXPECT_THROW(FuzzyPidController(test::jiaolong_model(), kTs, f), std::invalid_argument);
  EXPECT_THROW(PidController(test::jiaolong_model(), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace uuvmpc
