#pragma once
// The settings a controller ran with, as it resolved them: the defaults taken from the vehicle's
// rules (control/default_tuning.hpp), the output weights fitted to the noise budget, the preview
// times fitted, the PID's navigation "auto" decided. Written to metrics.json ("settings") so a
// run can be repeated from its own record.
#include <optional>
#include <string>
#include <variant>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/fuzzy_pid.hpp"
#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/control/pid.hpp"
#include "uuvmpc/control/thruster_mpc.hpp"

namespace uuvmpc {

struct ControllerSettingsRecord {
  /// The scenario file's table of these settings: "mpc" (also the thruster-level MPC), "pid",
  /// "fuzzy_pid", "lqr"; "" for a controller of another type (a user's own).
  std::string table;
  double sample_time = 0.0;  ///< s
  std::variant<std::monostate, MpcSettings, ThrusterMpcSettings, PidSettings, FuzzyPidSettings, LqrSettings> settings;
  /// The settings of the estimator the controller reads (Controller::state_estimator(): the
  /// model-based controllers' and the PID's navigation filter); none when it reads the raw readings.
  std::optional<EstimatorSettings> estimator;
};

/// The record of `c` (the resolved settings its settings() returns).
ControllerSettingsRecord controller_settings_record(const Controller& c);

}  // namespace uuvmpc
