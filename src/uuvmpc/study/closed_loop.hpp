#pragma once
// The closed loop, the one every experiment runs (run, paper, qp-study, the benchmarks, and a
// user's own controller): a controller sampling a plant every Ts with a zero-order hold between.
//
//   every Ts:  y = faults(plant.measure());  (command, info) = controller.step(y, r(t));
//              plant.advance(command, Ts)
//
// r(t) is the schedule's; on a waypoint path it is the LOS guidance's (study/guidance.hpp), from
// the measurement. When the reference is known ahead and the controller can use it
// (Controller::preview_samples() > 0), the loop also passes r(t + Ts), ..., r(t + N Ts).
//
// A step whose status is not usable() keeps the previous command (the controller already holds
// it, but the loop does not trust that); every status is counted and logged. The scripted sensor
// faults of the plant's disturbances (sim/sensor_fault.hpp) act on the measurement; the samples
// they touch are counted and logged. If the plant's state stops being finite (dynamics too stiff
// for its dt, extreme coefficients) the loop stops there and says so (plant_failure); the log
// ends with the last finite state.
//
// Thruster-level actuation (options.actuation.mode other than "wrench-box", study/actuation.hpp;
// the plant built with PlantSettings::thruster_level): every Ts the controller's per-thruster
// command (Controller::thruster_command(), when it gives one) or else the allocation of its wrench
// (ThrustAllocator, rate-limited from the previous thrusts over Ts) is held on the plant's
// thrusters (Plant::advance_thrusters). A thruster fault (Disturbances::thruster_faults) is told
// to the allocator and to the controller (set_thruster_health) at the first sample at or after
// its time + detect_after. The commanded and delivered thrust of every thruster is logged.
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/estimator.hpp"
#include "uuvmpc/sim/plant.hpp"
#include "uuvmpc/study/actuation.hpp"
#include "uuvmpc/study/reference.hpp"

