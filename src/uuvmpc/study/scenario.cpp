#include "uuvmpc/study/scenario.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "uuvmpc/model/six_dof.hpp"
#include "uuvmpc/study/closed_loop.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

/// One kind of reference; the times of [[reference.step]] and [[reference.point]] in order
/// (within the run: their fields' range); guidance settings only for waypoints.
void validate_reference(const Scenario& sc, const SettingsValidator& v) {
  const ReferenceSchedule& ref = sc.reference;
  // A file's keys count as given even when empty; a trajectory's rows are the points.
  const bool trajectory = sc.gives("reference.trajectory");
  const int kinds = int(!ref.steps.empty() || sc.gives("reference.step")) +
                    int((!ref.points.empty() && !trajectory) || sc.gives("reference.point")) + int(trajectory) +
                    int(!ref.waypoints.empty() || sc.gives("reference.waypoint"));
  if (kinds > 1) {
    v.fail("reference.step", "give one kind of reference: [[reference.step]], [[reference.point]], trajectory or "
                             "[[reference.waypoint]]");
  }
  double last = -1.0;
  for (std::size_t i = 0; i < ref.steps.size(); ++i) {
    const std::string key = fmt::format("reference.step[{}].time", i);
    if (ref.steps[i].time < last) v.fail(key, "steps must be in time order");
    last = ref.steps[i].time;
  }
  for (std::size_t i = 0; i < ref.points.size(); ++i) {
    const std::string key = fmt::format("reference.point[{}].time", i);
    if (!(ref.points[i].time > last)) v.fail(key, "points must be in increasing time order");
    last = ref.points[i].time;
  }
  if (sc.gives("reference.guidance") && ref.waypoints.empty()) {
    v.fail("reference.guidance.lookahead", "guidance settings need [[reference.waypoint]]s");
  }
}

/// A current series excludes the stepped current; current_after needs its time.
void validate_current(const Scenario& sc, const SettingsValidator& v) {
  const CurrentProfile& c = sc.plant.disturbance.current;
  if (!c.series.empty() && (sc.gives("disturbance.current_after") || sc.gives("disturbance.current_step_time"))) {
    v.fail("disturbance.current", "a [[disturbance.current]] series excludes current_after and current_step_time");
  }
  for (std::size_t i = 1; i < c.series.size(); ++i) {
    if (!(c.series[i].time > c.series[i - 1].time)) {
      v.fail(fmt::format("disturbance.current[{}].time", i), "points must be in increasing time order");
    }
  }
  if (sc.gives("disturbance.current_after") && !sc.gives("disturbance.current_step_time")) {
    v.fail("disturbance.current_step_time", "is required with current_after (a number >= 0, s)");
  }
}

/// True when `given` holds the table `prefix` or a key in it.
bool gives_under(const GivenKeys& given, const std::string& prefix) {
  if (given.contains(prefix)) return true;
  const std::string dotted = prefix + ".";
  const auto it = given.lower_bound(dotted);
  return it != given.end() && it->starts_with(dotted);
}

/// The outputs whose reference moves (at any time) or differs from the initial pose.
std::vector<int> moving_outputs(const Scenario& sc) {
  Vec4 moved = Vec4::Zero();
  auto note = [&](const Vec4& v) {
    moved = moved.cwiseMax((v - sc.reference.initial).cwiseAbs()).cwiseMax((v - sc.initial_state.tail<4>()).cwiseAbs());
  };
  note(sc.reference.at(sc.duration));
  for (const auto& s : sc.reference.steps) note(s.value);
  for (const auto& p : sc.reference.points) note(p.value);
  for (const auto& w : sc.reference.waypoints) note(Vec4(w.position[0], w.position[1], w.position[2], sc.reference.initial[3]));
  if (sc.reference.has_waypoints()) moved[3] = 1.0;  // the guidance steers the heading
  std::vector<int> outputs;
  for (int i = 0; i < 4; ++i) {
    if (moved[i] > 0.0) outputs.push_back(i);
  }
  return outputs;
}

