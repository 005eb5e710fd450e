#include "uuvmpc/io/experiment.hpp"

#include <cmath>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/analysis/signal_stats.hpp"

namespace uuvmpc::io {

double display_value(int output, double value) { return output == 3 ? value * 180.0 / M_PI : value; }
const char* display_unit(int output) { return output == 3 ? "deg" : "m"; }

std::size_t ExperimentResult::total_violations() const noexcept {
  std::size_t n = 0;
  for (const DofMetrics& d : dof) n += d.limit_violations;
  return n;
}

std::vector<TrajectorySample> ExperimentResult::trajectory() const {
  std::vector<TrajectorySample> out;
  out.reserve(loop.samples.size());
  for (const LoggedSample& s : loop.samples) out.push_back({s.t, s.x, s.thrust, s.reference});
  return out;
}

ExperimentResult run_experiment(const Scenario& sc, const std::string& controller, const ProgressCallback& progress) {
  const VehicleModel model(sc.vehicle);
  std::unique_ptr<Controller> ctl = make_controller(controller, sc, model);
  Plant plant(model, sc.plant, sc.initial_state);
  ExperimentResult r;
  r.scenario = sc.name;
  r.controller = controller;
  r.loop = run_closed_loop(plant, *ctl, sc.reference, sc.duration, progress);
  r.metric_settings.final_window_s = sc.final_window_s;

  const auto& S = r.loop.samples;
  std::vector<double> t(S.size()), y(S.size());
  for (std::size_t k = 0; k < S.size(); ++k) t[k] = S[k].t;
  for (int out : sc.evaluated_outputs) {
    OutputMetrics om;
    om.output = out;
    // The last change of this output's reference is the step that is evaluated.
    om.y0 = sc.reference.initial[out];
    om.y_ref = sc.reference.initial[out];
    om.step_time = 0.0;
    for (const auto& st : sc.reference.steps) {
      if (st.value[out] != om.y_ref) {
        om.y0 = om.y_ref;
        om.y_ref = st.value[out];
        om.step_time = st.time;
      }
    }
    if (om.y_ref == om.y0) om.y0 = sc.initial_state[4 + out];  // a move from the initial pose
    for (std::size_t k = 0; k < S.size(); ++k) y[k] = S[k].x[4 + out];
    if (om.y_ref == om.y0) continue;  // nothing to step to: no step metrics
    om.m = compute_step_metrics(t, y, om.step_time, om.y0, om.y_ref, r.metric_settings);
    r.outputs.push_back(om);
  }
  const ThrusterLimits& lim = sc.vehicle.thrusters;
  std::vector<double> thrust(S.size()), command(S.size());
  for (int i = 0; i < 4; ++i) {
    for (std::size_t k = 0; k < S.size(); ++k) {
      thrust[k] = S[k].thrust[i];
      command[k] = S[k].command[i];
    }
    DofMetrics& d = r.dof[i];
    d.peak_thrust = peak_abs(thrust);
    d.effort = effort(t, thrust);
    d.max_command_rate = max_rate(t, command);
    // A relative tolerance of 1e-9 absorbs round-off of the limit itself.
    d.limit_violations = count_range_violations(thrust, lim.min[i], lim.max[i], 1e-9) +
                         count_range_violations(command, lim.min[i], lim.max[i], 1e-9);
  }
  return r;
}

namespace {
nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json experiment_to_json(const ExperimentResult& r) {
  using nlohmann::json;
  json j;
  j["scenario"] = r.scenario;
  j["controller"] = r.controller;
  j["definitions"] = step_metric_definitions(r.metric_settings);
  json outs = json::array();
  for (const OutputMetrics& o : r.outputs) {
    outs.push_back({{"output", kOutputNames[o.output]},
                    {"unit", o.output == 3 ? "rad" : "m"},
                    {"step_time_s", o.step_time},
                    {"from", o.y0},
                    {"to", o.y_ref},
                    {"overshoot_pct", o.m.overshoot_pct},
                    {"rise_time_s", opt(o.m.rise_time_s)},
                    {"settling_time_s", opt(o.m.settling_time_s)},
                    {"steady_state_error_pct", o.m.steady_state_error_pct},
                    {"final_max_error_pct", o.m.final_max_error_pct},
                    {"iae", o.m.iae}});
  }
  j["outputs"] = outs;
  json dofs = json::object();
  for (int i = 0; i < 4; ++i) {
    dofs[kThrustNames[i]] = {{"peak", r.dof[i].peak_thrust},
                             {"effort", r.dof[i].effort},
                             {"max_command_rate", r.dof[i].max_command_rate},
                             {"limit_violations", r.dof[i].limit_violations}};
  }
  j["thrust"] = dofs;
  json statuses = json::object();
  for (int s = 0; s < 6; ++s) statuses[to_string(static_cast<StepStatus>(s))] = r.loop.status_counts[s];
  j["step_status"] = statuses;
  j["solver_time_s"] = {{"mean", r.loop.solve_time_mean_s}, {"max", r.loop.solve_time_max_s}};
  j["step_time_s"] = {{"mean", r.loop.step_time_mean_s}, {"max", r.loop.step_time_max_s}};
  return j;
}

std::string format_metrics_table(const ExperimentResult& r) {
  auto time = [](const std::optional<double>& v) { return v ? fmt::format("{:.1f} s", *v) : std::string("never"); };
  std::string s = fmt::format("{} with {}\n", r.scenario, r.controller);
  s += fmt::format("  {:<6} {:>14} {:>10} {:>9} {:>10} {:>12} {:>10}\n", "output", "step", "overshoot", "rise",
                   "settling", "ss error", "IAE");
  for (const OutputMetrics& o : r.outputs) {
    s += fmt::format("  {:<6} {:>14} {:>9.2f}% {:>9} {:>10} {:>11.3f}% {:>10.3f}\n", kOutputNames[o.output],
                     fmt::format("{:g}->{:g} {}", display_value(o.output, o.y0), display_value(o.output, o.y_ref),
                                 display_unit(o.output)),
                     o.m.overshoot_pct, time(o.m.rise_time_s), time(o.m.settling_time_s), o.m.steady_state_error_pct,
                     o.m.iae);
  }
  s += fmt::format("  {:<6} {:>12} {:>14} {:>16} {:>11}\n", "thrust", "peak", "effort", "max rate", "violations");
  for (int i = 0; i < 4; ++i) {
    s += fmt::format("  {:<6} {:>12.1f} {:>14.0f} {:>16.1f} {:>11}\n", kThrustNames[i], r.dof[i].peak_thrust,
                     r.dof[i].effort, r.dof[i].max_command_rate, r.dof[i].limit_violations);
  }
  s += fmt::format("  solver time per step: mean {:.1f} us, max {:.1f} us; controller step: mean {:.1f} us\n",
                   r.loop.solve_time_mean_s * 1e6, r.loop.solve_time_max_s * 1e6, r.loop.step_time_mean_s * 1e6);
  std::string st;
  for (int k = 0; k < 6; ++k) {
    if (r.loop.status_counts[k] > 0) st += fmt::format(" {}={}", to_string(static_cast<StepStatus>(k)), r.loop.status_counts[k]);
  }
  s += fmt::format("  step status:{}\n", st);
  return s;
}

}  // namespace uuvmpc::io
