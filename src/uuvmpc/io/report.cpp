#include "uuvmpc/io/report.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>
#include <utility>
#include <variant>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/io/settings_json.hpp"

namespace uuvmpc::io {

double display_value(int output, double value) { return output == 3 ? value * 180.0 / std::numbers::pi : value; }
const char* display_unit(int output) { return output == 3 ? "deg" : "m"; }

std::vector<TrajectorySample> trajectory_samples(const ClosedLoopResult& loop) {
  std::vector<TrajectorySample> out;
  out.reserve(loop.samples.size());
  for (const LoggedSample& s : loop.samples) {
    out.push_back({s.t, s.x, s.thrust, s.reference, s.roll_pitch, s.sensor_fault, s.estimate_error, {}, {}});
  }
  const ActuationLog& a = loop.actuation;
  if (a.active()) {
    const std::size_t n = a.size();
    for (std::size_t k = 0; k < out.size() && (k + 1) * n <= a.commanded.size(); ++k) {
      out[k].thruster_delivered.assign(a.delivered.begin() + static_cast<long>(k * n), a.delivered.begin() + static_cast<long>((k + 1) * n));
      out[k].thruster_commanded.assign(a.commanded.begin() + static_cast<long>(k * n), a.commanded.begin() + static_cast<long>((k + 1) * n));
    }
  }
  return out;
}

namespace {
nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
constexpr const char* kDofNames4[kDof] = {"surge", "sway", "heave", "yaw"};
}  // namespace

namespace {

/// Standard deviation of each commanded thrust over the samples from t0 on, and its fraction of
/// the DOF's limit u_max.
Vec4 command_std(const ClosedLoopResult& loop, double t0) {
  Vec4 sum = Vec4::Zero(), sq = Vec4::Zero();
  int n = 0;
  for (const LoggedSample& s : loop.samples) {
    if (s.t < t0) continue;
    sum += s.command;
    sq += s.command.cwiseProduct(s.command);
    ++n;
  }
  if (n < 2) return Vec4::Zero();
  const Vec4 mean = sum / n;
  return (sq / n - mean.cwiseProduct(mean)).cwiseMax(0.0).cwiseSqrt();
}

}  // namespace

Vec8 estimate_rms_error(const ClosedLoopResult& loop) {
  Vec8 sq = Vec8::Zero();
  int n = 0;
  for (const LoggedSample& s : loop.samples) {
    if (!s.estimate_error.allFinite()) continue;
    sq += s.estimate_error.cwiseProduct(s.estimate_error);
    ++n;
  }
  return n > 0 ? Vec8((sq / n).cwiseSqrt()) : Vec8::Constant(std::numeric_limits<double>::quiet_NaN());
}

std::vector<std::string> experiment_warnings(const ExperimentResult& r) {
  std::vector<std::string> w;
  int steps = 0;
  for (int s = 0; s < kStepStatusCount; ++s) steps += r.loop.status_counts[s];
  const int numerical = r.loop.count(StepStatus::kNumericalError);
  const int fallback = r.loop.count(StepStatus::kQpFallback);
  if (steps > 0 && 2 * (numerical + fallback) > steps) {
    w.push_back(fmt::format("numerical_error or qp_fallback in {} of {} steps ({} numerical_error, {} "
                            "qp_fallback): the primary QP solver did not deliver most commands",
                            numerical + fallback, steps, numerical, fallback));
  } else if (steps > 0 && 20 * fallback > steps) {
    // More than 5 % of the steps: say why it is likely, from what the run shows.
    std::string cause;
    int saturated = -1;
    for (int i = 0; i < 4; ++i) {
      if (r.dof[i].saturated) saturated = i;
    }
    const Vec4 sd = command_std(r.loop, r.loop.samples.empty() ? 0.0 : r.loop.samples.back().t - r.final_window_s);
    int noisy = -1;
    double worst = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double f = sd[i] / std::max(r.dof_limit[i], 1e-300);
      if (f > worst) {
        worst = f;
        noisy = i;
      }
    }
    if (saturated >= 0) {
      cause = fmt::format("{} thrust {} sits at its limit, so the QP has many active constraints and Hildreth's "
                          "sweeps run out (the reference cannot be held, see below)",
                          kDofNames4[saturated], kThrustNames[saturated]);
    } else if (noisy >= 0 && worst > 0.1) {
      cause = fmt::format("the sensor noise reaches the thrust ({} varies by {:.0f} % of its limit in the final "
                          "{:g} s), so the active constraints change every sample: declare the sensors' noise "
                          "([sensors]) and leave mpc.Q at its default (it fits mpc.noise_budget), or raise mpc.R",
                          kThrustNames[noisy], 100.0 * worst, r.final_window_s);
    } else {
      cause = "the QPs need more sweeps than mpc.hildreth.max_sweeps allows: raise it, or use mpc.solver = "
              "\"active-set\"";
    }
    w.push_back(fmt::format("the MPC's Hildreth QP fell back to the exact solver in {} of {} steps ({:.0f} %): {}",
                            fallback, steps, 100.0 * fallback / steps, cause));
  }
  if (r.loop.estimator_counts) {
    for (int k = 0; k < kSensorKinds; ++k) {
      const SensorCounts& c = (*r.loop.estimator_counts)[static_cast<std::size_t>(k)];
      const long total = c.fused + c.rejected;
      if (total >= 10 && 20 * c.rejected > total) {
        w.push_back(fmt::format("the estimator rejected {} of {} {} readings ({:.0f} %) as outliers: the sensor has "
                                "outliers, or its true noise is larger than sensors.{}.noise_std says",
                                c.rejected, total, kSensorNames[static_cast<std::size_t>(k)], 100.0 * c.rejected / total,
                                kSensorNames[static_cast<std::size_t>(k)]));
      }
      if (c.too_old > 0) {
        w.push_back(fmt::format("{} {} readings arrived later than the estimator keeps samples for (their latency is "
                                "beyond sensors.{}.latency) and were dropped",
                                c.too_old, kSensorNames[static_cast<std::size_t>(k)],
                                kSensorNames[static_cast<std::size_t>(k)]));
      }
    }
  }
  if (r.actuation.mode == ActuationMode::kWrenchBox) {
    if (r.total_violations() > 0) w.push_back(fmt::format("{} thrust-limit violations", r.total_violations()));
  } else if (r.actuation.violations() > 0) {
    w.push_back(fmt::format("{} samples with a thruster beyond its limits", r.actuation.violations()));
  }
  if (r.actuation.allocation_failed > 0) {
    w.push_back(fmt::format("the thrust allocation failed in {} samples (the thrusts were held)",
                            r.actuation.allocation_failed));
  }
  for (int i = 0; i < 4; ++i) {
    const DofMetrics& d = r.dof[i];
    const char* unit = i == 3 ? "N m" : "N";
    if (d.saturated) {
      w.push_back(fmt::format("{} thrust {} at its limit for {:.0f} % of the final {:g} s ({:.1f} s in all), its mean "
                              "{:.4g} {} at the limit: a sustained demand the thrust limits cannot meet; lower the "
                              "demand (the reference, disturbance.current) or raise [thrusters] max / min",
                              kDofNames4[i], kThrustNames[i], 100.0 * d.final_window_at_limit, r.final_window_s,
                              d.time_at_limit_s, d.final_window_mean_command, unit));
    } else if (d.chattering) {
      w.push_back(fmt::format("{} thrust {} chatters: at a limit for {:.0f} % of the final {:g} s while its mean, "
                              "{:.4g} {}, is well inside the limits (spread {:.3g} {}): measurement noise reaches "
                              "the thrust, not a demand beyond the limits; declare the sensors ([sensors]: the "
                              "estimator of the MPC and LQR, and the PIDs' navigation filter, follow their noise), "
                              "or for PIDs on raw readings lower pid.kp / pid.kd or raise "
                              "pid.derivative_filter_time",
                              kDofNames4[i], kThrustNames[i], 100.0 * d.final_window_at_limit, r.final_window_s,
                              d.final_window_mean_command, unit, d.final_window_command_std, unit));
    }
  }
  if (r.loop.sensor_fault_samples > 0) {
    w.push_back(fmt::format("scripted sensor faults acted on {} of {} samples ({} steps measurement_fault)",
                            r.loop.sensor_fault_samples, steps, r.loop.count(StepStatus::kMeasurementFault)));
  }
  return w;
}

