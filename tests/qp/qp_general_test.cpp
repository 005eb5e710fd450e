// Rows that are zero up to round-off, equalities and bounds, a positive semidefinite H.
// Every answer is checked against an independent one: the same QP without the degenerate rows,
// a KKT linear system solved by Eigen (equalities only), the same QP written as rows only
// (equalities and bounds as pairs of rows, the inequality-only path), or the KKT conditions
// themselves (which prove optimality for a convex QP).
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "support/random_qp.hpp"
#include "support/test_names.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"

namespace uuvmpc::qp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using test::make_random_qp;
using test::relative_distance;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::unique_ptr<QpSolver> make_general(const std::string& kind, const QpSize& size, bool semidefinite = false) {
  if (kind == "hildreth") return std::make_unique<HildrethSolver>(size);
  ActiveSetSettings s;
  s.semidefinite = semidefinite;
  return std::make_unique<ActiveSetSolver>(size, s);
}

struct General {
  MatrixXd H, A, Aeq;
  VectorXd f, b, beq, lb, ub;
  QpSize size() const { return QpSize{f.size(), A.rows(), Aeq.rows(), lb.size() > 0}; }
  QpData data() const { return QpData{H, f, A, b, Aeq, beq, lb, ub}; }
};

/// The KKT conditions of the general form at the solver's answer, each residual relative to the
/// size of its terms: stationarity, feasibility, signs and complementarity.
void expect_kkt(const General& p, const QpResult& r, double tol) {
  const VectorXd& x = r.x;
  const VectorXd g = p.H * x + p.f + p.A.transpose() * r.lambda + p.Aeq.transpose() * r.lambda_eq +
                     (p.lb.size() > 0 ? r.lambda_bounds : VectorXd::Zero(x.size()));
  const double scale = 1.0 + (p.H * x).lpNorm<Eigen::Infinity>() + p.f.lpNorm<Eigen::Infinity>() +
                       (p.A.transpose() * r.lambda).lpNorm<Eigen::Infinity>() +
                       (p.Aeq.transpose() * r.lambda_eq).lpNorm<Eigen::Infinity>() +
                       r.lambda_bounds.lpNorm<Eigen::Infinity>();
  EXPECT_LE(g.lpNorm<Eigen::Infinity>(), tol * scale) << "stationarity";
  const double xs = 1.0 + x.lpNorm<Eigen::Infinity>();
  for (Eigen::Index i = 0; i < p.A.rows(); ++i) {
    const double a = p.A.row(i).norm();
    const double res = p.A.row(i).dot(x) - p.b(i);
    EXPECT_GE(r.lambda(i), 0.0);
    if (a <= kDegenerateRowTolerance * 10.0) continue;  // a zero row: decided by its own rule
    EXPECT_LE(res, tol * (a * xs + std::abs(p.b(i)))) << "row " << i;
    EXPECT_LE(r.lambda(i) * std::abs(res), tol * scale * (a * xs + std::abs(p.b(i)))) << "complementarity " << i;
  }
  for (Eigen::Index i = 0; i < p.Aeq.rows(); ++i) {
    const double a = p.Aeq.row(i).norm();
    EXPECT_LE(std::abs(p.Aeq.row(i).dot(x) - p.beq(i)), tol * (a * xs + std::abs(p.beq(i)))) << "equality " << i;
  }
  for (Eigen::Index j = 0; j < p.lb.size(); ++j) {
    EXPECT_GE(x(j), p.lb(j) - tol * xs) << "lb " << j;
    EXPECT_LE(x(j), p.ub(j) + tol * xs) << "ub " << j;
    const double z = r.lambda_bounds(j);
    if (z > 0.0) {
      EXPECT_LE(z * std::abs(x(j) - p.ub(j)), tol * scale * xs) << "upper " << j;
    }
    if (z < 0.0) {
      EXPECT_LE(-z * std::abs(x(j) - p.lb(j)), tol * scale * xs) << "lower " << j;
    }
  }
}

