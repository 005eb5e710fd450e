#include "uuvmpc/study/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "uuvmpc/analysis/signal_stats.hpp"
#include "uuvmpc/model/kinematics.hpp"
#include "uuvmpc/study/controller_factory.hpp"
#include "uuvmpc/study/guidance.hpp"

namespace uuvmpc {

std::size_t ExperimentResult::total_violations() const noexcept {
  // Against the limits the run uses: the thrusters' own when they are modelled one by one.
  if (actuation.mode != ActuationMode::kWrenchBox) return actuation.violations();
  std::size_t n = 0;
  for (const DofMetrics& d : dof) n += d.limit_violations;
  return n;
}

double ExperimentResult::total_effort() const noexcept {
  double e = 0.0;
  for (const DofMetrics& d : dof) e += d.effort;
  return e;
}

StepMetricsSettings ExperimentResult::metric_settings_for(int output) const {
  StepMetricsSettings s = metric_settings;
  s.absolute_band = settling_band[static_cast<std::size_t>(output)];
  return s;
}

namespace {

/// r - y of sample k, heading wrapped to (-pi, pi].
Vec4 tracking_error(const LoggedSample& s) {
  Vec4 e = s.reference - s.x.tail<4>();
  e[3] = wrap_angle(e[3]);
  return e;
}

/// Samples [first, last] of S (indices), scored into leg.
void score_leg(const std::vector<LoggedSample>& S, std::size_t first, std::size_t last, LegMetrics& leg) {
  Vec4 sq = Vec4::Zero(), mx = Vec4::Zero();
  std::size_t n = 0;
  for (std::size_t k = first; k <= last && k < S.size(); ++k, ++n) {
    const Vec4 e = tracking_error(S[k]).cwiseAbs();
    sq += e.cwiseProduct(e);
    mx = mx.cwiseMax(e);
  }
  leg.rms_error = n > 0 ? Vec4((sq / static_cast<double>(n)).cwiseSqrt()) : Vec4::Zero();
  leg.max_error = mx;
}

std::size_t first_at_or_after(const std::vector<LoggedSample>& S, double t) {
  std::size_t k = 0;
  while (k < S.size() && S[k].t + 1e-9 < t) ++k;
  return k;
}

/// Step metrics of output `out` stepping from y0 to y1 at t0, on the samples up to t1.
std::optional<OutputMetrics> leg_step_metrics(const std::vector<LoggedSample>& S, int out, double t0, double t1,
                                              double y0, double y1, const StepMetricsSettings& settings) {
  if (y0 == y1) return std::nullopt;
  std::vector<double> t, y;
  for (const LoggedSample& s : S) {
    if (s.t > t1 + 1e-9) break;
    t.push_back(s.t);
    y.push_back(s.x[4 + out]);
  }
  if (t.size() < 2 || t0 >= t.back()) return std::nullopt;
  StepMetricsSettings st = settings;
  if (st.final_window_s && *st.final_window_s > t.back() - t0) st.final_window_s.reset();
  OutputMetrics om;
  om.output = out;
  om.step_time = t0;
  om.y0 = y0;
  om.y_ref = y1;
  om.m = compute_step_metrics(t, y, t0, y0, y1, st);
  return om;
}

void evaluate_legs(const Scenario& sc, ExperimentResult& r) {
  const auto& S = r.loop.samples;
  r.legs.clear();
  if (S.empty()) return;
  const double t_end = S.back().t;
  const ReferenceSchedule& ref = sc.reference;
  auto add = [&](const std::string& kind, double t0, double t1, const Vec4& target) -> LegMetrics& {
    LegMetrics& leg = r.legs.emplace_back();
    leg.index = static_cast<int>(r.legs.size()) - 1;
    leg.kind = kind;
    leg.start = t0;
    leg.end = t1;
    leg.target = target;
    // The samples of [t0, t1): a sample at t1 belongs to the next leg (its reference has
    // changed); the last leg keeps the run's final sample.
    const std::size_t a = first_at_or_after(S, t0);
    std::size_t b = t1 >= t_end - 1e-9 ? S.size() - 1 : first_at_or_after(S, t1);
    if (t1 < t_end - 1e-9 && b > a) --b;
    score_leg(S, a, std::min(b, S.size() - 1), leg);
    return leg;
  };
  if (ref.has_waypoints()) {
    LosGuidance geometry(ref);
    for (int k = 0; k < geometry.legs(); ++k) {
      std::size_t a = 0;
      while (a < S.size() && S[a].leg < k) ++a;
      if (a >= S.size() || S[a].leg > k) {  // never started (or skipped): not reached
        if (a >= S.size()) {
          LegMetrics& leg = r.legs.emplace_back();
          leg.index = k;
          leg.kind = "waypoint";
          leg.start = leg.end = t_end;
          leg.arrived = false;
          leg.target.head<3>() = ref.waypoints[k].position;
          continue;
        }
      }
      std::size_t b = a;
      while (b + 1 < S.size() && S[b + 1].leg == k) ++b;
      const bool arrived = b + 1 < S.size() && S[b + 1].leg > k;
      Vec4 target = S[b].reference;
      target.head<3>() = ref.waypoints[k].position;
      LegMetrics& leg = add("waypoint", S[a].t, arrived ? S[b + 1].t : t_end, target);
      leg.arrived = arrived;
      const Vec3 d = ref.waypoints[k].position - (k == 0 ? Vec3(ref.initial.head<3>()) : ref.waypoints[k - 1].position);
      if (std::hypot(d[0], d[1]) > 1e-9) {
        double sq = 0.0, mx = 0.0;
        for (std::size_t i = a; i <= b; ++i) {
          const double e = geometry.cross_track_error(k, S[i].x[kXi], S[i].x[kEta]);
          sq += e * e;
          mx = std::max(mx, std::abs(e));
        }
        leg.cross_track_rms = std::sqrt(sq / static_cast<double>(b - a + 1));
        leg.cross_track_max = mx;
      }
    }
    // The whole path: every sample on a leg with a horizontal length.
    double sq = 0.0, mx = 0.0;
    std::size_t n = 0;
    for (const LoggedSample& s : S) {
      if (s.leg < 0 || s.leg >= geometry.legs()) continue;
      const Vec3 d = ref.waypoints[s.leg].position -
                     (s.leg == 0 ? Vec3(ref.initial.head<3>()) : ref.waypoints[s.leg - 1].position);
      if (std::hypot(d[0], d[1]) <= 1e-9) continue;
      const double e = geometry.cross_track_error(s.leg, s.x[kXi], s.x[kEta]);
      sq += e * e;
      mx = std::max(mx, std::abs(e));
      ++n;
    }
    if (n > 0) {
      r.cross_track_rms = std::sqrt(sq / static_cast<double>(n));
      r.cross_track_max = mx;
    }
    return;
  }
  if (!ref.points.empty()) {
    double t0 = 0.0;
    for (const auto& p : ref.points) {
      if (p.time > t0 + 1e-9 && t0 < t_end) add("segment", t0, std::min(p.time, t_end), p.value);
      t0 = p.time;
    }
    if (t0 < t_end - 1e-9) add("hold", t0, t_end, ref.points.back().value);
    return;
  }
  // Steps: a leg from each step to the next (and the hold before the first, if any).
  // A step or hold leg [t0, t1) before a step from `now` to `next` at t1: scored (by add) up to
  // when the controller may start to anticipate that step (LegMetrics::anticipation_start); the
  // rest is the anticipation, reported apart. Without a next step, the whole leg.
  const auto add_before_step = [&](const std::string& kind, double t0, double t1, const Vec4& now,
                                   const Vec4* next) -> LegMetrics& {
    double t_score = t1;
    for (int out = 0; next != nullptr && out < 4; ++out) {
      if ((*next)[out] != now[out] && r.step_anticipation[out] > 0.0) t_score = std::min(t_score, t1 - r.step_anticipation[out]);
    }
    t_score = std::max(t_score, t0);
    LegMetrics& leg = add(kind, t0, t_score, now);
    if (t_score < t1) {
      leg.end = t1;
      leg.anticipation_start = t_score;
      for (std::size_t k = first_at_or_after(S, t_score); k < S.size() && S[k].t < t1; ++k) {
        leg.anticipation_excursion = leg.anticipation_excursion.cwiseMax(tracking_error(S[k]).cwiseAbs());
      }
    }
    return leg;
  };
  if (ref.steps.empty() || ref.steps.front().time > 1e-9) {
    const double t1 = ref.steps.empty() ? t_end : ref.steps.front().time;
    (void)add_before_step("hold", 0.0, t1, ref.initial, ref.steps.empty() ? nullptr : &ref.steps.front().value);
  }
  Vec4 before = ref.initial;
  for (std::size_t i = 0; i < ref.steps.size(); ++i) {
    const double t0 = ref.steps[i].time;
    const double t1 = i + 1 < ref.steps.size() ? ref.steps[i + 1].time : t_end;
    if (t1 <= t0 + 1e-9) {
      before = ref.steps[i].value;
      continue;
    }
    LegMetrics& leg =
        add_before_step("step", t0, t1, ref.steps[i].value, i + 1 < ref.steps.size() ? &ref.steps[i + 1].value : nullptr);
    const double t_score = leg.anticipation_start.value_or(t1);
    for (int out : sc.evaluated_outputs) {
      // The first leg steps from where the vehicle starts when the reference did not move.
      double y0 = before[out];
      if (i == 0 && y0 == ref.steps[i].value[out]) y0 = sc.initial_state[4 + out];
      if (auto om = leg_step_metrics(S, out, t0, t_score, y0, ref.steps[i].value[out], r.metric_settings_for(out))) {
        leg.steps.push_back(*om);
      }
    }
    before = ref.steps[i].value;
  }
}

}  // namespace

ExperimentResult run_experiment(const Scenario& sc, const std::string& controller, const ClosedLoopOptions& options) {
  const auto model = std::make_shared<const VehicleModel>(sc.vehicle);
  std::unique_ptr<Controller> ctl = make_controller(controller, sc, model);
  ExperimentResult r = run_experiment(sc, *ctl, options);
  r.controller = controller;
  return r;
}

Plant scenario_plant(const Scenario& sc) {
  PlantSettings plant_settings = sc.plant;
  plant_settings.thruster_level = sc.actuation.thruster_level();
  return Plant(std::make_shared<const VehicleModel>(sc.plant_base_vehicle()), plant_settings, sc.initial_state);
}

ClosedLoopOptions scenario_loop_options(const Scenario& sc, const ClosedLoopOptions& options) {
  ClosedLoopOptions loop_options = options;
  loop_options.actuation = sc.actuation;
  loop_options.allocation_layout = sc.vehicle.thruster_layout;
  return loop_options;
}

ExperimentResult run_experiment(const Scenario& sc, Controller& controller, const ClosedLoopOptions& options) {
  Plant plant = scenario_plant(sc);
  const ClosedLoopOptions loop_options = scenario_loop_options(sc, options);
  ExperimentResult r;
  r.scenario = sc.name;
  r.plant.vehicle_file = sc.plant_base_vehicle_file();
  r.plant.vehicle_name = sc.plant_base_vehicle().name;
  r.plant.own_vehicle = sc.plant_vehicle.has_value();
  r.plant.scale = sc.plant.scale;
  r.plant.sensors = sc.plant.sensors;
  r.plant.shorthand_noise = sc.plant.disturbance.noise_std;
  r.plant.model = choice_name(kPlantModelNames, sc.plant.model);
  r.plant.free_surface = sc.plant.free_surface;
  r.plant.hull_height = plant.model().vehicle().hull_height();
  r.controller = std::string(controller.name());
  r.settings = {sc.duration, sc.initial_state, controller_settings_record(controller), sc.plant, sc.actuation};
  r.step_anticipation = controller.step_anticipation();
  r.loop = run_closed_loop(plant, controller, sc.reference, sc.duration, loop_options);
  if (r.loop.plant_failure) throw SettingError("plant.dt", r.loop.plant_failure->reason);
  evaluate_experiment(sc, r);
  return r;
}

double figure_end_time(const Scenario& sc, const std::vector<ExperimentResult>& results) {
  const ReferenceSchedule& ref = sc.reference;
  double end = 0.0;
  bool events = false;
  for (const ExperimentResult& r : results) {
    if (r.loop.samples.empty()) continue;
    const auto& S = r.loop.samples;
    const double t_run = S.back().t;
    double te = 0.0;
    if (!ref.steps.empty()) te = ref.steps.back().time;
    if (!ref.points.empty()) te = ref.points.back().time;
    if (ref.has_waypoints()) {
      bool all_arrived = true;
      te = 0.0;
      for (const LegMetrics& l : r.legs) {
        all_arrived = all_arrived && l.arrived;
        te = std::max(te, l.end);
      }
      if (!all_arrived) te = t_run;
    }
    events = events || !ref.steps.empty() || !ref.points.empty() || ref.has_waypoints();
    double settled = te;
    if (!r.legs.empty() && r.legs.back().kind == "step") {
      for (const OutputMetrics& om : r.legs.back().steps) {
        settled = std::max(settled, om.m.settling_time_s ? om.step_time + *om.m.settling_time_s : t_run);
      }
    } else {
      Vec4 lo = S.front().reference, hi = S.front().reference;
      for (const LoggedSample& s : S) {
        lo = lo.cwiseMin(s.reference);
        hi = hi.cwiseMax(s.reference);
      }
      Vec4 band = 0.02 * (hi - lo);
      band = band.cwiseMax(Vec4(0.02, 0.02, 0.02, 0.5 * std::numbers::pi / 180.0));
      for (int i = 0; i < kDof; ++i) band[i] = sc.settling_band[static_cast<std::size_t>(i)].value_or(band[i]);
      for (const LoggedSample& s : S) {
        if (s.t <= te) continue;
        Vec4 e = s.reference - s.x.tail<4>();
        e[3] = wrap_angle(e[3]);
        for (int out : sc.evaluated_outputs) {
          if (std::abs(e[out]) > band[out]) settled = std::max(settled, s.t);
        }
      }
    }
    end = std::max(end, settled);
  }
  if (!events) return sc.duration;
  // A disturbance that comes after the settling (a current that changes, a fault) is what the
  // figure is for: it then covers the whole run.
  const Disturbances& d = sc.plant.disturbance;
  double last_disturbance = 0.0;
  if (d.current.series.size() > 1) last_disturbance = d.current.series.back().time;
  if (std::isfinite(d.current.step_time) && d.current.after != d.current.before) {
    last_disturbance = std::max(last_disturbance, d.current.step_time);
  }
  if (d.fault.dof >= 0) last_disturbance = std::max(last_disturbance, d.fault.time);
  for (const SensorFault& f : d.sensor_faults) last_disturbance = std::max(last_disturbance, f.time);
  for (const ThrusterFaultEvent& f : d.thruster_faults) last_disturbance = std::max(last_disturbance, f.time);
  if (last_disturbance >= end && last_disturbance > 0.0) return sc.duration;
  return std::min(sc.duration, end + std::max(10.0, 0.2 * end));
}

namespace {

std::string current_text(const Current& c) { return fmt::format("({:g}, {:g}, {:g})", c[0], c[1], c[2]); }

/// The half-width of the band an output's recovery is judged by, and where it comes from
/// (EventMetrics::band_source).
std::pair<double, std::string> recovery_band(const Scenario& sc, const ExperimentResult& r, int out, double onset) {
  if (const auto b = sc.settling_band[static_cast<std::size_t>(out)]) return {*b, "metrics.band"};
  // The last step of this output's reference at or before the onset, as the step legs take it
  // (the first one from the initial pose when the reference did not move).
  const ReferenceSchedule& ref = sc.reference;
  double before = ref.initial[out];
  std::optional<double> step;
  for (std::size_t i = 0; i < ref.steps.size() && ref.steps[i].time <= onset + 1e-9; ++i) {
    double from = before;
    if (i == 0 && from == ref.steps[i].value[out]) from = sc.initial_state[4 + out];
    if (ref.steps[i].value[out] != from) step = ref.steps[i].value[out] - from;
    before = ref.steps[i].value[out];
  }
  if (step) return {r.metric_settings.settling_band * std::abs(*step), "step"};
  double lo = 0.0, hi = 0.0;
  if (!r.loop.samples.empty()) lo = hi = r.loop.samples.front().reference[out];
  for (const LoggedSample& s : r.loop.samples) {
    lo = std::min(lo, s.reference[out]);
    hi = std::max(hi, s.reference[out]);
  }
  return {std::max(0.02 * (hi - lo), out == 3 ? 0.5 * std::numbers::pi / 180.0 : 0.02), "default"};
}

void evaluate_disturbances(const Scenario& sc, ExperimentResult& r) {
  r.disturbances.clear();
  const auto& S = r.loop.samples;
  if (S.size() < 2) return;
  const double t_run = S.back().t;
  std::vector<double> t(S.size());
  std::vector<std::array<double, kDof>> e(S.size());
  for (std::size_t k = 0; k < S.size(); ++k) {
    t[k] = S[k].t;
    const Vec4 ek = tracking_error(S[k]);
    for (int i = 0; i < kDof; ++i) e[k][static_cast<std::size_t>(i)] = ek[i];
  }
  std::vector<double> ei(S.size());
  for (DisturbanceEvent ev : disturbance_events(sc)) {
    ev.end = std::min(ev.end, t_run);
    const std::size_t a = first_at_or_after(S, ev.time);
    std::size_t n = 0;
    for (std::size_t k = a; k < S.size() && S[k].t <= ev.end + 1e-9; ++k) ++n;
    if (n < 2) continue;
    const double length = ev.end - ev.time;
    // The hold is the steady-state window of the step metrics: the setting's when it fits in the
    // event's window, else its fraction of the window.
    const double hold = sc.final_window_s && *sc.final_window_s <= length
                            ? *sc.final_window_s
                            : r.metric_settings.final_window_fraction * length;
    EventMetrics& em = r.disturbances.emplace_back();
    em.event = ev;
    for (int i = 0; i < kDof; ++i) {
      for (std::size_t k = 0; k < S.size(); ++k) ei[k] = e[k][static_cast<std::size_t>(i)];
      const auto [band, source] = recovery_band(sc, r, i, ev.time);
      em.outputs[static_cast<std::size_t>(i)] = compute_recovery_metrics(t, ei, ev.time, ev.end, band, hold);
      em.band_source[static_cast<std::size_t>(i)] = source;
    }
  }
}

}  // namespace

std::string figure_window_problem(double t0, double t1, double duration) {
  if (std::isfinite(t0) && std::isfinite(t1) && t0 >= 0.0 && t0 < t1 && t1 <= duration) return {};
  return fmt::format("must satisfy 0 <= T0 < T1 <= duration = {:g} s, finite (got T0 = {:g}, T1 = {:g})", duration, t0, t1);
}

std::vector<DisturbanceEvent> disturbance_events(const Scenario& sc) {
  std::vector<DisturbanceEvent> ev;
  const Disturbances& d = sc.plant.disturbance;
  auto add = [&](double time, std::string kind, std::string description) {
    if (!(time < sc.duration)) return;
    ev.push_back({time, sc.duration, std::move(kind), std::move(description)});
  };
  const CurrentProfile& c = d.current;
  if (c.series.empty()) {
    if (std::isfinite(c.step_time) && c.after != c.before) {
      add(c.step_time, "current", fmt::format("current {} -> {} m/s", current_text(c.before), current_text(c.after)));
    }
  } else {
    for (std::size_t i = 1; i < c.series.size(); ++i) {
      if (c.series[i].value == c.series[i - 1].value) continue;
      std::size_t j = i;  // the ramp: the changing segments from i on
      while (j + 1 < c.series.size() && c.series[j + 1].value != c.series[j].value) ++j;
      add(c.series[i - 1].time, "current",
          fmt::format("current ramp {} -> {} m/s over {:g}-{:g} s", current_text(c.series[i - 1].value),
                      current_text(c.series[j].value), c.series[i - 1].time, c.series[j].time));
      i = j;
    }
  }
  if (d.fault.dof >= 0 && d.fault.efficiency != 1.0) {
    add(d.fault.time, "dof_fault",
        fmt::format("{} thrust at {:g} %", choice_name(ThrusterFault::kDofNames, d.fault.dof), 100.0 * d.fault.efficiency));
  }
  for (const ThrusterFaultEvent& f : d.thruster_faults) {
    add(f.time, "thruster_fault", fmt::format("thruster {} at {:g} % (detected after {:g} s)", f.name,
                                              100.0 * f.efficiency, f.detect_after));
  }
  for (const SensorFault& f : d.sensor_faults) {
    std::string what = choice_name(SensorFault::kKindNames, f.kind);
    if (f.kind == SensorFaultKind::kJump) {
      what += fmt::format(" {:+g} {}", f.value, f.output == 3 ? "deg" : f.output < 0 ? "m (deg on psi)" : "m");
    }
    add(f.time, "sensor_fault", fmt::format("sensor fault: {} on {} for {:g} s", what,
                                            choice_name(SensorFault::kOutputNames, f.output), f.duration));
  }
  std::stable_sort(ev.begin(), ev.end(), [](const DisturbanceEvent& a, const DisturbanceEvent& b) { return a.time < b.time; });
  // Events at the same time are one.
  std::vector<DisturbanceEvent> merged;
  for (DisturbanceEvent& x : ev) {
    if (!merged.empty() && std::abs(merged.back().time - x.time) <= 1e-9) {
      if (merged.back().kind.find(x.kind) == std::string::npos) merged.back().kind += "+" + x.kind;
      merged.back().description += "; " + x.description;
    } else {
      merged.push_back(std::move(x));
    }
  }
  // Each owns the time up to the next event or the next step of the reference.
  for (std::size_t i = 0; i < merged.size(); ++i) {
    double end = i + 1 < merged.size() ? merged[i + 1].time : sc.duration;
    for (const auto& st : sc.reference.steps) {
      if (st.time > merged[i].time + 1e-9) {
        end = std::min(end, st.time);
        break;
      }
    }
    merged[i].end = end;
  }
  return merged;
}

void evaluate_experiment(const Scenario& sc, ExperimentResult& r) {
  r.outputs.clear();
  r.metric_settings.final_window_s = sc.final_window_s;
  r.settling_band = sc.settling_band;
  r.dof_limit = sc.vehicle.thrusters.smaller();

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
    om.m = compute_step_metrics(t, y, om.step_time, om.y0, om.y_ref, r.metric_settings_for(out));
    r.outputs.push_back(om);
  }
  evaluate_legs(sc, r);
  evaluate_disturbances(sc, r);
  {
    Vec4 sq = Vec4::Zero(), mx = Vec4::Zero();
    for (const LoggedSample& s : S) {
      const Vec4 e = tracking_error(s).cwiseAbs();
      sq += e.cwiseProduct(e);
      mx = mx.cwiseMax(e);
    }
    r.rms_error = S.empty() ? Vec4::Zero() : Vec4((sq / static_cast<double>(S.size())).cwiseSqrt());
    r.max_error = mx;
    // IAE: effort() is the integral of |v| dt that the step metrics' IAE uses, here of r - y.
    std::vector<double> e(S.size());
    for (int o = 0; o < kDof; ++o) {
      for (std::size_t k = 0; k < S.size(); ++k) e[k] = tracking_error(S[k])[o];
      r.iae[o] = effort(t, e);
    }
  }
  // The plant's thrusters saturate at their own limits; the controllers' limits come from their
  // model. Either vehicle's limits count (the same unless [plant] vehicle differs).
  const ThrusterLimits& lim = sc.vehicle.thrusters;
  const ThrusterLimits& plant_lim = sc.plant_base_vehicle().thrusters;
  std::vector<double> thrust(S.size()), command(S.size()), clipped(S.size());
  // The final window of the step metrics (the scenario's final_window, else 10 % of the run).
  const double t_end = S.empty() ? 0.0 : S.back().t;
  const double t_begin = S.empty() ? 0.0 : S.front().t;
  const double window = std::min(t_end - t_begin, sc.final_window_s.value_or(r.metric_settings.final_window_fraction *
                                                                             (t_end - t_begin)));
  r.final_window_s = window;
  for (int i = 0; i < 4; ++i) {
    for (std::size_t k = 0; k < S.size(); ++k) {
      thrust[k] = S[k].thrust[i];
      command[k] = S[k].command[i];
    }
    DofMetrics& d = r.dof[i];
    d.peak_thrust = peak_abs(thrust);
    d.effort = effort(t, thrust);
    d.max_command_rate = max_rate(t, command);
    d.total_variation = 0.0;
    for (std::size_t k = 1; k + 1 < S.size(); ++k) d.total_variation += std::abs(command[k] - command[k - 1]);
    // A relative tolerance of 1e-9 absorbs round-off of the limit itself.
    // Saturation: the command as the plant's thrusters clip it, at a limit (time held per sample).
    for (std::size_t k = 0; k < S.size(); ++k) {
      clipped[k] = std::clamp(command[k], plant_lim.min[i], plant_lim.max[i]);
    }
    d.time_at_limit_s = time_at_limit(t, clipped, plant_lim.min[i], plant_lim.max[i], DofMetrics::kAtLimitTolerance);
    d.final_window_at_limit =
        window > 0.0 ? time_at_limit(t, clipped, plant_lim.min[i], plant_lim.max[i], DofMetrics::kAtLimitTolerance,
                                     t_end - window) / window
                     : 0.0;
    double sum = 0.0, sq = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < S.size(); ++k) {
      if (t[k] < t_end - window) continue;
      sum += clipped[k];
      sq += clipped[k] * clipped[k];
      ++n;
    }
    d.final_window_mean_command = n > 0 ? sum / n : 0.0;
    d.final_window_command_std = n > 0 ? std::sqrt(std::max(sq / n - d.final_window_mean_command * d.final_window_mean_command, 0.0)) : 0.0;
    // The limit on the side the mean leans to: a mean near it is a sustained demand.
    const double side = d.final_window_mean_command >= 0.0 ? plant_lim.max[i] : -plant_lim.min[i];
    const bool sustained = std::abs(d.final_window_mean_command) >= DofMetrics::kSustainedFraction * side;
    d.saturated = d.final_window_at_limit >= DofMetrics::kSaturatedFraction && sustained;
    d.chattering = !sustained && d.final_window_at_limit >= DofMetrics::kChatterFraction;
    // Against the per-DOF box only when the run uses it: with thrusters modelled one by one
    // (allocated, thruster-mpc) the box bounds nothing; actuation.thrusters count their own limits.
    d.limit_violations = r.loop.actuation.mode != ActuationMode::kWrenchBox
                             ? 0
                             : count_range_violations(thrust, std::max(lim.min[i], plant_lim.min[i]),
                                                      std::min(lim.max[i], plant_lim.max[i]), 1e-9) +
                                   count_range_violations(command, lim.min[i], lim.max[i], 1e-9);
  }
  evaluate_actuation(r);
}

