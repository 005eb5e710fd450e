#pragma once
// One experiment: a scenario run with one controller, and its metrics (docs/metrics.md).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "uuvmpc/analysis/step_metrics.hpp"
#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/io/scenario_file.hpp"

namespace uuvmpc::io {

struct OutputMetrics {
  int output = 0;        ///< index into [xi eta zeta psi]
  double step_time = 0;  ///< s
  double y0 = 0, y_ref = 0;
  StepMetrics m;
};

struct DofMetrics {
  double peak_thrust = 0;     ///< max |delivered thrust|, N or N*m
  double effort = 0;          ///< integral of |delivered thrust| dt
  double max_command_rate = 0;///< max |command change| / Ts
  std::size_t limit_violations = 0;  ///< samples with delivered or commanded thrust beyond the limits
};

struct ExperimentResult {
  std::string scenario, controller;
  ClosedLoopResult loop;
  std::vector<OutputMetrics> outputs;
  DofMetrics dof[4];
  StepMetricsSettings metric_settings;
  [[nodiscard]] std::size_t total_violations() const noexcept;
  [[nodiscard]] std::vector<TrajectorySample> trajectory() const;
};

/// Runs `controller` ("mpc", "pid", "fuzzy-pid", "lqr") on the scenario.
ExperimentResult run_experiment(const Scenario& scenario, const std::string& controller,
                                const ProgressCallback& progress = {});

nlohmann::json experiment_to_json(const ExperimentResult& r);

/// The metrics table as text (one row per evaluated output, then thrust per DOF).
std::string format_metrics_table(const ExperimentResult& r);

/// Human-readable output value in the table's units (deg for psi).
double display_value(int output, double value);
const char* display_unit(int output);

}  // namespace uuvmpc::io