/// A random QP with a known optimum (support/random_qp.hpp) as a General without equalities.
General random_general(std::mt19937_64& rng, int n, int m, int active) {
  const QpProblem q = make_random_qp(rng, n, m, active, 1e2);
  General p;
  p.H = q.H;
  p.f = q.f;
  p.A = q.A;
  p.b = q.b;
  p.Aeq.resize(0, n);
  p.beq.resize(0);
  return p;
}

/// The same QP with `rows` prepended to A and `rhs` to b.
General with_rows(General p, const MatrixXd& rows, const VectorXd& rhs) {
  MatrixXd A(p.A.rows() + rows.rows(), p.A.cols());
  A << rows, p.A;
  VectorXd b(p.b.size() + rhs.size());
  b << rhs, p.b;
  p.A = A;
  p.b = b;
  return p;
}

class Degenerate : public ::testing::TestWithParam<std::string> {};

// Zero rows whose b is round-off (the benchmark's 0 <= -7e-18) or +-1e-3, and nearly zero rows
// (random rows scaled by 1e-12): round-off and positive b hold (the answer is that of the QP
// without them), -1e-3 proves the QP infeasible.
TEST_P(Degenerate, ZeroAndNearlyZeroRows) {
  std::mt19937_64 rng(3401);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 6 + trial % 5, m = 3 * n;
    const General base = random_general(rng, n, m, n / 2);
    auto reference = make_general(GetParam(), base.size());
    ASSERT_EQ(reference->solve(base.data()), QpStatus::kSolved);
    const VectorXd x_ref = reference->result().x;
    for (const double row_scale : {0.0, 1e-12}) {
      MatrixXd rows(2, n);
      for (Eigen::Index i = 0; i < rows.rows(); ++i)
        for (Eigen::Index j = 0; j < n; ++j) rows(i, j) = row_scale * normal(rng);
      for (const double rhs : {-7e-18, 7e-18, 1e-3, 0.0, -1e-3}) {
        SCOPED_TRACE("trial " + std::to_string(trial) + ", rows x" + std::to_string(row_scale) + ", b " + std::to_string(rhs));
        const VectorXd b = VectorXd::Constant(2, rhs);
        const General p = with_rows(base, rows, b);
        auto solver = make_general(GetParam(), p.size());
        const QpStatus st = solver->solve(p.data());
        EXPECT_EQ(solver->result().degenerate_rows, 2);
        if (rhs < -1e-6) {
          EXPECT_EQ(st, QpStatus::kInfeasible) << to_string(st);
          continue;
        }
        ASSERT_EQ(st, QpStatus::kSolved) << to_string(st);
        EXPECT_LT(relative_distance(solver->result().x, x_ref), 1e-8);
        EXPECT_EQ(solver->result().lambda.head(2).cwiseAbs().maxCoeff(), 0.0);
        expect_kkt(p, solver->result(), 1e-8);
      }
    }
  }
}

// A row far below the others (1e-12 of them) but with a b of its own scale is still zero up to
// round-off; the same row alone (the problem's only row) is a real constraint, whatever its
// scale, and so is a row 1e-6 of the others.
TEST_P(Degenerate, TheThresholdIsRelativeToTheProblem) {
  const MatrixXd H = MatrixXd::Identity(2, 2);
  const VectorXd f = VectorXd::Zero(2);
  MatrixXd A(1, 2);
  A << 0.0, 1e-12;
  VectorXd b(1);
  b << -1e-11;  // x2 <= -10
  auto alone = make_general(GetParam(), QpSize{2, 1, 0, false});
  ASSERT_EQ(alone->solve(QpData{H, f, A, b, MatrixXd(0, 2), VectorXd(0), VectorXd(0), VectorXd(0)}), QpStatus::kSolved);
  EXPECT_NEAR(alone->result().x(1), -10.0, 1e-8);
  EXPECT_EQ(alone->result().degenerate_rows, 0);

  for (const double scale : {1e-12, 1e-6}) {
    MatrixXd A2(2, 2);
    A2 << 0.0, scale, 1.0, 0.0;  // with x1 <= 5, a row of norm 1
    VectorXd b2(2);
    b2 << -10.0 * scale, 5.0;
    auto solver = make_general(GetParam(), QpSize{2, 2, 0, false});
    const QpStatus st = solver->solve(QpData{H, f, A2, b2, MatrixXd(0, 2), VectorXd(0), VectorXd(0), VectorXd(0)});
    if (scale < kDegenerateRowTolerance) {
      // Zero up to round-off against the row of norm 1, and its b (-1e-11) is within round-off
      // of the problem's scale: the row holds, x2 = 0.
      ASSERT_EQ(st, QpStatus::kSolved) << to_string(st);
      EXPECT_EQ(solver->result().degenerate_rows, 1);
      EXPECT_NEAR(solver->result().x(1), 0.0, 1e-12);
    } else {
      ASSERT_EQ(st, QpStatus::kSolved) << to_string(st);
      EXPECT_EQ(solver->result().degenerate_rows, 0);
      EXPECT_NEAR(solver->result().x(1), -10.0, 1e-6);
    }
  }
}

