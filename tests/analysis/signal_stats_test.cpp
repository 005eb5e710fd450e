#include "uuvmpc/analysis/signal_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace uuvmpc {
namespace {

TEST(SignalStats, PeakAbs) {
  const std::vector<double> v = {0.5, -3.0, 2.0};
  EXPECT_DOUBLE_EQ(peak_abs(v), 3.0);
  EXPECT_DOUBLE_EQ(peak_abs({}), 0.0);
  const std::vector<double> bad = {1.0, NAN};
  EXPECT_THROW((void)peak_abs(bad), std::invalid_argument);
}

TEST(SignalStats, EffortOfConstantAndSignChange) {
  std::vector<double> t;
  std::vector<double> c;
  for (int k = 0; k <= 1000; ++k) {
    t.push_back(2.0 + 1e-2 * k + (k % 2 == 1 ? 3e-3 : 0.0));  // non-uniform
    c.push_back(-4.0);
  }
  EXPECT_NEAR(effort(t, c), 4.0 * (t.back() - t.front()), 1e-12);
  // A line from -1 to 1 over [0, 2]: |tau| integrates to 1 exactly (split at the crossing).
  const std::vector<double> t2 = {0.0, 2.0};
  const std::vector<double> line = {-1.0, 1.0};
  EXPECT_DOUBLE_EQ(effort(t2, line), 1.0);
  const std::vector<double> t1 = {0.0};
  const std::vector<double> one = {5.0};
  EXPECT_DOUBLE_EQ(effort(t1, one), 0.0);
  // Sine: integral of |sin| over one period is 4.
  std::vector<double> ts;
  std::vector<double> s;
  for (int k = 0; k <= 100000; ++k) {
    ts.push_back(2.0 * std::numbers::pi * k / 100000.0);
    s.push_back(std::sin(ts.back()));
  }
  EXPECT_NEAR(effort(ts, s), 4.0, 1e-8);
}

TEST(SignalStats, MaxRate) {
  const std::vector<double> t = {0.0, 0.5, 0.6, 2.0};
  const std::vector<double> tau = {0.0, 1.5, 1.0, 1.0};  // rates 3, -5, 0
  EXPECT_DOUBLE_EQ(max_rate(t, tau), 5.0);
  const std::vector<double> t1 = {1.0};
  EXPECT_DOUBLE_EQ(max_rate(t1, t1), 0.0);
}

TEST(SignalStats, TimeSeriesChecks) {
  const std::vector<double> t = {0.0, 1.0, 0.5};
  const std::vector<double> v = {1.0, 2.0, 3.0};
  const std::vector<double> v2 = {1.0, 2.0};
  EXPECT_THROW((void)effort(t, v), std::invalid_argument);   // not increasing
  EXPECT_THROW((void)max_rate(t, v), std::invalid_argument);
  EXPECT_THROW((void)effort(v, v2), std::invalid_argument);  // lengths differ
  EXPECT_THROW((void)max_rate(v, v2), std::invalid_argument);
}

TEST(SignalStats, LimitViolations) {
  const std::vector<double> v = {0.0, 1.0, 1.05, -1.2, 0.99, -1.0, 1.1};
  EXPECT_EQ(count_limit_violations(v, 1.0), 3U);         // 1.05, -1.2, 1.1
  EXPECT_EQ(count_limit_violations(v, 1.0, 0.1), 1U);    // only -1.2 beyond 1.1 (1.1 itself is not)
  EXPECT_EQ(count_limit_violations(v, 2.0), 0U);
  EXPECT_EQ(count_limit_violations({}, 1.0), 0U);
  EXPECT_EQ(count_range_violations(v, -0.5, 1.0), 4U);   // 1.05, -1.2, -1.0, 1.1
  EXPECT_EQ(count_range_violations(v, -1.0, 1.0, 0.1), 1U);
  EXPECT_EQ(count_range_violations(v, -2.0, 1.0, 0.06), 1U);  // 1.1 > 1.06
  const std::vector<double> pos = {0.4, 0.6, 2.5};
  EXPECT_EQ(count_range_violations(pos, 0.5, 2.0, 0.1), 2U);  // 0.4 < 0.45, 2.5 > 2.2
  const std::vector<double> nan = {NAN};
  EXPECT_EQ(count_limit_violations(nan, 1.0), 1U);
  EXPECT_THROW((void)count_limit_violations(v, -1.0), std::invalid_argument);
  EXPECT_THROW((void)count_limit_violations(v, 1.0, -0.1), std::invalid_argument);
  EXPECT_THROW((void)count_range_violations(v, 1.0, -1.0), std::invalid_argument);
  EXPECT_THROW((void)count_range_violations(v, NAN, 1.0), std::invalid_argument);
}

TEST(SignalStats, EigenVectorsThroughAsSpan) {
  Eigen::VectorXd t(3);
  Eigen::VectorXd tau(3);
  t << 0.0, 1.0, 2.0;
  tau << 1.0, -2.0, 1.0;
  EXPECT_DOUBLE_EQ(peak_abs(as_span(tau)), 2.0);
  EXPECT_DOUBLE_EQ(max_rate(as_span(t), as_span(tau)), 3.0);
  EXPECT_NEAR(effort(as_span(t), as_span(tau)), 2.0 * (1.0 + 4.0) / 6.0, 1e-12);
}

}  // namespace
}  // namespace uuvmpc