namespace {

/// What the settling band of these runs is, for step_metric_definitions: "" when every scored
/// output used the relative default (the settings describe it), else the half-widths per output.
std::string settling_band_text(const std::vector<const ExperimentResult*>& runs, const StepMetricsSettings& common) {
  std::vector<std::pair<int, std::optional<double>>> used;  // (output, absolute band), distinct
  auto note = [&](const ExperimentResult& r, const OutputMetrics& o) {
    const std::pair<int, std::optional<double>> u{o.output, r.settling_band[static_cast<std::size_t>(o.output)]};
    if (std::find(used.begin(), used.end(), u) == used.end()) used.push_back(u);
  };
  for (const ExperimentResult* r : runs) {
    for (const OutputMetrics& o : r->outputs) note(*r, o);
    for (const LegMetrics& l : r->legs) {
      for (const OutputMetrics& o : l.steps) note(*r, o);
    }
  }
  std::sort(used.begin(), used.end());
  std::vector<std::string> absolute, relative;
  for (const auto& [o, band] : used) {
    if (band) absolute.push_back(fmt::format("{} +-{:g} {}", kOutputNames[o], display_value(o, *band), display_unit(o)));
    else relative.emplace_back(kOutputNames[o]);
  }
  if (absolute.empty()) return {};
  if (relative.empty() && used.size() == 1) {
    const auto& [o, band] = used.front();
    return fmt::format("+-{:g} {} (metrics.band)", display_value(o, *band), display_unit(o));
  }
  std::string s = fmt::format("its settling band (metrics.band: {}", fmt::join(absolute, ", "));
  if (!relative.empty()) {
    s += fmt::format("; {}: +-{:g} % of |step|", fmt::join(relative, ", "), 100.0 * common.settling_band);
  }
  return s + ")";
}

}  // namespace

