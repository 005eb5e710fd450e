#include "uuvmpc/io/campaign_report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/io/campaign_file.hpp"
#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/io/plots.hpp"

namespace uuvmpc::io {
namespace fs = std::filesystem;
namespace {

std::string shell_quoted(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::string_view("._-+/=:,@%").find(c) != std::string_view::npos;
  });
  if (plain) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// The row's values back as ParameterValues (they were written as literals).
std::vector<ParameterValue> row_values(const CampaignRow& row) {
  std::vector<ParameterValue> v;
  for (const std::string& p : row.parameters) v.push_back(parse_literal(p));
  return v;
}

std::string number(double x) {
  if (x != 0.0 && (std::abs(x) >= 1e6 || std::abs(x) < 1e-3)) return fmt::format("{:.3g}", x);
  return fmt::format("{:.4g}", x);
}

/// The first evaluated output of the table ("zeta"), from its metric columns.
std::vector<std::string> output_names(const CampaignTable& t) {
  std::vector<std::string> out;
  for (const std::string& c : t.metric_columns) {
    const auto dot = c.find(".overshoot_pct");
    if (dot != std::string::npos) out.push_back(c.substr(0, dot));
  }
  return out;
}

const MetricStats* stats(const ControllerSummary& cs, const std::string& column) {
  for (const MetricStats& m : cs.metrics) {
    if (m.column == column) return &m;
  }
  return nullptr;
}

std::size_t reason_count(const ControllerSummary& cs, const std::string& reason) {
  for (const auto& [r, n] : cs.reasons) {
    if (r == reason) return n;
  }
  return 0;
}

std::string file_key(const std::string& key) {
  std::string s;
  for (char c : key) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s;
}

/// CDF of overshoot and settling time of each output: one panel per (output, metric).
bool plot_cdf(const std::string& png, const CampaignDefinition& def, const CampaignTable& t) {
  const std::vector<std::string> outs = output_names(t);
  if (outs.empty()) return false;
  std::string s = fmt::format(
      "set terminal pngcairo noenhanced size 1300,{} font ',10'\nset output {}\nset grid\nset key outside right top vertical Left reverse\n"
      "set ylabel 'fraction of runs'\nset yrange [0:1.02]\nset multiplot layout {},2 title {}\n",
      330 * outs.size() + 40, gnuplot_quoted(png), outs.size(),
      gnuplot_quoted(fmt::format("{}: {} runs per controller", fs::path(def.file).filename().string(), def.total_runs())));
  for (const std::string& o : outs) {
    for (const auto& [metric, label] : {std::pair<std::string, std::string>{"overshoot_pct", "overshoot (%)"},
                                        {"settling_time_s", "settling time (s; runs that never settle are missing)"}}) {
      const auto col = t.column(o + "." + metric);
      if (!col) continue;
      std::string plot = "plot ";
      std::string data;
      for (std::size_t c = 0; c < def.controllers.size(); ++c) {
        std::vector<double> v;
        std::size_t n = 0;
        for (const CampaignRow& r : t.rows) {
          if (r.controller != def.controllers[c]) continue;
          ++n;
          if (r.metrics[*col]) v.push_back(*r.metrics[*col]);
        }
        std::sort(v.begin(), v.end());
        const std::string block = fmt::format("$d{}_{}_{}", file_key(o), metric == "overshoot_pct" ? 0 : 1, c);
        data += block + " << EOD\n";
        // A step CDF: every value raises the fraction by 1/n (n: all runs of the controller).
        for (std::size_t k = 0; k < v.size(); ++k) data += fmt::format("{} {}\n", v[k], static_cast<double>(k + 1) / static_cast<double>(n));
        if (v.empty()) data += "NaN NaN\n";
        data += "EOD\n";
        // The legend says how many runs the curve holds: a curve of 2 of 16 runs ends at 0.125.
        const std::string title = v.size() == n ? def.controllers[c]
                                                : fmt::format("{} ({} of {} runs; {} missing)", def.controllers[c],
                                                              v.size(), n, n - v.size());
        plot += fmt::format("{}{} using 1:2 with steps lw 2 lc rgb '{}' title {}", c ? ", " : "", block,
                            controller_colour(def.controllers[c], c), gnuplot_quoted(title));
      }
      s += data;
      s += fmt::format("set xlabel {}\n{}\n", gnuplot_quoted(fmt::format("{}: {}", o, label)), plot);
    }
  }
  s += "unset multiplot\n";
  return run_gnuplot(png, s);
}

/// Overshoot and settling time of the first output against one varied key, per controller.
bool plot_against(const std::string& png, const CampaignDefinition& def, const CampaignTable& t, std::size_t key) {
  const std::vector<std::string> outs = output_names(t);
  if (outs.empty()) return false;
  const std::string o = outs.front();
  std::string s = fmt::format(
      "set terminal pngcairo noenhanced size 1300,420 font ',10'\nset output {}\nset grid\nset key outside right top vertical Left reverse\n"
      "set multiplot layout 1,2 title {}\n",
      gnuplot_quoted(png), gnuplot_quoted(fmt::format("{} against {}", o, t.parameter_keys[key])));
  for (const auto& [metric, label] : {std::pair<std::string, std::string>{"overshoot_pct", "overshoot (%)"},
                                      {"settling_time_s", "settling time (s)"}}) {
    const auto col = t.column(o + "." + metric);
    if (!col) continue;
    std::string data, plot = "plot ";
    for (std::size_t c = 0; c < def.controllers.size(); ++c) {
      const std::string block = fmt::format("$p{}_{}", metric == "overshoot_pct" ? 0 : 1, c);
      data += block + " << EOD\n";
      bool any = false;
      for (const CampaignRow& r : t.rows) {
        if (r.controller != def.controllers[c] || !r.metrics[*col]) continue;
        const auto x = parse_literal(r.parameters[key]).number();
        if (!x) continue;
        data += fmt::format("{} {}\n", *x, *r.metrics[*col]);
        any = true;
      }
      if (!any) data += "NaN NaN\n";
      data += "EOD\n";
      plot += fmt::format("{}{} using 1:2 with points pt 7 ps 0.5 lc rgb '{}' title {}", c ? ", " : "", block,
                          controller_colour(def.controllers[c], c),
                          gnuplot_quoted(def.controllers[c]));
    }
    s += data;
    s += fmt::format("set xlabel {}\nset ylabel {}\n{}\n", gnuplot_quoted(t.parameter_keys[key]),
                     gnuplot_quoted(fmt::format("{}: {}", o, label)), plot);
  }
  s += "unset multiplot\n";
  return run_gnuplot(png, s);
}

}  // namespace

