#pragma once
// A scenario: one experiment that any controller can run (the in-memory form of a scenario file;
// io/scenario_file.hpp reads it). Everything SI with radians.
#include <array>
#include <optional>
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

/// The controllers a scenario can be run with.
enum class ControllerKind { kMpc, kPid, kFuzzyPid, kLqr };

/// Their names as in files and on the command line.
inline constexpr std::array<ChoiceName<ControllerKind>, 4> kControllerKindNames = {{
    {"mpc", ControllerKind::kMpc},
    {"pid", ControllerKind::kPid},
    {"fuzzy-pid", ControllerKind::kFuzzyPid},
    {"lqr", ControllerKind::kLqr},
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
/// (a TOML bare key may hold either; the files have always used "fuzzy_pid").
[[nodiscard]] constexpr const char* settings_table(ControllerKind kind) noexcept {
  switch (kind) {
    case ControllerKind::kMpc: return "mpc";
    case ControllerKind::kPid: return "pid";
    case ControllerKind::kFuzzyPid: return "fuzzy_pid";
    case ControllerKind::kLqr: return "lqr";
  }
  return "?";
}

struct Scenario {
  std::string file;          ///< where it was read from ("" when built in code)
  std::string name;
  std::string description;
  std::string vehicle_file;  ///< resolved path ("" when built in code)
  Vehicle vehicle;           ///< the controllers' model (and the plant's unless plant_vehicle is set)
  /// The plant's own vehicle ([plant] vehicle = "..."), before plant.scale; none: `vehicle`.
  std::optional<Vehicle> plant_vehicle;
  std::string plant_vehicle_file;  ///< resolved path of plant_vehicle ("" when none)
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
