// Random strictly convex QPs with a constructed optimum (support/random_qp.hpp): the active-set solver
// must satisfy the KKT conditions and find x*; Hildreth, when it says solved, must agree.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/qp/qp_problem.hpp"
#include "support/random_qp.hpp"

namespace uuvmpc::qp {
namespace {

using uuvmpc::test::make_box_pair_qp;
using uuvmpc::test::make_random_qp;
using uuvmpc::test::relative_distance;

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kKktTolerance = 1e-9;       // relative to the size of the terms (see below)
constexpr double kSolutionTolerance = 1e-8;  // ||x - x*||_inf / (1 + ||x*||_inf)
constexpr double kHildrethAgreement = 1e-6;  // ||x_h - x_as||_inf / (1 + ||x_as||_inf)

std::vector<QpProblem> make_problem_set(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> size(2, 30);
  std::uniform_real_distribution<double> log_condition(0.0, 4.0);
  std::vector<QpProblem> problems;
  for (int k = 0; k < 300; ++k) {
    const int n = size(rng);
    const int m = std::uniform_int_distribution<int>(1, 4 * n)(rng);
    const int active = std::uniform_int_distribution<int>(1, std::min(n, m))(rng);
    problems.push_back(make_random_qp(rng, n, m, active, std::pow(10.0, log_condition(rng))));
  }
  for (int k = 0; k < 100; ++k) {
    const int n = 4 * std::uniform_int_distribution<int>(1, 7)(rng);
    const int active = std::uniform_int_distribution<int>(1, n)(rng);
    problems.push_back(make_box_pair_qp(rng, n, 4, active, std::pow(10.0, log_condition(rng))));
  }
  return problems;
}

struct KktError {
  double stationarity = 0.0;
  double primal = 0.0;
  double dual = 0.0;
  double complementarity = 0.0;
};

/// KKT residuals, each divided by the size of the terms it is made of.
KktError kkt_error(const QpProblem& p, const VectorXd& x, const VectorXd& lambda) {
  const double x_inf = x.lpNorm<Eigen::Infinity>();
  const double lambda_inf = lambda.lpNorm<Eigen::Infinity>();
  const double H_norm = p.H.cwiseAbs().rowwise().sum().maxCoeff();
  const double At_norm = p.A.cwiseAbs().colwise().sum().maxCoeff();
  const double A_norm = p.A.cwiseAbs().rowwise().sum().maxCoeff();
  const VectorXd gradient = p.H * x + p.f + p.A.transpose() * lambda;
  const VectorXd residual = p.A * x - p.b;
  const double primal_scale = 1.0 + A_norm * x_inf + p.b.lpNorm<Eigen::Infinity>();
  KktError e;
  e.stationarity = gradient.lpNorm<Eigen::Infinity>() /
                   (1.0 + H_norm * x_inf + p.f.lpNorm<Eigen::Infinity>() + At_norm * lambda_inf);
  e.primal = std::max(0.0, residual.maxCoeff()) / primal_scale;
  e.dual = std::max(0.0, -lambda.minCoeff()) / (1.0 + lambda_inf);
  e.complementarity =
      (lambda.array() * residual.array().abs()).maxCoeff() / ((1.0 + lambda_inf) * primal_scale);
  return e;
}

TEST(RandomQp, ActiveSetSatisfiesKktAndFindsTheConstructedOptimum) {
  const std::vector<QpProblem> problems = make_problem_set(20240611);
  int max_iterations = 0;
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const QpProblem& p = problems[k];
    SCOPED_TRACE(p.name + " #" + std::to_string(k));
    ActiveSetSolver solver(p.H.rows(), p.A.rows());
    ASSERT_EQ(solver.solve(p.H, p.f, p.A, p.b), QpStatus::kSolved);
    const QpResult& r = solver.result();
    const KktError e = kkt_error(p, r.x, r.lambda);
    EXPECT_LE(e.stationarity, kKktTolerance);
    EXPECT_LE(e.primal, kKktTolerance);
    EXPECT_LE(e.dual, 0.0);
    EXPECT_LE(e.complementarity, kKktTolerance);
    EXPECT_LE(relative_distance(r.x, p.x_star), kSolutionTolerance);
    // Strict complementarity by construction: the active set is exactly the constructed one.
    EXPECT_EQ(r.active_constraints, p.num_active);
    max_iterations = std::max(max_iterations, r.iterations);
  }
  std::printf("[ measured ] active set: %zu QPs, max %d working-set changes\n", problems.size(),
              max_iterations);
}

TEST(RandomQp, ActiveSetWarmStartFromTheSolutionTakesNoLongerAndAgrees) {
  const std::vector<QpProblem> problems = make_problem_set(7);
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const QpProblem& p = problems[k];
    SCOPED_TRACE(p.name + " #" + std::to_string(k));
    ActiveSetSolver solver(p.H.rows(), p.A.rows());
    ASSERT_EQ(solver.solve(p.H, p.f, p.A, p.b), QpStatus::kSolved);
    const QpResult cold = solver.result();
    ASSERT_TRUE(solver.set_warm_start(cold.lambda));
    ASSERT_EQ(solver.solve(p.H, p.f, p.A, p.b), QpStatus::kSolved);
    EXPECT_LE(solver.result().iterations, cold.iterations);
    EXPECT_EQ(solver.result().iterations, 0);
    EXPECT_LE(relative_distance(solver.result().x, cold.x), 1e-10);

    // Warm start from a perturbed QP's answer (as in receding horizon): still exact.
    QpProblem shifted = p;
    shifted.f += 0.01 * VectorXd::Ones(p.f.size());
    ActiveSetSolver reference(p.H.rows(), p.A.rows());
    ASSERT_EQ(reference.solve(shifted.H, shifted.f, shifted.A, shifted.b), QpStatus::kSolved);
    ASSERT_TRUE(solver.set_warm_start(cold.lambda));
    ASSERT_EQ(solver.solve(shifted.H, shifted.f, shifted.A, shifted.b), QpStatus::kSolved);
    EXPECT_LE(relative_distance(solver.result().x, reference.result().x), 1e-9);
  }
}

