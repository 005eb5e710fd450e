// Hand-made QPs with known answers, status reporting, rejected data, zero rows, infeasibility
// and warm start, for both solvers.
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "support/qp_solvers.hpp"
#include "support/test_names.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"

namespace uuvmpc::qp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

using test::make_solver;

VectorXd vec(std::initializer_list<double> values) {
  VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double value : values) v(i++) = value;
  return v;
}

TEST(QpTypes, StatusNamesAreExact) {
  EXPECT_STREQ(to_string(QpStatus::kSolved), "solved");
  EXPECT_STREQ(to_string(QpStatus::kMaxIterations), "max_iterations");
  EXPECT_STREQ(to_string(QpStatus::kInfeasible), "infeasible");
  EXPECT_STREQ(to_string(QpStatus::kInvalid), "invalid");
  EXPECT_STREQ(to_string(QpDefect::kNotPositiveDefinite), "not_positive_definite");
  EXPECT_STREQ(to_string(QpDefect::kNotPrepared), "not_prepared");
}

class BothSolvers : public ::testing::TestWithParam<std::string> {};

// min 1/2 (x - 3)^2 s.t. x <= 1  ->  x = 1, lambda = 2.
TEST_P(BothSolvers, OneDimensionalUpperBound) {
  auto solver = make_solver(GetParam(), 1, 1);
  const MatrixXd H = MatrixXd::Constant(1, 1, 1.0);
  const MatrixXd A = MatrixXd::Constant(1, 1, 1.0);
  ASSERT_EQ(solver->solve(H, vec({-3.0}), A, vec({1.0})), QpStatus::kSolved);
  const QpResult& r = solver->result();
  EXPECT_NEAR(r.x(0), 1.0, 1e-9);
  EXPECT_NEAR(r.lambda(0), 2.0, 1e-8);
  EXPECT_NEAR(r.objective, 0.5 - 3.0, 1e-9);
  EXPECT_EQ(r.active_constraints, 1);
  EXPECT_LE(r.kkt_residual, 1e-9);
  EXPECT_LE(r.max_violation, 1e-9);
}

// The unconstrained optimum is feasible: answer in 0 iterations, lambda = 0.
TEST_P(BothSolvers, InactiveConstraintsTakeNoIterations) {
  auto solver = make_solver(GetParam(), 2, 2);
  const MatrixXd H = MatrixXd::Identity(2, 2);
  MatrixXd A(2, 2);
  A << 1, 0, 0, 1;
  ASSERT_EQ(solver->solve(H, vec({-0.5, 0.25}), A, vec({1.0, 1.0})), QpStatus::kSolved);
  EXPECT_EQ(solver->result().iterations, 0);
  EXPECT_NEAR(solver->result().x(0), 0.5, 1e-12);
  EXPECT_NEAR(solver->result().x(1), -0.25, 1e-12);
  EXPECT_EQ(solver->result().lambda.norm(), 0.0);
  EXPECT_EQ(solver->result().active_constraints, 0);
}

// min 1/2 ||x - (2, -3)||^2 in the box [-1, 1]^2 written as pairs of rows -> x = (1, -1).
TEST_P(BothSolvers, TwoDimensionalBoxAsPairsOfRows) {
  auto solver = make_solver(GetParam(), 2, 4);
  const MatrixXd H = 2.0 * MatrixXd::Identity(2, 2);
  MatrixXd A(4, 2);
  A << 1, 0, 0, 1, -1, 0, 0, -1;
  const VectorXd b = VectorXd::Ones(4);
  ASSERT_EQ(solver->solve(H, vec({-4.0, 6.0}), A, b), QpStatus::kSolved);
  const QpResult& r = solver->result();
  EXPECT_NEAR(r.x(0), 1.0, 1e-9);
  EXPECT_NEAR(r.x(1), -1.0, 1e-9);
  // H x + f + A^T lambda = 0: lambda_0 = 4 - 2 = 2 (x0 <= 1), lambda_3 = 6 - 2 = 4 (-x1 <= 1).
  EXPECT_NEAR(r.lambda(0), 2.0, 1e-7);
  EXPECT_NEAR(r.lambda(3), 4.0, 1e-7);
  EXPECT_NEAR(r.lambda(1), 0.0, 1e-9);
  EXPECT_NEAR(r.lambda(2), 0.0, 1e-9);
  EXPECT_EQ(r.active_constraints, 2);
}

