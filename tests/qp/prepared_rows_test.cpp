// The constraint data the solvers derive once from A (PreparedRows) and the cache comparison
// (same_entries): the shortcuts they take must give exactly what the dense forms give.
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Cholesky>

#include <gtest/gtest.h>

#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/qp/prepared_rows.hpp"
#include "uuvmpc/qp/row_equilibration.hpp"
#include "support/random_qp.hpp"

namespace {

using uuvmpc::qp::ActiveSetSolver;
using uuvmpc::qp::PreparedRows;
using uuvmpc::qp::QpDefect;
using uuvmpc::qp::QpStatus;

TEST(PreparedRows, DistinctRowsAndPartnersDescribeEveryPairOfTheMpcRows) {
  std::mt19937_64 rng(41);
  const auto qp = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 6, 1e3);  // [-C2; C2; -I; I], m = 80
  const Eigen::Index m = qp.A.rows(), n = qp.A.cols();
  PreparedRows rows(m, n);
  ASSERT_TRUE(rows.prepare(qp.A, qp.b, false));
  ASSERT_FALSE(rows.equilibrated());
  EXPECT_EQ(rows.distinct_count(), m / 2);  // 40 two-sided constraints

  Eigen::VectorXi seen = Eigen::VectorXi::Zero(m);
  for (Eigen::Index c = 0; c < rows.distinct_count(); ++c) {
    const int i = rows.distinct_row(c);
    EXPECT_EQ(rows.pair(i), -1);
    if (c > 0) {
      EXPECT_GT(i, rows.distinct_row(c - 1));  // increasing
    }
    ++seen(i);
    const int k = rows.partner(c);
    ASSERT_GE(k, 0) << "row " << i << " has no partner";
    EXPECT_EQ(rows.pair(k), i);
    EXPECT_TRUE(qp.A.row(k) == -qp.A.row(i));
    ++seen(k);
  }
  EXPECT_TRUE((seen.array() == 1).all()) << "every row once, as a distinct row or a partner";

  // The products: the distinct rows as the dense product, the partners as its exact negative.
  const Eigen::VectorXd x = Eigen::VectorXd::Random(n);
  const Eigen::VectorXd dense = qp.A * x;
  Eigen::VectorXd distinct = Eigen::VectorXd::Constant(m, 7.0);
  rows.distinct_rows_times(x, distinct);
  Eigen::VectorXd all(m);
  rows.rows_times(x, all);
  for (Eigen::Index c = 0; c < rows.distinct_count(); ++c) {
    const int i = rows.distinct_row(c), k = rows.partner(c);
    EXPECT_NEAR(distinct(i), dense(i), 1e-14 * (1.0 + std::abs(dense(i))));
    EXPECT_EQ(distinct(k), 7.0) << "partners are left as they were";
    EXPECT_EQ(all(i), distinct(i));
    EXPECT_EQ(all(k), -all(i));
    EXPECT_NEAR(all(k), dense(k), 1e-14 * (1.0 + std::abs(dense(k))));
  }

  // A^T lambda over the nonzero multipliers only.
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(m);
  lambda(3) = 2.5;
  lambda(m - 1) = 0.25;
  lambda(m / 2) = 1e-3;
  Eigen::VectorXd sum = Eigen::VectorXd::Ones(n);
  rows.add_transpose_times(lambda, sum);
  const Eigen::VectorXd expected = Eigen::VectorXd::Ones(n) + qp.A.transpose() * lambda;
  EXPECT_LE((sum - expected).lpNorm<Eigen::Infinity>(), 1e-14);
}