std::vector<std::string> metric_definitions(const std::vector<const ExperimentResult*>& runs) {
  const StepMetricsSettings common = runs.empty() ? StepMetricsSettings{} : runs.front()->metric_settings;
  return step_metric_definitions(common, settling_band_text(runs, common));
}

std::vector<std::string> metric_definitions(const ExperimentResult& r) { return metric_definitions({&r}); }

nlohmann::json leg_step_json(const OutputMetrics& o) {
  return nlohmann::json{{"output", kOutputNames[o.output]},
                        {"from", o.y0},
                        {"to", o.y_ref},
                        {"overshoot_pct", o.m.overshoot_pct},
                        {"rise_time_s", opt(o.m.rise_time_s)},
                        {"settling_time_s", opt(o.m.settling_time_s)},
                        {"settling_band", o.m.band},
                        {"steady_state_error_pct", o.m.steady_state_error_pct},
                        {"iae", o.m.iae}};
}

nlohmann::json event_outputs_json(const EventMetrics& e) {
  nlohmann::json outs = nlohmann::json::array();
  for (int i = 0; i < kDof; ++i) {
    const RecoveryMetrics& m = e.outputs[static_cast<std::size_t>(i)];
    outs.push_back({{"output", kOutputNames[i]},
                    {"unit", i == 3 ? "rad" : "m"},
                    {"band", m.band},
                    {"band_source", e.band_source[static_cast<std::size_t>(i)]},
                    {"error_at_onset", m.error_at_onset},
                    {"peak_error", m.peak_error},
                    {"peak_abs_error", std::abs(m.peak_error)},
                    {"peak_after_onset_s", m.peak_time_s},
                    {"left_band", m.left_band},
                    {"recovered", m.recovery_time_s.has_value()},
                    {"recovery_time_s", opt(m.recovery_time_s)},
                    {"hold_s", m.hold_s}});
  }
  return outs;
}

nlohmann::json event_json(const DisturbanceEvent& e) {
  return nlohmann::json{{"time_s", e.time}, {"end_s", e.end}, {"kind", e.kind}, {"description", e.description}};
}

const char* const kDisturbanceUnits =
    "errors r - y in m (xi, eta, zeta) and rad (psi, wrapped), as 'unit' says; band: half-width, same units; "
    "peak_after_onset_s and recovery_time_s: s after the onset (time_s); the window is [time_s, end_s]";