// x0 + x1 = 1 as the pair x0 + x1 <= 1, -x0 - x1 <= -1, with min 1/2(x0^2 + 2 x1^2):
// x = (2/3, 1/3), lambda on the ">= 1" row = 2/3.
TEST_P(BothSolvers, EqualityAsPairOfRows) {
  auto solver = make_solver(GetParam(), 2, 2);
  MatrixXd H(2, 2);
  H << 1, 0, 0, 2;
  MatrixXd A(2, 2);
  A << 1, 1, -1, -1;
  ASSERT_EQ(solver->solve(H, VectorXd::Zero(2), A, vec({1.0, -1.0})), QpStatus::kSolved);
  const QpResult& r = solver->result();
  EXPECT_NEAR(r.x(0), 2.0 / 3.0, 1e-8);
  EXPECT_NEAR(r.x(1), 1.0 / 3.0, 1e-8);
  EXPECT_NEAR(r.lambda(1) - r.lambda(0), 2.0 / 3.0, 1e-7);  // only the difference is unique
  EXPECT_LE(r.kkt_residual, 1e-8);
}

// A crossed pair, x <= 1 and -x <= -2 (2 <= x <= 1), is infeasible: never `solved`. (Hildreth
// takes pairs as one multiplier only when u - l >= 0; this one keeps the row-by-row sweeps, whose
// dual is unbounded: max_iterations. The active set proves it infeasible.)
TEST_P(BothSolvers, CrossedPairIsNeverSolved) {
  auto solver = make_solver(GetParam(), 1, 2);
  MatrixXd A(2, 1);
  A << 1, -1;
  const QpStatus st = solver->solve(MatrixXd::Identity(1, 1), vec({0.0}), A, vec({1.0, -2.0}));
  EXPECT_NE(st, QpStatus::kSolved) << to_string(st);
  EXPECT_TRUE(st == QpStatus::kInfeasible || st == QpStatus::kMaxIterations) << to_string(st);
}

// Zero rows: 0 x <= 2 is always true (lambda 0, no division by zero); 0 x <= -1 never is.
TEST_P(BothSolvers, ZeroRowSatisfiedIsIgnored) {
  auto solver = make_solver(GetParam(), 2, 3);
  const MatrixXd H = MatrixXd::Identity(2, 2);
  MatrixXd A(3, 2);
  A << 0, 0, 1, 0, 0, 0;
  ASSERT_EQ(solver->solve(H, vec({-3.0, -1.0}), A, vec({2.0, 1.0, 0.0})), QpStatus::kSolved);
  const QpResult& r = solver->result();
  EXPECT_NEAR(r.x(0), 1.0, 1e-9);
  EXPECT_NEAR(r.x(1), 1.0, 1e-9);
  EXPECT_EQ(r.lambda(0), 0.0);
  EXPECT_EQ(r.lambda(2), 0.0);
  EXPECT_TRUE(r.x.allFinite());
}

TEST_P(BothSolvers, ZeroRowWithNegativeBoundIsInfeasible) {
  auto solver = make_solver(GetParam(), 2, 2);
  const MatrixXd H = MatrixXd::Identity(2, 2);
  MatrixXd A(2, 2);
  A << 1, 0, 0, 0;
  EXPECT_EQ(solver->solve(H, vec({-3.0, 0.0}), A, vec({1.0, -1.0})), QpStatus::kInfeasible);
  EXPECT_GT(solver->result().max_violation, 0.5);
  EXPECT_TRUE(solver->result().x.allFinite());
}

