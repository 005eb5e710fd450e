// The MPC's real-time path and its parts, on HOV Jiao-long with the default MpcSettings.
//
//  - BM_MpcStep/<solver>/<phase>: one sample of the MPC: MpcController::prepare() (between the
//    samples: re-linearise at the estimate, ZOH-discretise, build F and Phi and E, factorise E)
//    and step() (from the measurement: f, gamma, solve the QP, update the observer).
//    The measurements are those of an exact-MPC hover manoeuvre (target xi = 2 m, eta = 1 m,
//    zeta = 1 m, psi = 10 deg from rest at the origin), recorded once; the controller steps
//    through a window of it, so each iteration is a real sample of the manoeuvre.
//      phase "transient": samples 0-31 (0-16 s), where the thrust and rate limits are active;
//      phase "settled":   samples 120-151 (60-76 s), unconstrained QPs near the target;
//      phase "whole":     all 180 samples (90 s), the manoeuvre as a whole.
//    At the end of the window the controller's run state is restored (timer paused) to what it
//    was at the window's start (MpcController::state() / restore(), no copy of the controller). solver "hildreth" = the default settings (Hildreth, KKT rule, 500 sweeps,
//    exact fallback when unconverged); "active_set" = the exact dual active-set solver.
//    Counters: active = fraction of steps with an active constraint, fallback = fraction of
//    steps that fell back to the exact solver, qp_iter = mean QP iterations, qp_us = mean time
//    of the QP solve inside step() (the step's own clock), step_median_us / step_max_us = median
//    and largest wall time of single steps (timed one by one around step(), without prepare());
//    worst_us, worst_over_median: the slowest sample's step() and its ratio to the median one,
//    on each sample's fastest time over the repetitions; sample_worst_us, sample_median_us,
//    sample_worst_over_median: the same for prepare() + step(), the whole sample.
//    Counters sample_mean_us, step_mean_us: the mean of prepare() + step() (the whole sample) and
//    of step() alone (the feedback, from measurement to command).
//  - BM_RtiMpcStep/<solver>/<phase>: the same for formulation = "rti" (control/mpc_rti.hpp),
//    on the measurements of the exact nonlinear MPC's own hover (as the LPV MPC's are its own;
//    replaying the LPV MPC's instead gave the same means within 1 %, 2026-12-24): prepare()
//    rolls the shifted plan out and builds Phi and E along it, step() is the feedback.
//  - BM_ThrusterMpcStep/<solver>/<phase>: the same for the thruster-level MPC
//    (ThrusterMpcController, 7 thrust inputs of Jiao-long's layout, default settings), on its own
//    closed-loop hover manoeuvre (same target; rigid-body plant driven by sim/ThrusterPlant's
//    B f), recorded once the same way. Same phases and counters. Its QP has 7 Nc unknowns and
//    28 Nc rows (the wrench MPC's: 4 Nc and 16 Nc). Nc: the default 5, or 3 (21 unknowns, about
//    the wrench MPC's 20; the controller's own settings, not the default).
//  - BM_RtiThrusterMpcStep/<solver>/<phase>/3: the thruster MPC with formulation = "rti", Nc = 3,
//    on its own closed-loop hover.
//  - BM_RtiLinearise/<part>: the nonlinear MPC's preparation in parts, on a plan from the hover's
//    state at sample 10 (moving, turning): part 0, RtiPrediction::linearise with every sample's
//    sensitivities taken anew (tolerance 0: the roll-out, 40 RK4 variational steps, Phi
//    condensed); part 1, RtiPrediction::roll_out alone (the nonlinear outputs).
//  - BM_BuildPrediction: MpcPrediction::build (F and Phi of eqs. 8-10) alone.
//  - BM_BuildQp: MpcQp::build (E, f, gamma of eqs. 12-15, Rs held) alone.
//  - BM_Discretise: ZOH of the 8-state model (matrix exponential of the 12 x 12 augmented
//    matrix) alone; BM_LinearisePlusDiscretise adds the quasi-LPV A(x), B at the estimate.
#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/control/mpc_rti.hpp"
#include "uuvmpc/control/thruster_mpc.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/zoh.hpp"
#include "uuvmpc/sim/thruster_plant.hpp"
#include "uuvmpc/study/closed_loop.hpp"

