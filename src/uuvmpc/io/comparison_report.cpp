#include "uuvmpc/io/comparison_report.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/io/report.hpp"

namespace uuvmpc::io {
namespace {

const LegMetrics* leg_at(const ExperimentResult& r, int index) {
  for (const LegMetrics& l : r.legs) {
    if (l.index == index) return &l;
  }
  return nullptr;
}

const OutputMetrics* step_of(const LegMetrics& l, int output) {
  for (const OutputMetrics& o : l.steps) {
    if (o.output == output) return &o;
  }
  return nullptr;
}

/// The legs that are steps, by the first run that has them (every run has the same reference).
std::vector<int> step_leg_indices(const std::vector<ExperimentResult>& runs) {
  std::vector<int> out;
  for (const ExperimentResult& r : runs) {
    for (const LegMetrics& l : r.legs) {
      if (l.kind == "step" && std::find(out.begin(), out.end(), l.index) == out.end()) out.push_back(l.index);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// m with 3 decimals, deg with 2; a value that rounds to zero prints without its sign.
std::string value_text(int output, double v) {
  std::string s = output == 3 ? fmt::format("{:.2f}", display_value(3, v)) : fmt::format("{:.3f}", v);
  if (s.front() == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string time_text(const std::optional<double>& t) { return t ? fmt::format("{:.1f}", *t) : std::string("never"); }

nlohmann::json per_output(const Vec4& v) {
  nlohmann::json o = nlohmann::json::object();
  for (int i = 0; i < kDof; ++i) o[kOutputNames[i]] = v[i];
  return o;
}

}  // namespace

std::string step_legs_markdown(const std::vector<ExperimentResult>& runs) {
  const std::vector<int> legs = step_leg_indices(runs);
  if (legs.empty()) return {};
  std::string s =
      "## Step legs\n\n"
      "Every output that steps at a step leg's start, scored on that leg's samples: up to the next step, or for a "
      "controller that previews the next step up to when it may start on it (`anticipation from`). Overshoot and "
      "steady-state error in % of |step|; rise from 10 % to 90 % of the step; settling: when the output enters the "
      "band around the reference and stays in it (never: not settled, or not seen to stay for the final window); "
      "times in s after the step. Heading in degrees.\n\n"
      "| leg | step at (s) | output | step | controller | overshoot (%) | rise (s) | settling (s) | ss error (%) | "
      "band | anticipation from (s) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const int index : legs) {
    for (int out = 0; out < kDof; ++out) {
      for (const ExperimentResult& r : runs) {
        const LegMetrics* l = leg_at(r, index);
        const OutputMetrics* o = l != nullptr ? step_of(*l, out) : nullptr;
        if (o == nullptr) continue;
        const char* unit = display_unit(out);
        s += fmt::format("| {} | {:.1f} | {} | {:g} -> {:g} {} | {} | {:.2f} | {} | {} | {:.3f} | +-{:g} {} | {} |\n",
                         index, l->start, kOutputNames[out], display_value(out, o->y0), display_value(out, o->y_ref),
                         unit, r.controller, o->m.overshoot_pct, time_text(o->m.rise_time_s),
                         time_text(o->m.settling_time_s), o->m.steady_state_error_pct, display_value(out, o->m.band),
                         unit, l->anticipation_start ? fmt::format("{:.1f}", *l->anticipation_start) : std::string("-"));
      }
    }
  }
  return s + "\n";
}

std::string disturbances_markdown(const std::vector<ExperimentResult>& runs) {
  if (runs.empty() || runs.front().disturbances.empty()) return {};
  std::string s =
      "## Disturbance rejection\n\n"
      "Each event (a current change, a thrust or thruster fault, a sensor fault) owns the time from its onset to the "
      "next event or step of the reference, or to the end of the run. Per output, the error r - y (true position, "
      "heading in degrees): at the onset, its largest magnitude in the window (signed) and when, and the recovery "
      "time: when the error is back inside the band and stays there, seen inside for the hold before the window "
      "ends (`within band`: it never left the band; `not recovered`: it is outside, or not seen to stay inside, at "
      "the window's end). Times in s after the onset. An event during a step's transient finds the step's own "
      "error at the onset: then the peak is that error, at 0 s.\n\n";
  const std::vector<EventMetrics>& events = runs.front().disturbances;
  for (std::size_t e = 0; e < events.size(); ++e) {
    const EventMetrics& first = events[e];
    s += fmt::format("**Event {} at {:g} s (window to {:g} s, hold {:g} s): {}**\n\n", e, first.event.time,
                     first.event.end, first.outputs[0].hold_s, first.event.description);
    s += "| output | band | controller | error at onset | peak error | peak at (s) | recovery (s) |\n"
         "|---|---|---|---|---|---|---|\n";
    for (int out = 0; out < kDof; ++out) {
      for (const ExperimentResult& r : runs) {
        if (e >= r.disturbances.size()) continue;
        const RecoveryMetrics& m = r.disturbances[e].outputs[static_cast<std::size_t>(out)];
        const std::string recovery = !m.left_band          ? std::string("within band")
                                     : m.recovery_time_s ? fmt::format("{:.1f}", *m.recovery_time_s)
                                                         : std::string("not recovered");
        s += fmt::format("| {} ({}) | +-{} ({}) | {} | {} | {} | {:.1f} | {} |\n", kOutputNames[out], display_unit(out),
                         value_text(out, m.band), r.disturbances[e].band_source[static_cast<std::size_t>(out)],
                         r.controller, value_text(out, m.error_at_onset), value_text(out, m.peak_error), m.peak_time_s,
                         recovery);
      }
    }
    s += "\n";
  }
  return s;
}

nlohmann::json step_legs_json(const std::vector<ExperimentResult>& runs) {
  using nlohmann::json;
  json legs = json::array();
  for (const int index : step_leg_indices(runs)) {
    json lj;
    json by_run = json::object();
    for (const ExperimentResult& r : runs) {
      const LegMetrics* l = leg_at(r, index);
      if (l == nullptr) continue;
      if (lj.is_null()) lj = {{"leg", index}, {"start_s", l->start}, {"end_s", l->end}, {"target", per_output(l->target)}};
      json steps = json::array();
      for (const OutputMetrics& o : l->steps) steps.push_back(leg_step_json(o));
      json run = {{"steps", steps}, {"anticipation", nullptr}};
      if (l->anticipation_start) {
        run["anticipation"] = {{"start_s", *l->anticipation_start}, {"excursion", per_output(l->anticipation_excursion)}};
      }
      by_run[r.controller] = run;
    }
    lj["runs"] = by_run;
    legs.push_back(lj);
  }
  return {{"units", "from, to, settling_band, target, excursion: m (xi, eta, zeta) and rad (psi); times s after the "
                    "step; overshoot and steady-state error % of |step|"},
          {"legs", legs}};
}

nlohmann::json disturbances_json(const std::vector<ExperimentResult>& runs) {
  using nlohmann::json;
  json events = json::array();
  if (!runs.empty()) {
    for (std::size_t e = 0; e < runs.front().disturbances.size(); ++e) {
      json ej = event_json(runs.front().disturbances[e].event);
      json by_run = json::object();
      for (const ExperimentResult& r : runs) {
        if (e < r.disturbances.size()) by_run[r.controller] = event_outputs_json(r.disturbances[e]);
      }
      ej["runs"] = by_run;
      events.push_back(ej);
    }
  }
  return {{"units", kDisturbanceUnits},
          {"window", "from the onset to the next event (disturbance or step of the reference) or the run's end"},
          {"events", events}};
}

}  // namespace uuvmpc::io