TEST_P(BothSolvers, RejectsInvalidDataWithoutCrashing) {
  auto solver = make_solver(GetParam(), 2, 2);
  const MatrixXd A = MatrixXd::Identity(2, 2);
  const VectorXd b = VectorXd::Ones(2);
  const VectorXd f = VectorXd::Ones(2);
  MatrixXd indefinite(2, 2);
  indefinite << 1, 2, 2, 1;  // eigenvalues 3, -1
  EXPECT_EQ(solver->solve(indefinite, f, A, b), QpStatus::kInvalid);
  EXPECT_EQ(solver->result().defect, QpDefect::kNotPositiveDefinite);

  MatrixXd semidefinite(2, 2);
  semidefinite << 1, 1, 1, 1;
  EXPECT_EQ(solver->solve(semidefinite, f, A, b), QpStatus::kInvalid);
  EXPECT_EQ(solver->result().defect, QpDefect::kNotPositiveDefinite);

  MatrixXd asymmetric(2, 2);
  asymmetric << 2, 1, 0, 2;
  EXPECT_EQ(solver->solve(asymmetric, f, A, b), QpStatus::kInvalid);
  EXPECT_EQ(solver->result().defect, QpDefect::kNotSymmetric);

  const MatrixXd H = MatrixXd::Identity(2, 2);
  VectorXd f_nan = f;
  f_nan(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver->solve(H, f_nan, A, b), QpStatus::kInvalid);
  EXPECT_EQ(solver->result().defect, QpDefect::kNonFinite);
  VectorXd b_inf = b;
  b_inf(0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solver->solve(H, f, A, b_inf), QpStatus::kInvalid);

  EXPECT_EQ(solver->solve(H, VectorXd::Ones(3), A, b), QpStatus::kInvalid);
  EXPECT_EQ(solver->result().defect, QpDefect::kSizeMismatch);
  EXPECT_EQ(solver->solve(H, f, MatrixXd::Identity(3, 2), VectorXd::Ones(3)), QpStatus::kInvalid);
  EXPECT_EQ(solver->solve(MatrixXd::Identity(3, 3), VectorXd::Ones(3), MatrixXd::Identity(2, 3), b),
            QpStatus::kInvalid);  // consistent, but not the size the solver was built for
  EXPECT_EQ(solver->result().defect, QpDefect::kSizeMismatch);
  EXPECT_EQ(solver->result().status, QpStatus::kInvalid);

  // A valid problem afterwards is solved normally.
  EXPECT_EQ(solver->solve(H, f, A, b), QpStatus::kSolved);
}

// The solvers keep H's factor and the prepared rows while H and A are bit for bit the last
// ones; a NaN or infinity in A after a valid solve with the same H is still refused, and the
// next valid problem is solved from fresh data, not from the rejected one.
TEST_P(BothSolvers, CachedDataNeverLetsANonFiniteConstraintMatrixThrough) {
  auto solver = make_solver(GetParam(), 2, 2);
  const MatrixXd H = MatrixXd::Identity(2, 2);
  const VectorXd f = vec({-2.0, -2.0});
  const MatrixXd A = MatrixXd::Identity(2, 2);
  const VectorXd b = VectorXd::Ones(2);
  ASSERT_EQ(solver->solve(H, f, A, b), QpStatus::kSolved);
  ASSERT_EQ(solver->solve(H, f, A, b), QpStatus::kSolved);  // the cached path
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    MatrixXd A_bad = A;
    A_bad(1, 0) = bad;
    EXPECT_EQ(solver->solve(H, f, A_bad, b), QpStatus::kInvalid);
    EXPECT_EQ(solver->result().defect, QpDefect::kNonFinite);
  }
  MatrixXd A_new = A;
  A_new(0, 1) = 1.0;  // x0 + x1 <= 1, x1 <= 1: the answer is (0.5, 0.5)
  ASSERT_EQ(solver->solve(H, f, A_new, b), QpStatus::kSolved);
  EXPECT_NEAR(solver->result().x(0), 0.5, 1e-12);
  EXPECT_NEAR(solver->result().x(1), 0.5, 1e-12);
}

