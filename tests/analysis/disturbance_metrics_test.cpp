// compute_recovery_metrics against signals whose peak and band entry are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "uuvmpc/analysis/disturbance_metrics.hpp"

namespace {

using uuvmpc::compute_recovery_metrics;

struct Signal {
  std::vector<double> t, e;
};

/// e = a (t - t0) exp(-(t - t0) / tau) after t0 (0 before): a disturbance pushed away and rejected.
Signal pulse(double a, double tau, double t0, double t_end, double dt) {
  Signal s;
  for (double t = 0.0; t <= t_end + 1e-12; t += dt) {
    s.t.push_back(t);
    const double x = t - t0;
    s.e.push_back(x > 0.0 ? a * x * std::exp(-x / tau) : 0.0);
  }
  return s;
}

/// The time after t0 at which a x exp(-x / tau) falls back to `band` after its peak (bisection).
double exact_entry(double a, double tau, double band) {
  double lo = tau, hi = 100.0 * tau;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (a * mid * std::exp(-mid / tau) > band ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(RecoveryMetrics, PulsePeakAndEntryMatchTheClosedForm) {
  const double a = 0.1, tau = 8.0, t0 = 60.0, band = 0.02;
  const Signal s = pulse(a, tau, t0, 200.0, 0.01);
  const auto m = compute_recovery_metrics(s.t, s.e, t0, 200.0, band, 40.0);
  // The peak of a x e^{-x/tau} is a tau / e at x = tau.
  EXPECT_NEAR(m.peak_error, a * tau / std::exp(1.0), 1e-8);
  EXPECT_NEAR(m.peak_time_s, tau, 0.011);
  EXPECT_TRUE(m.left_band);
  ASSERT_TRUE(m.recovery_time_s.has_value());
  // Linear interpolation on a 0.01 s grid of a smooth signal: well within 1e-4 s.
  EXPECT_NEAR(*m.recovery_time_s, exact_entry(a, tau, band), 1e-4);
  EXPECT_DOUBLE_EQ(m.error_at_onset, 0.0);
  EXPECT_DOUBLE_EQ(m.band, band);
  EXPECT_DOUBLE_EQ(m.hold_s, 40.0);
  EXPECT_NEAR(m.window_s, 140.0, 1e-9);
}

TEST(RecoveryMetrics, NegativeErrorsKeepTheirSignAndEnterAtMinusTheBand) {
  const Signal s = pulse(-0.1, 8.0, 60.0, 200.0, 0.5);
  const auto m = compute_recovery_metrics(s.t, s.e, 60.0, 200.0, 0.02, 40.0);
  EXPECT_LT(m.peak_error, -0.29);
  ASSERT_TRUE(m.recovery_time_s.has_value());
  // On the 0.5 s grid the entry is the chord's crossing of -0.02 between the samples around it.
  std::size_t k = 0;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (std::abs(s.e[i]) > 0.02) k = i;
  }
  const double chord = s.t[k] + (-0.02 - s.e[k]) / (s.e[k + 1] - s.e[k]) * 0.5;
  EXPECT_NEAR(*m.recovery_time_s, chord - 60.0, 1e-12);
  EXPECT_NEAR(*m.recovery_time_s, exact_entry(0.1, 8.0, 0.02), 0.05);
}

TEST(RecoveryMetrics, OnlyTheWindowsSamplesCount) {
  // A large error before the onset and after the window's end is not this event's.
  Signal s = pulse(0.1, 8.0, 60.0, 200.0, 0.5);
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (s.t[i] < 60.0 || s.t[i] > 150.0) s.e[i] = 5.0;
  }
  const auto m = compute_recovery_metrics(s.t, s.e, 60.0, 150.0, 0.02, 9.0);
  EXPECT_NEAR(m.peak_error, 0.1 * 8.0 / std::exp(1.0), 1e-3);
  EXPECT_TRUE(m.recovery_time_s.has_value());
  EXPECT_NEAR(m.window_s, 90.0, 1e-12);
}

TEST(RecoveryMetrics, NeverLeavingTheBandIsZeroAndAnOffsetIsNotRecovered) {
  const Signal small = pulse(0.01, 8.0, 60.0, 200.0, 0.5);  // peak 0.029, inside a 0.05 band
  const auto inside = compute_recovery_metrics(small.t, small.e, 60.0, 200.0, 0.05, 40.0);
  EXPECT_FALSE(inside.left_band);
  ASSERT_TRUE(inside.recovery_time_s.has_value());
  EXPECT_EQ(*inside.recovery_time_s, 0.0);
  // A step of the error that stays: outside at the end.
  std::vector<double> t, e;
  for (int k = 0; k <= 400; ++k) {
    t.push_back(0.5 * k);
    e.push_back(t.back() >= 60.0 ? 0.05 : 0.0);
  }
  const auto offset = compute_recovery_metrics(t, e, 60.0, 200.0, 0.02, 40.0);
  EXPECT_TRUE(offset.left_band);
  EXPECT_FALSE(offset.recovery_time_s.has_value());
  EXPECT_DOUBLE_EQ(offset.peak_error, 0.05);
  EXPECT_DOUBLE_EQ(offset.error_at_onset, 0.05);
}

TEST(RecoveryMetrics, AnEntryInsideTheHoldIsNotARecovery) {
  // Back in the band at 190 s, 10 s before the window ends: not seen inside for a 40 s hold,
  // though it is for a 5 s one.
  std::vector<double> t, e;
  for (int k = 0; k <= 400; ++k) {
    t.push_back(0.5 * k);
    e.push_back(t.back() >= 60.0 && t.back() < 190.0 ? 0.05 : 0.0);
  }
  EXPECT_FALSE(compute_recovery_metrics(t, e, 60.0, 200.0, 0.02, 40.0).recovery_time_s.has_value());
  const auto short_hold = compute_recovery_metrics(t, e, 60.0, 200.0, 0.02, 5.0);
  ASSERT_TRUE(short_hold.recovery_time_s.has_value());
  // 0.05 at 189.5 s, 0 at 190 s: the chord reaches 0.02 at 189.8 s.
  EXPECT_NEAR(*short_hold.recovery_time_s, 129.8, 1e-9);
}

TEST(RecoveryMetrics, BadInputIsRefusedNamingIt) {
  const std::vector<double> t{0.0, 1.0, 2.0}, e{0.0, 1.0, 0.0};
  auto message = [&](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& ex) {
      return std::string(ex.what());
    }
    return std::string();
  };
  EXPECT_NE(message([&] { (void)compute_recovery_metrics(t, e, 0.0, 2.0, 0.0, 1.0); }).find("band"), std::string::npos);
  EXPECT_NE(message([&] { (void)compute_recovery_metrics(t, e, 0.0, 2.0, 0.1, -1.0); }).find("hold_s"), std::string::npos);
  EXPECT_NE(message([&] { (void)compute_recovery_metrics(t, e, 2.0, 1.0, 0.1, 1.0); }).find("window"), std::string::npos);
  EXPECT_NE(message([&] { (void)compute_recovery_metrics(t, e, 1.5, 2.0, 0.1, 1.0); }).find("fewer than 2"), std::string::npos);
  const std::vector<double> bad{0.0, NAN, 0.0};
  EXPECT_NE(message([&] { (void)compute_recovery_metrics(t, bad, 0.0, 2.0, 0.1, 1.0); }).find("e[1]"), std::string::npos);
}

}  // namespace
