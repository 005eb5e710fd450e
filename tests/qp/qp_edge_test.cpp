// Extreme numbers, for both solvers: a status is decided on scale-safe row norms and NaN-aware
// comparisons, so `solved` never comes with a NaN or a violation, a feasible QP with tiny rows
// is not called infeasible, and scaling a row (a_i, b_i) by 1e+-150 changes nothing.
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "support/qp_solvers.hpp"
#include "support/test_names.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/qp/row_equilibration.hpp"

namespace uuvmpc::qp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

using test::make_solver;

/// What every answer must satisfy, whatever the problem: solved means finite and feasible.
void expect_honest(const QpResult& r, const MatrixXd& A, const VectorXd& b) {
  if (r.status != QpStatus::kSolved) return;
  EXPECT_TRUE(r.x.allFinite());
  EXPECT_TRUE(r.lambda.allFinite());
  EXPECT_TRUE(std::isfinite(r.objective));
  EXPECT_TRUE(std::isfinite(r.kkt_residual));
  ASSERT_TRUE(std::isfinite(r.max_violation));
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    const double res = A.row(i).dot(r.x) - b(i);
    EXPECT_LE(res, feasibility_threshold(stable_row_norm(A, i), b(i), r.x.lpNorm<Eigen::Infinity>(), 1e-6))
        << "row " << i;
  }
}

class EdgeBothSolvers : public ::testing::TestWithParam<std::string> {};