nlohmann::json run_settings_json(const RunSettings& rs) {
  using nlohmann::json;
  constexpr double kDeg = std::numbers::pi / 180.0;
  auto vec3 = [](const Current& c) { return json::array({c[0], c[1], c[2]}); };
  json j;
  j["units"] = "as in a scenario file: SI with angles in degrees (deg/s for the initial yaw rate); \"inf\": none";
  j["duration"] = rs.duration;
  j["sample_time"] = rs.controller.sample_time;
  const Vec8& x0 = rs.initial_state;
  j["initial"] = {{"position", {x0[4], x0[5], x0[6], x0[7] / kDeg}},
                  {"velocity", {x0[0], x0[1], x0[2], x0[3] / kDeg}}};
  if (!rs.controller.table.empty()) {
    std::visit(
        [&](const auto& s) {
          if constexpr (!std::is_same_v<std::decay_t<decltype(s)>, std::monostate>) {
            j[rs.controller.table] = settings_json(s);
          }
        },
        rs.controller.settings);
  }
  if (rs.controller.estimator) j["estimator"] = settings_json(*rs.controller.estimator);
  json plant = settings_json(rs.plant);
  json dist = settings_json(rs.plant.disturbance);
  const CurrentProfile& cp = rs.plant.disturbance.current;
  if (!cp.series.empty()) {
    json series = json::array();
    for (const CurrentProfile::Point& p : cp.series) series.push_back({{"time", p.time}, {"value", vec3(p.value)}});
    dist["current"] = std::move(series);
  } else {
    dist["current"] = vec3(cp.before);
    if (std::isfinite(cp.step_time)) {
      dist["current_after"] = vec3(cp.after);
      dist["current_step_time"] = cp.step_time;
    }
  }
  json sensor_faults = json::array();
  for (const SensorFault& f : rs.plant.disturbance.sensor_faults) sensor_faults.push_back(settings_json(f));
  if (!sensor_faults.empty()) dist["sensor_fault"] = std::move(sensor_faults);
  json thruster_faults = json::array();
  for (const ThrusterFaultEvent& f : rs.plant.disturbance.thruster_faults) {
    json e = settings_json(f);
    e["name"] = f.name;
    thruster_faults.push_back(std::move(e));
  }
  if (!thruster_faults.empty()) dist["thruster_fault"] = std::move(thruster_faults);
  j["plant"] = std::move(plant);
  j["disturbance"] = std::move(dist);
  j["sensors"] = settings_json(rs.plant.sensors);
  j["actuation"] = settings_json(rs.actuation);
  return j;
}