TEST(PreparedRows, EachSumOfMovesHasTheSumOneStepShorterAsItsPrefix) {
  // [-C2; C2; -I; I] with blocks of 4: distinct rows 0..19 are -C2 (row i sums the moves of input
  // i % 4 up to step i / 4), 20..39 are -I. Row i's nonzeros are row i - 4's and one more.
  std::mt19937_64 rng(47);
  const auto qp = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 6, 1e3);
  PreparedRows rows(qp.A.rows(), qp.A.cols());
  ASSERT_TRUE(rows.prepare(qp.A, qp.b, false));
  ASSERT_TRUE(rows.sparse());
  ASSERT_EQ(rows.distinct_count(), 40);
  for (Eigen::Index c = 0; c < rows.distinct_count(); ++c) {
    EXPECT_EQ(rows.prefix(c), c >= 4 && c < 20 ? c - 4 : -1) << "distinct row " << c;
  }

  // A leading part with other values is no prefix; an earlier duplicate is none either; of two
  // prefixes the longer one is taken.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(5, 8);
  A.row(0).head(2) << 1.0, 2.0;
  A.row(1).head(3) << 1.0, 2.0, 3.0;  // row 0 and one more
  A.row(2).head(3) << 1.0, 2.5, 3.0;  // a different second value
  A.row(3).head(2) << 1.0, 2.0;       // row 0 again
  A.row(4).head(4) << 1.0, 2.0, 3.0, 4.0;  // rows 0 and 1 lead it: 1, the longer
  PreparedRows small(5, 8);
  ASSERT_TRUE(small.prepare(A, Eigen::VectorXd::Ones(5), false));
  ASSERT_TRUE(small.sparse());
  ASSERT_EQ(small.distinct_count(), 5);
  EXPECT_EQ(small.prefix(0), -1);
  EXPECT_EQ(small.prefix(1), 0);
  EXPECT_EQ(small.prefix(2), -1);
  EXPECT_EQ(small.prefix(3), -1);
  EXPECT_EQ(small.prefix(4), 1);
}

TEST(PreparedRows, SparseKernelsOfTheDualDataMatchTheDenseProducts) {
  // Hildreth's dual data of sparse rows: W = M As_d^T column by column (distinct_columns_times)
  // and the lower triangle of As_d W (distinct_lower_rows_times), for a mirrored symmetric M as
  // H^{-1} is. Rows built on their prefixes must give the very sums of the row-by-row forms.
  std::mt19937_64 rng(43);
  const auto qp = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 6, 1e3);
  const Eigen::Index m = qp.A.rows(), n = qp.A.cols();
  PreparedRows rows(m, n);
  ASSERT_TRUE(rows.prepare(qp.A, qp.b, false));
  ASSERT_TRUE(rows.sparse());
  const Eigen::Index u = rows.distinct_count();
  Eigen::MatrixXd M = Eigen::MatrixXd::Random(n, n);
  M = (M * M.transpose()).eval();
  M.triangularView<Eigen::StrictlyUpper>() = M.transpose();  // mirrored: M(i, j) == M(j, i) bit for bit
  Eigen::MatrixXd W(n, u);
  Eigen::VectorXd minus(n);
  rows.distinct_columns_times(M, W);
  for (Eigen::Index c = 0; c < u; ++c) {
    const int i = rows.distinct_row(c);
    const Eigen::VectorXd dense = M * qp.A.row(i).transpose();
    EXPECT_LE((W.col(c) - dense).lpNorm<Eigen::Infinity>(), 1e-13 * (1.0 + dense.lpNorm<Eigen::Infinity>()));
    // The same sums in the same order as the gathered dot products: equal bit for bit.
    rows.minus_transpose_times_row(M, i, minus);
    for (Eigen::Index j = 0; j < n; ++j) EXPECT_EQ(W(j, c), -minus(j)) << "row " << i << ", entry " << j;
  }
  Eigen::MatrixXd G = Eigen::MatrixXd::Constant(m, m, 7.0);
  auto Gu = G.topLeftCorner(u, u);
  rows.distinct_lower_rows_times(W, Gu);
  for (Eigen::Index c = 0; c < u; ++c) {
    for (Eigen::Index d = 0; d < u; ++d) {
      if (d < c) {
        EXPECT_EQ(G(d, c), 7.0) << "the strict upper triangle is left as it was";
        continue;
      }
      EXPECT_EQ(G(d, c), rows.row_dot(rows.distinct_row(d), W.col(c)));
      const double dense = qp.A.row(rows.distinct_row(d)).dot(W.col(c));
      EXPECT_NEAR(G(d, c), dense, 1e-13 * (1.0 + std::abs(dense)));
    }
  }
}

