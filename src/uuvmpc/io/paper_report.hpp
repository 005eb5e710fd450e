#pragma once
// What `uuvmpc paper` writes: report.md (Tables 1-3 of the paper) and results.json.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "uuvmpc/study/paper.hpp"

namespace uuvmpc::io {

/// The step-metric definitions of every run of the paper (metric_definitions of report.hpp).
std::vector<std::string> metric_definitions(const PaperResults& paper);
/// report.md of `uuvmpc paper`: what was run, Tables 1-3, the metric definitions, and the
/// figures that were drawn (base names) or, when there are none, `figures_note`.
std::string paper_report_markdown(const PaperResults& paper, const std::vector<std::string>& figures,
                                  const std::string& figures_note);
/// results.json of `uuvmpc paper`: metrics.json of every run, by scenario and controller.
nlohmann::json paper_results_json(const PaperResults& paper);

}  // namespace uuvmpc::io
