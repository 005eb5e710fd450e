// A whole closed-loop run as `uuvmpc run SCENARIO --no-figures` does it, without the files:
// load nothing inside the timing; run_experiment (plant, controller, metrics) on the scenario.
//
//  - BM_ScenarioRun/<scenario>: scenarios/depth.toml (120 s, MPC, 240 samples) and
//    scenarios/hover.toml (120 s, MPC). cpu_time is the CPU time of one whole run (the process
//    is single-threaded here).
//    Counters: samples, step_mean_us / solver_mean_us (the loop's own step and QP clocks).
#include <string>

#include <benchmark/benchmark.h>

#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace {

using namespace uuvmpc;

void BM_ScenarioRun(benchmark::State& state, const std::string& file) {
  const Scenario scenario = io::load_scenario(std::string(UUVMPC_SOURCE_DIR) + "/scenarios/" + file);
  double step = 0.0, solver = 0.0, samples = 0.0;
  long runs = 0;
  for (auto _ : state) {
    const ExperimentResult r = run_experiment(scenario, scenario.controller);
    benchmark::DoNotOptimize(r.rms_error.data());
    step += r.loop.step_time_mean_s;
    solver += r.loop.solve_time_mean_s;
    samples = static_cast<double>(r.loop.samples.size());
    ++runs;
  }
  state.counters["samples"] = samples;
  state.counters["step_mean_us"] = 1e6 * step / static_cast<double>(runs);
  state.counters["solver_mean_us"] = 1e6 * solver / static_cast<double>(runs);
}
BENCHMARK_CAPTURE(BM_ScenarioRun, depth, std::string("depth.toml"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ScenarioRun, hover, std::string("hover.toml"))->Unit(benchmark::kMillisecond);

}  // namespace
