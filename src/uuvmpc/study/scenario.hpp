#pragma once
// A scenario: one experiment that any controller can run (the in-memory form of a scenario file;
// io/scenario_file.hpp reads it). Everything SI with radians.
//
// Scenario::fields describes the whole file from its root down (every table, the arrays of tables
// included), so the file reader, an override (`--set mpc.Np=60`, a campaign's values, Python
// keywords) and the checks walk one description. Defaults that follow other keys (a waypoint's
// speed, the vehicle's sensors under [sensors], ...) are derived by derive_defaults() from what
// the file gave (Scenario::given); the rules between keys are validate()'s.
#include <array>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/control/fuzzy_pid.hpp"
#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/control/pid.hpp"
#include "uuvmpc/model/vehicle.hpp"
#include "uuvmpc/sim/plant.hpp"
#include "uuvmpc/study/actuation.hpp"
#include "uuvmpc/study/reference.hpp"

namespace uuvmpc {

/// The controllers a scenario can be run with. kNmpc is the MPC of the scenario's [mpc] table
/// with its nonlinear formulation forced (formulation = "rti", [mpc.rti]): everything else, the
/// estimator and the actuation included, is kMpc's, so the two compare the formulations.
enum class ControllerKind { kMpc, kPid, kFuzzyPid, kLqr, kNmpc };

/// Their names as in files and on the command line.
inline constexpr std::array<ChoiceName<ControllerKind>, 5> kControllerKindNames = {{
    {"mpc", ControllerKind::kMpc},
    {"pid", ControllerKind::kPid},
    {"fuzzy-pid", ControllerKind::kFuzzyPid},
    {"lqr", ControllerKind::kLqr},
    {"nmpc", ControllerKind::kNmpc},
}};

/// The names alone, in that order.
inline const std::vector<std::string> kControllerNames = [] {
  std::vector<std::string> names;
  for (const auto& n : kControllerKindNames) names.emplace_back(n.name);
  return names;
}();

/// The controller of a name; nullopt for a name that is none.
[[nodiscard]] inline std::optional<ControllerKind> controller_kind(std::string_view name) noexcept {
  for (const auto& n : kControllerKindNames) {
    if (name == n.name) return n.value;
  }
  return std::nullopt;
}

/// The table of a scenario file that holds the controller's settings: the name with '_' for '-'
/// (a TOML bare key may hold either; the files have always used "fuzzy_pid"); "mpc" for nmpc.
[[nodiscard]] constexpr const char* settings_table(ControllerKind kind) noexcept {
  switch (kind) {
    case ControllerKind::kMpc:
    case ControllerKind::kNmpc: return "mpc";
    case ControllerKind::kPid: return "pid";
    case ControllerKind::kFuzzyPid: return "fuzzy_pid";
    case ControllerKind::kLqr: return "lqr";
  }
  return "?";
}

/// The allowed run length, s.
inline constexpr Range kDurationRange = Range::left_open(0.0, 1e6);

/// The outputs [xi eta zeta psi] by name ([metrics] outputs).
inline constexpr std::array<ChoiceName<int>, kDof> kEvaluatedOutputNames{
    {{"xi", 0}, {"eta", 1}, {"zeta", 2}, {"psi", 3}}};

struct Scenario {
  std::string file;          ///< where it was read from ("" when built in code)
  std::string name;
  std::string description;
  std::string vehicle_file;  ///< resolved path ("" when built in code)
  Vehicle vehicle;           ///< the controllers' model (and the plant's unless plant_vehicle is set)
  /// The plant's own vehicle ([plant] vehicle = "..."), before plant.scale; none: `vehicle`.
  std::optional<Vehicle> plant_vehicle;
  std::string plant_vehicle_file;  ///< resolved path of plant_vehicle ("" when none)
  /// [reference] trajectory = "file.csv": its resolved path; the reader loads its rows into
  /// reference.points ("" when none).
  std::string trajectory_file;
  double duration = 0.0;     ///< s
  double sample_time = 0.5;  ///< s, every controller's
  std::string controller = "mpc";
  Vec8 initial_state = Vec8::Zero();
  ReferenceSchedule reference;
  PlantSettings plant;
  ActuationSettings actuation;  ///< [actuation]: wrench box (default), allocated or thruster MPC
  std::vector<int> evaluated_outputs;  ///< indices into [xi eta zeta psi]
  std::optional<double> final_window_s;
  /// [metrics] band: the settling band's half-width per output [xi eta zeta psi] (m, rad), for
  /// a band a noisy run can meet; none: the relative default (StepMetricsSettings::settling_band).
  std::array<std::optional<double>, kDof> settling_band;
  /// [plots] window = [T0, T1]: the time axis of the figures (s, 0 <= T0 < T1 <= duration);
  /// none: from 0 to figure_end_time() (study/experiment.hpp).
  std::optional<std::array<double, 2>> plot_window;
  /// [estimator]: the one estimator of the model-based controllers (MPC, LQR, thruster-level
  /// MPC); the sensors it is told of are plant.sensors with the shorthand (estimator_settings()).
  EstimatorSettings estimator;
  MpcSettings mpc;
  PidSettings pid;
  FuzzyPidSettings fuzzy_pid;
  LqrSettings lqr;
  /// The dotted keys its file and overrides gave ("plant.dt", "sensors.dvl.rate"); empty for a
  /// scenario built in code. What is not given is a default, derived again when the key it
  /// follows changes (derive_defaults()), and an error names a key the user can change.
  GivenKeys given;