namespace {

using namespace uuvmpc;

constexpr double kTs = 0.5;  // s, the paper scenarios' sample time

const std::shared_ptr<const VehicleModel>& jiaolong_model() {
  static const auto model = std::make_shared<const VehicleModel>(
      io::load_vehicle(std::string(UUVMPC_SOURCE_DIR) + "/vehicles/jiaolong.toml"));
  return model;
}
const VehicleModel& jiaolong() { return *jiaolong_model(); }

Vec4 hover_reference() { return Vec4(2.0, 1.0, 1.0, 10.0 * std::numbers::pi / 180.0); }

/// Measurements of the exact-MPC hover manoeuvre, 90 s, one per sample; and the plant state at
/// each sample (for the linearisation points of the build benchmarks).
struct HoverRun {
  std::vector<Measurement> measurements;
  std::vector<Vec8> states;
};

HoverRun record_hover(MpcFormulation formulation) {
  HoverRun r;
  MpcSettings s;
  s.solver = QpSolverChoice::kActiveSet;
  s.formulation = formulation;
  MpcController mpc(jiaolong_model(), kTs, s);
  PlantSettings open_water;  // the paper's hover (scenarios/hover.toml): zeta = 0 is no sea surface
  open_water.free_surface = false;
  Plant plant(jiaolong_model(), open_water, Vec8::Zero());
  ReferenceSchedule reference;
  reference.initial = hover_reference();
  ClosedLoopOptions options;
  options.on_sample = [&](const Measurement& m, const StepResult&, const Controller&) {
    r.measurements.push_back(m);
    r.states.push_back(plant.state());
  };
  (void)run_closed_loop(plant, mpc, reference, 90.0, options);
  return r;
}

/// A recording of that formulation's run, made once, when it is first asked for.
template <HoverRun (*record)(MpcFormulation)>
const HoverRun& recorded(MpcFormulation formulation) {
  if (formulation == MpcFormulation::kRti) {
    static const HoverRun rti = record(MpcFormulation::kRti);
    return rti;
  }
  static const HoverRun lpv = record(MpcFormulation::kLpv);
  return lpv;
}

/// The hover manoeuvre of the exact MPC of that formulation in its own closed loop.
const HoverRun& hover_run(MpcFormulation formulation = MpcFormulation::kLpv) {
  return recorded<record_hover>(formulation);
}

/// The thruster MPC's own hover manoeuvre (active-set QP, as hover_run), 90 s: the rigid-body
/// plant without its per-DOF saturation and lag, driven by the thruster plant's B f.
HoverRun record_thruster_hover(MpcFormulation formulation) {
  HoverRun r;
  ThrusterMpcSettings s;
  s.solver = QpSolverChoice::kActiveSet;
  s.formulation = formulation;
  ThrusterMpcController mpc(jiaolong_model(), kTs, s);
  PlantSettings ps;
  ps.saturate = false;
  ps.thruster_lag = false;
  ps.free_surface = false;  // as hover_run: open water
  Plant plant(jiaolong_model(), ps, Vec8::Zero());
  ThrusterPlant thrusters(jiaolong().vehicle().thruster_layout);
  constexpr double dt = 0.01;
  for (int k = 0; k < 180; ++k) {
    const Measurement m = plant.measure();
    r.measurements.push_back(m);
    r.states.push_back(plant.state());
    (void)mpc.step(m, hover_reference());
    const Eigen::Map<const Eigen::VectorXd> f(mpc.thruster_command().data(),
                                              static_cast<Eigen::Index>(mpc.thruster_command().size()));
    for (int j = 0; j < 50; ++j) {
      (void)thrusters.step(f, dt);
      plant.step(thrusters.wrench4(), dt);
    }
  }
  return r;
}

const HoverRun& thruster_hover_run(MpcFormulation formulation = MpcFormulation::kLpv) {
  return recorded<record_thruster_hover>(formulation);
}

template <class Settings>
Settings settings_for(int solver) {
  Settings s;  // defaults: Hildreth with the KKT rule and exact fallback
  if (solver == 1) s.solver = QpSolverChoice::kActiveSet;
  return s;
}

template <class Mpc, class Settings>
void mpc_step_benchmark(benchmark::State& state, const HoverRun& run, int nc = 0,
                        MpcFormulation formulation = MpcFormulation::kLpv) {
  const int solver = static_cast<int>(state.range(0));
  const int phase = static_cast<int>(state.range(1));  // 0 transient, 1 settled, 2 whole manoeuvre
  const std::size_t first = phase == 1 ? 120 : 0, window = phase == 2 ? run.measurements.size() : 32;
  if (run.measurements.size() < first + window) {
    state.SkipWithError("hover run too short");
    return;
  }
  // Step a controller up to the window's start, and keep that state to come back to.
  Settings settings = settings_for<Settings>(solver);
  if (nc > 0) settings.Nc = nc;  // a shorter control horizon (fewer QP unknowns)
  if constexpr (requires { settings.formulation; }) settings.formulation = formulation;
  Mpc mpc(jiaolong_model(), kTs, settings);
  for (std::size_t k = 0; k < first; ++k) {
    benchmark::DoNotOptimize(mpc.step(run.measurements[k], hover_reference()));
    if (k + 1 < first) mpc.prepare();
  }
  const typename Mpc::State start = mpc.state();
  const Vec4 reference = hover_reference();
  std::size_t k = 0;
  long steps = 0, active = 0, fallback = 0, iterations = 0, not_ok = 0;
  double qp_seconds = 0.0, sample_seconds = 0.0;
  std::vector<double> step_seconds;  // each step by its own clock, for the median
  step_seconds.reserve(static_cast<std::size_t>(state.max_iterations));
  // The fastest time of each sample of the window over its repetitions: what the step costs
  // without the machine's interruptions (a preempted step is slow once, not every time).
  // best: step() alone, from measurement to command; best_sample: with the prepare() before it
  // (Controller::prepare, as the closed loop calls it between the samples), the whole sample.
  std::vector<double> best(window, std::numeric_limits<double>::infinity()), best_sample = best;
  const auto timed_prepare = [&mpc] {
    const auto t0 = std::chrono::steady_clock::now();
    mpc.prepare();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  double prepared_s = timed_prepare();  // the preparation of the window's first sample
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const StepResult res = mpc.step(run.measurements[first + k], reference);
    step_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    best[k] = std::min(best[k], step_seconds.back());
    best_sample[k] = std::min(best_sample[k], prepared_s + step_seconds.back());
    sample_seconds += prepared_s + step_seconds.back();
    prepared_s = timed_prepare();  // for the next sample (after the window's last: unused)
    benchmark::DoNotOptimize(res.command.data());
    ++steps;
    active += res.info.active_constraints > 0 ? 1 : 0;
    fallback += res.info.status == StepStatus::kQpFallback ? 1 : 0;
    not_ok += usable(res.info.status) ? 0 : 1;
    iterations += res.info.qp_iterations;
    qp_seconds += res.info.solve_time_s;
    if (++k == window) {
      state.PauseTiming();
      if (!mpc.restore(start)) state.SkipWithError("restore failed");
      prepared_s = timed_prepare();
      k = 0;
      state.ResumeTiming();
    }
  }
  const auto per_step = [steps](double v) { return benchmark::Counter(v / static_cast<double>(steps)); };
  state.counters["active"] = per_step(static_cast<double>(active));
  state.counters["fallback"] = per_step(static_cast<double>(fallback));
  state.counters["not_usable"] = per_step(static_cast<double>(not_ok));
  state.counters["qp_iter"] = per_step(static_cast<double>(iterations));
  state.counters["qp_us"] = per_step(1e6 * qp_seconds);
  state.counters["sample_mean_us"] = per_step(1e6 * sample_seconds);
  if (!step_seconds.empty()) {
    double total = 0.0;
    for (double t : step_seconds) total += t;
    state.counters["step_mean_us"] = 1e6 * total / static_cast<double>(step_seconds.size());
    auto mid = step_seconds.begin() + static_cast<std::ptrdiff_t>(step_seconds.size() / 2);
    std::nth_element(step_seconds.begin(), mid, step_seconds.end());
    state.counters["step_median_us"] = 1e6 * *mid;
    state.counters["step_max_us"] = 1e6 * *std::max_element(step_seconds.begin(), step_seconds.end());
  }
  if (steps >= static_cast<long>(window)) {
    // The worst step over the median step, on the per-sample best times (each sample of the
    // window stepped from the same state every repetition, after the same prepare(): for the
    // window's first sample, the one after restore()), for step() alone (measurement to
    // command) and for the whole sample (prepare() + step()).
    std::vector<double> sorted = best;
    std::sort(sorted.begin(), sorted.end());
    state.counters["worst_us"] = 1e6 * sorted.back();
    state.counters["worst_over_median"] = sorted.back() / sorted[sorted.size() / 2];
    sorted = best_sample;
    std::sort(sorted.begin(), sorted.end());
    state.counters["sample_worst_us"] = 1e6 * sorted.back();
    state.counters["sample_median_us"] = 1e6 * sorted[sorted.size() / 2];
    state.counters["sample_worst_over_median"] = sorted.back() / sorted[sorted.size() / 2];
  }
  const char* phases[] = {"/transient", "/settled", "/whole"};
  state.SetLabel(std::string(formulation == MpcFormulation::kRti ? "rti/" : "") +
                 (solver == 1 ? "active_set" : "hildreth") + phases[phase]);
}
void BM_MpcStep(benchmark::State& state) { mpc_step_benchmark<MpcController, MpcSettings>(state, hover_run()); }
BENCHMARK(BM_MpcStep)
    ->ArgNames({"solver", "phase"})
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMicrosecond);

