#pragma once
// One experiment: a scenario run with one controller on the closed loop, and its metrics
// (docs/metrics.md).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uuvmpc/analysis/disturbance_metrics.hpp"
#include "uuvmpc/analysis/step_metrics.hpp"
#include "uuvmpc/study/closed_loop.hpp"
#include "uuvmpc/study/controller_settings.hpp"
#include "uuvmpc/study/scenario.hpp"

namespace uuvmpc {

struct OutputMetrics {
  int output = 0;        ///< index into [xi eta zeta psi]
  double step_time = 0;  ///< s
  double y0 = 0, y_ref = 0;
  StepMetrics m;
};

/// One leg of a mission: a step (from its time to the next step), a via-point segment (from the
/// point before to this point), or a waypoint leg (from its start to the arrival at its waypoint,
/// hold included). Errors are r - y with the reference the loop logged (heading wrapped).
struct LegMetrics {
  int index = 0;
  std::string kind;               ///< "step", "segment", "hold", "waypoint"
  double start = 0, end = 0;      ///< s
  bool arrived = true;            ///< waypoint legs: the vehicle reached the waypoint before the end
  Vec4 target = Vec4::Zero();     ///< reference at the leg's end (m, rad)
  Vec4 rms_error = Vec4::Zero();  ///< root-mean-square of r - y over the leg's samples, per output
  Vec4 max_error = Vec4::Zero();  ///< max |r - y| over the leg, per output
  /// Waypoint legs with a horizontal length: cross-track error to the leg's line (Fossen's e).
  std::optional<double> cross_track_rms, cross_track_max;
  /// Steps: the step metrics of each evaluated output that steps at this leg's start.
  std::vector<OutputMetrics> steps;
  /// Step legs before another step: when the controller may start to anticipate it, the next
  /// step's time less the controller's lead (Controller::step_anticipation) of the outputs that
  /// step there, never before the leg's start. The leg's errors and step metrics are taken up to
  /// it; what follows is the anticipation, reported apart.
  std::optional<double> anticipation_start;
  /// The largest |r - y| per output from anticipation_start to the end (m, rad; the reference is
  /// still this leg's): how far the anticipation moved the vehicle off this leg's target.
  Vec4 anticipation_excursion = Vec4::Zero();
};

/// A disturbance with an onset time: a change of the current, a loss of thrust on a DOF
/// ([disturbance.fault]) or a thruster ([[disturbance.thruster_fault]]), a sensor fault
/// ([[disturbance.sensor_fault]]). Events at the same time are one event.
struct DisturbanceEvent {
  double time = 0.0;  ///< onset, s
  /// The window the event owns ends here: the next event's onset or the next step of the
  /// reference ([[reference.step]]), whichever comes first, else the run's end (s).
  double end = 0.0;
  std::string kind;         ///< "current", "dof_fault", "thruster_fault", "sensor_fault" (several: joined by "+")
  std::string description;  ///< for people: "current (0, 0, 0) -> (0.1, 0.1, 0.02) m/s"
};

/// The scenario's events in time order, each with its window (the last one's ends at the
/// duration). A current series gives one event per ramp (a run of changing segments), at the
/// ramp's start; the random current (Gauss-Markov) has no onset and gives none. Events at or
/// after the duration are left out.
[[nodiscard]] std::vector<DisturbanceEvent> disturbance_events(const Scenario& scenario);

/// The rejection of one event by one run: per output [xi eta zeta psi], the error r - y (m, rad;
/// heading wrapped) over the event's window (docs/metrics.md, "Disturbance rejection").
struct EventMetrics {
  DisturbanceEvent event;
  std::array<RecoveryMetrics, kDof> outputs;
  /// Where each band comes from: "metrics.band", "step" (the settling band of the output's last
  /// step before the onset) or "default" (2 % of the reference's range, at least 2 cm / 0.5 deg).
  std::array<std::string, kDof> band_source;
};

struct DofMetrics {
  double peak_thrust = 0;     ///< max |delivered thrust|, N or N*m
  double effort = 0;          ///< integral of |delivered thrust| dt
  double total_variation = 0; ///< sum of |command(k) - command(k-1)| (chattering), N or N*m
  double max_command_rate = 0;///< max |command change| / Ts
  /// Samples with delivered or commanded thrust beyond the per-DOF box; 0 in the allocated and
  /// thruster-mpc modes, which do not use the box (ActuationMetrics counts per thruster there).
  std::size_t limit_violations = 0;
  /// Time the command (as the plant's thrusters clip it) was at a thrust limit (within
  /// kAtLimitTolerance of it), s, over the whole run and as a fraction of the final window.
  double time_at_limit_s = 0;
  double final_window_at_limit = 0;  ///< in [0, 1]
  /// Mean and standard deviation of that command over the final window (N or N*m).
  double final_window_mean_command = 0;
  double final_window_command_std = 0;
  /// A sustained demand beyond a limit: at the limit for at least kSaturatedFraction of the final
  /// window with the mean command within kSustainedFraction of that limit (the reference cannot
  /// be held within the thrust limits; what `uuvmpc run` warns about).
  bool saturated = false;
  /// Chatter: at a limit for at least kChatterFraction of the final window although the mean
  /// command is well inside the limits (noise passed to the thrust, not an unreachable demand).
  bool chattering = false;
  static constexpr double kAtLimitTolerance = 0.01;
  static constexpr double kSaturatedFraction = 0.5;
  static constexpr double kSustainedFraction = 0.9;
  static constexpr double kChatterFraction = 0.05;
};

/// The plant a run used (metrics.json "plant").
struct PlantRecord {
  std::string vehicle_file;  ///< the plant's vehicle file ("" when built in code)
  std::string vehicle_name;
  bool own_vehicle = false;  ///< [plant] vehicle named a file other than the controllers'
  std::string model = "4dof";
  bool free_surface = true;  ///< [plant] free_surface
  double hull_height = 0.0;  ///< the plant vehicle's hull_height(), m (what the free surface uses)
  VehicleScale scale;        ///< the multipliers applied to that vehicle
  SensorSuite sensors;       ///< the declared sensors ([sensors], the vehicle's and the scenario's)
  Vec4 shorthand_noise = Vec4::Zero();  ///< disturbance.noise_std, for the outputs no declared sensor serves
};

/// The settings a run used (metrics.json "settings"), enough with the reference and the vehicle
/// files to repeat it: the controller's as it resolved them, and the scenario's world.
struct RunSettings {
  double duration = 0.0;        ///< s
  Vec8 initial_state = Vec8::Zero();  ///< [u v w r xi eta zeta psi], SI
  ControllerSettingsRecord controller;
  PlantSettings plant;          ///< [plant] with its disturbance and sensors
  ActuationSettings actuation;
};

/// One thruster over a run (thruster-level actuation; metrics.json "actuation").
struct ThrusterMetrics {
  std::string name;
  double lower = 0, upper = 0;          ///< limits, N (-max_reverse, max_forward)
  double max_abs_commanded = 0;         ///< max |commanded thrust|, N
  double max_abs_delivered = 0;         ///< max |delivered thrust|, N
  double max_commanded = 0, min_commanded = 0, max_delivered = 0, min_delivered = 0;  ///< signed extremes, N
  /// Time the commanded thrust sat at a limit (within DofMetrics::kAtLimitTolerance of it), s.
  double time_at_limit_s = 0;
  /// Samples with commanded or delivered thrust beyond the limits (relative tolerance 1e-9).
  std::size_t limit_violations = 0;
};

struct ActuationMetrics {
  ActuationMode mode = ActuationMode::kWrenchBox;
  std::vector<ThrusterMetrics> thrusters;   ///< empty for wrench-box
  int allocation_exact = 0, allocation_saturated = 0, allocation_failed = 0;
  std::vector<ThrusterFaultRecord> faults;
  [[nodiscard]] std::size_t violations() const noexcept {
    std::size_t n = 0;
    for (const ThrusterMetrics& t : thrusters) n += t.limit_violations;
    return n;
  }
};

struct ExperimentResult {
  std::string scenario, controller;
  PlantRecord plant;
  RunSettings settings;
  ClosedLoopResult loop;
  std::vector<OutputMetrics> outputs;   ///< the last step of each evaluated output (the paper's tables)
  std::vector<LegMetrics> legs;         ///< every leg of the reference
  std::vector<EventMetrics> disturbances;  ///< every disturbance_events() event inside the run
  Vec4 step_anticipation = Vec4::Zero();  ///< the controller's (Controller::step_anticipation), s
  Vec4 rms_error = Vec4::Zero();        ///< whole run, per output (m, rad)
  Vec4 max_error = Vec4::Zero();
  /// Integral of |r - y| dt over the whole run, per output (m s, rad s; heading wrapped).
  Vec4 iae = Vec4::Zero();
  std::optional<double> cross_track_rms, cross_track_max;  ///< waypoint paths, whole path
  DofMetrics dof[4];
  Vec4 dof_limit = Vec4::Ones();        ///< u_max = min(max, -min) per DOF of the controllers' vehicle
  ActuationMetrics actuation;           ///< per-thruster figures (thruster-level actuation)
  StepMetricsSettings metric_settings;  ///< common to every output (no absolute_band)
  /// The scenario's absolute settling band per output (m, rad; Scenario::settling_band).
  std::array<std::optional<double>, kDof> settling_band;
  double final_window_s = 0;  ///< the window of DofMetrics::final_window_at_limit, s
  /// Samples beyond the limits the run uses: per thruster (actuation.violations()) in the
  /// allocated and thruster-mpc modes, whose commands the per-DOF box does not bound; the per-DOF
  /// box (dof[i].limit_violations) in the wrench-box mode.
  [[nodiscard]] std::size_t total_violations() const noexcept;
  /// Sum over the DOFs of the effort (N s and N m s added, as the tables print it).
  [[nodiscard]] double total_effort() const noexcept;
  /// metric_settings with the output's absolute band (settling_band[output]), if it has one.
  [[nodiscard]] StepMetricsSettings metric_settings_for(int output) const;
};

/// The plant of a run of the scenario, at its initial state: the plant's own vehicle
/// (plant_vehicle, scaled by [plant.scale]; else the scenario's vehicle), driven through its
/// thrusters when the scenario's actuation is thruster-level. The controllers keep the model
/// they were built with (the scenario's vehicle).
[[nodiscard]] Plant scenario_plant(const Scenario& scenario);
/// `options` with the scenario's actuation and the allocator's layout (the controllers' vehicle's),
/// as run_closed_loop needs them for scenario_plant(scenario).
[[nodiscard]] ClosedLoopOptions scenario_loop_options(const Scenario& scenario, const ClosedLoopOptions& options);

/// Runs the named controller ("mpc", "pid", "fuzzy-pid", "lqr", "nmpc", see make_controller) on the
/// scenario. Throws SettingError for settings the controller rejects.
ExperimentResult run_experiment(const Scenario& scenario, const std::string& controller,
                                const ClosedLoopOptions& options = {});

/// Runs a given controller (e.g. a user's own) on the scenario: the plant starts from the
/// scenario's initial state; the controller is used as it is (reset it first). Its sample time
/// is the loop's. A plant that diverges (ClosedLoopResult::plant_failure) throws SettingError
/// (key "plant.dt") saying when and why.
ExperimentResult run_experiment(const Scenario& scenario, Controller& controller,
                                const ClosedLoopOptions& options = {});

/// Where the time axis of a figure of these runs should end: a margin (20 %, at least 10 s)
/// after the last event of the reference (step, via-point, arrival at the last waypoint) has
/// settled in every run (a step's settling time; else the last time any evaluated output is
/// outside a band of 2 % of its reference's range, at least 2 cm / 0.5 deg, or the scenario's
/// settling band of that output where it has one), never after the
/// run's end; the run's end for a reference without events (station keeping), and when a
/// disturbance (a current that changes, a thruster or sensor fault) comes at or after that point
/// (so that a figure never ends before a late disturbance, e.g. hover-current's current).
[[nodiscard]] double figure_end_time(const Scenario& scenario, const std::vector<ExperimentResult>& results);

/// What is wrong with a figure window [t0, t1] of a run of `duration` s ("" when nothing): it
/// must be finite with 0 <= t0 < t1 <= duration ("must satisfy 0 <= T0 < T1 <= duration = 200 s
/// (got T0 = 50, T1 = 10)").
[[nodiscard]] std::string figure_window_problem(double t0, double t1, double duration);

/// The step metrics and thrust statistics of a finished closed loop on the scenario.
void evaluate_experiment(const Scenario& scenario, ExperimentResult& result);
/// result.actuation from result.loop.actuation (called by evaluate_experiment).
void evaluate_actuation(ExperimentResult& result);

}  // namespace uuvmpc
