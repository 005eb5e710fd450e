// `uuvmpc run`: one scenario with one controller (metrics table, trajectory, figures).
#include <filesystem>
#include <memory>
#include <string>

#include <fmt/core.h>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/app/data_dir.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc::app {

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
  cmd->add_option("--controller", o->controller, "mpc | pid | fuzzy-pid | lqr | nmpc (default: the scenario's)")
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
    const RunFiles w = write_run(sc, r, dir, note.empty(), window);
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

}  // namespace uuvmpc::app