// A zero equality row holds when its beq is round-off, and proves the QP infeasible otherwise.
TEST_P(Degenerate, ZeroEqualityRow) {
  const MatrixXd H = MatrixXd::Identity(2, 2);
  const VectorXd f = -VectorXd::Ones(2);
  MatrixXd Aeq(2, 2);
  Aeq << 1.0, 1.0, 0.0, 0.0;
  for (const double rhs : {1e-17, -1e-17, 1e-3}) {
    VectorXd beq(2);
    beq << 1.0, rhs;
    auto solver = make_general(GetParam(), QpSize{2, 0, 2, false});
    const QpStatus st = solver->solve(QpData{H, f, MatrixXd(0, 2), VectorXd(0), Aeq, beq, VectorXd(0), VectorXd(0)});
    EXPECT_EQ(solver->result().degenerate_rows, 1);
    if (std::abs(rhs) > 1e-6) {
      EXPECT_EQ(st, QpStatus::kInfeasible) << to_string(st);
    } else {
      ASSERT_EQ(st, QpStatus::kSolved) << to_string(st);
      EXPECT_NEAR(solver->result().x(0), 0.5, 1e-9);
      EXPECT_NEAR(solver->result().x(1), 0.5, 1e-9);
      EXPECT_NEAR(solver->result().lambda_eq(0), 0.5, 1e-8);
    }
  }
}

class Equalities : public ::testing::TestWithParam<std::string> {};

// Equalities only: the KKT system [H Aeq^T; Aeq 0] [x; y] = [-f; beq], solved by Eigen.
TEST_P(Equalities, MatchTheKktLinearSystem) {
  std::mt19937_64 rng(3402);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 4 + trial % 9, meq = 1 + trial % (n - 1);
    const General q = random_general(rng, n, 1, 0);
    General p;
    p.H = q.H;
    p.f = q.f;
    p.A.resize(0, n);
    p.b.resize(0);
    p.Aeq.resize(meq, n);
    p.beq.resize(meq);
    for (int i = 0; i < meq; ++i) {
      for (int j = 0; j < n; ++j) p.Aeq(i, j) = normal(rng);
      p.beq(i) = normal(rng);
    }
    MatrixXd K = MatrixXd::Zero(n + meq, n + meq);
    K.topLeftCorner(n, n) = p.H;
    K.topRightCorner(n, meq) = p.Aeq.transpose();
    K.bottomLeftCorner(meq, n) = p.Aeq;
    VectorXd rhs(n + meq);
    rhs << -p.f, p.beq;
    const VectorXd sol = K.fullPivLu().solve(rhs);
    auto solver = make_general(GetParam(), p.size());
    SCOPED_TRACE("trial " + std::to_string(trial));
    ASSERT_EQ(solver->solve(p.data()), QpStatus::kSolved);
    const QpResult& r = solver->result();
    EXPECT_LT(relative_distance(r.x, sol.head(n)), 1e-8);
    EXPECT_LT(relative_distance(r.lambda_eq, sol.tail(meq)), 1e-7);
    expect_kkt(p, r, 1e-8);
  }
}

