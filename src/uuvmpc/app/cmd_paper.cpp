// `uuvmpc paper`: the paper's three experiments with its MPC and the three baselines, Tables 1-3
// beside the published values, and a Markdown report.
#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/io/paper_report.hpp"
#include "uuvmpc/io/plots.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"
#include "uuvmpc/study/paper.hpp"

namespace uuvmpc::app {
namespace fs = std::filesystem;
namespace {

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

void add_paper_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "paper", "Reproduce the paper: depth, heading and hover with the MPC and the baselines, Tables 1-3 and a report");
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
        const RunFiles w = write_run(sc, r, (fs::path(o->out) / sc.name / r.controller).string(), note.empty(),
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