TEST(PreparedRows, RowsWithoutPartnersAreAllDistinct) {
  std::mt19937_64 rng(7);
  const auto qp = uuvmpc::test::make_random_qp(rng, 6, 9, 3, 10.0);
  PreparedRows rows(9, 6);
  rows.prepare(qp.A, qp.b, false);
  ASSERT_EQ(rows.distinct_count(), 9);
  for (Eigen::Index c = 0; c < 9; ++c) {
    EXPECT_EQ(rows.distinct_row(c), c);
    EXPECT_EQ(rows.partner(c), -1);
  }
}

TEST(SameEntries, SignedZerosCompareEqualAndStridedViewsAreCompared) {
  Eigen::MatrixXd cache(3, 2);
  cache << 1.0, 0.0, -2.0, 3.0, 0.5, -0.0;
  Eigen::MatrixXd x = cache;
  EXPECT_TRUE(uuvmpc::qp::same_entries(x, cache));
  x(0, 1) = -0.0;  // other bits, same value
  x(2, 1) = 0.0;
  EXPECT_TRUE(uuvmpc::qp::same_entries(x, cache));
  x(1, 1) = std::nextafter(3.0, 4.0);
  EXPECT_FALSE(uuvmpc::qp::same_entries(x, cache));
  x(1, 1) = std::nan("");
  EXPECT_FALSE(uuvmpc::qp::same_entries(x, cache));

  // A block of a larger matrix (outer stride 5): compared entry by entry.
  Eigen::MatrixXd big = Eigen::MatrixXd::Constant(5, 2, 9.0);
  big.topRows(3) = cache;
  const Eigen::Ref<const Eigen::MatrixXd> view = big.topRows(3);
  EXPECT_TRUE(uuvmpc::qp::same_entries(view, cache));
  EXPECT_TRUE(uuvmpc::qp::same_entries(cache, view)) << "a strided cache";
  // A vector against a vector (the MPC's weights): one column each.
  Eigen::VectorXd w(4), w_cache(4);
  w << 1.0, 2.0, 0.0, 4.0;
  w_cache << 1.0, 2.0, -0.0, 4.0;
  EXPECT_TRUE(uuvmpc::qp::same_entries(w, w_cache));
  w_cache[3] = 4.5;
  EXPECT_FALSE(uuvmpc::qp::same_entries(w, w_cache));
  big(2, 0) = 0.75;
  EXPECT_FALSE(uuvmpc::qp::same_entries(cache, big.topRows(3))) << "a strided cache that differs";
  EXPECT_FALSE(uuvmpc::qp::same_entries(big.topRows(3), cache));
  EXPECT_FALSE(uuvmpc::qp::same_entries(big, cache)) << "sizes differ";
}

// The working set's orthogonal factors are built by Householder reflections when a constraint is
// added: on MPC-shaped QPs with many active bounds the answer must still be the known optimum,
// with J^T N_W = [R; 0] implied by exact multipliers, cold and warm alike.
TEST(ActiveSetHouseholder, ManyActiveBoundsGiveTheKnownOptimumColdAndWarm) {
  std::mt19937_64 rng(2026);
  for (int trial = 0; trial < 40; ++trial) {
    const int active = 4 + trial % 14;  // up to 17 of n = 20 directions fixed
    const auto qp = uuvmpc::test::make_box_pair_qp(rng, 20, 4, active, 1e4);
    ActiveSetSolver cold(20, 80);
    ASSERT_EQ(cold.solve(qp.H, qp.f, qp.A, qp.b), QpStatus::kSolved) << "trial " << trial;
    EXPECT_LE((cold.result().x - qp.x_star).lpNorm<Eigen::Infinity>(),
              1e-8 * (1.0 + qp.x_star.lpNorm<Eigen::Infinity>()))
        << "trial " << trial;
    EXPECT_LE(cold.result().kkt_residual, 1e-8 * (1.0 + qp.f.lpNorm<Eigen::Infinity>()));

    ActiveSetSolver warm(20, 80);
    ASSERT_TRUE(warm.set_warm_start(cold.result().lambda));
    ASSERT_EQ(warm.solve(qp.H, qp.f, qp.A, qp.b), QpStatus::kSolved);
    EXPECT_EQ(warm.result().iterations, 0) << "the optimal working set needs no change";
    EXPECT_LE((warm.result().x - cold.result().x).lpNorm<Eigen::Infinity>(),
              1e-10 * (1.0 + qp.x_star.lpNorm<Eigen::Infinity>()));
  }
}