TEST_P(BothSolvers, NoConstraints) {
  auto solver = make_solver(GetParam(), 3, 0);
  const MatrixXd H = 4.0 * MatrixXd::Identity(3, 3);
  ASSERT_EQ(solver->solve(H, vec({4.0, -8.0, 0.0}), MatrixXd::Zero(0, 3), VectorXd::Zero(0)),
            QpStatus::kSolved);
  EXPECT_NEAR(solver->result().x(0), -1.0, 1e-12);
  EXPECT_NEAR(solver->result().x(1), 2.0, 1e-12);
}

// Warm start from the previous multipliers: same x, no more iterations than cold.
TEST_P(BothSolvers, WarmStartFromPreviousMultipliers) {
  const int n = 6;
  auto solver = make_solver(GetParam(), n, 2 * n);
  MatrixXd H = MatrixXd::Identity(n, n) * 2.0;
  for (int i = 0; i + 1 < n; ++i) H(i, i + 1) = H(i + 1, i) = -0.5;
  MatrixXd A(2 * n, n);
  A << MatrixXd::Identity(n, n), -MatrixXd::Identity(n, n);
  const VectorXd b = VectorXd::Ones(2 * n) * 0.5;
  VectorXd f(n);
  f << -3, 2, -1, 4, 0.2, -2;
  ASSERT_EQ(solver->solve(H, f, A, b), QpStatus::kSolved);
  const int cold_iterations = solver->result().iterations;
  const VectorXd cold_x = solver->result().x;
  const VectorXd cold_lambda = solver->result().lambda;
  EXPECT_GT(cold_iterations, 0);

  ASSERT_TRUE(solver->set_warm_start(cold_lambda));
  ASSERT_EQ(solver->solve(H, f, A, b), QpStatus::kSolved);
  EXPECT_LE(solver->result().iterations, cold_iterations);
  EXPECT_LE(solver->result().iterations, 1);
  EXPECT_LE((solver->result().x - cold_x).lpNorm<Eigen::Infinity>(), 1e-7);

  EXPECT_FALSE(solver->set_warm_start(VectorXd::Ones(3)));  // wrong size is refused
  solver->clear_warm_start();
  ASSERT_EQ(solver->solve(H, f, A, b), QpStatus::kSolved);
  EXPECT_EQ(solver->result().iterations, cold_iterations);  // cold again
}

INSTANTIATE_TEST_SUITE_P(Qp, BothSolvers, ::testing::Values("hildreth", "active_set"), test::StringParamName());

// x <= -1 and -x <= -1 (x >= 1): no x satisfies both.
TEST(ActiveSet, ContradictoryBoundsAreInfeasible) {
  ActiveSetSolver solver(1, 2);
  const MatrixXd H = MatrixXd::Identity(1, 1);
  MatrixXd A(2, 1);
  A << 1, -1;
  EXPECT_EQ(solver.solve(H, VectorXd::Zero(1), A, vec({-1.0, -1.0})), QpStatus::kInfeasible);
  EXPECT_GT(solver.result().max_violation, 0.5);
}

TEST(ActiveSet, InfeasibleAmongManyConstraints) {
  // x0 + x1 >= 3 with 0 <= x <= 1.
  ActiveSetSolver solver(2, 5);
  const MatrixXd H = MatrixXd::Identity(2, 2);
  MatrixXd A(5, 2);
  A << 1, 0, 0, 1, -1, 0, 0, -1, -1, -1;
  EXPECT_EQ(solver.solve(H, VectorXd::Zero(2), A, vec({1, 1, 0, 0, -3})), QpStatus::kInfeasible);
  EXPECT_GT(solver.result().max_violation, 0.0);
}