/// The plant's vehicle with plant.scale must be a model the plant can integrate.
void validate_plant_model(const Scenario& sc, const SettingsValidator& v) {
  try {
    const Vehicle plant_vehicle = scaled_vehicle(sc.plant_base_vehicle(), sc.plant.scale);
    (void)VehicleModel(plant_vehicle);
    if (sc.plant.model == PlantModel::k6Dof) (void)SixDofModel(plant_vehicle);
  } catch (const SettingError& e) {
    v.fail("plant.model", fmt::format("\"6dof\" needs key '{}' of the plant's vehicle file {}: {}", e.key(),
                                      sc.plant_base_vehicle_file(), e.problem()));
  } catch (const std::invalid_argument& e) {
    v.fail("plant.scale", fmt::format("gives a plant the model refuses: {}", e.what()));
  }
}

/// Thruster-level actuation needs the same [[thruster]] layout in the controllers' and the plant's
/// vehicle; a thruster fault names one of the plant's thrusters.
void validate_thrusters(const Scenario& sc, const SettingsValidator& v) {
  const ThrusterLayout& plant_layout = sc.plant_base_vehicle().thruster_layout;
  if (sc.actuation.thruster_level()) {
    const auto names = sc.vehicle.thruster_layout.names();
    if (sc.vehicle.thruster_layout.empty() || plant_layout.empty()) {
      const std::string& file = sc.vehicle.thruster_layout.empty() ? sc.vehicle_file : sc.plant_base_vehicle_file();
      v.fail("actuation.mode", fmt::format("\"{}\" needs [[thruster]] entries in the vehicle file {} (it has only the "
                                           "per-DOF box); use \"wrench-box\"",
                                           choice_name(kActuationModeNames, sc.actuation.mode), file));
    }
    if (plant_layout.names() != names) {
      v.fail("plant.vehicle", fmt::format("its thrusters ({}) must be the controllers' vehicle's ({}) with [actuation] "
                                          "mode = \"{}\"",
                                          fmt::join(plant_layout.names(), ", "), fmt::join(names, ", "),
                                          choice_name(kActuationModeNames, sc.actuation.mode)));
    }
  }
  const std::vector<std::string> allowed = plant_layout.names();
  for (std::size_t i = 0; i < sc.plant.disturbance.thruster_faults.size(); ++i) {
    const ThrusterFaultEvent& f = sc.plant.disturbance.thruster_faults[i];
    const std::string key = fmt::format("disturbance.thruster_fault[{}]", i);
    if (!sc.actuation.thruster_level()) {
      v.fail(key + ".name", "a thruster fault needs thruster-level actuation: [actuation] mode = \"allocated\" or "
                            "\"thruster-mpc\" (with \"wrench-box\" use [disturbance.fault] on a DOF)");
    }
    if (f.name.empty()) {
      v.fail(key + ".name", fmt::format("is required (a thruster of the plant's vehicle: {})", fmt::join(allowed, ", ")));
    }
    if (std::find(allowed.begin(), allowed.end(), f.name) == allowed.end()) {
      v.fail(key + ".name", fmt::format("must be one of {} (got \"{}\")", fmt::join(allowed, ", "), f.name));
    }
    if (f.time >= sc.duration) v.fail(key + ".time", fmt::format("must be < duration = {:g} s", sc.duration));
  }
  for (std::size_t i = 0; i < sc.plant.disturbance.sensor_faults.size(); ++i) {
    if (sc.plant.disturbance.sensor_faults[i].time >= sc.duration) {
      v.fail(fmt::format("disturbance.sensor_fault[{}].time", i), fmt::format("must be < duration = {:g} s", sc.duration));
    }
  }
}

/// At most Measurement::kMaxReadings readings may arrive in one sample; the error names the
/// sensor that delivers most.
void validate_sensor_rates(const Scenario& sc, const SettingsValidator& v) {
  const int most = sc.plant.sensors.max_readings_per_sample(sc.sample_time);
  if (most <= Measurement::kMaxReadings) return;
  int worst = 0;
  for (int k = 1; k < kSensorKinds; ++k) {
    if (sc.plant.sensors.max_readings_per_sample(static_cast<SensorKind>(k), sc.sample_time) >
        sc.plant.sensors.max_readings_per_sample(static_cast<SensorKind>(worst), sc.sample_time)) {
      worst = k;
    }
  }
  v.fail(fmt::format("sensors.{}.rate", kSensorNames[static_cast<std::size_t>(worst)]),
         fmt::format("the sensors would deliver up to {} readings in one sample of sample_time = {:g} s; at most {} "
                     "are allowed (lower the rates or the sample time)",
                     most, sc.sample_time, Measurement::kMaxReadings));
}

}  // namespace