template <class Solver>
void expect_prepared_solves_equal_plain_ones() {
  // prepare_constraints() at setup only moves work out of the first solve: the answers are the
  // plain solver's bit for bit, and another A is still noticed and prepared afresh.
  std::mt19937_64 rng(77);
  const auto first = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 9, 1e3);
  const auto other = uuvmpc::test::make_random_qp(rng, 20, 80, 7, 1e2);
  Solver prepared(20, 80), plain(20, 80);
  ASSERT_TRUE(prepared.prepare_constraints(first.A));
  for (const auto* qp : {&first, &first, &other, &first}) {
    const QpStatus a = prepared.solve(qp->H, qp->f, qp->A, qp->b);
    const QpStatus b = plain.solve(qp->H, qp->f, qp->A, qp->b);
    ASSERT_EQ(a, QpStatus::kSolved);
    EXPECT_EQ(a, b);
    EXPECT_EQ(prepared.result().iterations, plain.result().iterations);
    EXPECT_TRUE(prepared.result().x == plain.result().x);
    EXPECT_TRUE(prepared.result().lambda == plain.result().lambda);
    const Eigen::VectorXd error = prepared.result().x - qp->x_star;
    EXPECT_LE(error.cwiseAbs().maxCoeff(), 1e-7 * (1.0 + qp->x_star.cwiseAbs().maxCoeff()));
  }
  // Refused: a wrong size, a non-finite entry.
  EXPECT_FALSE(prepared.prepare_constraints(Eigen::MatrixXd::Zero(79, 20)));
  Eigen::MatrixXd bad = first.A;
  bad(3, 4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(prepared.prepare_constraints(bad));
}