namespace uuvmpc {

struct LoggedSample {
  double t = 0.0;
  Vec8 x = Vec8::Zero();          ///< true plant state
  Vec4 thrust = Vec4::Zero();     ///< delivered thrust at t
  Vec4 command = Vec4::Zero();    ///< command computed at t (held until t + Ts)
  Vec4 reference = Vec4::Zero();  ///< reference at t (the guidance's, on a waypoint path)
  StepInfo info;
  Vec4 roll_pitch = Vec4::Zero(); ///< [p q phi theta] of the plant at t (zero for the 4-DOF plant)
  std::uint8_t sensor_fault = 0;  ///< bit i: a scripted sensor fault acted on channel i at t
  int leg = -1;                   ///< waypoint path: the leg being followed (-1: no path)
  /// A model-based controller's estimate of the state at t (after fusing this sample's readings)
  /// minus the true state, heading wrapped; NaN for a controller without an estimator.
  Vec8 estimate_error = Vec8::Constant(std::numeric_limits<double>::quiet_NaN());
};

/// Why and when a closed loop stopped early.
struct PlantFailure {
  double t = 0.0;       ///< time of the last finite state, s
  std::string reason;   ///< one line, e.g. "the plant's state is not finite at t = ..."
};

/// A thruster fault as the closed loop saw it.
struct ThrusterFaultRecord {
  std::string name;
  Eigen::Index thruster = 0;      ///< index in the layout
  double time = 0.0;              ///< s, when the thruster lost thrust
  double efficiency = 0.0;
  double detect_after = 0.0;      ///< s
  std::optional<double> detected_at;  ///< s, the sample at which allocator and controller were told
};

/// What the thrusters did (thruster-level actuation only; empty otherwise).
struct ActuationLog {
  ActuationMode mode = ActuationMode::kWrenchBox;
  std::vector<std::string> names;   ///< the plant's thrusters, in layout order
  Eigen::VectorXd lower, upper;     ///< their limits (-max_reverse, max_forward), N
  /// Per logged sample (same order as ClosedLoopResult::samples), names.size() values each:
  /// the thrust commanded at t (held until t + Ts) and the thrust delivered at t, N.
  std::vector<double> commanded, delivered;
  int allocation_counts[kAllocationStatusCount] = {};  ///< indexed by AllocationStatus (exact, saturated, failed)
  std::vector<ThrusterFaultRecord> faults;
  [[nodiscard]] bool active() const noexcept { return !names.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return names.size(); }
  [[nodiscard]] int count(AllocationStatus s) const noexcept { return allocation_counts[static_cast<int>(s)]; }
};

struct ClosedLoopResult {
  std::vector<LoggedSample> samples;   ///< one per controller sample, plus the final state
  int status_counts[kStepStatusCount] = {};  ///< indexed by StepStatus
  int relinearisations = 0;                     ///< samples whose step re-linearised its model (MPC)
  /// MPC, SaturationPriority's lexicographic stage: samples that held some outputs first
  /// (StepInfo::held_outputs != 0), and samples whose stage failed (the single QP applied).
  int priority_held_samples = 0;
  int priority_failures = 0;
  int sensor_fault_samples = 0;                 ///< samples with any scripted sensor fault
  int sensor_fault_samples_by_output[kDof] = {};  ///< [xi eta zeta psi]
  std::optional<PlantFailure> plant_failure;    ///< set when the plant diverged (run cut short)
  int plant_substeps_max = 1;                   ///< most RK4 sub-steps the plant took in one dt
  ActuationLog actuation;                       ///< thruster-level actuation: per-thruster log
  /// What the controller's estimator did with each sensor's readings (model-based controllers).
  std::optional<std::array<SensorCounts, kSensorKinds>> estimator_counts;
  double solve_time_mean_s = 0.0;
  double solve_time_max_s = 0.0;
  /// Wall time of the controller per sample: its step() and the prepare() before it
  /// (Controller::prepare, ClosedLoopOptions::prepare), s.
  double step_time_mean_s = 0.0;
  double step_time_median_s = 0.0;  ///< the typical sample (the upper median), against which max is an outlier
  double step_time_max_s = 0.0;
  /// Wall time of step() alone, from measurement to command (the latency), s.
  double feedback_time_mean_s = 0.0;
  double feedback_time_median_s = 0.0;
  double feedback_time_max_s = 0.0;
  [[nodiscard]] int count(StepStatus s) const noexcept { return status_counts[static_cast<int>(s)]; }
  /// Samples whose status was not usable() (the plant was given the held command).
  [[nodiscard]] int unusable_steps() const noexcept {
    int n = 0;
    for (int s = 0; s < kStepStatusCount; ++s) n += usable(static_cast<StepStatus>(s)) ? 0 : status_counts[s];
    return n;
  }
};

/// Called after each sample with (t, duration) so long runs can show progress.
using ProgressCallback = std::function<void(double, double)>;
/// Called after each controller step with the measurement it saw and its result, before the
/// plant moves on (e.g. to record the MPC's QP of that sample).
using SampleCallback = std::function<void(const Measurement&, const StepResult&, const Controller&)>;

struct ClosedLoopOptions {
  ProgressCallback progress;
  SampleCallback on_sample;
  /// Must be thruster-level exactly when the plant is (PlantSettings::thruster_level).
  ActuationSettings actuation;
  /// The allocator's layout (the controllers' vehicle's; same thruster names as the plant's);
  /// empty: the plant's.
  ThrusterLayout allocation_layout;
  /// Call Controller::prepare() between the samples (after each step() but the last, and
  /// before the first), as a real-time loop would while it waits for the next measurement. The
  /// run is the same either way; only where the time is spent differs.
  bool prepare = true;
  /// Before the first sample, let the controller warm up (Controller::warm_up: a copy of it runs
  /// its real-time path on the initial, noise-free measurement and reference), so that the first
  /// sample's step_time is not that of code run for the first time. The run is the same either
  /// way: the controller itself is untouched, and the plant's noise is not drawn.
  bool warm_up = true;
};

/// Largest number of samples one closed loop logs (about 0.4 kB each: 2e6 samples ~ 0.9 GB).
inline constexpr double kMaxLoggedSamples = 2e6;
/// Largest number of plant integration steps one closed loop makes (hours of CPU beyond).
inline constexpr double kMaxPlantSteps = 2e9;

/// Throws SettingError before anything is allocated when a run of `duration` at sample time Ts
/// and plant step dt would log more than kMaxLoggedSamples or step the plant more than
/// kMaxPlantSteps times; the message names the keys (duration, sample_time, plant.dt).
void check_run_size(double duration, double Ts, double dt);

/// Runs floor(duration / Ts) samples from the plant's present state and time (check_run_size first).
/// Throws SettingError ("actuation.mode") when options.actuation and the plant disagree about
/// thruster-level actuation, ("plant.vehicle") when the allocator's layout has other thrusters.
ClosedLoopResult run_closed_loop(Plant& plant, Controller& controller, const ReferenceSchedule& reference,
                                 double duration, const ClosedLoopOptions& options = {});

}  // namespace uuvmpc
