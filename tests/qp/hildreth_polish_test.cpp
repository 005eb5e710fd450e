// Hildreth's polishing (HildrethSettings::polish): it may only end the sweeps early. A failed
// attempt must leave the sweeps exactly as they were, a polished answer must be the exact
// optimum, and rows that repeat one another must not stop it.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/qp/qp_problem.hpp"
#include "support/random_qp.hpp"

namespace uuvmpc::qp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using uuvmpc::test::relative_distance;

HildrethSettings sweeps_only() {
  HildrethSettings s;
  s.polish = false;
  return s;
}

std::vector<QpProblem> problems(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> log_condition(0.0, 4.0);
  std::vector<QpProblem> out;
  for (int k = 0; k < 60; ++k) {
    const int n = 4 * std::uniform_int_distribution<int>(1, 6)(rng);
    const int active = std::uniform_int_distribution<int>(1, n)(rng);
    out.push_back(uuvmpc::test::make_box_pair_qp(rng, n, 4, active, std::pow(10.0, log_condition(rng))));
  }
  for (int k = 0; k < 60; ++k) {
    const int n = std::uniform_int_distribution<int>(2, 20)(rng);
    const int m = std::uniform_int_distribution<int>(1, 3 * n)(rng);
    const int active = std::uniform_int_distribution<int>(1, std::min(n, m))(rng);
    out.push_back(uuvmpc::test::make_random_qp(rng, n, m, active, std::pow(10.0, log_condition(rng))));
  }
  return out;
}

TEST(HildrethPolish, OnlyEndsTheSweepsEarlyAndGivesTheExactOptimum) {
  int polished_count = 0;
  int sweeps_capped = 0;
  int capped_unpolished = 0;
  int slow_unpolished = 0;
  long sweeps_polished = 0;
  long sweeps_alone = 0;
  const std::vector<QpProblem> set = problems(20261220);
  for (std::size_t k = 0; k < set.size(); ++k) {
    const QpProblem& p = set[k];
    SCOPED_TRACE(p.name + " #" + std::to_string(k));
    const Eigen::Index n = p.H.rows(), m = p.A.rows();
    ActiveSetSolver exact(n, m);
    ASSERT_EQ(exact.solve(p.H, p.f, p.A, p.b), QpStatus::kSolved);
    HildrethSolver polishing(n, m);
    HildrethSolver alone(n, m, sweeps_only());
    const QpStatus ps = polishing.solve(p.H, p.f, p.A, p.b);
    const QpStatus as = alone.solve(p.H, p.f, p.A, p.b);
    const QpResult& rp = polishing.result();
    const QpResult& ra = alone.result();
    EXPECT_FALSE(alone.last_polished());
    if (as == QpStatus::kMaxIterations) ++sweeps_capped;
    if (as == QpStatus::kMaxIterations && !polishing.last_polished()) ++capped_unpolished;
    if (!polishing.last_polished() && ra.iterations > 10) ++slow_unpolished;
    if (!polishing.last_polished()) {
      // No attempt succeeded: every attempt was undone, so the sweeps are the same bit for bit.
      EXPECT_EQ(ps, as);
      EXPECT_EQ(rp.iterations, ra.iterations);
      EXPECT_TRUE(rp.x == ra.x);
      EXPECT_TRUE(rp.lambda == ra.lambda);
      continue;
    }
    ++polished_count;
    EXPECT_EQ(ps, QpStatus::kSolved);
    EXPECT_LE(rp.iterations, ra.iterations);  // the same sweeps, cut short
    sweeps_polished += rp.iterations;
    sweeps_alone += ra.iterations;
    // The exact optimum: as close to the active-set answer as two exact solvers get.
    EXPECT_LE(relative_distance(rp.x, exact.result().x), 1e-9);
    EXPECT_NEAR(rp.objective, exact.result().objective, 1e-10 * (1.0 + std::abs(exact.result().objective)));
    EXPECT_LE(rp.complementarity, 1e-9 * (1.0 + std::abs(rp.objective)));
  }
  std::printf("[ measured ] polished %d of %zu QPs; sweeps on those %ld polished against %ld alone; "
              "sweeps alone hit the cap on %d, %d of them not polished; %d unpolished took > 10 sweeps\n",
              polished_count, set.size(), sweeps_polished, sweeps_alone, sweeps_capped, capped_unpolished, slow_unpolished);
  // Polishing must actually happen on these: measured 106 of 120, and every QP the sweeps alone
  // leave at the cap (28) is polished.
  EXPECT_GE(polished_count, 3 * static_cast<int>(set.size()) / 4);
  EXPECT_GT(sweeps_capped, 0);
  EXPECT_EQ(capped_unpolished, 0);
  EXPECT_LT(sweeps_polished, sweeps_alone);
}