template <class Solver>
void expect_solve_prepared_to_answer_as_solve() {
  // solve_prepared(H, f, b) uses the held A: the answers of solve(H, f, A, b) bit for bit, cold
  // and warm, with a new H at each re-linearisation; the A it holds is the last one prepared.
  std::mt19937_64 rng(79);
  const auto first = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 9, 1e3);
  auto second = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 12, 1e3);
  second.A = first.A;
  const auto other = uuvmpc::test::make_random_qp(rng, 20, 80, 7, 1e2);
  Solver prepared(20, 80), plain(20, 80);
  EXPECT_EQ(prepared.solve_prepared(first.H, first.f, first.b), QpStatus::kInvalid);
  EXPECT_EQ(prepared.result().defect, QpDefect::kNotPrepared);
  ASSERT_TRUE(prepared.prepare_constraints(first.A));
  const auto expect_same = [&](const uuvmpc::qp::QpProblem& qp, QpStatus a, QpStatus b) {
    ASSERT_EQ(a, QpStatus::kSolved);
    EXPECT_EQ(a, b);
    EXPECT_EQ(prepared.result().iterations, plain.result().iterations);
    EXPECT_TRUE(prepared.result().x == plain.result().x);
    EXPECT_TRUE(prepared.result().lambda == plain.result().lambda);
    EXPECT_EQ(prepared.result().max_violation, plain.result().max_violation);
    const Eigen::VectorXd error = prepared.result().x - qp.x_star;
    EXPECT_LE(error.cwiseAbs().maxCoeff(), 1e-7 * (1.0 + qp.x_star.cwiseAbs().maxCoeff()));
  };
  const uuvmpc::qp::QpProblem* const sequence[] = {&first, &second, &second, &first};
  for (const uuvmpc::qp::QpProblem* qp : sequence) {
    const Eigen::VectorXd seed = plain.result().lambda;  // the last answer, as a warm start
    ASSERT_TRUE(prepared.set_warm_start(seed));
    ASSERT_TRUE(plain.set_warm_start(seed));
    const QpStatus a = prepared.solve_prepared(qp->H, qp->f, qp->b);
    expect_same(*qp, a, plain.solve(qp->H, qp->f, qp->A, qp->b));
  }
  // A defect in the data it is given leaves the held A good for the next solve.
  Eigen::VectorXd f_bad = first.f;
  f_bad(7) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(prepared.solve_prepared(first.H, f_bad, first.b), QpStatus::kInvalid);
  EXPECT_EQ(prepared.result().defect, QpDefect::kNonFinite);
  EXPECT_EQ(prepared.solve_prepared(first.H, first.f, first.b.head(79)), QpStatus::kInvalid);
  EXPECT_EQ(prepared.result().defect, QpDefect::kSizeMismatch);
  (void)plain.solve(first.H, f_bad, first.A, first.b);  // the same history for the warm starts
  expect_same(first, prepared.solve_prepared(first.H, first.f, first.b), plain.solve(first.H, first.f, first.A, first.b));
  // A solve() with another A prepares that one; a rejected A leaves nothing held.
  expect_same(other, prepared.solve(other.H, other.f, other.A, other.b), plain.solve(other.H, other.f, other.A, other.b));
  expect_same(other, prepared.solve_prepared(other.H, other.f, other.b), plain.solve(other.H, other.f, other.A, other.b));
  Eigen::MatrixXd A_bad = first.A;
  A_bad(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(prepared.solve(first.H, first.f, A_bad, first.b), QpStatus::kInvalid);
  EXPECT_EQ(prepared.solve_prepared(first.H, first.f, first.b), QpStatus::kInvalid);
  EXPECT_EQ(prepared.result().defect, QpDefect::kNotPrepared);
  // Without constraints there is nothing to prepare.
  Solver unconstrained(20, 0);
  ASSERT_EQ(unconstrained.solve_prepared(first.H, first.f, Eigen::VectorXd::Zero(0)), QpStatus::kSolved);
  const Eigen::VectorXd x_free = first.H.llt().solve(-first.f);
  EXPECT_LE((unconstrained.result().x - x_free).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + x_free.cwiseAbs().maxCoeff()));
}

TEST(SolvePrepared, HildrethAnswersAsSolveBitForBit) { expect_solve_prepared_to_answer_as_solve<uuvmpc::qp::HildrethSolver>(); }
TEST(SolvePrepared, ActiveSetAnswersAsSolveBitForBit) { expect_solve_prepared_to_answer_as_solve<ActiveSetSolver>(); }

TEST(ActiveSetHistory, AnswersDoNotDependOnTheSolvesBefore) {
  // Each solve starts from J = L^{-T} and an empty working set (R is not cleared: only what the
  // solve writes is read): without warm starts, a solver that has solved other QPs before, with
  // many or few active rows, answers each QP bit for bit as a new solver does.
  std::mt19937_64 rng(80);
  uuvmpc::qp::ActiveSetSettings settings;
  settings.warm_start = false;
  ActiveSetSolver used(20, 80, settings);
  for (int k = 0; k < 12; ++k) {
    const auto qp = uuvmpc::test::make_box_pair_qp(rng, 20, 4, (k * 7) % 19 + 1, 1e3);
    ActiveSetSolver fresh(20, 80, settings);
    const QpStatus a = used.solve(qp.H, qp.f, qp.A, qp.b);
    ASSERT_EQ(a, QpStatus::kSolved) << "QP " << k;
    EXPECT_EQ(a, fresh.solve(qp.H, qp.f, qp.A, qp.b));
    EXPECT_EQ(used.result().iterations, fresh.result().iterations) << "QP " << k;
    EXPECT_TRUE(used.result().x == fresh.result().x) << "QP " << k;
    EXPECT_TRUE(used.result().lambda == fresh.result().lambda) << "QP " << k;
    EXPECT_GT(used.result().active_constraints, 0);
  }
}