TEST(RandomQp, HildrethAgreesWhenSolvedAndTheTextbookCapIsMeasured) {
  const std::vector<QpProblem> problems = make_problem_set(20240611);
  // Counts per family: [0] dense random rows, [1] MPC-shaped box pairs.
  int total[2] = {0, 0};
  int default_solved[2] = {0, 0};
  long default_sweeps[2] = {0, 0};
  int textbook_capped[2] = {0, 0};
  int textbook_solved_but_off[2] = {0, 0};  // "solved" by the Delta-lambda rule, x off > 1e-3
  double textbook_worst[2] = {0.0, 0.0};
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const QpProblem& p = problems[k];
    SCOPED_TRACE(p.name + " #" + std::to_string(k));
    const int family = p.name.rfind("box_pair", 0) == 0 ? 1 : 0;
    ++total[family];
    ActiveSetSolver exact(p.H.rows(), p.A.rows());
    ASSERT_EQ(exact.solve(p.H, p.f, p.A, p.b), QpStatus::kSolved);

    HildrethSolver hildreth(p.H.rows(), p.A.rows());
    const QpStatus status = hildreth.solve(p.H, p.f, p.A, p.b);
    ASSERT_TRUE(status == QpStatus::kSolved || status == QpStatus::kMaxIterations);
    const QpResult& r = hildreth.result();
    EXPECT_LE(r.kkt_residual, 1e-8 * (1.0 + p.f.lpNorm<Eigen::Infinity>()));
    if (status == QpStatus::kSolved) {
      ++default_solved[family];
      default_sweeps[family] += r.iterations;
      EXPECT_LE(relative_distance(r.x, exact.result().x), kHildrethAgreement);
      EXPECT_NEAR(r.objective, exact.result().objective,
                  1e-8 * (1.0 + std::abs(exact.result().objective)));
    } else {
      EXPECT_EQ(r.iterations, hildreth.settings().max_sweeps);
    }

    HildrethSolver textbook(p.H.rows(), p.A.rows(), HildrethSettings::textbook());
    if (textbook.solve(p.H, p.f, p.A, p.b) == QpStatus::kMaxIterations) {
      ++textbook_capped[family];
      // 38 = the cap; fewer = the multipliers stalled at a point that violates A x <= b, which
      // the verification in finish() no longer lets pass as `solved`.
      EXPECT_LE(textbook.result().iterations, 38);
    } else {
      const double off = relative_distance(textbook.result().x, exact.result().x);
      textbook_worst[family] = std::max(textbook_worst[family], off);
      if (off > 1e-3) ++textbook_solved_but_off[family];
    }
  }
  const char* family_name[2] = {"dense random", "box pairs (MPC-shaped)"};
  for (int family = 0; family < 2; ++family) {
    const int textbook_solved = total[family] - textbook_capped[family];
    std::printf("[ measured ] %s: Hildreth default (KKT rule, 500 sweeps) solved %d/%d, mean "
                "sweeps when solved %.1f; textbook (38 sweeps) capped %d/%d, 'solved' %d of "
                "which %d off by > 1e-3 (worst %.2e)\n",
                family_name[family], default_solved[family], total[family],
                default_solved[family] > 0
                    ? static_cast<double>(default_sweeps[family]) / default_solved[family]
                    : 0.0,
                textbook_capped[family], total[family], textbook_solved,
                textbook_solved_but_off[family], textbook_worst[family]);
  }
  ::testing::Test::RecordProperty("hildreth_default_solved", default_solved[0] + default_solved[1]);
  ::testing::Test::RecordProperty("hildreth_textbook_capped",
                                  textbook_capped[0] + textbook_capped[1]);
  // A floor well under the measured rate (see docs/qp.md): catches a broken stopping rule.
  EXPECT_GE(default_solved[0] + default_solved[1], (total[0] + total[1]) / 2);
}

TEST(QpProblemText, RoundTripsExactly) {
  std::mt19937_64 rng(3);
  const QpProblem p = make_box_pair_qp(rng, 8, 4, 3, 100.0);
  std::stringstream text;
  write_qp_text(text, p);
  QpProblem q;
  ASSERT_TRUE(read_qp_text(text, q));
  EXPECT_EQ(q.H, p.H);
  EXPECT_EQ(q.f, p.f);
  EXPECT_EQ(q.A, p.A);
  EXPECT_EQ(q.b, p.b);
  std::stringstream broken("uuvmpc-qp 1\n2 1\n1 0 0 1\n");
  EXPECT_FALSE(read_qp_text(broken, q));
}

}  // namespace
}  // namespace uuvmpc::qp
