#include "uuvmpc/study/paper.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace uuvmpc {

const std::vector<PaperExperiment>& paper_experiments() {
  static const std::vector<PaperExperiment> experiments = {
      {"depth", "Table 1. Depth control (0 -> 1 m)", "fig3-depth", {{kZeta - 4, 3.2, 11, 22, 0}}},
      {"heading", "Table 2. Heading control (0 -> 20 deg)", "fig4-heading", {{kPsi - 4, 2.8, 39, 60, 0.7}}},
      {"hover",
       "Table 3. Hovering control",
       "fig5-hover",
       {{kXi - 4, 0, 9, 15, 0}, {kEta - 4, 0, 11, 14, 0}, {kZeta - 4, 0.31, 13, 13, 0}, {kPsi - 4, 0.89, 18, 18, 0}}},
  };
  return experiments;
}

namespace {
std::string cell(const std::optional<double>& v) { return v ? fmt::format("{:.1f} s", *v) : std::string("never"); }
}  // namespace

std::string paper_table_markdown(const PaperExperiment& e, const std::vector<ExperimentResult>& results) {
  std::string t = fmt::format("{}\n\n| controller | output | overshoot | rise | settling | steady-state error | "
                              "peak thrust (Tx, Ty, Tz, Mz) | effort (kN s) | violations |\n|---|---|---|---|---|---|---|---|---|\n",
                              e.title);
  for (const PublishedMetrics& p : e.published) {
    for (const ExperimentResult& r : results) {
      for (const OutputMetrics& om : r.outputs) {
        if (om.output != p.output) continue;
        t += fmt::format("| {} | {} | {:.2f} % | {} | {} | {:.2f} % | {:.0f}, {:.0f}, {:.0f}, {:.0f} | {:.1f} | {} |\n",
                         r.controller, kOutputNames[p.output], om.m.overshoot_pct, cell(om.m.rise_time_s),
                         cell(om.m.settling_time_s), om.m.steady_state_error_pct, r.dof[0].peak_thrust,
                         r.dof[1].peak_thrust, r.dof[2].peak_thrust, r.dof[3].peak_thrust, r.total_effort() / 1e3,
                         r.total_violations());
      }
    }
    t += fmt::format("| MPC (paper) | {} | {:g} % | {:g} s | {:g} s | {:g} % | | | |\n", kOutputNames[p.output],
                     p.overshoot_pct, p.rise_s, p.settling_s, p.steady_state_error_pct);
  }
  return t;
}

std::string PaperResults::tables_markdown() const {
  std::string t;
  for (std::size_t e = 0; e < runs.size(); ++e) t += paper_table_markdown(paper_experiments()[e], runs[e]) + "\n";
  return t;
}

std::size_t PaperResults::total_violations() const {
  std::size_t n = 0;
  for (const auto& experiment : runs) {
    for (const ExperimentResult& r : experiment) n += r.total_violations();
  }
  return n;
}

PaperResults run_paper(std::vector<Scenario> scenarios, const ProgressFactory& progress) {
  if (scenarios.size() != paper_experiments().size()) {
    throw std::invalid_argument(fmt::format("the paper has {} experiments, got {} scenarios",
                                            paper_experiments().size(), scenarios.size()));
  }
  PaperResults out;
  out.scenarios = std::move(scenarios);
  for (const Scenario& sc : out.scenarios) {
    std::vector<ExperimentResult>& results = out.runs.emplace_back();
    for (const std::string& c : kPaperControllerNames) {
      ClosedLoopOptions options;
      if (progress) options.progress = progress(sc.name + " / " + c);
      results.push_back(run_experiment(sc, c, options));
    }
  }
  return out;
}

}  // namespace uuvmpc