TEST(ActiveSetReuse, KeepsTheFactorisationOfTheWorkingSetWhileHAndTheRowsStay) {
  // A warm start whose seeds contain the leading rows of the last working set keeps their
  // factorisation (reused_constraints()) while H and the rows are the last QP's; the answers are
  // the optimum to round-off, and anything else (a new H, new rows, seeds without the leading
  // row, no warm start) starts from L^-T and answers bit for bit as a new solver does.
  std::mt19937_64 rng(81);
  const auto qp = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 9, 1e3);
  auto other_h = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 9, 1e3);
  other_h.A = qp.A;
  const double scale = 1.0 + qp.x_star.cwiseAbs().maxCoeff();
  ActiveSetSolver s(20, 80);
  ASSERT_EQ(s.solve(qp.H, qp.f, qp.A, qp.b), QpStatus::kSolved);
  EXPECT_EQ(s.reused_constraints(), 0);
  const Eigen::VectorXd x_first = s.result().x, lambda_first = s.result().lambda;
  const Eigen::Index q = s.working_set().size();
  ASSERT_GE(q, 5);
  // The same QP, warm: every row kept, no iteration.
  ASSERT_TRUE(s.set_warm_start(lambda_first));
  ASSERT_EQ(s.solve(qp.H, qp.f, qp.A, qp.b), QpStatus::kSolved);
  EXPECT_EQ(s.reused_constraints(), q);
  EXPECT_EQ(s.result().iterations, 0);
  EXPECT_LE((s.result().x - x_first).cwiseAbs().maxCoeff(), 1e-12 * scale);
  EXPECT_LE((s.result().lambda - lambda_first).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + lambda_first.cwiseAbs().maxCoeff()));
  // A new f and b (the next sample with a kept model): kept rows, and the optimum a cold solve finds.
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd f = qp.f, b = qp.b;
    f *= 1.0 + 0.05 * k;
    b.array() += 0.01 * k;
    ASSERT_TRUE(s.set_warm_start(s.result().lambda));
    ASSERT_EQ(s.solve(qp.H, f, qp.A, b), QpStatus::kSolved) << k;
    EXPECT_GT(s.reused_constraints(), 0) << k;
    ActiveSetSolver cold(20, 80);
    ASSERT_EQ(cold.solve(qp.H, f, qp.A, b), QpStatus::kSolved);
    EXPECT_LE((s.result().x - cold.result().x).cwiseAbs().maxCoeff(), 1e-10 * scale) << k;
    EXPECT_LE(s.result().kkt_residual, 1e-8 * (1.0 + f.cwiseAbs().maxCoeff())) << k;
  }
  // Seeds without the working set's leading row: nothing kept, a new solver's answer bit for bit.
  const Eigen::VectorXi W = s.working_set();
  Eigen::VectorXd seeds = s.result().lambda;
  seeds(W(0)) = 0.0;
  ActiveSetSolver fresh(20, 80);
  ASSERT_TRUE(s.set_warm_start(seeds));
  ASSERT_TRUE(fresh.set_warm_start(seeds));
  ASSERT_EQ(s.solve(qp.H, qp.f, qp.A, qp.b), fresh.solve(qp.H, qp.f, qp.A, qp.b));
  EXPECT_EQ(s.reused_constraints(), 0);
  EXPECT_TRUE(s.result().x == fresh.result().x);
  // A new H: nothing kept, bit for bit as a new solver with the same seeds.
  const Eigen::VectorXd seeds2 = s.result().lambda;
  ActiveSetSolver fresh2(20, 80);
  ASSERT_TRUE(s.set_warm_start(seeds2));
  ASSERT_TRUE(fresh2.set_warm_start(seeds2));
  ASSERT_EQ(s.solve(other_h.H, other_h.f, other_h.A, other_h.b), QpStatus::kSolved);
  ASSERT_EQ(fresh2.solve(other_h.H, other_h.f, other_h.A, other_h.b), QpStatus::kSolved);
  EXPECT_EQ(s.reused_constraints(), 0);
  EXPECT_TRUE(s.result().x == fresh2.result().x);
  EXPECT_TRUE(s.result().lambda == fresh2.result().lambda);
  // New rows (prepare_constraints), a rejected problem, no warm start: nothing kept.
  ASSERT_TRUE(s.set_warm_start(s.result().lambda));
  ASSERT_TRUE(s.prepare_constraints(other_h.A));
  ASSERT_EQ(s.solve(other_h.H, other_h.f, other_h.A, other_h.b), QpStatus::kSolved);
  EXPECT_EQ(s.reused_constraints(), 0);
  Eigen::VectorXd f_bad = other_h.f;
  f_bad(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s.solve(other_h.H, f_bad, other_h.A, other_h.b), QpStatus::kInvalid);
  ASSERT_TRUE(s.set_warm_start(lambda_first));
  ASSERT_EQ(s.solve(other_h.H, other_h.f, other_h.A, other_h.b), QpStatus::kSolved);
  EXPECT_EQ(s.reused_constraints(), 0);
  ASSERT_EQ(s.solve(other_h.H, other_h.f, other_h.A, other_h.b), QpStatus::kSolved);  // no warm start
  EXPECT_EQ(s.reused_constraints(), 0);
}

