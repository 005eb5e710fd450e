#include "uuvmpc/analysis/step_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace uuvmpc {
namespace {

using Fn = std::function<double(double)>;

struct Sampled {
  std::vector<double> t;
  std::vector<double> y;
};

/// f sampled at t = t_begin, t_begin + dt, ... up to t_end (inclusive, within rounding).
Sampled sample(const Fn& f, double t_begin, double t_end, double dt) {
  Sampled s;
  const auto n = static_cast<int>(std::lround((t_end - t_begin) / dt));
  for (int k = 0; k <= n; ++k) {
    const double t = t_begin + k * dt;
    s.t.push_back(t);
    s.y.push_back(f(t));
  }
  return s;
}

/// Root of f on [a, b] (f(a), f(b) of opposite signs) by bisection to machine precision.
double bisect(const Fn& f, double a, double b) {
  const bool a_neg = f(a) < 0.0;
  for (int i = 0; i < 200 && b - a > 1e-14; ++i) {
    const double m = 0.5 * (a + b);
    if ((f(m) < 0.0) == a_neg) {
      a = m;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

constexpr double kTau = 2.0;
double first_order(double t) { return 1.0 - std::exp(-t / kTau); }

constexpr double kZeta = 0.3;
constexpr double kWn = 1.0;
double second_order(double t) {
  const double s = std::sqrt(1.0 - kZeta * kZeta);
  const double wd = kWn * s;
  return 1.0 - std::exp(-kZeta * kWn * t) * (std::cos(wd * t) + kZeta / s * std::sin(wd * t));
}

TEST(StepMetrics, FirstOrder) {
  const Sampled s = sample(first_order, 0.0, 40.0, 1e-3);
  const StepMetrics m = compute_step_metrics(s.t, s.y, 0.0, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(m.step, 1.0);
  EXPECT_EQ(m.overshoot_pct, 0.0);
  EXPECT_FALSE(m.peak_time_s.has_value());
  ASSERT_TRUE(m.rise_time_s.has_value());
  EXPECT_NEAR(*m.rise_time_s, kTau * std::log(9.0), 1e-6);
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_NEAR(*m.settling_time_s, kTau * std::log(50.0), 1e-6);
  // Final window [36, 40]: mean of e^{-t/tau} there is tau (e^{-18} - e^{-20}) / 4.
  const double mean_err = kTau * (std::exp(-36.0 / kTau) - std::exp(-40.0 / kTau)) / 4.0;
  EXPECT_NEAR(m.steady_state_error_pct, 100.0 * mean_err, 1e-9);
  EXPECT_LT(m.steady_state_error_pct, 1e-5);
  EXPECT_NEAR(m.final_max_error_pct, 100.0 * std::exp(-36.0 / kTau), 1e-9);
  EXPECT_NEAR(m.final_window_start_s, 36.0, 1e-12);
  // IAE = tau (1 - e^{-T/tau}).
  EXPECT_NEAR(m.iae, kTau * (1.0 - std::exp(-40.0 / kTau)), 1e-6);
}

TEST(StepMetrics, FirstOrderNonUniformSampling) {
  // Jittered grid, spacing between 0.4e-3 and 3.6e-3.
  Sampled s;
  for (int k = 0; k <= 10000; ++k) {
    const double t = k * 2e-3 + (k == 0 || k == 10000 ? 0.0 : 0.8e-3 * std::sin(1.7 * k));
    s.t.push_back(t);
    s.y.push_back(first_order(t));
  }
  const StepMetrics m = compute_step_metrics(s.t, s.y, 0.0, 0.0, 1.0);
  ASSERT_TRUE(m.rise_time_s.has_value());
  EXPECT_NEAR(*m.rise_time_s, kTau * std::log(9.0), 1e-5);
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_NEAR(*m.settling_time_s, kTau * std::log(50.0), 1e-5);
  EXPECT_NEAR(m.iae, kTau * (1.0 - std::exp(-20.0 / kTau)), 1e-5);
}

TEST(StepMetrics, UnderdampedSecondOrder) {
  const double T = 40.0;
  const double dt = 1e-3;
  const Sampled s = sample(second_order, 0.0, T, dt);
  const StepMetrics m = compute_step_metrics(s.t, s.y, 0.0, 0.0, 1.0);

  const double root = std::sqrt(1.0 - kZeta * kZeta);
  const double tp = std::numbers::pi / (kWn * root);
  EXPECT_NEAR(m.overshoot_pct, 100.0 * std::exp(-kZeta * std::numbers::pi / root), 1e-3);
  ASSERT_TRUE(m.peak_time_s.has_value());
  EXPECT_NEAR(*m.peak_time_s, tp, dt);

  // Rise time against the roots of y = 0.1 and y = 0.9 (y increases monotonically on (0, tp)).
  const double t10 = bisect([](double t) { return second_order(t) - 0.1; }, 0.0, tp);
  const double t90 = bisect([](double t) { return second_order(t) - 0.9; }, 0.0, tp);
  ASSERT_TRUE(m.rise_time_s.has_value());
  EXPECT_NEAR(*m.rise_time_s, t90 - t10, 1e-6);

  // Settling against brute force: the last sample outside the band, and the root just after it.
  std::size_t last_out = 0;
  for (std::size_t k = 0; k < s.y.size(); ++k) {
    if (std::abs(s.y[k] - 1.0) > 0.02) last_out = k;
  }
  const double t_out = s.t[last_out];
  const double edge = s.y[last_out] > 1.0 ? 1.02 : 0.98;
  const double t_settle = bisect([edge](double t) { return second_order(t) - edge; }, t_out, t_out + dt);
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_NEAR(*m.settling_time_s, t_settle, 1e-6);
  // ... consistent with the envelope bound |y - 1| <= e^{-zeta wn t} / sqrt(1 - zeta^2), and
  // beyond the peak.
  EXPECT_LE(*m.settling_time_s, std::log(0.02 * root) / (-kZeta * kWn));
  EXPECT_GT(*m.settling_time_s, tp);
  // Final window [36, 40]: both errors are below the envelope there (about 2e-3 %).
  const double envelope_pct = 100.0 * std::exp(-kZeta * kWn * 36.0) / root;
  EXPECT_LT(m.final_max_error_pct, envelope_pct);
  EXPECT_GT(m.final_max_error_pct, 0.5 * envelope_pct);
  EXPECT_LT(m.steady_state_error_pct, m.final_max_error_pct);
}

TEST(StepMetrics, NegativeStepMatchesPositive) {
  const Sampled up = sample(first_order, 0.0, 40.0, 1e-3);
  const Sampled down = sample([](double t) { return 1.0 - first_order(t); }, 0.0, 40.0, 1e-3);
  const StepMetrics a = compute_step_metrics(up.t, up.y, 0.0, 0.0, 1.0);
  const StepMetrics b = compute_step_metrics(down.t, down.y, 0.0, 1.0, 0.0);
  EXPECT_DOUBLE_EQ(b.step, -1.0);
  EXPECT_EQ(b.overshoot_pct, 0.0);
  ASSERT_TRUE(b.rise_time_s && b.settling_time_s);
  EXPECT_NEAR(*b.rise_time_s, *a.rise_time_s, 1e-9);
  EXPECT_NEAR(*b.settling_time_s, *a.settling_time_s, 1e-9);
  EXPECT_NEAR(b.steady_state_error_pct, a.steady_state_error_pct, 1e-9);
  EXPECT_NEAR(b.iae, a.iae, 1e-9);

  // Underdamped, from 5 down to 2: the undershoot below 2 is the overshoot.
  const Sampled u2 = sample([](double t) { return 5.0 - 3.0 * second_order(t); }, 0.0, 40.0, 1e-3);
  const StepMetrics c = compute_step_metrics(u2.t, u2.y, 0.0, 5.0, 2.0);
  const double root = std::sqrt(1.0 - kZeta * kZeta);
  EXPECT_NEAR(c.overshoot_pct, 100.0 * std::exp(-kZeta * std::numbers::pi / root), 1e-3);
  ASSERT_TRUE(c.peak_time_s.has_value());
  EXPECT_NEAR(*c.peak_time_s, std::numbers::pi / root, 1e-3);
  const Sampled u1 = sample(second_order, 0.0, 40.0, 1e-3);
  const StepMetrics d = compute_step_metrics(u1.t, u1.y, 0.0, 0.0, 1.0);
  EXPECT_NEAR(c.overshoot_pct, d.overshoot_pct, 1e-9);
  ASSERT_TRUE(c.rise_time_s && d.rise_time_s && c.settling_time_s && d.settling_time_s);
  EXPECT_NEAR(*c.rise_time_s, *d.rise_time_s, 1e-9);
  EXPECT_NEAR(*c.settling_time_s, *d.settling_time_s, 1e-9);
  EXPECT_NEAR(c.iae, 3.0 * d.iae, 1e-9);
}

TEST(StepMetrics, DelayedStepWithOffset) {
  // Holds 2 until t0 = 5.0005 (between samples), then rises to 5 with time constant tau.
  const double t0 = 5.0005;
  const Fn f = [t0](double t) { return t < t0 ? 2.0 : 2.0 + 3.0 * first_order(t - t0); };
  const Sampled s = sample(f, 0.0, 45.0, 1e-3);
  const StepMetrics m = compute_step_metrics(s.t, s.y, t0, 2.0, 5.0);
  EXPECT_DOUBLE_EQ(m.step, 3.0);
  EXPECT_EQ(m.overshoot_pct, 0.0);
  ASSERT_TRUE(m.rise_time_s && m.settling_time_s);
  EXPECT_NEAR(*m.rise_time_s, kTau * std::log(9.0), 1e-6);
  EXPECT_NEAR(*m.settling_time_s, kTau * std::log(50.0), 1e-6);
  // Window: last 10 % of the 39.9995 s after t0.
  EXPECT_NEAR(m.final_window_start_s, 45.0 - 0.1 * (45.0 - t0), 1e-12);
  EXPECT_LT(m.steady_state_error_pct, 1e-5);
  // IAE counts from t0 only: 3 tau (1 - e^{-(T - t0)/tau}).
  EXPECT_NEAR(m.iae, 3.0 * kTau * (1.0 - std::exp(-(45.0 - t0) / kTau)), 1e-6);
}

TEST(StepMetrics, SustainedOscillationNeverSettles) {
  const Fn f = [](double t) { return 1.0 - std::exp(-t) + 0.1 * std::sin(2.0 * std::numbers::pi * t / 5.0); };
  // Whatever the run length, the oscillation leaves the band within the final window.
  for (const double T : {50.0, 51.0, 52.3, 53.7}) {
    const Sampled s = sample(f, 0.0, T, 1e-2);
    const StepMetrics m = compute_step_metrics(s.t, s.y, 0.0, 0.0, 1.0);
    EXPECT_FALSE(m.settling_time_s.has_value()) << "T = " << T;
    EXPECT_NEAR(m.final_max_error_pct, 10.0, 0.05) << "T = " << T;
    EXPECT_GT(m.overshoot_pct, 9.0) << "T = " << T;
  }
}

TEST(StepMetrics, ResponseLeavingTheBandAtTheEndIsNotSettled) {
  // Settled for most of the run, then drifts out in the final window.
  const Fn f = [](double t) { return t < 9.5 ? first_order(t) : first_order(t) + 0.1 * (t - 9.5); };
  const Sampled s = sample(f, 0.0, 10.0, 1e-3);
  EXPECT_FALSE(compute_step_metrics(s.t, s.y, 0.0, 0.0, 1.0).settling_time_s.has_value());
}

TEST(StepMetrics, ConstantOffsetSteadyStateError) {
  // Settles at 0.95 instead of 1: 5 % steady-state error, outside the 2 % band.
  const Sampled s = sample([](double t) { return 0.95 * first_order(t); }, 0.0, 60.0, 1e-3);
  const StepMetrics m = compute_step_metrics(s.t, s.y, 0.0, 0.0, 1.0);
  EXPECT_NEAR(m.steady_state_error_pct, 5.0, 1e-6);
  EXPECT_NEAR(m.final_max_error_pct, 5.0, 1e-4);
  EXPECT_FALSE(m.settling_time_s.has_value());
  EXPECT_EQ(m.overshoot_pct, 0.0);

  // The same with a wider band settles; and an overshooting offset (1.05) gives the same error.
  StepMetricsSettings wide;
  wide.settling_band = 0.1;
  EXPECT_TRUE(compute_step_metrics(s.t, s.y, 0.0, 0.0, 1.0, wide).settling_time_s.has_value());
  const Sampled over = sample([](double t) { return 1.05 * first_order(t); }, 0.0, 60.0, 1e-3);
  const StepMetrics o = compute_step_metrics(over.t, over.y, 0.0, 0.0, 1.0);
  EXPECT_NEAR(o.steady_state_error_pct, 5.0, 1e-6);
  EXPECT_NEAR(o.overshoot_pct, 5.0, 1e-6);
}

// A decaying oscillation sampled once a second, worked by hand: e = y_ref - y is
// 1, .5, .2, .05, -.1, .08, -.04, .03, 0, 0, 0 at t = 0..10 (step 0 -> 1; final window [9, 10]).
TEST(StepMetrics, AbsoluteBandReplacesTheRelativeOne) {
  const std::vector<double> t = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const std::vector<double> y = {0.0, 0.5, 0.8, 0.95, 1.1, 0.92, 1.04, 0.97, 1.0, 1.0, 1.0};
  auto settling = [&](const StepMetricsSettings& s, double scale = 1.0) {
    std::vector<double> ys = y;
    for (double& v : ys) v *= scale;
    const StepMetrics m = compute_step_metrics(t, ys, 0.0, 0.0, scale, s);
    EXPECT_TRUE(m.settling_time_s.has_value());
    return std::pair{m.settling_time_s.value_or(-1.0), m.band};
  };
  // Default, +-0.02: the last sample outside is t = 7 (e = 0.03); entry at 7 + 0.01/0.03.
  const auto [t_default, band_default] = settling({});
  EXPECT_DOUBLE_EQ(t_default, 7.0 + 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(band_default, 0.02);
  // +-0.05: the last sample outside is t = 5 (e = 0.08); entry at 5 + 0.03/0.12. The relative
  // setting no longer matters.
  StepMetricsSettings abs5;
  abs5.absolute_band = 0.05;
  EXPECT_DOUBLE_EQ(settling(abs5).first, 5.25);
  EXPECT_EQ(settling(abs5).second, 0.05);
  abs5.settling_band = 0.5;
  EXPECT_DOUBLE_EQ(settling(abs5).first, 5.25);
  // +-0.15: the last sample outside is t = 2 (e = 0.2); entry at 2 + 0.05/0.15.
  StepMetricsSettings abs15;
  abs15.absolute_band = 0.15;
  EXPECT_DOUBLE_EQ(settling(abs15).first, 2.0 + 1.0 / 3.0);
  // The absolute band does not scale with the step: on a step of 10 the error is ten times as
  // large, so +-0.5 is met where +-0.05 was on the unit step (t = 5.25), and +-0.05 only after
  // t = 7 (e = 0.3, entry at 7 + 0.25/0.3). The relative band scales: 7 + 1/3 again.
  StepMetricsSettings abs50;
  abs50.absolute_band = 0.5;
  EXPECT_DOUBLE_EQ(settling(abs50, 10.0).first, 5.25);
  EXPECT_DOUBLE_EQ(settling(abs5, 10.0).first, 7.0 + 0.25 / 0.3);
  EXPECT_DOUBLE_EQ(settling({}, 10.0).first, 7.0 + 1.0 / 3.0);
  EXPECT_EQ(settling({}, 10.0).second, 0.02 * 10.0);
  // A negative step mirrors it.
  std::vector<double> neg = y;
  for (double& v : neg) v = -v;
  const StepMetrics m = compute_step_metrics(t, neg, 0.0, 0.0, -1.0, abs5);
  EXPECT_DOUBLE_EQ(m.settling_time_s.value_or(-1.0), 5.25);
  // The other metrics do not depend on the band.
  const StepMetrics a = compute_step_metrics(t, y, 0.0, 0.0, 1.0, abs5);
  const StepMetrics d = compute_step_metrics(t, y, 0.0, 0.0, 1.0);
  EXPECT_EQ(a.overshoot_pct, d.overshoot_pct);
  EXPECT_EQ(a.rise_time_s, d.rise_time_s);
  EXPECT_EQ(a.steady_state_error_pct, d.steady_state_error_pct);
  EXPECT_EQ(a.iae, d.iae);
  // Outside the band in the final window: not settled, whatever the band's kind.
  StepMetricsSettings tight;
  tight.absolute_band = 1e-3;
  std::vector<double> late = y;
  late.back() = 1.01;
  EXPECT_FALSE(compute_step_metrics(t, late, 0.0, 0.0, 1.0, tight).settling_time_s.has_value());
}

TEST(StepMetrics, FinalWindowIsTimeWeightedAndConfigurable) {
  // Piecewise-constant error on a non-uniform grid: 0.1 on [0, 9] (coarse), 0 after.
  const std::vector<double> t = {0.0, 9.0, 9.5, 10.0};
  const std::vector<double> y = {0.9, 0.9, 1.0, 1.0};
  StepMetricsSettings s;
  s.final_window_s = 2.0;  // [8, 10]: error 0.1 on [8, 9], linear to 0 on [9, 9.5], 0 after
  const StepMetrics m = compute_step_metrics(t, y, 0.0, 0.0, 1.0, s);
  EXPECT_NEAR(m.final_window_start_s, 8.0, 1e-12);
  EXPECT_NEAR(m.steady_state_error_pct, 100.0 * (0.1 + 0.025) / 2.0, 1e-9);
  EXPECT_NEAR(m.final_max_error_pct, 10.0, 1e-9);
  EXPECT_NEAR(m.iae, 0.9 + 0.025, 1e-12);  // 0.1 over [0, 9], then a triangle over [9, 9.5]
}

TEST(StepMetrics, RiseNotReached) {
  // Reaches only 80 % of the step.
  const Sampled s = sample([](double t) { return 0.8 * first_order(t); }, 0.0, 40.0, 1e-3);
  const StepMetrics m = compute_step_metrics(s.t, s.y, 0.0, 0.0, 1.0);
  EXPECT_FALSE(m.rise_time_s.has_value());
  EXPECT_FALSE(m.settling_time_s.has_value());
  EXPECT_NEAR(m.steady_state_error_pct, 20.0, 1e-6);
  // With a 0-to-50 % rise it is reached: tau ln 2.
  StepMetricsSettings st;
  st.rise_low = 0.0;
  st.rise_high = 0.5;
  const StepMetrics m2 = compute_step_metrics(s.t, s.y, 0.0, 0.0, 1.0, st);
  ASSERT_TRUE(m2.rise_time_s.has_value());
  EXPECT_NEAR(*m2.rise_time_s, kTau * std::log(1.0 / (1.0 - 0.5 / 0.8)), 1e-6);
}

/// True when f throws std::invalid_argument whose message contains `word`.
template <typename F>
bool throws_naming(F&& f, const std::string& word) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return std::string(e.what()).find(word) != std::string::npos;
  }
  return false;
}

TEST(StepMetrics, InvalidArguments) {
  const std::vector<double> t = {0.0, 1.0, 2.0};
  const std::vector<double> y = {0.0, 0.5, 1.0};
  const auto with = [&](auto edit, const std::string& word) {
    StepMetricsSettings s;
    edit(s);
    return throws_naming([&] { (void)compute_step_metrics(t, y, 0.0, 0.0, 1.0, s); }, word) &&
           throws_naming([&] { s.validate(); }, word);
  };
  EXPECT_TRUE(with([](auto& s) { s.settling_band = 0.0; }, "settling_band"));
  EXPECT_TRUE(with([](auto& s) { s.settling_band = 1.0; }, "settling_band"));
  EXPECT_TRUE(with([](auto& s) { s.settling_band = std::nan(""); }, "settling_band"));
  EXPECT_TRUE(with([](auto& s) { s.rise_low = -0.1; }, "rise_low"));
  EXPECT_TRUE(with([](auto& s) { s.rise_high = 0.05; }, "rise_high"));
  EXPECT_TRUE(with([](auto& s) { s.rise_high = 1.1; }, "rise_high"));
  EXPECT_TRUE(with([](auto& s) { s.final_window_fraction = 0.0; }, "final_window_fraction"));
  EXPECT_TRUE(with([](auto& s) { s.final_window_fraction = 1.5; }, "final_window_fraction"));
  EXPECT_TRUE(with([](auto& s) { s.final_window_s = -1.0; }, "final_window_s"));
  EXPECT_TRUE(with([](auto& s) { s.absolute_band = 0.0; }, "absolute_band"));
  EXPECT_TRUE(with([](auto& s) { s.absolute_band = -0.1; }, "absolute_band"));
  EXPECT_TRUE(with([](auto& s) { s.absolute_band = std::nan(""); }, "absolute_band"));
  EXPECT_TRUE(with([](auto& s) { s.absolute_band = INFINITY; }, "absolute_band"));
  EXPECT_NO_THROW(StepMetricsSettings{}.validate());

  StepMetricsSettings long_window;
  long_window.final_window_s = 3.0;  // the run is 2 s
  EXPECT_TRUE(throws_naming([&] { (void)compute_step_metrics(t, y, 0.0, 0.0, 1.0, long_window); },
                            "final_window_s"));

  const std::vector<double> y2 = {0.0, 1.0};
  EXPECT_TRUE(throws_naming([&] { (void)compute_step_metrics(t, y2, 0.0, 0.0, 1.0); }, "length"));
  const std::vector<double> one = {0.0};
  EXPECT_TRUE(throws_naming([&] { (void)compute_step_metrics(one, one, 0.0, 0.0, 1.0); }, "2 samples"));
  EXPECT_TRUE(throws_naming([&] { (void)compute_step_metrics(t, y, 0.0, 1.0, 1.0); }, "step size"));
  const std::vector<double> bad_t = {0.0, 1.0, 1.0};
  EXPECT_TRUE(throws_naming([&] { (void)compute_step_metrics(bad_t, y, 0.0, 0.0, 1.0); }, "increasing"));
  const std::vector<double> nan_y = {0.0, std::nan(""), 1.0};
  EXPECT_TRUE(throws_naming([&] { (void)compute_step_metrics(t, nan_y, 0.0, 0.0, 1.0); }, "y[1]"));
  EXPECT_TRUE(throws_naming([&] { (void)compute_step_metrics(t, y, 2.0, 0.0, 1.0); }, "t0"));
  EXPECT_TRUE(throws_naming([&] { (void)compute_step_metrics(t, y, -1.0, 0.0, 1.0); }, "t0"));
  EXPECT_TRUE(throws_naming([&] { (void)compute_step_metrics(t, y, 0.0, 0.0, INFINITY); }, "y_ref"));
}

TEST(StepMetrics, Definitions) {
  const auto lines = step_metric_definitions();
  ASSERT_GE(lines.size(), 7U);
  for (const auto& l : lines) {
    EXPECT_FALSE(l.empty());
    EXPECT_EQ(l.find('\n'), std::string::npos) << l;
  }
  const auto joined = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& l : v) s += l + "|";
    return s;
  };
  const std::string d = joined(lines);
  EXPECT_NE(d.find("10 %"), std::string::npos);
  EXPECT_NE(d.find("90 %"), std::string::npos);
  EXPECT_NE(d.find("+-2 %"), std::string::npos);
  StepMetricsSettings s;
  s.settling_band = 0.05;
  s.final_window_s = 20.0;
  const std::string d5 = joined(step_metric_definitions(s));
  EXPECT_NE(d5.find("+-5 %"), std::string::npos);
  EXPECT_NE(d5.find("last 20 s"), std::string::npos);
  // An absolute band, and a caller's own description of the band.
  s.absolute_band = 0.25;
  const std::string da = joined(step_metric_definitions(s));
  EXPECT_NE(da.find("within +-0.25 around the reference"), std::string::npos) << da;
  EXPECT_EQ(da.find("% of |step| around"), std::string::npos) << da;
  const std::string dt = joined(step_metric_definitions(s, "+-0.03 m (metrics.band)"));
  EXPECT_NE(dt.find("within +-0.03 m (metrics.band) around the reference"), std::string::npos) << dt;
}

}  // namespace
}  // namespace uuvmpc
