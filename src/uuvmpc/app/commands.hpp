#pragma once
// Sub-commands of the uuvmpc command line. Each add_* registers its sub-command and options;
// the callbacks throw UsageError or io::ConfigError for bad input, which main() reports as one
// line on stderr with exit status 2.
#include <array>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <toml++/toml.h>

#include "uuvmpc/model/types.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc::app {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses "a,b,c,..." into exactly n finite numbers; `what` names the option in errors
/// (number_lists.cpp).
std::vector<double> parse_numbers(const std::string& text, std::size_t n, const std::string& what);
Vec4 parse_vec4(const std::string& text, const std::string& what);

/// Options every scenario-running sub-command (run, compare, paper) shares: `--set key=value`
/// (repeatable; io::add_override) and `--vehicle FILE` (replaces the scenario's vehicle; relative
/// to the working directory).
struct ScenarioOptions {
  std::vector<std::string> set;
  std::string vehicle;
};
void add_scenario_options(CLI::App& cmd, ScenarioOptions& o);
/// The overrides the options give (the vehicle as an absolute path).
toml::table scenario_overrides(const ScenarioOptions& o);

/// The folder of the shipped scenario files.
std::filesystem::path scenario_dir();

void add_vehicle_command(CLI::App& app);
void add_model_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_qp_command(CLI::App& app);
void add_qp_study_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_paper_command(CLI::App& app);
void add_campaign_command(CLI::App& app);
void add_allocate_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_review_command(CLI::App& app);

// Shared by run, compare and paper (scenario_runs.cpp).
/// Progress of a run on stderr under `label`: redrawn on a terminal, every 10 % after 5 s off one.
ProgressCallback terminal_progress(const std::string& label);
/// Runs one experiment with terminal progress; settings a controller rejects are reported
/// against the scenario file (io::ConfigError).
ExperimentResult run_scenario(const Scenario& sc, const std::string& controller);
/// "" when figures are to be drawn, else the note saying why not.
std::string plots_note(bool requested);
/// The figures' time axis: `--window T0,T1`, else the scenario's [plots] window, else from 0 to
/// figure_end_time(); `source` says which ("--window", "plots.window", "default").
struct FigureWindow {
  double begin = 0.0, end = 0.0;
  std::string source = "default";
};
/// Parses and checks `--window` against the scenario (UsageError naming --window and the allowed
/// range); empty text: none.
std::optional<std::array<double, 2>> parse_window_option(const std::string& text, const Scenario& sc);
FigureWindow figure_window(const Scenario& sc, const std::vector<ExperimentResult>& results,
                           const std::optional<std::array<double, 2>>& option);
/// What write_run wrote: the trajectory file, and whether the figures were drawn.
struct RunFiles {
  std::string csv;
  bool figures = false;
};
/// Writes trajectory.csv, metrics.json and (`plots`, gnuplot) the two figures of one run to `dir`.
RunFiles write_run(const Scenario& sc, const ExperimentResult& r, const std::string& dir, bool plots,
                  const FigureWindow& window);
/// The help text of --window.
inline constexpr const char* kWindowHelp =
    "time axis of the figures, T0,T1 in s (0 <= T0 < T1 <= duration; overrides [plots] window; default: 0 to a "
    "margin after the last event has settled, the whole run when a disturbance comes later)";

/// compare's table: one row per run (tracking errors and IAE, cross-track, effort, total variation,
/// steps not ok, and last the controller's wall time per sample).
std::string comparison_table_markdown(const Scenario& sc, const std::vector<ExperimentResult>& results);

}  // namespace uuvmpc::app