TEST(Hildreth, ContradictoryBoundsAreNotReportedSolved) {
  for (const HildrethSettings& settings : {HildrethSettings{}, HildrethSettings::textbook()}) {
    HildrethSolver solver(1, 2, settings);
    const MatrixXd H = MatrixXd::Identity(1, 1);
    MatrixXd A(2, 1);
    A << 1, -1;
    const QpStatus status = solver.solve(H, VectorXd::Zero(1), A, vec({-1.0, -1.0}));
    if (settings.stop_rule == HildrethStopRule::kKkt) {
      EXPECT_EQ(status, QpStatus::kMaxIterations);
    }
    // The textbook rule may "converge" on a stalled lambda; either way the answer violates.
    EXPECT_GT(solver.result().max_violation, 0.5);
    EXPECT_TRUE(solver.result().x.allFinite());
  }
}

TEST(Hildreth, TextbookSettingsAndSweepCap) {
  const HildrethSettings textbook = HildrethSettings::textbook();
  EXPECT_EQ(textbook.max_sweeps, 38);
  EXPECT_EQ(textbook.stop_rule, HildrethStopRule::kMultiplierChange);
  EXPECT_DOUBLE_EQ(textbook.multiplier_tolerance, 1e-7);

  // Ill-conditioned H with two coupled active constraints: one sweep is not enough.
  HildrethSettings one_sweep;
  one_sweep.max_sweeps = 1;
  HildrethSolver solver(2, 2, one_sweep);
  MatrixXd H(2, 2);
  H << 1, 0.999, 0.999, 1;
  const MatrixXd A = MatrixXd::Identity(2, 2);
  EXPECT_EQ(solver.solve(H, vec({-10, -10}), A, vec({0, 0})), QpStatus::kMaxIterations);
  EXPECT_EQ(solver.result().iterations, 1);
}

TEST(ActiveSet, IterationCapIsReported) {
  ActiveSetSettings settings;
  settings.max_iterations = 1;  // the box corner below needs two additions
  ActiveSetSolver solver(2, 4, settings);
  const MatrixXd H = 2.0 * MatrixXd::Identity(2, 2);
  MatrixXd A(4, 2);
  A << 1, 0, 0, 1, -1, 0, 0, -1;
  EXPECT_EQ(solver.solve(H, vec({-4.0, 6.0}), A, VectorXd::Ones(4)), QpStatus::kMaxIterations);
  EXPECT_EQ(solver.result().iterations, 1);
  EXPECT_GT(solver.result().max_violation, 0.5);  // the second bound is still violated
}

TEST(ActiveSet, WorkingSetWarmStartAndReuse) {
  ActiveSetSettings settings;
  settings.warm_start = true;  // reuse the previous working set automatically
  ActiveSetSolver solver(2, 4, settings);
  const MatrixXd H = 2.0 * MatrixXd::Identity(2, 2);
  MatrixXd A(4, 2);
  A << 1, 0, 0, 1, -1, 0, 0, -1;
  const VectorXd b = VectorXd::Ones(4);
  ASSERT_EQ(solver.solve(H, vec({-4.0, 6.0}), A, b), QpStatus::kSolved);
  EXPECT_EQ(solver.working_set().size(), 2);
  const int cold = solver.result().iterations;
  ASSERT_EQ(solver.solve(H, vec({-4.0, 6.0}), A, b), QpStatus::kSolved);
  EXPECT_EQ(solver.result().iterations, 0);
  EXPECT_LT(solver.result().iterations, cold);

  // A wrong seed (the opposite bounds) is corrected: negative multipliers are dropped.
  Eigen::VectorXi wrong(2);
  wrong << 2, 1;
  ASSERT_TRUE(solver.set_warm_start_working_set(wrong));
  ASSERT_EQ(solver.solve(H, vec({-4.0, 6.0}), A, b), QpStatus::kSolved);
  EXPECT_NEAR(solver.result().x(0), 1.0, 1e-12);
  EXPECT_NEAR(solver.result().x(1), -1.0, 1e-12);
}

}  // namespace
}  // namespace uuvmpc::qp