// Equalities, inequalities and bounds together: the same optimum as the QP written as rows only
// ([A; Aeq; -Aeq; I; -I], the inequality-only path), multipliers mapped by group, and the KKT
// conditions. Hildreth and the active set agree.
TEST_P(Equalities, WithBoundsMatchTheRowForm) {
  std::mt19937_64 rng(3403);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.1, 1.0);
  int bounds_active = 0, infeasible = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 5 + trial % 8, m = 2 * n, meq = 1 + trial % 3;
    const QpProblem q = make_random_qp(rng, n, m, n / 3, 1e2);
    General p;
    p.H = q.H;
    p.f = q.f;
    p.A = q.A;
    p.b = q.b;
    p.Aeq.resize(meq, n);
    for (int i = 0; i < meq; ++i)
      for (int j = 0; j < n; ++j) p.Aeq(i, j) = normal(rng);
    p.beq = p.Aeq * q.x_star;  // x* is feasible for them
    p.lb = q.x_star.array() - uniform(rng);
    p.ub = q.x_star.array() + uniform(rng);
    for (int j = 2; j < n; j += 3) p.ub(j) = q.x_star(j) - 0.1;  // cuts x* off: bounds become active
    p.lb(0) = -kInf;  // a variable without a lower bound
    p.ub(1) = kInf;   // and one without an upper bound
    SCOPED_TRACE("trial " + std::to_string(trial));
    // The row form, solved by the plain active set.
    const int rows = m + 2 * meq + 2 * n;
    MatrixXd Ar = MatrixXd::Zero(rows, n);
    VectorXd br = VectorXd::Zero(rows);
    Ar.topRows(m) = p.A;
    br.head(m) = p.b;
    Ar.middleRows(m, meq) = p.Aeq;
    br.segment(m, meq) = p.beq;
    Ar.middleRows(m + meq, meq) = -p.Aeq;
    br.segment(m + meq, meq) = -p.beq;
    for (int j = 0; j < n; ++j) {
      // A missing bound as a far one (it is never active).
      Ar(m + 2 * meq + j, j) = 1.0;
      br(m + 2 * meq + j) = std::isfinite(p.ub(j)) ? p.ub(j) : 1e6;
      Ar(m + 2 * meq + n + j, j) = -1.0;
      br(m + 2 * meq + n + j) = std::isfinite(p.lb(j)) ? -p.lb(j) : 1e6;
    }
    ActiveSetSolver rowform(n, rows);
    const QpStatus expected = rowform.solve(p.H, p.f, Ar, br);
    auto solver = make_general(GetParam(), p.size());
    const QpStatus st = solver->solve(p.data());
    if (expected == QpStatus::kInfeasible) {  // the cut bounds can contradict the equalities
      if (GetParam() == "active-set") {
        EXPECT_EQ(st, QpStatus::kInfeasible) << to_string(st);
      } else {
        EXPECT_NE(st, QpStatus::kSolved) << to_string(st);
      }
      ++infeasible;
      continue;
    }
    ASSERT_EQ(expected, QpStatus::kSolved) << to_string(expected);
    ASSERT_EQ(st, QpStatus::kSolved) << to_string(st);
    const QpResult& r = solver->result();
    expect_kkt(p, r, 1e-7);
    bounds_active += (r.lambda_bounds.array() != 0.0).count() > 0 ? 1 : 0;
    EXPECT_LT(relative_distance(r.x, rowform.result().x), 1e-8);
    EXPECT_NEAR(r.objective, rowform.result().objective, 1e-9 * (1.0 + std::abs(r.objective)));
    const VectorXd& l = rowform.result().lambda;
    // Multipliers (unique here: the active rows are independent at a random optimum).
    EXPECT_LT(relative_distance(r.lambda, l.head(m)), 1e-6);
    EXPECT_LT(relative_distance(r.lambda_eq, l.segment(m, meq) - l.segment(m + meq, meq)), 1e-6);
    EXPECT_LT(relative_distance(r.lambda_bounds, l.segment(m + 2 * meq, n) - l.tail(n)), 1e-6);
  }
  EXPECT_GT(bounds_active, 20);  // the bounds were really in use
  EXPECT_LT(infeasible, 10);
}

