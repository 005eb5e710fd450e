// `uuvmpc run` (one scenario, one controller) and `uuvmpc paper` (the paper's three experiments
// with every controller, Tables 1-3 beside the published values, and a Markdown report).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <map>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/app/data_dir.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/plots.hpp"
#include "uuvmpc/io/paper_report.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"
#include "uuvmpc/study/paper.hpp"

namespace uuvmpc::app {
namespace fs = std::filesystem;
namespace {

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

struct Written {
  std::string csv;
  bool figures = false;
};

/// Writes trajectory.csv, metrics.json and (if gnuplot is there) the two figures of one run.
Written write_run(const Scenario& sc, const ExperimentResult& r, const std::string& dir, bool plots,
                  const FigureWindow& window) {
  io::ensure_directory(dir);
  Written w;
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

/// The scenario files of a folder by their `name` key (files that are no scenario are skipped).
std::map<std::string, std::string> scenarios_by_name(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw io::ConfigError(fmt::format("{}: not a folder", dir));
  std::map<std::string, std::string> by_name;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".toml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    toml::table t;
    try {
      t = io::parse_toml_file(f.string());
    } catch (const io::ConfigError&) {
      continue;  // not ours to judge here; a scenario the paper needs is reported below
    }
    if (auto name = t["name"].value<std::string>()) by_name.emplace(*name, f.string());
  }
  return by_name;
}

}  // namespace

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

void add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Run one scenario with one controller: metrics table, trajectory, figures");
  struct Options {
    std::string scenario, controller, out, window;
    bool no_plots = false;
    ScenarioOptions scenario_options;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("SCENARIO", o->scenario, "scenario file (TOML), e.g. scenarios/depth.toml")->required();
  add_scenario_options(*cmd, o->scenario_options);
  cmd->add_option("--controller", o->controller, "mpc | pid | fuzzy-pid | lqr (default: the scenario's)")
      ->check(CLI::IsMember(kControllerNames));
  cmd->add_option("--out", o->out, "output directory (default results/<scenario>-<controller>)");
  cmd->add_flag("--no-plots", o->no_plots, "do not draw figures");
  cmd->add_option("--window", o->window, kWindowHelp);
  cmd->callback([o] {
    const Scenario sc = io::load_scenario(o->scenario, scenario_overrides(o->scenario_options));
    const auto window_option = parse_window_option(o->window, sc);
    const std::string controller = o->controller.empty() ? sc.controller : o->controller;
    const std::string dir = o->out.empty() ? fmt::format("results/{}-{}", sc.name, controller) : o->out;
    const ExperimentResult r = run_scenario(sc, controller);
    const std::string note = plots_note(!o->no_plots);
    const FigureWindow window = figure_window(sc, {r}, window_option);
    const Written w = write_run(sc, r, dir, note.empty(), window);
    fmt::print("{}", io::format_metrics_table(r));
    for (const std::string& d : io::metric_definitions(r)) fmt::print("  {}\n", d);
    fmt::print("wrote {}/trajectory.csv, {}/metrics.json{}\n", dir, dir,
               w.figures ? fmt::format(", {}/outputs.png, {}/thrust.png (t = {:g} to {:g} s, {})", dir, dir,
                                       window.begin, window.end, window.source)
                         : std::string());
    if (!note.empty()) fmt::print("{}\n", note);
    if (note.empty() && !w.figures) fmt::print("figures: gnuplot failed; the data files are complete\n");
    for (const std::string& warning : io::experiment_warnings(r)) fmt::print("WARNING: {}\n", warning);
  });
}

std::filesystem::path scenario_dir() { return data_dir() / "scenarios"; }

void add_paper_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "paper", "Reproduce the paper: depth, heading and hover with every controller, Tables 1-3 and a report");
  struct Options {
    std::string out = "results/paper", scenarios;  // default: data_dir() / "scenarios", when the command runs
    bool no_plots = false;
    ScenarioOptions scenario_options;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--scenarios", o->scenarios, "folder with the scenarios named depth, heading and hover "
                  "(found by their `name`; default: the data folder's scenarios/: $UUVMPC_DATA_DIR or "
                  "<bin>/../share/uuvmpc)");
  add_scenario_options(*cmd, o->scenario_options);
  cmd->add_flag("--no-plots", o->no_plots, "do not draw figures");
  cmd->callback([o] {
    if (o->scenarios.empty()) o->scenarios = scenario_dir().string();
    const toml::table overrides = scenario_overrides(o->scenario_options);
    const std::map<std::string, std::string> files = scenarios_by_name(o->scenarios);
    std::vector<Scenario> scenarios;
    for (const PaperExperiment& e : paper_experiments()) {
      const auto f = files.find(e.scenario);
      if (f == files.end()) {
        throw io::ConfigError(fmt::format("{}: no scenario file with name = \"{}\" (the paper needs depth, "
                                          "heading and hover)", o->scenarios, e.scenario));
      }
      scenarios.push_back(io::load_scenario(f->second, overrides));
    }
    PaperResults paper;
    try {
      paper = run_paper(std::move(scenarios), terminal_progress);
    } catch (const SettingError& e) {
      throw io::ConfigError(fmt::format("{}: {}", o->scenarios, e.what()));
    }
    io::ensure_directory(o->out);
    const std::string note = plots_note(!o->no_plots);
    std::vector<std::string> figures;
    for (std::size_t e = 0; e < paper.scenarios.size(); ++e) {
      const PaperExperiment& experiment = paper_experiments()[e];
      const Scenario& sc = paper.scenarios[e];
      std::vector<io::Curve> curves;
      for (const ExperimentResult& r : paper.runs[e]) {
        const Written w = write_run(sc, r, (fs::path(o->out) / sc.name / r.controller).string(), note.empty(),
                                    figure_window(sc, {r}, std::nullopt));
        curves.push_back({r.controller, w.csv});
      }
      if (note.empty()) {
        const std::string png = (fs::path(o->out) / (experiment.figure + ".png")).string();
        const std::string tpng = (fs::path(o->out) / (experiment.figure + "-thrust.png")).string();
        const FigureWindow window = figure_window(sc, paper.runs[e], std::nullopt);
        const io::TimeAxis axis(window.begin, window.end);
        if (io::plot_outputs(png, fmt::format("{}: every controller", sc.name), curves, sc.evaluated_outputs, axis) &&
            io::plot_thrusts(tpng, fmt::format("{}: thrust", sc.name), curves, sc.vehicle.thrusters, axis)) {
          figures.push_back(experiment.figure);
        }
      }
    }
    const std::string tables = paper.tables_markdown();
    fmt::print("{}", tables);
    fmt::print("Definitions:\n");
    for (const std::string& d : io::metric_definitions(paper)) fmt::print("- {}\n", d);
    io::write_text_file((fs::path(o->out) / "report.md").string(),
                        io::paper_report_markdown(paper, figures, note.empty() ? "Figures: gnuplot failed." : note));
    io::write_text_file((fs::path(o->out) / "tables.md").string(), tables);
    io::write_json_file((fs::path(o->out) / "results.json").string(), io::paper_results_json(paper));
    fmt::print("wrote {}/report.md, tables.md, results.json and one folder per run{}\n", o->out,
               figures.empty() ? "" : ", with figures");
    const std::size_t violations = paper.total_violations();
    if (!note.empty()) fmt::print("{}\n", note);
    if (violations > 0) fmt::print("WARNING: {} thrust-limit violations\n", violations);
  });
}

}  // namespace uuvmpc::app
