// Hildreth (default and textbook settings) against the dual active-set solver on the same QPs.
//
// Problem sets:
//  - generated: MPC-shaped QPs (support/random_qp.hpp, make_box_pair_qp) with n = 16 and 40
//    increments (4 inputs), m = 4n rows as box pairs, 25 % - 75 % of n bounds active;
//  - recorded: every file *.qp in $UUVMPC_QP_BENCH_DIR (text format of qp_problem.hpp, e.g.
//    QPs written by closed-loop runs) is a set of its own, grouped by file.
//  - hot start (BM_ActiveSetHotStart): one H and A, f moving, each solve warm from the last,
//    with and without the kept factorisation of the working set.
// Each benchmark iteration solves the next QP of its set; the counters give the mean
// iterations per solve and the fraction of solves that ended kSolved.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/qp/qp_problem.hpp"
#include "uuvmpc/qp/validation.hpp"
#include "support/random_qp.hpp"

namespace {

using uuvmpc::qp::ActiveSetSolver;
using uuvmpc::qp::HildrethSettings;
using uuvmpc::qp::HildrethSolver;
using uuvmpc::qp::QpProblem;
using uuvmpc::qp::QpSolver;
using uuvmpc::qp::QpStatus;

struct ProblemSet {
  std::vector<QpProblem> problems;  // all of one size (n, m)
  std::vector<Eigen::VectorXd> previous_lambda;  // answer of a nearby QP, for warm starts
};

/// The answer of the QP with f perturbed by 1 %: what the previous sample would hand over.
void add_warm_starts(ProblemSet& set) {
  for (const QpProblem& p : set.problems) {
    ActiveSetSolver solver(p.H.rows(), p.A.rows());
    const Eigen::VectorXd f_nearby = 1.01 * p.f;
    solver.solve(p.H, f_nearby, p.A, p.b);
    set.previous_lambda.push_back(solver.result().lambda);
  }
}

/// Recorded QPs come in sample order: warm start each from the previous sample's answer.
void add_sequence_warm_starts(ProblemSet& set) {
  const QpProblem& first = set.problems.front();
  ActiveSetSolver solver(first.H.rows(), first.A.rows());
  set.previous_lambda.push_back(Eigen::VectorXd::Zero(first.A.rows()));
  for (std::size_t k = 0; k + 1 < set.problems.size(); ++k) {
    const QpProblem& p = set.problems[k];
    solver.solve(p.H, p.f, p.A, p.b);
    set.previous_lambda.push_back(solver.result().lambda);
  }
}

const ProblemSet& generated_set(int n) {
  static std::vector<std::pair<int, ProblemSet>> cache;
  for (const auto& [size, set] : cache) {
    if (size == n) return set;
  }
  std::mt19937_64 rng(1000 + static_cast<std::uint64_t>(n));
  std::uniform_int_distribution<int> active(n / 4, 3 * n / 4);
  ProblemSet set;
  for (int k = 0; k < 64; ++k) {
    set.problems.push_back(uuvmpc::test::make_box_pair_qp(rng, n, 4, active(rng), 1e3));
  }
  add_warm_starts(set);
  cache.emplace_back(n, std::move(set));
  return cache.back().second;
}

enum class Method { kHildreth, kHildrethTextbook, kActiveSet, kActiveSetWarm, kHildrethWarm };

/// How the constraint matrix reaches the solver: with every problem (solve(H, f, A, b), which
/// compares it with the prepared copy), or prepared once and held (solve_prepared(H, f, b)), as
/// the MPC does with its constant M. Only for a set whose problems share A bit for bit.
enum class Rows { kPassed, kPrepared };

std::unique_ptr<QpSolver> make_solver(Method method, Eigen::Index n, Eigen::Index m) {
  switch (method) {
    case Method::kHildreth:
    case Method::kHildrethWarm: return std::make_unique<HildrethSolver>(n, m);
    case Method::kHildrethTextbook:
      return std::make_unique<HildrethSolver>(n, m, HildrethSettings::textbook());
    case Method::kActiveSet:
    case Method::kActiveSetWarm: return std::make_unique<ActiveSetSolver>(n, m);
  }
  return nullptr;
}

void run(benchmark::State& state, const ProblemSet& set, Method method, Rows rows = Rows::kPassed) {
  if (set.problems.empty()) {
    state.SkipWithError("empty problem set");
    return;
  }
  const QpProblem& first = set.problems.front();
  const auto solver = make_solver(method, first.H.rows(), first.A.rows());
  const bool warm = method == Method::kActiveSetWarm || method == Method::kHildrethWarm;
  const bool prepared = rows == Rows::kPrepared;
  if (prepared && !solver->prepare_constraints(first.A)) {
    state.SkipWithError("constraint matrix not preparable");
    return;
  }
  std::size_t next = 0;
  long solves = 0;
  long solved = 0;
  long iterations = 0;
  for (auto _ : state) {
    const QpProblem& p = set.problems[next];
    if (warm) solver->set_warm_start(set.previous_lambda[next]);
    const QpStatus status = prepared ? solver->solve_prepared(p.H, p.f, p.b) : solver->solve(p.H, p.f, p.A, p.b);
    benchmark::DoNotOptimize(solver->result().x.data());
    ++solves;
    solved += status == QpStatus::kSolved ? 1 : 0;
    iterations += solver->result().iterations;
    next = (next + 1) % set.problems.size();
  }
  state.counters["iterations"] =
      benchmark::Counter(static_cast<double>(iterations) / static_cast<double>(solves));
  state.counters["solved"] =
      benchmark::Counter(static_cast<double>(solved) / static_cast<double>(solves));
  state.counters["n"] = static_cast<double>(first.H.rows());
  state.counters["m"] = static_cast<double>(first.A.rows());
}

void BM_Hildreth(benchmark::State& state) {
  run(state, generated_set(static_cast<int>(state.range(0))), Method::kHildreth);
}
void BM_HildrethTextbook(benchmark::State& state) {
  run(state, generated_set(static_cast<int>(state.range(0))), Method::kHildrethTextbook);
}
void BM_HildrethWarm(benchmark::State& state) {
  run(state, generated_set(static_cast<int>(state.range(0))), Method::kHildrethWarm);
}
void BM_ActiveSet(benchmark::State& state) {
  run(state, generated_set(static_cast<int>(state.range(0))), Method::kActiveSet);
}
void BM_ActiveSetWarm(benchmark::State& state) {
  run(state, generated_set(static_cast<int>(state.range(0))), Method::kActiveSetWarm);
}

/// The MPC with a kept model: one H and one A, f moving a little from QP to QP, each solve warm
/// from the last one's working set (ActiveSetSettings::warm_start). Args: n, and whether the
/// solver keeps the working set's factorisation (reuse_factorisation).
void BM_ActiveSetHotStart(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937_64 rng(2000 + static_cast<std::uint64_t>(n));
  const QpProblem qp = uuvmpc::test::make_box_pair_qp(rng, n, 4, n / 2, 1e3);
  std::vector<Eigen::VectorXd> fs;
  for (int k = 0; k < 32; ++k) {  // there and back: the sequence repeats without a jump
    const double s = 0.01 * (k < 16 ? k : 32 - k);
    fs.push_back(qp.f + s * qp.f.cwiseAbs().maxCoeff() * Eigen::VectorXd::Ones(n));
  }
  uuvmpc::qp::ActiveSetSettings settings;
  settings.warm_start = true;
  settings.reuse_factorisation = state.range(1) != 0;
  ActiveSetSolver solver(n, qp.A.rows(), settings);
  (void)solver.prepare_constraints(qp.A);
  std::size_t next = 0;
  long solves = 0, solved = 0, reused = 0, iterations = 0;
  for (auto _ : state) {
    const QpStatus status = solver.solve_prepared(qp.H, fs[next], qp.b);
    benchmark::DoNotOptimize(solver.result().x.data());
    ++solves;
    solved += status == QpStatus::kSolved ? 1 : 0;
    reused += solver.reused_constraints();
    iterations += solver.result().iterations;
    next = (next + 1) % fs.size();
  }
  state.counters["solved"] = benchmark::Counter(static_cast<double>(solved) / static_cast<double>(solves));
  state.counters["reused"] = benchmark::Counter(static_cast<double>(reused) / static_cast<double>(solves));
  state.counters["iterations"] = benchmark::Counter(static_cast<double>(iterations) / static_cast<double>(solves));
}

BENCHMARK(BM_Hildreth)->Arg(16)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HildrethTextbook)->Arg(16)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HildrethWarm)->Arg(16)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ActiveSet)->Arg(16)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ActiveSetWarm)->Arg(16)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ActiveSetHotStart)->ArgsProduct({{20, 40}, {0, 1}})->ArgNames({"n", "reuse"})->Unit(benchmark::kMicrosecond);

