#pragma once
// Scenario files (TOML, scenarios/): one experiment that any controller can run.
//
//   name, description
//   vehicle = "../vehicles/jiaolong.toml"      path relative to the scenario file
//   duration = 120.0                            s
//   sample_time = 0.5                           s, the controller's (every controller)
//   controller = "mpc"                          default for `uuvmpc run`: mpc | pid | fuzzy-pid | lqr | nmpc
//   [initial]   position = [xi, eta, zeta, psi_deg], velocity = [u, v, w, r_deg_per_s]
//   [reference] initial = [xi, eta, zeta, psi_deg] (default: the initial position)
//               [[reference.step]] time = s, value = [xi, eta, zeta, psi_deg]
//   [plant]     vehicle = "..." (the plant's own vehicle file, relative to the scenario file;
//               default: the scenario's vehicle, which the controllers always use), and
//               PlantSettings::fields: dt = 0.01, thruster_lag = true, saturate = true,
//               [plant.scale] (VehicleScale::fields: added_mass, damping, mass, thruster_lag
//               multipliers, net_buoyancy N added)
//   [disturbance] current = [m/s earth frame], current_after = [...], current_step_time = s,
//               and Disturbances::fields: noise_std = [m, m, m, deg], seed = 1,
//               [disturbance.fault] dof = "surge"|"sway"|"heave"|"yaw", time = s, efficiency = 0..1
//   [metrics]   outputs = ["zeta", ...] (default: the outputs whose reference steps),
//               final_window = s (steady-state error window, default 10 % of the run)
//   [plots]     window = [T0, T1] (s, the figures' time axis; 0 <= T0 < T1 <= duration)
//   [sensors.*] position, depth, heading, dvl, gyro (SensorSuite::fields; the vehicle file's
//               overridden key by key), [estimator] (EstimatorSettings::fields): the one estimator
//   [mpc] (with [mpc.hildreth], [mpc.active_set]), [pid], [fuzzy_pid]
//               (with [fuzzy_pid.pid]), [lqr]: the controllers' settings,
//               keys and ranges as their settings structs describe them (MpcSettings::fields, ...).
// Angles are in degrees in the file (a person reads them) and radians inside.
//
// The reader walks Scenario::fields from the root (config_reader.hpp, walk_settings): every key
// with its type and range, unknown keys refused; then it loads the vehicle and trajectory files
// the tree names, derives the defaults that follow other keys (Scenario::derive_defaults) and
// checks the rules between keys (Scenario::validate), errors naming the file and the dotted key.
#include <memory>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "uuvmpc/study/scenario.hpp"

namespace uuvmpc::io {

/// Loads and validates a scenario (and its vehicle); throws ConfigError naming file and key.
Scenario load_scenario(const std::string& path);

/// The same, with `overrides` set on the scenario the file gives: each key of `overrides` is a
/// dotted scenario key ("mpc.Np", "duration", "plant.dt") and its value replaces (or adds) that
/// key, in the file's units (degrees for angles); an array of tables ([[reference.step]]) is
/// replaced as a whole. The keys are set on the typed tree by the file reader's own walk, so an
/// unknown or out-of-range key is refused as in a file, and what follows the key is derived
/// again (a new vehicle's sensors under the scenario's [sensors]). Throws ConfigError
/// ("f.toml: override 'duration.x': 'duration' is not a table").
Scenario load_scenario(const std::string& path, const toml::table& overrides);

/// A scenario file read once into its typed tree, with the files it names (vehicles, a
/// reference trajectory) read once each: the variants of a campaign's runs are built from a copy
/// of that tree with their overrides set on it, without reading a file or parsing TOML again.
/// load(overrides) is what load_scenario(path, overrides) gives, errors included. Safe to use
/// from several threads at once.
class ScenarioSource {
 public:
  /// Parses and reads the file; throws ConfigError ("no such file", a syntax error). A file that
  /// is no scenario without overrides (a required key missing, a bad value an override replaces)
  /// is kept parsed and read with each load's overrides written into its table.
  explicit ScenarioSource(std::string path);
  [[nodiscard]] Scenario load(const toml::table& overrides) const;
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

  /// The files a scenario names, each read once (errors are not kept: a bad file is read again).
  class Files;

 private:
  std::string path_;
  toml::table table_;                    ///< the parsed file
  std::shared_ptr<const Scenario> base_; ///< its tree with its files read (not derived or checked)
  std::shared_ptr<Files> files_;
};

/// Parses one command-line assignment `key=value` (`--set mpc.Np=60`) into `overrides`: the key
/// is a dotted scenario key, the value a TOML value (`60`, `0.5`, `true`, `[1, 2, 3]`,
/// `"text"`); a bare word such as `active-set` is taken as a string. Throws ConfigError naming
/// the assignment ("--set 'mpc.Np': no '=' ..."). The key itself is checked by load_scenario.
void add_override(toml::table& overrides, const std::string& assignment);
/// add_override for each assignment, in order (a later one replaces an earlier one's key).
toml::table parse_overrides(const std::vector<std::string>& assignments);

}  // namespace uuvmpc::io
