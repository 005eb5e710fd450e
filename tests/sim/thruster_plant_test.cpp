// The thruster-level plant: each thruster's lag, limits, dead band, rate limit and health, and the
// wrench B f they deliver together.
#include <gtest/gtest.h>

#include <cmath>

#include "support/vehicles.hpp"
#include "uuvmpc/sim/thruster_plant.hpp"

namespace uuvmpc {
namespace {

TEST(ThrusterPlant, EachThrusterLagsWithItsTimeConstant) {
  ThrusterPlant p(test::jiaolong().thruster_layout);
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(7, 500.0);
  const double dt = 0.01;
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(p.step(c, dt));  // 0.3 s = one time constant
  for (Eigen::Index i = 0; i < 7; ++i) EXPECT_NEAR(p.delivered()[i], 500.0 * (1 - std::exp(-1.0)), 1e-9);
}

// mean_wrench() of a step is the time average of the lagged wrench over it: the same as the mean
// of the delivered wrench over 10^4 sub-steps of the same held command (midpoint rule, relative
// error ~1e-9), from a non-zero start and with one thruster at half health.
TEST(ThrusterPlant, MeanWrenchIsTheLagsAverageOverTheStep) {
  ThrusterPlant coarse(test::jiaolong().thruster_layout), fine(test::jiaolong().thruster_layout);
  Eigen::VectorXd c0(7), c(7);
  c0 << 100, -200, 300, -400, 500, -600, 700;
  c << 800, 600, -400, 200, -700, 300, -100;
  for (ThrusterPlant* p : {&coarse, &fine}) {
    ASSERT_TRUE(p->reset(c0));
    p->set_efficiency(Eigen::Index{2}, 0.5);
  }
  const double h = 0.2;
  ASSERT_TRUE(coarse.step(c, h));
  const int n = 10000;
  Vec6 sum = Vec6::Zero();
  for (int k = 0; k < n; ++k) {
    const Vec6 before = fine.wrench();
    ASSERT_TRUE(fine.step(c, h / n));
    sum += 0.5 * (before + fine.wrench());  // trapezoid per sub-step
  }
  const Vec6 mean = sum / n;
  for (int r = 0; r < 6; ++r) EXPECT_NEAR(coarse.mean_wrench()[r], mean[r], 1e-6 * (1.0 + std::abs(mean[r]))) << r;
  for (int r = 0; r < 6; ++r) EXPECT_NEAR(coarse.wrench()[r], fine.wrench()[r], 1e-9 * (1.0 + std::abs(mean[r]))) << r;
}

TEST(ThrusterPlant, LimitsDeadBandRateAndHealth) {
  ThrusterLayout l = test::jiaolong().thruster_layout;
  for (Thruster& t : l.thrusters) {
    t.time_constant = 0.0;
    t.dead_band = 20.0;
  }
  l.thrusters[1].rate_limit = 100.0;
  ThrusterPlant p(l);
  Eigen::VectorXd c = Eigen::VectorXd::Constant(7, 5000.0);
  c[2] = -5000.0;
  c[3] = 10.0;  // inside the dead band
  ASSERT_TRUE(p.step(c, 0.5));
  EXPECT_EQ(p.delivered()[0], 872.5);   // forward limit
  EXPECT_EQ(p.delivered()[1], 50.0);    // rate limit: 100 N/s x 0.5 s
  EXPECT_EQ(p.delivered()[2], -872.5);  // reverse limit
  EXPECT_EQ(p.delivered()[3], 0.0);     // dead band
  EXPECT_TRUE(p.set_efficiency("vertical_port", 0.0));
  EXPECT_FALSE(p.set_efficiency("no_such_thruster", 0.0));
  ASSERT_TRUE(p.step(c, 0.5));
  EXPECT_EQ(p.delivered()[4], 0.0);  // lost
  EXPECT_EQ(p.delivered()[5], 875.0);
  EXPECT_FALSE(p.step(Eigen::VectorXd::Zero(6), 0.1));
  EXPECT_FALSE(p.step(c, 0.0));
}

TEST(ThrusterPlant, WrenchIsTheSumOfForcesAndMoments) {
  ThrusterLayout l = test::jiaolong().thruster_layout;
  for (Thruster& t : l.thrusters) t.time_constant = 0.0;
  ThrusterPlant p(l);
  Eigen::VectorXd c(7);
  c << 800, 800, -200, -200, 300, 300, 500;  // port pair forward, stbd pair reverse, bow to stbd
  ASSERT_TRUE(p.step(c, 0.1));
  const Vec4 w = p.wrench4();
  EXPECT_NEAR(w[0], 1200.0, 1e-9);                              // X
  EXPECT_NEAR(w[1], 500.0, 1e-9);                               // Y (bow)
  EXPECT_NEAR(w[2], 600.0, 1e-9);                               // Z (vertical pair)
  EXPECT_NEAR(w[3], 0.8 * (1600 + 400) + 3.2 * 500, 1e-9);      // N: stern differential + bow arm
  EXPECT_NEAR(p.wrench()[kWrenchK], 1.2 * 300 - 1.2 * 300, 1e-9);
}

TEST(ThrusterPlant, StepAllocatesNothing) {
  ThrusterPlant p(test::jiaolong().thruster_layout);
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(7, 100.0);
  Eigen::internal::set_is_malloc_allowed(false);
  bool ok = true;
  for (int k = 0; k < 100; ++k) ok = p.step(c, 0.01) && ok;
  const Vec4 w = p.wrench4();
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(ok);
  EXPECT_GT(w[0], 0.0);
}

}  // namespace
}  // namespace uuvmpc