  /// The keys of a scenario file, from the root down (core/settings.hpp). The vehicle and
  /// trajectory files are paths here; the reader (io layer) loads them after the walk.
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.required_string("name", s.name);
    v.string("description", s.description);
    v.required_file("vehicle", s.vehicle_file);
    v.required_number("duration", s.duration, kDurationRange, "s");
    v.number("sample_time", s.sample_time, kSampleTimeRange, "s");
    v.choice("controller", s.controller, kControllerNames);
    v.section("initial", [&s](auto& t) {
      t.pose("position", s.initial_state.template tail<4>(), Range::any(), "m, rad (deg in files)");
      t.pose("velocity", s.initial_state.template head<4>(), Range::any(), "m/s, rad/s (deg/s in files)");
    });
    v.required_section("reference", [&s](auto& t) {
      ReferenceSchedule::fields(s.reference, t, s.duration);
      t.file("trajectory", s.trajectory_file);
    });
    v.section("plant", [&s](auto& t) {
      t.file("vehicle", s.plant_vehicle_file);
      PlantSettings::fields(s.plant, t);
    });
    v.table("actuation", s.actuation);
    v.section("disturbance", [&s](auto& t) {
      auto& d = s.plant.disturbance;
      t.vector_or_tables("current", d.current.before, d.current.series, Range::any(), "m/s, earth frame");
      t.vector("current_after", d.current.after, Range::any(), "m/s, earth frame");
      t.number_or_never("current_step_time", d.current.step_time, Range::non_negative(), "s");
      t.tables("sensor_fault", d.sensor_faults);
      t.tables("thruster_fault", d.thruster_faults, [](auto& f, auto& w) {
        w.string("name", f.name);  // one of the plant's thrusters: validate()
        ThrusterFaultEvent::fields(f, w);
      });
      Disturbances::fields(d, t);
    });
    v.table("sensors", s.plant.sensors);
    v.table("estimator", s.estimator);
    v.section("metrics", [&s](auto& t) {
      t.choices("outputs", s.evaluated_outputs, kEvaluatedOutputNames);
      t.optional_number("final_window", s.final_window_s, Range::left_open(0.0, s.duration), "s");
      t.section("band", [&s](auto& b) {  // absolute half-widths
        b.optional_number("xi", s.settling_band[0], Range::positive(), "m");
        b.optional_number("eta", s.settling_band[1], Range::positive(), "m");
        b.optional_number("zeta", s.settling_band[2], Range::positive(), "m");
        b.optional_angle("psi_deg", s.settling_band[3], Range::positive(), "rad (deg in files)");
      });
    });
    v.section("plots", [&s](auto& t) { t.optional_array("window", s.plot_window, Range::any(), "s"); });
    v.table("mpc", s.mpc);
    v.table("pid", s.pid);
    v.table("fuzzy_pid", s.fuzzy_pid);
    v.table("lqr", s.lqr);
  }

  /// True when the file or an override gave `key`.
  [[nodiscard]] bool gives(std::string_view key) const { return given.contains(key); }

  /// The rules between keys that no single settings struct can check: sample_time against
  /// duration and plant.dt, reference and fault times within the run, Nc <= Np for every MPC
  /// (the thruster-level MPC's actuation.thruster_mpc_Nc too), thruster-level actuation and
  /// thruster faults against the vehicles' [[thruster]] layouts, the sensors' readings per
  /// sample, the plant's integrability and the run's size; and each part's own validate().
  /// Throws SettingError with the dotted key of the scenario file ("actuation.thruster_mpc_Nc");
  /// the file reader adds the file. A scenario built in code is checked by the same rules.
  void validate() const;

  /// Sets what a file leaves to follow other keys, each unless `given` names it: the reference's
  /// initial pose (the initial position), a via-point's components and interpolation (the point
  /// before's, [reference] interpolation), a waypoint's speed (guidance.speed), current_after
  /// (the current), a [disturbance.fault]'s DOF (heave), a thruster fault's detect_after
  /// ([actuation]'s), the sensors (the vehicle's, overridden key by key by [sensors]), the fuzzy
  /// PID's base (pid, overridden key by key by [fuzzy_pid.pid]) and the evaluated outputs (those
  /// whose reference moves). Run again after a key changes, it derives from the new value. Throws
  /// SettingError for a via-point that gives no component.
  void derive_defaults();

  /// The estimator's settings with the sensors it is told of: the declared ones (plant.sensors)
  /// and the disturbance.noise_std shorthand for the outputs none of them serves.
  [[nodiscard]] EstimatorSettings estimator_settings() const {
    EstimatorSettings e = estimator;
    e.sensors = with_shorthand(plant.sensors, plant.disturbance.noise_std);
    return e;
  }
  /// The vehicle the plant starts from (plant_vehicle, else vehicle); the plant applies plant.scale.
  [[nodiscard]] const Vehicle& plant_base_vehicle() const noexcept { return plant_vehicle ? *plant_vehicle : vehicle; }
  /// Its file (plant_vehicle_file, else vehicle_file).
  [[nodiscard]] const std::string& plant_base_vehicle_file() const noexcept {
    return plant_vehicle ? plant_vehicle_file : vehicle_file;
  }
};

}  // namespace uuvmpc
