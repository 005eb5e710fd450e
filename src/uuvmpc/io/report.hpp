#pragma once
// What the experiments write: metrics as JSON (metrics.json) and as a text table, the trajectory
// for trajectory.csv, and the QP study's JSON and table.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/study/experiment.hpp"
#include "uuvmpc/study/paper.hpp"
#include "uuvmpc/study/qp_study.hpp"
#include "uuvmpc/study/review.hpp"

namespace uuvmpc::io {

/// The logged samples of a closed loop as trajectory rows.
std::vector<TrajectorySample> trajectory_samples(const ClosedLoopResult& loop);
/// RMS over the run of the controller's estimate minus the true state [u v w r xi eta zeta psi]
/// (heading wrapped); NaN for a controller without an estimator.
Vec8 estimate_rms_error(const ClosedLoopResult& loop);

/// `uuvmpc review --json`: closed_loop {max_pole_magnitude, stable, poles [[re, im], ...]},
/// thrust_noise_std {Tx Ty Tz Mz} (N, N m), thrust_noise_fraction_of_range, output_noise_std,
/// margins per DOF, the MPC's QP and horizon figures, warnings.
nlohmann::json review_to_json(const ReviewResult& r);
/// The same as text for the terminal.
std::string format_review(const ReviewResult& r);
/// The step-metric definitions (step_metric_definitions) to print beside these runs' tables,
/// with the settling band every scored output used: its metrics.band half-width (m, deg), or
/// the relative default. The common settings are the first run's.
std::vector<std::string> metric_definitions(const std::vector<const ExperimentResult*>& runs);
std::vector<std::string> metric_definitions(const ExperimentResult& r);
/// Every run of the paper.
std::vector<std::string> metric_definitions(const PaperResults& paper);

/// One step of a leg as metrics.json's legs[].steps[] holds it (units of the output: m, rad).
nlohmann::json leg_step_json(const OutputMetrics& o);
/// An event as metrics.json's disturbances.events[] describes it (time_s, end_s, kind, description).
nlohmann::json event_json(const DisturbanceEvent& e);
/// Its rejection per output (metrics.json's disturbances.events[].outputs).
nlohmann::json event_outputs_json(const EventMetrics& e);
/// The "units" note of the disturbance metrics in the json files.
extern const char* const kDisturbanceUnits;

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

/// report.md of `uuvmpc paper`: what was run, Tables 1-3, the metric definitions, and the
/// figures that were drawn (base names) or, when there are none, `figures_note`.
std::string paper_report_markdown(const PaperResults& paper, const std::vector<std::string>& figures,
                                  const std::string& figures_note);
/// results.json of `uuvmpc paper`: metrics.json of every run, by scenario and controller.
nlohmann::json paper_results_json(const PaperResults& paper);

/// qp-study.json: settings, manoeuvres, the exact reference's quality and one entry per
/// configuration (with its figures on the QPs with an active constraint).
nlohmann::json qp_study_to_json(const QpStudyResult& r);
/// The text report of the QP study (what `uuvmpc qp-study` prints).
std::string format_qp_study(const QpStudyResult& r, const nlohmann::json& j);

}  // namespace uuvmpc::io