std::vector<std::string> campaign_definitions() {
  return {
      "A run (one controller on one set of values) fails for any of these reasons (runs.csv column `reasons`): "
      "`not_settled`: an evaluated output never enters the settling band for good (no settling time); "
      "`limit_cycle`: an evaluated output swings across the settling band, from above to below or back, at least "
      "3 times in the final window; `limit_violation`: a delivered or commanded thrust beyond the vehicle's limits "
      "(column `violations` > 0); `not_ok_majority`: fewer than half of the controller's steps had status ok; "
      "`rejected`: the scenario reader or the controller refused the run's values; `error`: the run stopped "
      "(e.g. a non-finite state).",
      "Percentiles: linear interpolation between the sorted values (Hyndman and Fan type 7, numpy's default) of "
      "the runs that have the metric (a run that never settles has no settling time; n says how many have it).",
      "Metrics as in `uuvmpc run` (docs/metrics.md); `swings` counts the crossings of the settling band in the "
      "final window.",
      fmt::format("Settling band: per output, the scenario's `metrics.band` where it names the output (an absolute "
                  "half-width; a campaign can set or vary `metrics.band.<output>`), else +-{:g} % of |step|; column "
                  "`<output>.settling_band` is the half-width each run used (m, rad), for `not_settled`, "
                  "`limit_cycle`, `settling_time_s` and `swings` alike.",
                  100.0 * StepMetricsSettings{}.settling_band),
  };
}

std::string reproduce_command(const CampaignDefinition& def, const CampaignRow& row) {
  std::string s = fmt::format("uuvmpc run {} --controller {}", shell_quoted(def.scenario), shell_quoted(row.controller));
  for (const auto& [key, value] : run_overrides(def, row_values(row))) {
    s += " --set " + shell_quoted(key + "=" + value.literal());
  }
  return s;
}