void Scenario::validate() const {
  validate_fields(*this);  // every field's range, each part's own validate()
  const SettingsValidator v;
  if (sample_time > duration) v.fail("sample_time", "must not exceed duration");
  validate_reference(*this, v);
  validate_plant_model(*this, v);
  if (plant.dt > sample_time) {
    // A [plant] table without dt keeps the default step: then sample_time is what to change.
    if (gives("plant.dt")) v.fail("plant.dt", fmt::format("must not exceed sample_time = {:g} s", sample_time));
    v.fail("sample_time", fmt::format("must be >= plant.dt = {:g} s (the plant's default integration step)", plant.dt));
  }
  validate_thrusters(*this, v);
  validate_current(*this, v);
  try {
    plant.validate();  // a declared sensor and the shorthand on the same output; the disturbances
  } catch (const SettingError& e) {
    // The plant's keys are those of [plant], except the tables a scenario gives at its root.
    const bool root_table = e.key().starts_with("disturbance") || e.key().starts_with("sensors");
    throw root_table ? e : e.prefixed("plant");
  }
  validate_sensor_rates(*this, v);
  try {
    PlantSettings built = plant;  // as scenario_plant builds it
    built.thruster_level = actuation.thruster_level();
    check_integrable(vehicle, built);
  } catch (const SettingError& e) {
    v.fail("plant.dt", e.problem());
  }
  check_run_size(duration, sample_time, plant.dt);
  if (plot_window) {
    if (const std::string p = figure_window_problem((*plot_window)[0], (*plot_window)[1], duration); !p.empty()) {
      v.fail("plots.window", fmt::format("[T0, T1] (s) {}", p));
    }
  }
  if (actuation.mode == ActuationMode::kThrusterMpc && mpc.Np > 0 && actuation.thruster_mpc_Nc > mpc.Np) {
    // The thruster-level MPC takes [mpc]'s horizon with its own control horizon.
    v.fail("actuation.thruster_mpc_Nc", fmt::format("must be <= Np = {} (got {})", mpc.Np, actuation.thruster_mpc_Nc));
  }
}

void Scenario::derive_defaults() {
  if (!gives("reference.initial")) reference.initial = initial_state.tail<4>();
  if (trajectory_file.empty()) {  // a trajectory's rows are complete
    static constexpr const char* kPointKeys[kDof] = {"xi", "eta", "zeta", "psi_deg"};
    Vec4 before = reference.initial;
    for (std::size_t i = 0; i < reference.points.size(); ++i) {
      ReferenceSchedule::Point& p = reference.points[i];
      const std::string key = fmt::format("reference.point[{}]", i);
      bool any = false;
      for (int c = 0; c < kDof; ++c) {
        if (gives(join_key(key, kPointKeys[c]))) any = true;
        else p.value[c] = before[c];
      }
      if (!any) throw SettingError(join_key(key, "xi"), "a point needs at least one of xi, eta, zeta, psi_deg");
      if (!gives(join_key(key, "interpolation"))) p.interpolation = reference.interpolation;
      before = p.value;
    }
  }
  for (std::size_t i = 0; i < reference.waypoints.size(); ++i) {
    if (!gives(fmt::format("reference.waypoint[{}].speed", i))) reference.waypoints[i].speed = reference.guidance.speed;
  }
  Disturbances& d = plant.disturbance;
  if (d.current.series.empty() && !gives("disturbance.current_after")) d.current.after = d.current.before;
  if (gives("disturbance.fault") && !gives("disturbance.fault.dof")) d.fault.dof = kHeave;
  for (std::size_t i = 0; i < d.thruster_faults.size(); ++i) {
    if (!gives(fmt::format("disturbance.thruster_fault[{}].detect_after", i))) {
      d.thruster_faults[i].detect_after = actuation.detect_after;
    }
  }
  if (gives_under(given, "sensors")) {
    SensorSuite sensors = vehicle.sensors;
    overlay_given(sensors, plant.sensors, "sensors", given);
    plant.sensors = sensors;
  } else {
    plant.sensors = vehicle.sensors;
  }
  if (gives_under(given, "fuzzy_pid.pid")) {
    PidSettings base = pid;
    overlay_given(base, fuzzy_pid.pid, "fuzzy_pid.pid", given);
    fuzzy_pid.pid = base;
  } else {
    fuzzy_pid.pid = pid;
  }
  if (!gives("metrics.outputs")) evaluated_outputs = moving_outputs(*this);
}

}  // namespace uuvmpc