// Dependent equalities: a repeated row is redundant; a contradicting one proves infeasibility.
// Bounds with lb > ub are infeasible, lb = ub fixes the variable.
TEST_P(Equalities, DependentRowsAndFixedOrCrossedBounds) {
  const MatrixXd H = MatrixXd::Identity(3, 3);
  const VectorXd f = VectorXd::Constant(3, -1.0);
  MatrixXd Aeq(3, 3);
  Aeq << 1.0, 1.0, 0.0, 2.0, 2.0, 0.0, 0.0, 0.0, 1.0;
  VectorXd beq(3);
  beq << 1.0, 2.0, 0.25;
  const MatrixXd A0(0, 3);
  const VectorXd b0(0), none(0);
  auto solver = make_general(GetParam(), QpSize{3, 0, 3, false});
  ASSERT_EQ(solver->solve(QpData{H, f, A0, b0, Aeq, beq, none, none}), QpStatus::kSolved);
  EXPECT_NEAR(solver->result().x(0), 0.5, 1e-8);
  EXPECT_NEAR(solver->result().x(2), 0.25, 1e-8);
  beq(1) = 2.5;  // 2 (x0 + x1) = 2.5 against x0 + x1 = 1
  const QpStatus st = solver->solve(QpData{H, f, A0, b0, Aeq, beq, none, none});
  if (GetParam() == "active-set") {
    EXPECT_EQ(st, QpStatus::kInfeasible) << to_string(st);
  } else {
    EXPECT_NE(st, QpStatus::kSolved) << to_string(st);  // Hildreth cannot prove it
  }

  auto boxed = make_general(GetParam(), QpSize{3, 0, 0, true});
  VectorXd lb(3), ub(3);
  lb << 0.2, -kInf, 2.0;
  ub << 0.2, 0.5, kInf;
  ASSERT_EQ(boxed->solve(QpData{H, f, A0, b0, MatrixXd(0, 3), none, lb, ub}), QpStatus::kSolved);
  EXPECT_NEAR(boxed->result().x(0), 0.2, 1e-9);
  EXPECT_NEAR(boxed->result().x(1), 0.5, 1e-9);
  EXPECT_NEAR(boxed->result().x(2), 2.0, 1e-9);
  EXPECT_NEAR(boxed->result().lambda_bounds(0), 0.8, 1e-8);  // fixed at 0.2 < 1: pushed against ub
  EXPECT_NEAR(boxed->result().lambda_bounds(1), 0.5, 1e-8);   // at its upper bound
  EXPECT_NEAR(boxed->result().lambda_bounds(2), -1.0, 1e-8);  // at its lower bound
  lb(1) = 0.6;  // above ub(1) = 0.5
  const QpStatus crossed = boxed->solve(QpData{H, f, A0, b0, MatrixXd(0, 3), none, lb, ub});
  if (GetParam() == "active-set") {
    EXPECT_EQ(crossed, QpStatus::kInfeasible) << to_string(crossed);
  } else {
    EXPECT_NE(crossed, QpStatus::kSolved) << to_string(crossed);
  }
  lb(1) = std::nan("");
  EXPECT_EQ(boxed->solve(QpData{H, f, A0, b0, MatrixXd(0, 3), none, lb, ub}), QpStatus::kInvalid);
  EXPECT_EQ(boxed->result().defect, QpDefect::kBadBounds);
  // Sizes are checked.
  EXPECT_EQ(boxed->solve(QpData{H, f, A0, b0, MatrixXd(0, 3), none, lb.head(2), ub}), QpStatus::kInvalid);
  EXPECT_EQ(boxed->result().defect, QpDefect::kSizeMismatch);
}

