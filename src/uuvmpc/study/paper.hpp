#pragma once
// The paper's three simulations (depth, heading, hovering: its Tables 1-3 and Figs. 3-5), the
// values it publishes for its MPC, and the tables that put every controller beside them.
#include <functional>
#include <string>
#include <vector>

#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {

/// What the paper publishes for one output of one experiment (MPC only).
struct PublishedMetrics {
  int output = 0;  ///< index into [xi eta zeta psi]
  double overshoot_pct, rise_s, settling_s, steady_state_error_pct;
};

struct PaperExperiment {
  std::string scenario;  ///< scenario name (the file scenarios/<name>.toml)
  std::string title;     ///< "Table 1. Depth control (0 -> 1 m)"
  std::string figure;    ///< base name of its figures, "fig3-depth"
  std::vector<PublishedMetrics> published;
};

/// Depth (Table 1), heading (Table 2), hovering (Table 3).
const std::vector<PaperExperiment>& paper_experiments();

/// One experiment's Markdown table: each evaluated output of each result, then the paper's row.
std::string paper_table_markdown(const PaperExperiment& experiment, const std::vector<ExperimentResult>& results);

/// The controllers of the paper's tables: its MPC and the three baselines (docs/results.md; the
/// nonlinear MPC "nmpc" is compared with the MPC apart, docs/nmpc.md).
inline const std::vector<std::string> kPaperControllerNames = {"mpc", "pid", "fuzzy-pid", "lqr"};

/// The paper's experiments run with each of kPaperControllerNames.
struct PaperResults {
  std::vector<Scenario> scenarios;                   ///< one per paper_experiments() entry
  std::vector<std::vector<ExperimentResult>> runs;   ///< [experiment][controller], kPaperControllerNames order
  /// Tables 1-3 in Markdown, each followed by a blank line.
  [[nodiscard]] std::string tables_markdown() const;
  [[nodiscard]] std::size_t total_violations() const;
};

/// Gives the progress callback of one run from its label ("depth / mpc"); may return empty.
using ProgressFactory = std::function<ProgressCallback(const std::string&)>;

/// Runs every paper experiment (its scenario, in paper_experiments() order) with every
/// controller of kPaperControllerNames. Throws std::invalid_argument when the number of scenarios
/// is not that of the experiments, SettingError for settings a controller rejects.
PaperResults run_paper(std::vector<Scenario> scenarios, const ProgressFactory& progress = {});

}  // namespace uuvmpc