nlohmann::json experiment_to_json(const ExperimentResult& r) {
  using nlohmann::json;
  json j;
  j["scenario"] = r.scenario;
  j["controller"] = r.controller;
  j["definitions"] = metric_definitions(r);
  j["settings"] = run_settings_json(r.settings);
  {
    json absolute = json::object();
    for (int i = 0; i < kDof; ++i) absolute[kOutputNames[i]] = opt(r.settling_band[static_cast<std::size_t>(i)]);
    j["settling_band"] = {{"absolute", absolute},
                          {"relative", r.metric_settings.settling_band},
                          {"units", "absolute: half-width, m (xi, eta, zeta) and rad (psi), metrics.band; null: the "
                                    "relative half-width times |step|"}};
  }
  const VehicleScale& sc = r.plant.scale;
  j["plant"] = {{"vehicle_file", r.plant.vehicle_file},
                {"vehicle", r.plant.vehicle_name},
                {"own_vehicle", r.plant.own_vehicle},
                {"model", r.plant.model},
                {"free_surface", r.plant.free_surface},
                {"hull_height", r.plant.hull_height},
                {"scale", {{"added_mass", sc.added_mass},
                           {"damping", sc.damping},
                           {"mass", sc.mass},
                           {"thruster_lag", sc.thruster_lag},
                           {"net_buoyancy", sc.net_buoyancy},
                           {"sensor_noise", sc.sensor_noise}}},
                {"rk4_substeps_max", r.loop.plant_substeps_max}};

  {
    // The sensors the run had: each declared one, the shorthand for the outputs none serves, and
    // what the estimator (model-based controllers) did with their readings.
    const SensorSuite& ss = r.plant.sensors;
    json sensors = json::object();
    for (int k = 0; k < kSensorKinds; ++k) {
      const auto kind = static_cast<SensorKind>(k);
      const bool output = kind == SensorKind::kPosition || kind == SensorKind::kDepth || kind == SensorKind::kHeading;
      json s = json::object();
      if (ss.declared(kind)) {
        const SensorTiming& t = ss.timing(kind);
        json noise = json::array();
        for (int i = 0; i < (kind == SensorKind::kDvl ? 3 : 1); ++i) noise.push_back(ss.noise(kind, i));
        s = {{"source", "declared"},
             {"noise_std", kind == SensorKind::kDvl ? noise : noise[0]},
             {"rate_hz", t.rate},
             {"every", t.every},
             {"latency_s", t.latency},
             {"outlier_probability", t.outlier_probability},
             {"dropout_probability", t.dropout_probability}};
      } else if (output) {
        const Vec4& n = r.plant.shorthand_noise;
        s = {{"source", "shorthand"},
             {"noise_std", kind == SensorKind::kPosition ? std::max(n[0], n[1]) : kind == SensorKind::kDepth ? n[2] : n[3]},
             {"rate_hz", 0.0},
             {"every", 1},
             {"latency_s", 0.0}};
      } else {
        s = {{"source", "none"}};
      }
      if (r.loop.estimator_counts) {
        const SensorCounts& c = (*r.loop.estimator_counts)[static_cast<std::size_t>(k)];
        s["readings"] = {{"fused", c.fused}, {"rejected", c.rejected}, {"too_old", c.too_old}, {"invalid", c.invalid}};
      }
      sensors[kSensorNames[static_cast<std::size_t>(k)]] = s;
    }
    sensors["seed"] = ss.seed;
    sensors["units"] = "noise_std: m (position, depth), rad (heading), m/s (dvl), rad/s (gyro)";
    j["sensors"] = sensors;
    // The estimate against the truth the simulator knows (model-based controllers).
    if (r.loop.estimator_counts) {
      const Vec8 e = estimate_rms_error(r.loop);
      json rms = json::object();
      for (int i = 0; i < 8; ++i) rms[kStateNames[i]] = e[i];
      j["estimation"] = {{"rms_error", rms}, {"units", "m/s, rad/s, m, rad; over every sample of the run"}};
    }
  }
  json outs = json::array();
  for (const OutputMetrics& o : r.outputs) {
    // A leg's step entry and three more keys (json objects keep their keys sorted: the same file).
    json oj = leg_step_json(o);
    oj["unit"] = o.output == 3 ? "rad" : "m";
    oj["step_time_s"] = o.step_time;
    oj["final_max_error_pct"] = o.m.final_max_error_pct;
    outs.push_back(std::move(oj));
  }
  j["outputs"] = outs;
  auto per_output = [](const Vec4& v) {
    json o = json::object();
    for (int i = 0; i < 4; ++i) o[kOutputNames[i]] = v[i];
    return o;
  };
  json legs = json::array();
  for (const LegMetrics& l : r.legs) {
    json lj = {{"leg", l.index},
               {"kind", l.kind},
               {"start_s", l.start},
               {"end_s", l.end},
               {"target", per_output(l.target)},
               {"rms_error", per_output(l.rms_error)},
               {"max_error", per_output(l.max_error)}};
    if (l.kind == "waypoint") {
      lj["arrived"] = l.arrived;
      lj["cross_track_rms_m"] = opt(l.cross_track_rms);
      lj["cross_track_max_m"] = opt(l.cross_track_max);
    }
    if (l.kind == "step") {
      json st = json::array();
      for (const OutputMetrics& o : l.steps) st.push_back(leg_step_json(o));
      lj["steps"] = st;
      if (l.anticipation_start) {
        lj["anticipation"] = {{"start_s", *l.anticipation_start}, {"excursion", per_output(l.anticipation_excursion)}};
      }
    }
    legs.push_back(lj);
  }
  j["legs"] = legs;
  {
    json events = json::array();
    for (const EventMetrics& e : r.disturbances) {
      json ej = event_json(e.event);
      ej["outputs"] = event_outputs_json(e);
      events.push_back(ej);
    }
    j["disturbances"] = {{"units", kDisturbanceUnits}, {"events", events}};
  }
  j["tracking"] = {{"units", "m, rad; iae m s, rad s"},
                   {"rms_error", per_output(r.rms_error)},
                   {"max_error", per_output(r.max_error)},
                   {"iae", per_output(r.iae)},
                   {"cross_track_rms_m", opt(r.cross_track_rms)},
                   {"cross_track_max_m", opt(r.cross_track_max)}};
  j["effort_total"] = r.total_effort();
  json dofs = json::object();
  for (int i = 0; i < 4; ++i) {
    dofs[kThrustNames[i]] = {{"peak", r.dof[i].peak_thrust},
                             {"effort", r.dof[i].effort},
                             {"total_variation", r.dof[i].total_variation},
                             {"max_command_rate", r.dof[i].max_command_rate},
                             {"limit_violations", r.dof[i].limit_violations},
                             {"saturated", r.dof[i].saturated},
                             {"chattering", r.dof[i].chattering},
                             {"final_window_mean_command", r.dof[i].final_window_mean_command},
                             {"final_window_command_std", r.dof[i].final_window_command_std},
                             {"time_at_limit_s", r.dof[i].time_at_limit_s},
                             {"final_window_at_limit_pct", 100.0 * r.dof[i].final_window_at_limit}};
  }
  j["thrust"] = dofs;
  {
    const ActuationMetrics& a = r.actuation;
    json act = {{"mode", choice_name(kActuationModeNames, a.mode)}};
    if (!a.thrusters.empty()) {
      json th = json::object();
      for (const ThrusterMetrics& t : a.thrusters) {
        th[t.name] = {{"lower", t.lower},
                      {"upper", t.upper},
                      {"max_abs_commanded", t.max_abs_commanded},
                      {"max_abs_delivered", t.max_abs_delivered},
                      {"commanded_range", {t.min_commanded, t.max_commanded}},
                      {"delivered_range", {t.min_delivered, t.max_delivered}},
                      {"time_at_limit_s", t.time_at_limit_s},
                      {"limit_violations", t.limit_violations}};
      }
      act["units"] = "N, s";
      act["thrusters"] = th;
      act["allocation_status"] = {{"exact", a.allocation_exact},
                                  {"saturated", a.allocation_saturated},
                                  {"failed", a.allocation_failed}};
      json faults = json::array();
      for (const ThrusterFaultRecord& f : a.faults) {
        faults.push_back({{"thruster", f.name},
                          {"time_s", f.time},
                          {"efficiency", f.efficiency},
                          {"detect_after_s", f.detect_after},
                          {"detected_at_s", opt(f.detected_at)}});
      }
      act["faults"] = faults;
    }
    j["actuation"] = act;
  }
  json statuses = json::object();
  for (int s = 0; s < kStepStatusCount; ++s) statuses[to_string(static_cast<StepStatus>(s))] = r.loop.status_counts[s];
  j["step_status"] = statuses;
  j["relinearisations"] = r.loop.relinearisations;
  j["priority"] = {{"held_samples", r.loop.priority_held_samples}, {"failures", r.loop.priority_failures}};
  json faulted = json::object();
  for (int i = 0; i < 4; ++i) faulted[kOutputNames[i]] = r.loop.sensor_fault_samples_by_output[i];
  j["sensor_faults"] = {{"samples", r.loop.sensor_fault_samples}, {"samples_by_output", faulted}};
  j["solver_time_s"] = {{"mean", r.loop.solve_time_mean_s}, {"max", r.loop.solve_time_max_s}};
  j["step_time_s"] = {
      {"mean", r.loop.step_time_mean_s}, {"median", r.loop.step_time_median_s}, {"max", r.loop.step_time_max_s}};
  j["feedback_time_s"] = {{"mean", r.loop.feedback_time_mean_s},
                          {"median", r.loop.feedback_time_median_s},
                          {"max", r.loop.feedback_time_max_s}};
  j["warnings"] = experiment_warnings(r);
  return j;
}

