// `uuvmpc run` (one scenario, one controller) and `uuvmpc paper` (the paper's three experiments
// with every controller, Tables 1-3 beside the published values, and a Markdown report).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/app/data_dir.hpp"
#include "uuvmpc/io/experiment.hpp"
#include "uuvmpc/io/plots.hpp"

namespace uuvmpc::app {
namespace fs = std::filesystem;
namespace {

/// Progress on a terminal only (stderr), so logs and pipes stay clean.
ProgressCallback terminal_progress(const std::string& label) {
  if (!isatty(fileno(stderr))) return {};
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
Written write_run(const io::Scenario& sc, const io::ExperimentResult& r, const std::string& dir, bool plots) {
  io::ensure_directory(dir);
  Written w;
  w.csv = (fs::path(dir) / "trajectory.csv").string();
  io::write_trajectory_csv(w.csv, r.trajectory(), true);
  io::write_json_file((fs::path(dir) / "metrics.json").string(), io::experiment_to_json(r));
  if (plots) {
    std::vector<int> outs = sc.evaluated_outputs.empty() ? std::vector<int>{0, 1, 2, 3} : sc.evaluated_outputs;
    const std::vector<io::Curve> curve{{r.controller, w.csv}};
    w.figures = io::plot_outputs((fs::path(dir) / "outputs.png").string(), fmt::format("{}: {}", sc.name, r.controller),
                                 curve, outs) &&
                io::plot_thrusts((fs::path(dir) / "thrust.png").string(),
                                 fmt::format("{}: {} thrust", sc.name, r.controller), curve, sc.vehicle.thrusters);
  }
  return w;
}

std::string plots_note(bool requested) {
  if (!requested) return "figures: skipped (--no-plots)";
  if (!io::gnuplot_available()) return "figures: skipped, gnuplot is not installed (apt-get install gnuplot-nox)";
  return "";
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Run one scenario with one controller: metrics table, trajectory, figures");
  struct Options {
    std::string scenario, controller, out;
    bool no_plots = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("SCENARIO", o->scenario, "scenario file (TOML), e.g. scenarios/depth.toml")->required();
  cmd->add_option("--controller", o->controller, "mpc | pid | fuzzy-pid | lqr (default: the scenario's)")
      ->check(CLI::IsMember(io::kControllerNames));
  cmd->add_option("--out", o->out, "output directory (default results/<scenario>-<controller>)");
  cmd->add_flag("--no-plots", o->no_plots, "do not draw figures");
  cmd->callback([o] {
    const io::Scenario sc = io::load_scenario(o->scenario);
    const std::string controller = o->controller.empty() ? sc.controller : o->controller;
    const std::string dir = o->out.empty() ? fmt::format("results/{}-{}", sc.name, controller) : o->out;
    const io::ExperimentResult r = io::run_experiment(sc, controller, terminal_progress(sc.name + " / " + controller));
    const std::string note = plots_note(!o->no_plots);
    const Written w = write_run(sc, r, dir, note.empty());
    fmt::print("{}", io::format_metrics_table(r));
    for (const std::string& d : step_metric_definitions(r.metric_settings)) fmt::print("  {}\n", d);
    fmt::print("wrote {}/trajectory.csv, {}/metrics.json{}\n", dir, dir,
               w.figures ? fmt::format(", {}/outputs.png, {}/thrust.png", dir, dir) : std::string());
    if (!note.empty()) fmt::print("{}\n", note);
    if (note.empty() && !w.figures) fmt::print("figures: gnuplot failed; the data files are complete\n");
    if (r.total_violations() > 0) fmt::print("WARNING: {} thrust-limit violations\n", r.total_violations());
  });
}

namespace {

struct Published {
  double overshoot, rise, settling, sse;
};

// The paper's Tables 1-3 (MPC only; it publishes no numbers for the baselines).
const std::map<std::string, std::map<int, Published>> kPublished = {
    {"depth", {{2, {3.2, 11, 22, 0}}}},
    {"heading", {{3, {2.8, 39, 60, 0.7}}}},
    {"hover", {{0, {0, 9, 15, 0}}, {1, {0, 11, 14, 0}}, {2, {0.31, 13, 13, 0}}, {3, {0.89, 18, 18, 0}}}},
};

std::string cell(const std::optional<double>& v) { return v ? fmt::format("{:.1f} s", *v) : std::string("never"); }

}  // namespace

void add_paper_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "paper", "Reproduce the paper: depth, heading and hover with every controller, Tables 1-3 and a report");
  struct Options {
    std::string out = "results/paper", scenarios;  // default: data_dir() / "scenarios", when the command runs
    bool no_plots = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--scenarios", o->scenarios, "folder with depth.toml, heading.toml, hover.toml "
                  "(default: the data folder's scenarios/: $UUVMPC_DATA_DIR or <bin>/../share/uuvmpc)");
  cmd->add_flag("--no-plots", o->no_plots, "do not draw figures");
  cmd->callback([o] {
    if (o->scenarios.empty()) o->scenarios = (data_dir() / "scenarios").string();
    const char* names[3] = {"depth", "heading", "hover"};
    const char* titles[3] = {"Table 1. Depth control (0 -> 1 m)", "Table 2. Heading control (0 -> 20 deg)",
                             "Table 3. Hovering control"};
    const char* figs[3] = {"fig3-depth", "fig4-heading", "fig5-hover"};
    std::vector<io::Scenario> scenarios;
    for (const char* n : names) scenarios.push_back(io::load_scenario((fs::path(o->scenarios) / (std::string(n) + ".toml")).string()));
    io::ensure_directory(o->out);
    const std::string note = plots_note(!o->no_plots);
    std::string tables, report;
    nlohmann::json summary = nlohmann::json::object();
    std::vector<std::string> figures;
    std::size_t violations = 0;
    for (int e = 0; e < 3; ++e) {
      const io::Scenario& sc = scenarios[static_cast<std::size_t>(e)];
      std::vector<io::Curve> curves;
      std::vector<io::ExperimentResult> results;
      for (const std::string& c : io::kControllerNames) {
        results.push_back(io::run_experiment(sc, c, terminal_progress(sc.name + " / " + c)));
        const Written w = write_run(sc, results.back(), (fs::path(o->out) / sc.name / c).string(), note.empty());
        curves.push_back({c, w.csv});
        summary[sc.name][c] = io::experiment_to_json(results.back());
        violations += results.back().total_violations();
      }
      std::string t = fmt::format("{}\n\n| controller | output | overshoot | rise | settling | steady-state error | "
                                  "peak thrust (Tx, Ty, Tz, Mz) | violations |\n|---|---|---|---|---|---|---|---|\n",
                                  titles[e]);
      for (const auto& [out, p] : kPublished.at(names[e])) {
        for (const io::ExperimentResult& r : results) {
          for (const io::OutputMetrics& om : r.outputs) {
            if (om.output != out) continue;
            t += fmt::format("| {} | {} | {:.2f} % | {} | {} | {:.2f} % | {:.0f}, {:.0f}, {:.0f}, {:.0f} | {} |\n",
                             r.controller, kOutputNames[out], om.m.overshoot_pct, cell(om.m.rise_time_s),
                             cell(om.m.settling_time_s), om.m.steady_state_error_pct, r.dof[0].peak_thrust,
                             r.dof[1].peak_thrust, r.dof[2].peak_thrust, r.dof[3].peak_thrust, r.total_violations());
          }
        }
        t += fmt::format("| MPC (paper) | {} | {:g} % | {:g} s | {:g} s | {:g} % | | |\n", kOutputNames[out], p.overshoot,
                         p.rise, p.settling, p.sse);
      }
      tables += t + "\n";
      if (note.empty()) {
        std::vector<int> outs = sc.evaluated_outputs;
        const std::string png = (fs::path(o->out) / (std::string(figs[e]) + ".png")).string();
        const std::string tpng = (fs::path(o->out) / (std::string(figs[e]) + "-thrust.png")).string();
        if (io::plot_outputs(png, fmt::format("{}: every controller", sc.name), curves, outs) &&
            io::plot_thrusts(tpng, fmt::format("{}: thrust", sc.name), curves, sc.vehicle.thrusters)) {
          figures.push_back(figs[e]);
        }
      }
    }
    fmt::print("{}", tables);
    StepMetricsSettings defs_settings;  // the scenarios share their metric settings
    defs_settings.final_window_s = scenarios[0].final_window_s;
    std::string defs;
    for (const std::string& d : step_metric_definitions(defs_settings)) defs += "- " + d + "\n";
    fmt::print("Definitions:\n{}", defs);
    report = "# uuvmpc: reproduction of the paper's simulations\n\n"
             "Generated by `uuvmpc paper`. Vehicle: " + scenarios[0].vehicle.name +
             " (vehicles/jiaolong.toml; the paper publishes no coefficients, see its provenance tags).\n"
             "Every controller runs the same scenario files (scenarios/) on the same nonlinear plant "
             "(RK4, thrust saturation, first-order thruster lag). The paper publishes numbers for its MPC only.\n\n" +
             tables + "## Definitions\n\n" + defs + "\n";
    if (!figures.empty()) {
      report += "## Figures\n\n";
      for (const std::string& f : figures) report += fmt::format("![{0}]({0}.png)\n\n![{0} thrust]({0}-thrust.png)\n\n", f);
    } else {
      report += note.empty() ? "Figures: gnuplot failed.\n" : note + "\n";
    }
    io::write_text_file((fs::path(o->out) / "report.md").string(), report);
    io::write_text_file((fs::path(o->out) / "tables.md").string(), tables);
    io::write_json_file((fs::path(o->out) / "results.json").string(), summary);
    fmt::print("wrote {}/report.md, tables.md, results.json and one folder per run{}\n", o->out,
               figures.empty() ? "" : ", with figures");
    if (!note.empty()) fmt::print("{}\n", note);
    if (violations > 0) fmt::print("WARNING: {} thrust-limit violations\n", violations);
  });
}

}  // namespace uuvmpc::app
