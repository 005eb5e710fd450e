#pragma once
// Scenario files (TOML, scenarios/): one experiment that any controller can run.
//
//   name, description
//   vehicle = "../vehicles/jiaolong.toml"      path relative to the scenario file
//   duration = 120.0                            s
//   sample_time = 0.5                           s, the controller's (every controller)
//   controller = "mpc"                          default for `uuvmpc run`: mpc | pid | fuzzy-pid | lqr
//   [initial]   position = [xi, eta, zeta, psi_deg], velocity = [u, v, w, r_deg_per_s]
//   [reference] initial = [xi, eta, zeta, psi_deg] (default: the initial position)
//               [[reference.step]] time = s, value = [xi, eta, zeta, psi_deg]
//   [plant]     dt = 0.01, thruster_lag = true, saturate = true
//   [disturbance] current = [m/s earth frame], current_after = [...], current_step_time = s,
//               noise_std = [m, m, m, deg], seed = 1
//               [disturbance.fault] dof = "surge"|"sway"|"heave"|"yaw", time = s, efficiency = 0..1
//   [metrics]   outputs = ["zeta", ...] (default: the outputs whose reference steps),
//               final_window = s (steady-state error window, default 10 % of the run)
//   [mpc], [mpc.observer], [pid], [fuzzy_pid], [lqr]: controller settings (README, "Scenario file")
// Angles are in degrees in the file (a person reads them) and radians inside.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uuvmpc/control/fuzzy_pid.hpp"
#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/control/pid.hpp"
#include "uuvmpc/sim/closed_loop.hpp"

namespace uuvmpc::io {

inline const std::vector<std::string> kControllerNames = {"mpc", "pid", "fuzzy-pid", "lqr"};

struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  std::string vehicle_file;  ///< resolved path
  Vehicle vehicle;
  double duration = 0.0;
  double sample_time = 0.5;
  std::string controller = "mpc";
  Vec8 initial_state = Vec8::Zero();
  ReferenceSchedule reference;
  PlantSettings plant;
  std::vector<int> evaluated_outputs;  ///< indices into [xi eta zeta psi]
  std::optional<double> final_window_s;
  MpcSettings mpc;
  PidSettings pid;
  FuzzyPidSettings fuzzy_pid;
  LqrSettings lqr;
};

/// Loads and validates a scenario (and its vehicle); throws ConfigError naming file and key.
Scenario load_scenario(const std::string& path);

/// Builds the named controller with the scenario's settings; reset to the initial state.
/// Throws ConfigError (naming the scenario's table) if the settings are rejected.
std::unique_ptr<Controller> make_controller(const std::string& name, const Scenario& scenario,
                                            const VehicleModel& model);

}  // namespace uuvmpc::io
