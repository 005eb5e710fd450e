#pragma once
// What an experiment writes: its metrics as JSON (metrics.json) and as a text table, and the
// trajectory for trajectory.csv. The paper's, the QP study's and review's reports are in
// paper_report.hpp, qp_study_report.hpp and review_report.hpp.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc::io {

/// The logged samples of a closed loop as trajectory rows.
std::vector<TrajectorySample> trajectory_samples(const ClosedLoopResult& loop);
/// RMS over the run of the controller's estimate minus the true state [u v w r xi eta zeta psi]
/// (heading wrapped); NaN for a controller without an estimator.
Vec8 estimate_rms_error(const ClosedLoopResult& loop);

/// The step-metric definitions (step_metric_definitions) to print beside these runs' tables,
/// with the settling band every scored output used: its metrics.band half-width (m, deg), or
/// the relative default. The common settings are the first run's.
std::vector<std::string> metric_definitions(const std::vector<const ExperimentResult*>& runs);
std::vector<std::string> metric_definitions(const ExperimentResult& r);

/// One step of a leg as metrics.json's legs[].steps[] holds it (units of the output: m, rad).
nlohmann::json leg_step_json(const OutputMetrics& o);
/// An event as metrics.json's disturbances.events[] describes it (time_s, end_s, kind, description).
nlohmann::json event_json(const DisturbanceEvent& e);
/// Its rejection per output (metrics.json's disturbances.events[].outputs).
nlohmann::json event_outputs_json(const EventMetrics& e);
/// The "units" note of the disturbance metrics in the json files.
extern const char* const kDisturbanceUnits;

/// metrics.json's "settings": what the run used, in a scenario file's keys and units (a table per
/// controller as its file table: mpc, pid, fuzzy_pid, lqr; plant, disturbance, sensors,
/// actuation; duration, sample_time and initial), so the run can be repeated from its record.
/// The controller's table holds its resolved settings (defaults and fitted weights filled in).
nlohmann::json run_settings_json(const RunSettings& s);

/// metrics.json; its "warnings" array holds experiment_warnings(r) (empty for a healthy run).
nlohmann::json experiment_to_json(const ExperimentResult& r);

/// Warnings about a run, one line each, without a "WARNING:" prefix: when numerical_error and
/// qp_fallback together are the status of most (more than half of the) steps, the controller's
/// own optimiser did not deliver the commands; also thrust-limit violations.
std::vector<std::string> experiment_warnings(const ExperimentResult& r);

/// The metrics table as text (one row per evaluated output, then thrust per DOF).
std::string format_metrics_table(const ExperimentResult& r);

/// One row per leg (kind, time span, rms and max tracking error, cross-track error).
std::string format_legs_table(const ExperimentResult& r);

/// Human-readable output value in the table's units (deg for psi).
double display_value(int output, double value);
const char* display_unit(int output);



}  // namespace uuvmpc::io