/// Recorded QPs: one set per file of $UUVMPC_QP_BENCH_DIR (a file may hold several QPs of one
/// size, one after the other). Registered before main() runs, like BENCHMARK does.
const bool kRecordedRegistered = [] {
  const char* directory = std::getenv("UUVMPC_QP_BENCH_DIR");
  if (directory == nullptr) return false;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
    if (entry.path().extension() != ".qp") continue;
    auto set = std::make_shared<ProblemSet>();
    std::ifstream in(entry.path());
    QpProblem p;
    while (uuvmpc::qp::read_qp_text(in, p)) {
      if (!set->problems.empty() && (p.H.rows() != set->problems.front().H.rows() ||
                                     p.A.rows() != set->problems.front().A.rows())) {
        break;  // one size per set: the solvers are built for fixed (n, m)
      }
      set->problems.push_back(p);
    }
    if (set->problems.empty()) continue;
    add_sequence_warm_starts(*set);
    const std::string stem = entry.path().stem().string();
    // Rows::kPrepared: the MPC's own call when its M is constant, the same QPs with A prepared
    // once (only for a set whose problems share A).
    const bool one_matrix = std::all_of(set->problems.begin(), set->problems.end(), [&](const QpProblem& q) {
      return uuvmpc::qp::same_entries(q.A, set->problems.front().A);
    });
    struct Registration {
      const char* prefix;
      Method method;
      Rows rows;
    };
    const Registration registrations[] = {
        {"BM_Recorded_Hildreth/", Method::kHildreth, Rows::kPassed},
        {"BM_Recorded_HildrethTextbook/", Method::kHildrethTextbook, Rows::kPassed},
        {"BM_Recorded_ActiveSet/", Method::kActiveSet, Rows::kPassed},
        {"BM_Recorded_ActiveSetWarm/", Method::kActiveSetWarm, Rows::kPassed},
        {"BM_Recorded_HildrethPrepared/", Method::kHildreth, Rows::kPrepared},
        {"BM_Recorded_ActiveSetPrepared/", Method::kActiveSet, Rows::kPrepared},
        {"BM_Recorded_ActiveSetWarmPrepared/", Method::kActiveSetWarm, Rows::kPrepared}};
    for (const Registration& r : registrations) {
      if (r.rows == Rows::kPrepared && !one_matrix) continue;
      benchmark::RegisterBenchmark((r.prefix + stem).c_str(),
                                   [set, r](benchmark::State& state) { run(state, *set, r.method, r.rows); })
          ->Unit(benchmark::kMicrosecond);
    }
  }
  return true;
}();

}  // namespace
