// solve() must not allocate. Two guards:
//  1. Eigen's runtime guard (EIGEN_RUNTIME_NO_MALLOC, which the build defines for every
//     translation unit, src/CMakeLists.txt, and
//     set_is_malloc_allowed(false) around solve()). Its check is an eigen_assert, which NDEBUG
//     (RelWithDebInfo, Release) compiles out, so in those builds it catches nothing.
//  2. Therefore this file also counts every malloc/calloc/realloc of the process (the
//     executable's definitions interpose glibc's); that catches Eigen, operator new and
//     everything else, in every build type.

#include <cstddef>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "support/random_qp.hpp"

// AddressSanitizer owns malloc itself: under it only Eigen's guard (1.) is active.
#if defined(__SANITIZE_ADDRESS__)
#define UUVMPC_COUNT_MALLOC 0
#else
#define UUVMPC_COUNT_MALLOC 1
#endif

namespace {
bool g_counting = false;
long g_allocations = 0;
}  // namespace

#if UUVMPC_COUNT_MALLOC
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t count, std::size_t size);
extern "C" void* __libc_realloc(void* pointer, std::size_t size);

extern "C" void* malloc(std::size_t size) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, std::size_t size) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_realloc(pointer, size);
}
#endif

namespace uuvmpc::qp {
namespace {

using uuvmpc::test::make_box_pair_qp;
using uuvmpc::test::make_random_qp;

/// Runs `work` with both guards on and returns the number of heap allocations it made.
template <typename Work>
long allocations_during(Work&& work, bool eigen_guard = true) {
  g_allocations = 0;
  // With assertions on (the project's presets) Eigen's guard aborts on the first allocation;
  // the malloc counter below also catches allocations that do not go through Eigen.
  Eigen::internal::set_is_malloc_allowed(!eigen_guard);
  g_counting = true;
  work();
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  return g_allocations;
}

TEST(NoAllocation, TheCounterSeesAnAllocation) {
  // The negative control: if this fails the other tests here prove nothing.
  if (!UUVMPC_COUNT_MALLOC) GTEST_SKIP() << "AddressSanitizer build: the malloc counter is off";
  const long count = allocations_during([] {
    Eigen::VectorXd v(1000);
    v.setOnes();
    volatile double sink = v.sum();
    (void)sink;
  }, /*eigen_guard=*/false);
  EXPECT_GE(count, 1);
}

class NoAllocationOnSolve : public ::testing::TestWithParam<int> {};

TEST_P(NoAllocationOnSolve, BothSolversCold) {
  const int n = GetParam();
  std::mt19937_64 rng(static_cast<std::uint64_t>(n));
  std::vector<QpProblem> problems;
  problems.push_back(make_box_pair_qp(rng, n, 4, n / 2, 1e3));
  problems.push_back(make_random_qp(rng, n, 4 * n, n, 1e2));
  for (const QpProblem& p : problems) {
    SCOPED_TRACE(p.name);
    HildrethSolver hildreth(n, p.A.rows());
    HildrethSolver textbook(n, p.A.rows(), HildrethSettings::textbook());
    ActiveSetSolver active_set(n, p.A.rows());
    QpStatus hs = QpStatus::kInvalid;
    QpStatus ts = QpStatus::kInvalid;
    QpStatus as = QpStatus::kInvalid;
    EXPECT_EQ(allocations_during([&] { hs = hildreth.solve(p.H, p.f, p.A, p.b); }), 0);
    EXPECT_EQ(allocations_during([&] { ts = textbook.solve(p.H, p.f, p.A, p.b); }), 0);
    EXPECT_EQ(allocations_during([&] { as = active_set.solve(p.H, p.f, p.A, p.b); }), 0);
    EXPECT_NE(hs, QpStatus::kInvalid);
    EXPECT_NE(ts, QpStatus::kInvalid);
    EXPECT_EQ(as, QpStatus::kSolved);
    EXPECT_GT(active_set.result().iterations, 0);  // the constrained path really ran
    // The polishing path as well, on the MPC-shaped problem at least (sweeps alone for n = 4).
    if (p.name.rfind("box_pair", 0) == 0 && n > 4) {
      EXPECT_TRUE(hildreth.last_polished());
    }

    // Warm starts and the rejection paths do not allocate either.
    const Eigen::VectorXd lambda = active_set.result().lambda;
    EXPECT_EQ(allocations_during([&] {
                hildreth.set_warm_start(lambda);
                hildreth.solve(p.H, p.f, p.A, p.b);
                active_set.set_warm_start(lambda);
                active_set.solve(p.H, p.f, p.A, p.b);
              }),
              0);
    Eigen::VectorXd f_nan = p.f;
    f_nan(0) = std::nan("");
    const Eigen::MatrixXd not_pd = -p.H;
    EXPECT_EQ(allocations_during([&] {
                hs = hildreth.solve(p.H, f_nan, p.A, p.b);
                as = active_set.solve(not_pd, p.f, p.A, p.b);
              }),
              0);
    EXPECT_EQ(hs, QpStatus::kInvalid);
    EXPECT_EQ(as, QpStatus::kInvalid);
  }
}

// The problem form with equalities, bounds, degenerate rows, and the proximal
// iteration of a semidefinite H: no allocation either, in both solvers.
TEST_P(NoAllocationOnSolve, EqualitiesBoundsDegenerateRowsAndSemidefiniteH) {
  const int n = GetParam();
  std::mt19937_64 rng(static_cast<std::uint64_t>(100 + n));
  const QpProblem p = make_random_qp(rng, n, 2 * n, n / 2, 1e2);
  const Eigen::Index m = p.A.rows() + 1, meq = n / 4;
  Eigen::MatrixXd A(m, n);
  A << p.A, Eigen::RowVectorXd::Zero(n);  // a zero row whose b is round-off
  Eigen::VectorXd b(m);
  b << p.b, -7e-18;
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd Aeq(meq, n);
  for (Eigen::Index i = 0; i < meq; ++i)
    for (Eigen::Index j = 0; j < n; ++j) Aeq(i, j) = normal(rng);
  const Eigen::VectorXd beq = Aeq * p.x_star;  // x* satisfies them: feasible
  const Eigen::VectorXd lb = p.x_star.array() - 0.5, ub = p.x_star.array() + 0.25;
  const QpData data{p.H, p.f, A, b, Aeq, beq, lb, ub};
  HildrethSolver hildreth(QpSize{n, m, meq, true});
  ActiveSetSolver active_set(QpSize{n, m, meq, true});
  QpStatus hs = QpStatus::kInvalid, as = QpStatus::kInvalid;
  EXPECT_EQ(allocations_during([&] { hs = hildreth.solve(data); }), 0);
  EXPECT_EQ(allocations_during([&] { as = active_set.solve(data); }), 0);
  EXPECT_EQ(as, QpStatus::kSolved);
  EXPECT_NE(hs, QpStatus::kInvalid);
  EXPECT_EQ(active_set.result().degenerate_rows, 1);
  // A semidefinite H: the proximal iteration.
  ActiveSetSettings settings;
  settings.semidefinite = true;
  ActiveSetSolver proximal(QpSize{n, m, meq, true}, settings);
  Eigen::MatrixXd G = p.H.leftCols(n / 2);
  const Eigen::MatrixXd Hpsd = G * G.transpose();
  const QpData psd{Hpsd, p.f, A, b, Aeq, beq, lb, ub};
  EXPECT_EQ(allocations_during([&] { as = proximal.solve(psd); }), 0);
  EXPECT_EQ(as, QpStatus::kSolved);
  EXPECT_GT(proximal.proximal_steps(), 0);
}

INSTANTIATE_TEST_SUITE_P(Sizes, NoAllocationOnSolve, ::testing::Values(4, 8, 16, 40),
                         [](const ::testing::TestParamInfo<int>& p) { return "n" + std::to_string(p.param); });

}  // namespace
}  // namespace uuvmpc::qp