TEST(QpEdge, StableRowNormNeitherOverflowsNorUnderflows) {
  MatrixXd A(3, 2);
  A << 1e-200, 1e-200, 1e200, 1e200, 0.0, 0.0;
  EXPECT_NEAR(stable_row_norm(A, 0) / 1e-200, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(stable_row_norm(A, 1) / 1e200, std::sqrt(2.0), 1e-12);
  EXPECT_EQ(stable_row_norm(A, 2), 0.0);
  EXPECT_TRUE(std::isfinite(feasibility_threshold(1e308, 1.0, 1.0, 1e-9)));
  EXPECT_GT(feasibility_threshold(1e308, 1.0, 1.0, 1e-9), 0.0);
  EXPECT_STREQ(to_string(QpDefect::kNumericalFailure), "numerical_failure");
}

// (a) A subnormal off-diagonal entry of H: never `solved` with a NaN x.
TEST_P(EdgeBothSolvers, SubnormalEntryInHNeverGivesSolvedNaN) {
  const Eigen::Index n = 16;
  MatrixXd H = MatrixXd::Identity(n, n);
  H(15, 13) = H(13, 15) = 1e-320;
  const VectorXd f = VectorXd::LinSpaced(n, -1.0, 1.0);
  MatrixXd A(2 * n, n);
  A << MatrixXd::Identity(n, n), -MatrixXd::Identity(n, n);
  const VectorXd b = VectorXd::Constant(2 * n, 0.5);
  auto solver = make_solver(GetParam(), n, 2 * n);
  const QpStatus st = solver->solve(H, f, A, b);
  const QpResult& r = solver->result();
  expect_honest(r, A, b);
  ASSERT_EQ(st, QpStatus::kSolved);  // the QP is harmless: x = clip(-f, -0.5, 0.5)
  EXPECT_LT((r.x - (-f).cwiseMax(-0.5).cwiseMin(0.5)).lpNorm<Eigen::Infinity>(), 1e-8);
}

// (b) A row near the overflow threshold: never `solved` with a violation of 1e308.
TEST_P(EdgeBothSolvers, HugeRowIsSolvedOrHonestlyNotSolved) {
  const MatrixXd H = MatrixXd::Identity(2, 2);
  const VectorXd f = VectorXd::Ones(2);
  MatrixXd A(1, 2);
  A << -1e308, 0.0;
  VectorXd b(1);
  b << 1.0;
  auto solver = make_solver(GetParam(), 2, 1);
  const QpStatus st = solver->solve(H, f, A, b);
  const QpResult& r = solver->result();
  expect_honest(r, A, b);
  // Before: `solved` at x = [-1, -1] with max_violation 1e308 (the threshold overflowed to inf).
  if (GetParam() == "active-set") {
    // Equilibrated row, x recomputed from the working set: the exact answer x1 = -1e-308.
    ASSERT_EQ(st, QpStatus::kSolved) << to_string(st);
    EXPECT_DOUBLE_EQ(r.x(1), -1.0);
    EXPECT_NEAR(r.x(0), -1e-308, 1e-310);
    EXPECT_LE(r.max_violation, 1e-6);
  } else {
    // Hildreth's x = x0 - H^-1 A^T lambda cancels: x1 is right only to 1e-16 relative to ||x||,
    // a violation of about 1e292 = 1e-16 of ||a||. Within the row's relative tolerance, but far
    // above the round-off of the residual's own terms |a_11 x_1| + |b|: not `solved` (it was,
    // before), and the violation is reported as it is.
    EXPECT_EQ(st, QpStatus::kMaxIterations) << to_string(st);
    EXPECT_NEAR(r.x(0), 0.0, 1e-15);
    EXPECT_DOUBLE_EQ(r.x(1), -1.0);
    EXPECT_TRUE(std::isfinite(r.max_violation));
    EXPECT_GT(r.max_violation, 1e280);
  }
}

// (c) A feasible QP with tiny coefficients is not `infeasible`: 1e-200 x2 <= -1e-199 is x2 <= -10.
TEST_P(EdgeBothSolvers, TinyRowIsFeasible) {
  const MatrixXd H = MatrixXd::Identity(2, 2);
  const VectorXd f = VectorXd::Zero(2);
  MatrixXd A(1, 2);
  A << 0.0, 1e-200;
  VectorXd b(1);
  b << -1e-199;
  auto solver = make_solver(GetParam(), 2, 1);
  const QpStatus st = solver->solve(H, f, A, b);
  const QpResult& r = solver->result();
  expect_honest(r, A, b);
  ASSERT_EQ(st, QpStatus::kSolved) << to_string(st);
  EXPECT_NEAR(r.x(0), 0.0, 1e-12);
  EXPECT_NEAR(r.x(1), -10.0, 1e-9);
}

// Overflow inside the solve (f near the largest double): the answer is not finite, and the
// status says so instead of `solved`.
TEST_P(EdgeBothSolvers, OverflowingAnswerIsNumericalFailure) {
  const MatrixXd H = MatrixXd::Identity(2, 2) * 1e-300;
  const VectorXd f = VectorXd::Constant(2, 1e300);
  MatrixXd A(1, 2);
  A << 1.0, 1.0;
  VectorXd b(1);
  b << 1e308;
  auto solver = make_solver(GetParam(), 2, 1);
  const QpStatus st = solver->solve(H, f, A, b);
  const QpResult& r = solver->result();
  EXPECT_NE(st, QpStatus::kSolved);
  if (st == QpStatus::kInvalid) {
    // Either rejected up front (H numerically singular) or the answer overflowed.
    EXPECT_TRUE(r.defect == QpDefect::kNumericalFailure || r.defect == QpDefect::kNotPositiveDefinite)
        << to_string(r.defect);
  }
}

// Scaling the rows (a_i, b_i) by 1e+-150 changes neither the answer nor the status, nor does
// scaling single rows by 1e+-4 on top. (Rows of one problem that differ by more than 1e10 in
// norm are not scaled freely any more: a row below 1e-10 of the largest is zero up to round-off,
// tested in qp_degenerate_test.cpp.)
TEST_P(EdgeBothSolvers, RowScalingBy1e150ChangesNothing) {
  std::mt19937 rng(20261214);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> sign(0, 1);
  const Eigen::Index n = 6;
  const Eigen::Index m = 12;
  for (int trial = 0; trial < 40; ++trial) {
    MatrixXd G(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) G(i, j) = normal(rng);
    const MatrixXd H = G * G.transpose() + MatrixXd::Identity(n, n);
    VectorXd f(n);
    for (Eigen::Index i = 0; i < n; ++i) f(i) = 3.0 * normal(rng);
    MatrixXd A(m, n);
    VectorXd b(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) A(i, j) = normal(rng);
      b(i) = 0.5 + std::abs(normal(rng));
    }
    auto reference = make_solver(GetParam(), n, m);
    const QpStatus st0 = reference->solve(H, f, A, b);
    MatrixXd As = A;
    VectorXd bs = b;
    const double common = sign(rng) != 0 ? 1e150 : 1e-150;
    VectorXd factor = VectorXd::Constant(m, common);
    for (Eigen::Index i = 0; i < m; i += 2) factor(i) *= sign(rng) != 0 ? 1e4 : 1e-4;
    for (Eigen::Index i = 0; i < m; ++i) {
      As.row(i) *= factor(i);
      bs(i) *= factor(i);
    }
    auto scaled = make_solver(GetParam(), n, m);
    const QpStatus st1 = scaled->solve(H, f, As, bs);
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_EQ(st0, st1) << to_string(st0) << " vs " << to_string(st1);
    expect_honest(scaled->result(), As, bs);
    if (st0 == QpStatus::kSolved && st1 == QpStatus::kSolved) {
      const VectorXd& x0 = reference->result().x;
      const VectorXd& x1 = scaled->result().x;
      EXPECT_LT((x0 - x1).lpNorm<Eigen::Infinity>(), 1e-7 * (1.0 + x0.lpNorm<Eigen::Infinity>()));
      // Multipliers scale inversely with their rows.
      const VectorXd l1 = scaled->result().lambda.cwiseProduct(factor);
      EXPECT_LT((reference->result().lambda - l1).lpNorm<Eigen::Infinity>(),
                1e-6 * (1.0 + reference->result().lambda.lpNorm<Eigen::Infinity>()));
    }
  }
}

// A stalled textbook stop with a large violation is not reported as `solved`.
TEST(QpEdge, HildrethTextbookStallWithViolationIsNotSolved) {
  const Eigen::Index n = 2;
  const MatrixXd H = MatrixXd::Identity(n, n);
  const VectorXd f = VectorXd::Constant(n, -10.0);
  MatrixXd A(2, n);
  A << 1.0, 0.0, 1.0, 1e-9;  // nearly dependent rows: sweeps crawl
  VectorXd b(2);
  b << 0.0, 1.0;
  HildrethSolver solver(n, 2, HildrethSettings::textbook());
  const QpStatus st = solver.solve(H, f, A, b);
  expect_honest(solver.result(), A, b);
  if (st == QpStatus::kSolved) {
    EXPECT_LE(solver.result().max_violation, 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(QpEdge, EdgeBothSolvers, ::testing::Values("hildreth", "active-set"),
                         test::StringParamName{});

}  // namespace
}  // namespace uuvmpc::qp