nlohmann::json campaign_summary_json(const CampaignDefinition& def, const CampaignTable& table,
                                     const CampaignSummary& summary) {
  using nlohmann::json;
  json controllers = json::array();
  for (const ControllerSummary& cs : summary.controllers) {
    json reasons = json::object();
    for (const auto& [r, n] : cs.reasons) reasons[r] = n;
    json metrics = json::object();
    for (const MetricStats& m : cs.metrics) {
      metrics[m.column] = {{"n", m.n}, {"p5", m.p5}, {"p50", m.p50}, {"p95", m.p95}, {"max", m.max}};
    }
    json failures = json::array();
    for (std::size_t i : cs.failures) {
      const CampaignRow& r = table.rows[i];
      json values = json::object();
      for (std::size_t k = 0; k < r.parameters.size(); ++k) values[table.parameter_keys[k]] = r.parameters[k];
      json f = {{"run", r.run}, {"reasons", r.reasons}, {"values", values}, {"command", reproduce_command(def, r)}};
      if (table.has_grid) {
        f["sample"] = r.sample;
        f["grid"] = r.grid;
      }
      if (!r.note.empty()) f["note"] = r.note;
      failures.push_back(std::move(f));
    }
    controllers.push_back({{"controller", cs.controller},
                           {"runs", cs.runs},
                           {"failed", cs.failed},
                           {"reasons", reasons},
                           {"metrics", metrics},
                           {"failures", failures}});
  }
  json vary = json::object();
  for (const VariedKey& k : def.vary) vary[k.key] = k.distribution.text;
  json set = json::object();
  for (const auto& [key, value] : def.set) set[key] = value.literal();
  return {{"campaign", def.file},       {"scenario", def.scenario},       {"seed", def.seed},
          {"runs", def.runs},           {"grid_size", def.grid_size()},   {"total_runs", def.total_runs()},
          {"rows", table.rows.size()},  {"vary", vary},                   {"set", set},
          {"definitions", campaign_definitions()},                        {"controllers", controllers}};
}

std::string campaign_overview_markdown(const CampaignTable& table, const CampaignSummary& summary) {
  const std::vector<std::string> outs = output_names(table);
  std::string s = "| controller | runs | failed | not settled | limit cycle | limit violation | not ok majority | rejected or error |";
  std::string rule = "|---|---|---|---|---|---|---|---|";
  for (const std::string& o : outs) {
    s += fmt::format(" {0} overshoot p50 / p95 / max | {0} settling p50 / p95 / max |", o);
    rule += "---|---|";
  }
  s += "\n" + rule + "\n";
  for (const ControllerSummary& cs : summary.controllers) {
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |", cs.controller, cs.runs, cs.failed,
                     reason_count(cs, kReasonNotSettled), reason_count(cs, kReasonLimitCycle),
                     reason_count(cs, kReasonViolation), reason_count(cs, kReasonNotOk),
                     reason_count(cs, kReasonRejected) + reason_count(cs, kReasonError));
    for (const std::string& o : outs) {
      const MetricStats* ov = stats(cs, o + ".overshoot_pct");
      const MetricStats* st = stats(cs, o + ".settling_time_s");
      s += ov ? fmt::format(" {:.2f} / {:.2f} / {:.2f} % |", ov->p50, ov->p95, ov->max) : std::string(" - |");
      s += st ? fmt::format(" {:.1f} / {:.1f} / {:.1f} s |", st->p50, st->p95, st->max) : std::string(" - |");
    }
    s += "\n";
  }
  return s;
}