// A positive semidefinite H: the active set's proximal iteration reaches a point that satisfies
// the KKT conditions (optimal for a convex QP); Hildreth refuses it; an indefinite H is refused.
TEST(Semidefinite, ProximalIterationSolvesOrRefuses) {
  std::mt19937_64 rng(3404);
  std::normal_distribution<double> normal(0.0, 1.0);
  int solved = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 4 + trial % 10, rank = 1 + trial % (n - 1), m = 2 * n;
    MatrixXd G(n, rank);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < rank; ++k) G(i, k) = normal(rng);
    General p;
    p.H = G * G.transpose();
    p.f.resize(n);
    for (int i = 0; i < n; ++i) p.f(i) = normal(rng);
    p.A.resize(m, n);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) p.A(i, j) = normal(rng);
    p.b = VectorXd::Constant(m, 1.0);
    p.Aeq.resize(0, n);
    p.beq.resize(0);
    p.lb = VectorXd::Constant(n, -3.0);  // bounded: the QP has an optimum
    p.ub = VectorXd::Constant(n, 3.0);
    auto solver = make_general("active-set", p.size(), true);
    SCOPED_TRACE("trial " + std::to_string(trial));
    ASSERT_EQ(solver->solve(p.data()), QpStatus::kSolved);
    expect_kkt(p, solver->result(), 1e-7);
    EXPECT_GT(dynamic_cast<ActiveSetSolver&>(*solver).proximal_steps(), 0);
    ++solved;
    HildrethSolver hildreth(p.size());
    EXPECT_EQ(hildreth.solve(p.data()), QpStatus::kInvalid);
    EXPECT_EQ(hildreth.result().defect, QpDefect::kNotPositiveDefinite);
  }
  EXPECT_EQ(solved, 30);

  // H = diag(1, 0): x1 = 1 from the curvature, x2 = 2 at its bound (a linear cost).
  MatrixXd H = MatrixXd::Zero(2, 2);
  H(0, 0) = 1.0;
  const VectorXd f = -VectorXd::Ones(2);
  const VectorXd lb = VectorXd::Constant(2, -kInf);
  VectorXd ub(2);
  ub << kInf, 2.0;
  ActiveSetSettings s;
  s.semidefinite = true;
  ActiveSetSolver solver(QpSize{2, 0, 0, true}, s);
  const MatrixXd A0(0, 2);
  const VectorXd b0(0);
  ASSERT_EQ(solver.solve(QpData{H, f, A0, b0, A0, b0, lb, ub}), QpStatus::kSolved);
  EXPECT_NEAR(solver.result().x(0), 1.0, 1e-9);
  EXPECT_NEAR(solver.result().x(1), 2.0, 1e-9);
  // Unbounded below (x2 free, a linear cost): never `solved`.
  const VectorXd free_ub = VectorXd::Constant(2, kInf);
  EXPECT_NE(solver.solve(QpData{H, f, A0, b0, A0, b0, lb, free_ub}), QpStatus::kSolved);
  // Indefinite: refused, with the defect that says why.
  H(1, 1) = -1.0;
  EXPECT_EQ(solver.solve(QpData{H, f, A0, b0, A0, b0, lb, ub}), QpStatus::kInvalid);
  EXPECT_EQ(solver.result().defect, QpDefect::kNotSemidefinite);
  // Without the setting (the MPC's solver) a semidefinite H is refused as before.
  H(1, 1) = 0.0;
  ActiveSetSolver strict(QpSize{2, 0, 0, true});
  EXPECT_EQ(strict.solve(QpData{H, f, A0, b0, A0, b0, lb, ub}), QpStatus::kInvalid);
  EXPECT_EQ(strict.result().defect, QpDefect::kNotPositiveDefinite);
}

INSTANTIATE_TEST_SUITE_P(BothSolvers, Degenerate, ::testing::Values("hildreth", "active-set"), test::StringParamName{});
INSTANTIATE_TEST_SUITE_P(BothSolvers, Equalities, ::testing::Values("hildreth", "active-set"), test::StringParamName{});

}  // namespace
}  // namespace uuvmpc::qp