void evaluate_actuation(ExperimentResult& r) {
  const ActuationLog& log = r.loop.actuation;
  ActuationMetrics& a = r.actuation;
  a = ActuationMetrics{};
  a.mode = log.mode;
  if (!log.active()) return;
  a.allocation_exact = log.count(AllocationStatus::kExact);
  a.allocation_saturated = log.count(AllocationStatus::kSaturated);
  a.allocation_failed = log.count(AllocationStatus::kFailed);
  a.faults = log.faults;
  const auto& S = r.loop.samples;
  const std::size_t n = log.size();
  const std::size_t m = std::min(S.size(), log.commanded.size() / n);
  std::vector<double> t(m), c(m), f(m);
  for (std::size_t k = 0; k < m; ++k) t[k] = S[k].t;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < m; ++k) {
      c[k] = log.commanded[k * n + i];
      f[k] = log.delivered[k * n + i];
    }
    ThrusterMetrics tm;
    tm.name = log.names[i];
    tm.lower = log.lower[static_cast<Eigen::Index>(i)];
    tm.upper = log.upper[static_cast<Eigen::Index>(i)];
    tm.max_abs_commanded = peak_abs(c);
    tm.max_abs_delivered = peak_abs(f);
    if (m > 0) {
      tm.max_commanded = *std::max_element(c.begin(), c.end());
      tm.min_commanded = *std::min_element(c.begin(), c.end());
      tm.max_delivered = *std::max_element(f.begin(), f.end());
      tm.min_delivered = *std::min_element(f.begin(), f.end());
    }
    tm.time_at_limit_s = time_at_limit(t, c, tm.lower, tm.upper, DofMetrics::kAtLimitTolerance);
    tm.limit_violations = count_range_violations(c, tm.lower, tm.upper, 1e-9) +
                          count_range_violations(f, tm.lower, tm.upper, 1e-9);
    a.thrusters.push_back(tm);
  }
}

}  // namespace uuvmpc
