// `uuvmpc compare SCENARIO --controllers mpc,pid,lqr`: every controller on the same scenario (the
// same plant, the same disturbances and noise: every random process is seeded), one table, and
// overlay figures (outputs, thrust, and the plan view xi-eta of a horizontal mission).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <fmt/core.h>
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/io/comparison_report.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/io/plots.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc::app {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split_controllers(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string c;
  while (std::getline(ss, c, ',')) {
    if (c.empty()) continue;
    if (std::find(kControllerNames.begin(), kControllerNames.end(), c) == kControllerNames.end()) {
      throw UsageError(fmt::format("--controllers: unknown controller '{}' (allowed: {})", c,
                                   fmt::join(kControllerNames, ", ")));
    }
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  if (out.empty()) throw UsageError("--controllers: name at least one controller (e.g. mpc,pid,lqr)");
  return out;
}

/// True when the reference moves in the horizontal plane (a plan view says something).
bool horizontal(const Scenario& sc, const std::vector<ExperimentResult>& results) {
  if (sc.reference.has_waypoints()) return true;
  for (const ExperimentResult& r : results) {
    for (const LoggedSample& s : r.loop.samples) {
      if (std::hypot(s.reference[0] - sc.reference.initial[0], s.reference[1] - sc.reference.initial[1]) > 1.0) {
        return true;
      }
      if (std::hypot(s.x[kXi] - sc.initial_state[kXi], s.x[kEta] - sc.initial_state[kEta]) > 1.0) return true;
    }
  }
  return false;
}

}  // namespace

std::string comparison_table_markdown(const Scenario& sc, const std::vector<ExperimentResult>& results) {
  std::vector<int> outs = sc.evaluated_outputs.empty() ? std::vector<int>{0, 1, 2, 3} : sc.evaluated_outputs;
  std::string head = "| controller |", rule = "|---|";
  for (int o : outs) {
    head += fmt::format(" rms {} ({}) | max {} ({}) | IAE {} ({} s) |", kOutputNames[o], io::display_unit(o),
                        kOutputNames[o], io::display_unit(o), kOutputNames[o], io::display_unit(o));
    rule += "---|---|---|";
  }
  const bool path = sc.reference.has_waypoints();
  if (path) {
    head += " cross-track rms / max (m) | waypoints reached |";
    rule += "---|---|";
  }
  // The wall times last: the only columns that differ between two runs of the same scenario.
  // step: the controller's work per sample (prepare and step); feedback: step() alone, the
  // latency from measurement to command.
  head += " effort (kN s) | thrust total variation (kN) | violations | steps not ok | step mean / max (us) |"
          " feedback mean / max (us) |\n";
  rule += "---|---|---|---|---|---|\n";
  std::string t = head + rule;
  for (const ExperimentResult& r : results) {
    t += fmt::format("| {} |", r.controller);
    for (int o : outs) {
      t += fmt::format(" {:.3f} | {:.3f} | {:.3f} |", io::display_value(o, r.rms_error[o]),
                       io::display_value(o, r.max_error[o]), io::display_value(o, r.iae[o]));
    }
    if (path) {
      int reached = 0;
      for (const LegMetrics& l : r.legs) reached += l.arrived ? 1 : 0;
      t += r.cross_track_rms ? fmt::format(" {:.3f} / {:.3f} |", *r.cross_track_rms, *r.cross_track_max) : " - |";
      t += fmt::format(" {} of {} |", reached, r.legs.size());
    }
    double tv = 0.0;
    for (const DofMetrics& d : r.dof) tv += d.total_variation;
    int not_ok = 0;
    for (int s = 1; s < kStepStatusCount; ++s) not_ok += r.loop.status_counts[s];
    t += fmt::format(" {:.1f} | {:.1f} | {} | {} | {:.1f} / {:.1f} | {:.1f} / {:.1f} |\n", r.total_effort() / 1e3,
                     tv / 1e3, r.total_violations(), not_ok, r.loop.step_time_mean_s * 1e6, r.loop.step_time_max_s * 1e6,
                     r.loop.feedback_time_mean_s * 1e6, r.loop.feedback_time_max_s * 1e6);
  }
  return t;
}

void add_compare_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "compare", "Run one scenario with several controllers on the same plant: one table, overlay figures");
  struct Options {
    std::string scenario, controllers = "mpc,pid,fuzzy-pid,lqr", out, window;
    bool no_plots = false;
    ScenarioOptions scenario_options;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("SCENARIO", o->scenario, "scenario file (TOML)")->required();
  cmd->add_option("--controllers", o->controllers, "comma-separated, among mpc,pid,fuzzy-pid,lqr,nmpc")->capture_default_str();
  cmd->add_option("--out", o->out, "output directory (default results/<scenario>-compare)");
  cmd->add_flag("--no-plots", o->no_plots, "do not draw figures");
  cmd->add_option("--window", o->window, kWindowHelp);
  add_scenario_options(*cmd, o->scenario_options);
  cmd->callback([o] {
    const std::vector<std::string> controllers = split_controllers(o->controllers);
    const Scenario sc = io::load_scenario(o->scenario, scenario_overrides(o->scenario_options));
    const auto window_option = parse_window_option(o->window, sc);
    const std::string dir = o->out.empty() ? fmt::format("results/{}-compare", sc.name) : o->out;
    std::vector<ExperimentResult> results;
    for (const std::string& c : controllers) results.push_back(run_scenario(sc, c));
    io::ensure_directory(dir);
    std::vector<io::Curve> curves;
    nlohmann::json all = nlohmann::json::object();
    for (const ExperimentResult& r : results) {
      const std::string sub = (fs::path(dir) / r.controller).string();
      io::ensure_directory(sub);
      const std::string csv = (fs::path(sub) / "trajectory.csv").string();
      io::write_trajectory_csv(csv, io::trajectory_samples(r.loop), true, r.loop.actuation.names);
      const nlohmann::json j = io::experiment_to_json(r);
      io::write_json_file((fs::path(sub) / "metrics.json").string(), j);
      all[r.controller] = j;
      curves.push_back({r.controller, csv});
    }
    const std::string table = comparison_table_markdown(sc, results);
    std::string md = fmt::format("# {}: {}\n\n{}\n\n", sc.name, fmt::join(controllers, ", "), sc.description);
    md += "Errors are reference minus position (heading in degrees), over every sample of the run.\n\n" + table + "\n";
    for (const ExperimentResult& r : results) {
      if (r.legs.empty()) continue;
      md += fmt::format("Legs with {}:\n\n```\n{}```\n\n", r.controller, io::format_legs_table(r));
    }
    const std::string step_legs = io::step_legs_markdown(results);
    const std::string disturbances = io::disturbances_markdown(results);
    md += step_legs + disturbances;
    std::vector<std::string> figures;
    const std::string note = plots_note(!o->no_plots);
    const FigureWindow window = figure_window(sc, results, window_option);
    if (note.empty()) {
      const io::TimeAxis axis(window.begin, window.end);
      const std::vector<int> outs = sc.evaluated_outputs.empty() ? std::vector<int>{0, 1, 2, 3} : sc.evaluated_outputs;
      const auto png = [&](const char* name) { return (fs::path(dir) / name).string(); };
      if (io::plot_outputs(png("outputs.png"), fmt::format("{}: outputs", sc.name), curves, outs, axis)) {
        figures.emplace_back("outputs.png");
      }
      if (io::plot_thrusts(png("thrust.png"), fmt::format("{}: delivered thrust", sc.name), curves,
                           sc.vehicle.thrusters, axis)) {
        figures.emplace_back("thrust.png");
      }
      if (horizontal(sc, results) &&
          io::plot_plan_view(png("plan.png"), fmt::format("{}: plan view", sc.name), curves)) {
        figures.emplace_back("plan.png");
      }
      if (!figures.empty()) {
        md += fmt::format("Figures: t = {:g} to {:g} s ({}); the plan view shows the whole run.\n\n", window.begin,
                          window.end,
                          window.source == "default" ? "default; --window T0,T1 or [plots] window change it"
                                                     : window.source);
      }
      for (const std::string& f : figures) md += fmt::format("![{}]({})\n\n", f, f);
    }
    io::write_text_file((fs::path(dir) / "comparison.md").string(), md);
    io::write_json_file((fs::path(dir) / "comparison.json").string(),
                        nlohmann::json{{"scenario", sc.name},
                                       {"controllers", controllers},
                                       {"runs", all},
                                       {"step_legs", io::step_legs_json(results)},
                                       {"disturbances", io::disturbances_json(results)},
                                       {"figures", {{"window_s", {window.begin, window.end}},
                                                    {"window_source", window.source},
                                                    {"drawn", figures}}}});
    fmt::print("{} ({}): {}\n\n{}\n", sc.name, sc.file, fmt::join(controllers, ", "), table);
    for (const ExperimentResult& r : results) {
      if (!r.legs.empty()) fmt::print("legs with {}:\n{}\n", r.controller, io::format_legs_table(r));
    }
    fmt::print("{}{}", step_legs, disturbances);
    fmt::print("wrote {}/comparison.md, comparison.json, <controller>/trajectory.csv and metrics.json{}\n", dir,
               figures.empty() ? std::string() : fmt::format(", {}", fmt::join(figures, ", ")));
    if (!note.empty()) fmt::print("{}\n", note);
    for (const ExperimentResult& r : results) {
      for (const std::string& w : io::experiment_warnings(r)) fmt::print("WARNING: {}: {}\n", r.controller, w);
    }
  });
}

}  // namespace uuvmpc::app