void BM_RtiMpcStep(benchmark::State& state) {
  mpc_step_benchmark<MpcController, MpcSettings>(state, hover_run(MpcFormulation::kRti), 0, MpcFormulation::kRti);
}
BENCHMARK(BM_RtiMpcStep)
    ->ArgNames({"solver", "phase"})
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMicrosecond);

void BM_ThrusterMpcStep(benchmark::State& state) {
  mpc_step_benchmark<ThrusterMpcController, ThrusterMpcSettings>(state, thruster_hover_run(),
                                                                  static_cast<int>(state.range(2)));
}
BENCHMARK(BM_ThrusterMpcStep)
    ->ArgNames({"solver", "phase", "Nc"})
    ->ArgsProduct({{0, 1}, {0, 1, 2}, {5, 3}})
    ->Unit(benchmark::kMicrosecond);

void BM_RtiThrusterMpcStep(benchmark::State& state) {
  mpc_step_benchmark<ThrusterMpcController, ThrusterMpcSettings>(state, thruster_hover_run(MpcFormulation::kRti),
                                                                  static_cast<int>(state.range(2)), MpcFormulation::kRti);
}
BENCHMARK(BM_RtiThrusterMpcStep)
    ->ArgNames({"solver", "phase", "Nc"})
    ->ArgsProduct({{0, 1}, {0, 1, 2}, {3}})
    ->Unit(benchmark::kMicrosecond);