TEST(ActiveSetReuse, ShiftedWarmStartsOfAnMpcKeepTheirLeadingRows) {
  // The MPC's case: the same H and rows from sample to sample, seeds from the previous answer
  // (the solver's own working-set warm start). Every answer is the cold solver's to round-off.
  std::mt19937_64 rng(82);
  const auto qp = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 12, 1e3);
  uuvmpc::qp::ActiveSetSettings settings;
  settings.warm_start = true;
  ActiveSetSolver warm(20, 80, settings);
  ASSERT_TRUE(warm.prepare_constraints(qp.A));
  Eigen::Index reused = 0;
  for (int k = 0; k < 10; ++k) {
    Eigen::VectorXd f = qp.f;
    f.array() += 0.02 * k * qp.f.cwiseAbs().maxCoeff();  // a slowly moving linear term
    ASSERT_EQ(warm.solve_prepared(qp.H, f, qp.b), QpStatus::kSolved) << k;
    reused += warm.reused_constraints();
    ActiveSetSolver cold(20, 80);
    ASSERT_EQ(cold.solve(qp.H, f, qp.A, qp.b), QpStatus::kSolved);
    EXPECT_LE((warm.result().x - cold.result().x).cwiseAbs().maxCoeff(),
              1e-10 * (1.0 + cold.result().x.cwiseAbs().maxCoeff())) << k;
    EXPECT_EQ(warm.result().active_constraints, cold.result().active_constraints) << k;
  }
  EXPECT_GT(reused, 20);  // most of each working set was kept
  // reuse_factorisation = false: nothing kept, each solve bit for bit a new solver's with the
  // same seeds (the previous working set).
  settings.reuse_factorisation = false;
  ActiveSetSolver plain(20, 80, settings);
  for (int k = 0; k < 4; ++k) {
    Eigen::VectorXd f = qp.f;
    f.array() += 0.02 * k * qp.f.cwiseAbs().maxCoeff();
    const Eigen::VectorXi seeds = plain.working_set();
    ASSERT_EQ(plain.solve(qp.H, f, qp.A, qp.b), QpStatus::kSolved) << k;
    EXPECT_EQ(plain.reused_constraints(), 0) << k;
    ActiveSetSolver fresh(20, 80);
    ASSERT_TRUE(fresh.set_warm_start_working_set(seeds));
    ASSERT_EQ(fresh.solve(qp.H, f, qp.A, qp.b), QpStatus::kSolved) << k;
    EXPECT_TRUE(plain.result().x == fresh.result().x) << k;
    EXPECT_TRUE(plain.result().lambda == fresh.result().lambda) << k;
  }
}