TEST(HildrethPolish, RepeatedRowsAreLeftOutOfTheFactor) {
  // x0 <= 1 written three times (as the MPC's first input-bound row and first rate-bound row
  // coincide), x1 <= 1 twice and a box -2 <= x <= 2, with H coupling the variables: the optimum
  // is x = (1, 1, -1/4) with multipliers 3.5 on x0 <= 1 and 2.5625 on x1 <= 1. A warm start that
  // spreads each multiplier over the copies of its row puts dependent rows into the pattern.
  const int n = 3;
  MatrixXd A = MatrixXd::Zero(11, n);
  VectorXd b(11);
  A(0, 0) = 1.0; b(0) = 1.0;
  A(1, 0) = 1.0; b(1) = 1.0;
  A(2, 0) = 2.0; b(2) = 2.0;  // the same constraint, scaled
  A(3, 1) = 1.0; b(3) = 1.0;
  A(4, 1) = 1.0; b(4) = 1.0;
  for (int i = 0; i < n; ++i) {
    A(5 + i, i) = 1.0; b(5 + i) = 2.0;
    A(8 + i, i) = -1.0; b(8 + i) = 2.0;
  }
  MatrixXd H(n, n);
  H << 1.0, 0.5, 0.0, 0.5, 1.0, 0.25, 0.0, 0.25, 1.0;
  const VectorXd f = (VectorXd(n) << -5.0, -4.0, 0.0).finished();
  VectorXd spread = VectorXd::Zero(A.rows());
  spread << 1.0, 1.0, 0.5, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;

  HildrethSolver polishing(n, A.rows());
  ASSERT_TRUE(polishing.set_warm_start(spread));
  ASSERT_EQ(polishing.solve(H, f, A, b), QpStatus::kSolved);
  ASSERT_TRUE(polishing.last_polished());
  const QpResult& r = polishing.result();
  EXPECT_NEAR(r.x(0), 1.0, 1e-14);
  EXPECT_NEAR(r.x(1), 1.0, 1e-14);
  EXPECT_NEAR(r.x(2), -0.25, 1e-14);
  EXPECT_NEAR(r.lambda(0) + r.lambda(1) + 2.0 * r.lambda(2), 3.5, 1e-13);
  EXPECT_NEAR(r.lambda(3) + r.lambda(4), 2.5625, 1e-13);
  // One copy of each constraint carries its multiplier: the others were left out of the factor.
  EXPECT_EQ((r.lambda.head(3).array() > 0.0).count(), 1);
  EXPECT_EQ((r.lambda.segment(3, 2).array() > 0.0).count(), 1);
  EXPECT_LE(r.kkt_residual, 1e-13);

  HildrethSolver alone(n, A.rows(), sweeps_only());
  ASSERT_TRUE(alone.set_warm_start(spread));
  EXPECT_EQ(alone.solve(H, f, A, b), QpStatus::kSolved);
  EXPECT_LT(r.iterations, alone.result().iterations);
}

TEST(HildrethPolish, IsOffInTheTextbookProcedureAndReadFromSettings) {
  EXPECT_FALSE(HildrethSettings::textbook().polish);
  EXPECT_TRUE(HildrethSettings{}.polish);
  HildrethSettings s;
  s.polish_after = 0;
  EXPECT_THROW(s.validate(), SettingError);
}

}  // namespace
}  // namespace uuvmpc::qp