std::string format_legs_table(const ExperimentResult& r) {
  std::string s = fmt::format("  {:<4} {:<9} {:>15} {:>32} {:>32} {:>12}\n", "leg", "kind", "time (s)",
                              "rms error (xi eta zeta m, psi deg)", "max error", "cross-track");
  for (const LegMetrics& l : r.legs) {
    auto four = [](const Vec4& v) {
      return fmt::format("{:.3f} {:.3f} {:.3f} {:.2f}", v[0], v[1], v[2], display_value(3, v[3]));
    };
    std::string xt = l.cross_track_rms ? fmt::format("{:.3f} m", *l.cross_track_rms) : std::string("-");
    if (l.kind == "waypoint" && !l.arrived) xt += " (not reached)";
    const double scored_end = l.anticipation_start.value_or(l.end);
    s += fmt::format("  {:<4} {:<9} {:>15} {:>32} {:>32} {:>12}\n", l.index, l.kind,
                     fmt::format("{:.1f}-{:.1f}", l.start, scored_end), four(l.rms_error), four(l.max_error), xt);
    if (l.anticipation_start) {
      s += fmt::format("  {:<4} {:<9} {:>15} {:>32} {:>32}\n", "", "anticipat", fmt::format("{:.1f}-{:.1f}", *l.anticipation_start, l.end),
                       "(the next step is previewed)", four(l.anticipation_excursion));
    }
  }
  return s;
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
  if (!r.legs.empty()) s += format_legs_table(r);
  s += fmt::format("  tracking  rms error (xi, eta, zeta m, psi deg): {:.3f}, {:.3f}, {:.3f}, {:.2f};  max: {:.3f}, "
                   "{:.3f}, {:.3f}, {:.2f}\n",
                   r.rms_error[0], r.rms_error[1], r.rms_error[2], display_value(3, r.rms_error[3]), r.max_error[0],
                   r.max_error[1], r.max_error[2], display_value(3, r.max_error[3]));
  if (r.cross_track_rms) {
    s += fmt::format("  cross-track error: rms {:.3f} m, max {:.3f} m\n", *r.cross_track_rms, *r.cross_track_max);
  }
  s += fmt::format("  {:<6} {:>12} {:>14} {:>16} {:>16} {:>11} {:>10}\n", "thrust", "peak", "effort", "total variation",
                   "max rate", "violations", "at limit");
  for (int i = 0; i < 4; ++i) {
    s += fmt::format("  {:<6} {:>12.1f} {:>14.0f} {:>16.0f} {:>16.1f} {:>11} {:>8.1f} s{}\n", kThrustNames[i],
                     r.dof[i].peak_thrust, r.dof[i].effort, r.dof[i].total_variation, r.dof[i].max_command_rate,
                     r.dof[i].limit_violations, r.dof[i].time_at_limit_s, r.dof[i].saturated ? " saturated" : "");
  }
  s += fmt::format("  solver time per step: mean {:.1f} us, max {:.1f} us; controller per sample: mean {:.1f} us "
                   "(measurement to command {:.1f} us)\n",
                   r.loop.solve_time_mean_s * 1e6, r.loop.solve_time_max_s * 1e6, r.loop.step_time_mean_s * 1e6,
                   r.loop.feedback_time_mean_s * 1e6);
  std::string st;
  for (int k = 0; k < kStepStatusCount; ++k) {
    if (r.loop.status_counts[k] > 0) st += fmt::format(" {}={}", to_string(static_cast<StepStatus>(k)), r.loop.status_counts[k]);
  }
  s += fmt::format("  step status:{}\n", st);
  if (r.loop.relinearisations > 0) s += fmt::format("  model re-linearised in {} steps\n", r.loop.relinearisations);
  if (r.loop.priority_held_samples > 0 || r.loop.priority_failures > 0) {
    s += fmt::format("  saturation priority: the outputs that can still be held were held first (lexicographic stages) in {} steps", r.loop.priority_held_samples);
    s += r.loop.priority_failures > 0 ? fmt::format(" ({} failed: the single QP's answer applied)\n", r.loop.priority_failures)
                                      : std::string("\n");
  }
  return s;
}


}  // namespace uuvmpc::io