void BM_RtiLinearise(benchmark::State& state) {
  const bool renew = state.range(0) == 0;
  const MpcSettings s;
  const MpcController mpc(jiaolong_model(), kTs, s);
  MpcPrediction prediction = mpc.core().prediction();
  const int np = prediction.horizon(), nc = prediction.control_horizon(), nu = kDof;
  RtiPrediction rti(jiaolong(), kTs, s.rti, np, nc, nu, true);
  // From the hover's state at sample 10 with thrust delivered and a plan that changes it.
  Vec16 z0 = Vec16::Zero();
  z0.head<8>() = hover_run(MpcFormulation::kRti).states[10];
  const Vec4 thrust(500.0, 200.0, 400.0, 300.0);
  z0.segment<4>(8) = thrust;
  const Eigen::VectorXd v_prev = thrust;
  Eigen::VectorXd dU = Eigen::VectorXd::Zero(nu * nc);
  for (int j = 0; j < nc; ++j) dU.segment<4>(nu * j) = Vec4(-150.0, 60.0, -90.0, 40.0) / (1.0 + j);
  const MpcPrediction::InputMatrix G = Mat4::Identity();
  prediction.set_input_matrix(G);
  Eigen::VectorXd Y = Eigen::VectorXd::Zero(kDof * np);
  bool finite = true;
  for (auto _ : state) {
    if (renew) {
      finite = rti.linearise(jiaolong(), z0, v_prev, dU, G, prediction, 0.0) && finite;
      benchmark::DoNotOptimize(prediction.Phi().data());
    } else {
      finite = rti.roll_out(jiaolong(), z0, v_prev, dU, G, Y) && finite;
      benchmark::DoNotOptimize(Y.data());
    }
    benchmark::ClobberMemory();
  }
  if (!finite) state.SkipWithError("not finite");
  state.counters["Np"] = np;
  state.SetLabel(renew ? "renew_all" : "roll_out");
}
BENCHMARK(BM_RtiLinearise)->ArgName("part")->DenseRange(0, 1)->Unit(benchmark::kMicrosecond);

