// What the scenario-running sub-commands (run, compare, paper) share: terminal progress, one
// run's output folder, the --set / --vehicle options and the figures' time axis.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include <fmt/core.h>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/io/plots.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc::app {
namespace fs = std::filesystem;

/// Progress on stderr, so that stdout and pipes stay clean: on a terminal a line redrawn at every
/// percent; off a terminal (a log, CI) one line per 10 % once the run has taken 5 s of wall time,
/// so short runs print nothing and long ones (e.g. duration = 1e6 s) show they are alive.
ProgressCallback terminal_progress(const std::string& label) {
  if (!isatty(fileno(stderr))) {
    return [label, last = 0, start = std::chrono::steady_clock::now()](double t, double duration) mutable {
      const int tenth = static_cast<int>(10.0 * t / duration);
      if (tenth <= last) return;
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (wall < 5.0) return;
      last = tenth;
      fmt::print(stderr, "uuvmpc: {}: {} % (t = {:.0f} of {:.0f} s, {:.0f} s so far)\n", label, 10 * tenth, t,
                 duration, wall);
      std::fflush(stderr);
    };
  }
  return [label, last = -1](double t, double duration) mutable {
    const int pct = static_cast<int>(100.0 * t / duration);
    if (pct == last) return;
    last = pct;
    fmt::print(stderr, "\r  {:<28} {:3d} %  (t = {:.0f} / {:.0f} s)", label, pct, t, duration);
    if (pct >= 100) fmt::print(stderr, "\r{:70}\r", "");
    std::fflush(stderr);
  };
}

/// Writes trajectory.csv, metrics.json and (if gnuplot is there) the two figures of one run.
RunFiles write_run(const Scenario& sc, const ExperimentResult& r, const std::string& dir, bool plots,
                  const FigureWindow& window) {
  io::ensure_directory(dir);
  RunFiles w;
  w.csv = (fs::path(dir) / "trajectory.csv").string();
  io::write_trajectory_csv(w.csv, io::trajectory_samples(r.loop), true, r.loop.actuation.names);
  io::write_json_file((fs::path(dir) / "metrics.json").string(), io::experiment_to_json(r));
  if (plots) {
    std::vector<int> outs = sc.evaluated_outputs.empty() ? std::vector<int>{0, 1, 2, 3} : sc.evaluated_outputs;
    const std::vector<io::Curve> curve{{r.controller, w.csv}};
    const io::TimeAxis axis(window.begin, window.end);
    w.figures = io::plot_outputs((fs::path(dir) / "outputs.png").string(), fmt::format("{}: {}", sc.name, r.controller),
                                 curve, outs, axis) &&
                io::plot_thrusts((fs::path(dir) / "thrust.png").string(),
                                 fmt::format("{}: {} thrust", sc.name, r.controller), curve, sc.vehicle.thrusters, axis);
  }
  return w;
}

ExperimentResult run_scenario(const Scenario& sc, const std::string& controller) {
  ClosedLoopOptions options;
  options.progress = terminal_progress(sc.name + " / " + controller);
  try {
    return run_experiment(sc, controller, options);
  } catch (const SettingError& e) {
    throw io::ConfigError(fmt::format("{}: {}", sc.file, e.what()));
  }
}

std::optional<std::array<double, 2>> parse_window_option(const std::string& text, const Scenario& sc) {
  if (text.empty()) return std::nullopt;
  const std::vector<double> w = parse_numbers(text, 2, "--window");
  if (const std::string p = figure_window_problem(w[0], w[1], sc.duration); !p.empty()) {
    throw UsageError(fmt::format("--window T0,T1: {}", p));
  }
  return std::array<double, 2>{w[0], w[1]};
}

FigureWindow figure_window(const Scenario& sc, const std::vector<ExperimentResult>& results,
                           const std::optional<std::array<double, 2>>& option) {
  if (option) return {(*option)[0], (*option)[1], "--window"};
  if (sc.plot_window) return {(*sc.plot_window)[0], (*sc.plot_window)[1], "plots.window"};
  return {0.0, figure_end_time(sc, results), "default"};
}

std::string plots_note(bool requested) {
  if (!requested) return "figures: skipped (--no-plots)";
  if (!io::gnuplot_available()) return "figures: skipped, gnuplot is not installed (apt-get install gnuplot-nox)";
  return "";
}

void add_scenario_options(CLI::App& cmd, ScenarioOptions& o) {
  cmd.add_option("--set", o.set, "override a scenario key: --set mpc.Np=60 (dotted TOML key, TOML value; repeatable)")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd.add_option("--vehicle", o.vehicle, "vehicle file replacing the scenario's");
}

toml::table scenario_overrides(const ScenarioOptions& o) {
  toml::table t = io::parse_overrides(o.set);
  if (!o.vehicle.empty()) t.insert_or_assign("vehicle", fs::absolute(o.vehicle).lexically_normal().string());
  return t;
}

}  // namespace uuvmpc::app