TEST(PrepareConstraints, HildrethAnswersAsWithoutIt) { expect_prepared_solves_equal_plain_ones<uuvmpc::qp::HildrethSolver>(); }
TEST(PrepareConstraints, ActiveSetAnswersAsWithoutIt) { expect_prepared_solves_equal_plain_ones<ActiveSetSolver>(); }

template <class Solver>
void expect_prepared_hessians_change_no_answer() {
  // prepare_hessian() between the solves factorises H (and, constrained, builds Hildreth's dual
  // data) as the solve would: the answers are the plain solver's bit for bit, whether the next
  // H is the prepared one or not, and a defective H is refused there and reported by the solve.
  std::mt19937_64 rng(78);
  const auto first = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 9, 1e3);
  auto second = uuvmpc::test::make_box_pair_qp(rng, 20, 4, 9, 1e3);
  second.A = first.A;  // the MPC's case: one A, a new H after each re-linearisation
  Solver prepared(20, 80), plain(20, 80);
  ASSERT_TRUE(prepared.prepare_constraints(first.A));
  ASSERT_TRUE(plain.prepare_constraints(first.A));
  struct Solve {
    const uuvmpc::qp::QpProblem* qp;
    const uuvmpc::qp::QpProblem* prepared_for;  // nullptr: no preparation
    bool constrained;
  };
  const Solve solves[] = {{&first, &first, true}, {&second, &second, false}, {&second, &second, true},
                          {&first, &second, true}, {&first, nullptr, true}, {&second, &second, true}};
  for (const Solve& s : solves) {
    if (s.prepared_for != nullptr) {
      EXPECT_TRUE(prepared.prepare_hessian(s.prepared_for->H, s.constrained));
    }
    const QpStatus a = prepared.solve(s.qp->H, s.qp->f, s.qp->A, s.qp->b);
    const QpStatus b = plain.solve(s.qp->H, s.qp->f, s.qp->A, s.qp->b);
    ASSERT_EQ(a, QpStatus::kSolved);
    EXPECT_EQ(a, b);
    EXPECT_EQ(prepared.result().iterations, plain.result().iterations);
    EXPECT_TRUE(prepared.result().x == plain.result().x);
    EXPECT_TRUE(prepared.result().lambda == plain.result().lambda);
    EXPECT_GT(prepared.result().active_constraints, 0);  // the dual data was used
  }
  Eigen::MatrixXd asymmetric = first.H;
  asymmetric(0, 1) += 1e-3 * first.H.cwiseAbs().maxCoeff();
  Eigen::MatrixXd indefinite = first.H;
  indefinite(5, 5) = -1.0;
  Eigen::MatrixXd not_finite = first.H;
  not_finite(2, 2) = std::numeric_limits<double>::infinity();
  for (const Eigen::MatrixXd* H : {&asymmetric, &indefinite, &not_finite}) {
    EXPECT_FALSE(prepared.prepare_hessian(*H, true));
    EXPECT_EQ(prepared.solve(*H, first.f, first.A, first.b), plain.solve(*H, first.f, first.A, first.b));
    EXPECT_EQ(prepared.result().defect, plain.result().defect);
    EXPECT_NE(prepared.result().defect, QpDefect::kNone);
  }
  EXPECT_FALSE(prepared.prepare_hessian(Eigen::MatrixXd::Identity(19, 19), true));  // wrong size
  // And a valid H after the refusals: back to the plain answers.
  EXPECT_TRUE(prepared.prepare_hessian(first.H, true));
  EXPECT_EQ(prepared.solve(first.H, first.f, first.A, first.b), plain.solve(first.H, first.f, first.A, first.b));
  EXPECT_TRUE(prepared.result().x == plain.result().x);
}

TEST(PrepareHessian, HildrethAnswersAsWithoutIt) { expect_prepared_hessians_change_no_answer<uuvmpc::qp::HildrethSolver>(); }
TEST(PrepareHessian, ActiveSetAnswersAsWithoutIt) { expect_prepared_hessians_change_no_answer<ActiveSetSolver>(); }

}  // namespace