/// The discrete model at the plant state of an early hover sample (moving, turning).
DiscreteModel hover_discrete_model(double Ts) {
  const Vec8& x = hover_run().states[10];
  LpvModel lpv;
  jiaolong().lpv(x, lpv);
  DiscreteModel d;
  discretise_zoh<8, 4>(lpv.A, lpv.B, Ts, d.Ad, d.Bd);
  return d;
}

void BM_BuildPrediction(benchmark::State& state) {
  const MpcSettings s;
  const MpcController mpc(jiaolong_model(), kTs, s);
  MpcPrediction prediction = mpc.core().prediction();
  const DiscreteModel d = hover_discrete_model(kTs);
  for (auto _ : state) {
    prediction.build(actuated_without_lag(d));
    benchmark::DoNotOptimize(prediction.Phi().data());
    benchmark::ClobberMemory();
  }
  state.counters["Np"] = prediction.horizon();
  state.counters["Nc"] = prediction.control_horizon();
}
BENCHMARK(BM_BuildPrediction)->Unit(benchmark::kMicrosecond);

void BM_BuildQp(benchmark::State& state) {
  const MpcController mpc(jiaolong_model(), kTs);
  MpcPrediction prediction = mpc.core().prediction();
  prediction.build(actuated_without_lag(hover_discrete_model(kTs)));
  MpcQp qp = mpc.core().qp();
  // x_a = [dz; y] with the controller's model state z (12 states with the lag model: dT = 0).
  Eigen::VectorXd xa = Eigen::VectorXd::Zero(prediction.F().cols());
  xa.head<8>() = hover_run().states[11] - hover_run().states[10];
  xa.tail<4>() = hover_run().measurements[11].y;
  const Vec4 u_prev(500.0, 200.0, 400.0, 300.0);
  for (auto _ : state) {
    qp.hold_reference(hover_reference());
    qp.build(prediction, xa, u_prev);
    benchmark::DoNotOptimize(qp.hessian().data());
    benchmark::DoNotOptimize(qp.linear().data());
    benchmark::ClobberMemory();
  }
  state.counters["n"] = static_cast<double>(qp.hessian().rows());
  state.counters["m"] = static_cast<double>(qp.constraints().rows());
}
BENCHMARK(BM_BuildQp)->Unit(benchmark::kMicrosecond);

void BM_Discretise(benchmark::State& state) {
  LpvModel lpv;
  jiaolong().lpv(hover_run().states[10], lpv);
  Mat8 Ad;
  Mat84 Bd;
  for (auto _ : state) {
    discretise_zoh<8, 4>(lpv.A, lpv.B, kTs, Ad, Bd);
    benchmark::DoNotOptimize(Ad.data());
    benchmark::DoNotOptimize(Bd.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Discretise)->Unit(benchmark::kMicrosecond);

void BM_LinearisePlusDiscretise(benchmark::State& state) {
  const Vec8 x = hover_run().states[10];
  LpvModel lpv;
  Mat8 Ad;
  Mat84 Bd;
  for (auto _ : state) {
    jiaolong().lpv(x, lpv);
    discretise_zoh<8, 4>(lpv.A, lpv.B, kTs, Ad, Bd);
    benchmark::DoNotOptimize(Ad.data());
    benchmark::DoNotOptimize(Bd.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_LinearisePlusDiscretise)->Unit(benchmark::kMicrosecond);

}  // namespace