std::string campaign_summary_markdown(const CampaignDefinition& def, const CampaignTable& table,
                                      const CampaignSummary& summary, std::size_t max_failures) {
  std::string s = fmt::format("# Campaign {}\n\n", def.file);
  s += fmt::format("Scenario `{}`; controllers {}; {} samples", def.scenario, fmt::join(def.controllers, ", "), def.runs);
  if (def.grid_size() > 1) s += fmt::format(" x {} grid combinations", def.grid_size());
  s += fmt::format(" = {} runs per controller; seed {}.\n\n", def.total_runs(), def.seed);
  if (!def.vary.empty()) {
    s += "| varied key | distribution |\n|---|---|\n";
    for (const VariedKey& k : def.vary) s += fmt::format("| `{}` | `{}` |\n", k.key, k.distribution.text);
    s += "\n";
  }
  if (!def.set.empty()) {
    s += "Fixed for every run: ";
    for (std::size_t i = 0; i < def.set.size(); ++i) {
      s += fmt::format("{}`{} = {}`", i ? ", " : "", def.set[i].first, def.set[i].second.literal());
    }
    s += ".\n\n";
  }
  s += "## Overview\n\n" + campaign_overview_markdown(table, summary) + "\n";
  s += "## Definitions\n\n";
  for (const std::string& d : campaign_definitions()) s += "- " + d + "\n";
  s += "\n";
  for (const ControllerSummary& cs : summary.controllers) {
    s += fmt::format("## {}\n\n| metric | n | p5 | p50 | p95 | max |\n|---|---|---|---|---|---|\n", cs.controller);
    for (const MetricStats& m : cs.metrics) {
      s += fmt::format("| {} | {} | {} | {} | {} | {} |\n", m.column, m.n, number(m.p5), number(m.p50), number(m.p95),
                       number(m.max));
    }
    s += fmt::format("\nFailures: {} of {} runs.\n", cs.failed, cs.runs);
    if (!cs.failures.empty()) s += "\n";
    for (std::size_t k = 0; k < cs.failures.size() && k < max_failures; ++k) {
      const CampaignRow& r = table.rows[cs.failures[k]];
      s += fmt::format("- run {} ({}): `{}`\n", r.run, fmt::join(r.reasons, ", "), reproduce_command(def, r));
    }
    if (cs.failures.size() > max_failures) {
      s += fmt::format("- ... and {} more (summary.json lists every one)\n", cs.failures.size() - max_failures);
    }
    s += "\n";
  }
  return s;
}

CampaignFiles write_campaign(const std::string& dir, const CampaignDefinition& def, const ShardSpec& shard,
                             const CampaignTable& table, bool plots) {
  ensure_directory(dir);
  const CampaignSummary summary = summarise_campaign(table, def.controllers);
  auto path = [&](const std::string& f) { return (fs::path(dir) / f).string(); };
  CampaignFiles w;
  write_json_file(path("campaign.json"), campaign_json(def, shard));
  write_text_file(path("runs.csv"), campaign_csv(table));
  write_text_file(path("summary.md"), campaign_summary_markdown(def, table, summary));
  write_json_file(path("summary.json"), campaign_summary_json(def, table, summary));
  w.files = {"campaign.json", "runs.csv", "summary.md", "summary.json"};
  if (!plots) {
    w.figures_note = "figures: skipped (--no-plots)";
    return w;
  }
  if (!gnuplot_available()) {
    w.figures_note = "figures: skipped, gnuplot is not installed (apt-get install gnuplot-nox)";
    return w;
  }
  if (table.rows.empty()) {
    w.figures_note = "figures: none (no runs in this shard)";
    return w;
  }
  bool ok = true;
  if (plot_cdf(path("cdf.png"), def, table)) w.files.emplace_back("cdf.png");
  else ok = false;
  for (std::size_t k = 0; k < table.parameter_keys.size(); ++k) {
    const bool numeric = std::any_of(table.rows.begin(), table.rows.end(), [&](const CampaignRow& r) {
      return parse_literal(r.parameters[k]).number().has_value();
    });
    // A random seed is a label, not a quantity: a metric against it says nothing.
    const std::string& key = table.parameter_keys[k];
    const bool seed = key == "seed" || (key.size() > 5 && key.compare(key.size() - 5, 5, ".seed") == 0);
    if (!numeric || seed) continue;
    const std::string f = fmt::format("vs-{}.png", file_key(table.parameter_keys[k]));
    if (plot_against(path(f), def, table, k)) w.files.push_back(f);
    else ok = false;
  }
  if (!ok) w.figures_note = "figures: gnuplot failed for some; the data files are complete";
  return w;
}

}  // namespace uuvmpc::io
