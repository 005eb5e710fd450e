// `uuvmpc qp-study`: how good is Hildreth's answer on the QPs the MPC actually poses?
// Parse the options, load the manoeuvres' scenario files, run the study (study/qp_study.hpp),
// write qp-study.json and, on request, the recorded QPs.
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/io/qp_study_report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/qp/qp_problem.hpp"
#include "uuvmpc/study/qp_study.hpp"

namespace uuvmpc::app {
namespace {

/// Writes the recorded QPs that `keep` selects, in order, to `path` (qp text format).
template <class Keep>
void write_qps(const std::string& path, const QpStudyResult& r, Keep&& keep) {
  std::ostringstream text;
  for (const RecordedQp& q : r.qps) {
    if (!keep(q)) continue;
    qp::QpProblem p;
    p.name = fmt::format("{} sample {} t = {:.2f} s (active at optimum: {})",
                         r.manoeuvres[static_cast<std::size_t>(q.manoeuvre)].name, q.sample, q.t, q.active_exact);
    p.H = q.H;
    p.f = q.f;
    p.A = q.A;
    p.b = q.b;
    qp::write_qp_text(text, p);
  }
  io::write_text_file(path, text.str());
  fmt::print("wrote {}\n", path);
}

}  // namespace

void add_qp_study_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "qp-study", "Record the MPC's QPs along closed-loop manoeuvres and measure Hildreth's answers against the exact ones");
  struct Options {
    std::vector<std::string> scenarios;
    std::string vehicle, out;
    double duration = 90.0;
    bool qp_files = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("SCENARIO", o->scenarios,
                  "manoeuvres: scenario files (default: hover, depth and heading of the data folder)");
  cmd->add_option("--vehicle", o->vehicle, "vehicle file replacing the scenarios' vehicle");
  cmd->add_option("--duration", o->duration, "simulated time of each manoeuvre, s")->capture_default_str();
  cmd->add_option("--out", o->out, "output directory (gets qp-study.json)");
  cmd->add_flag("--qp-files", o->qp_files,
                "also write the recorded QPs: <manoeuvre>.qp (every sample) and active.qp (those with an active constraint); "
                "replay: UUVMPC_QP_BENCH_DIR=DIR qp_bench");
  cmd->callback([o] {
    if (!std::isfinite(o->duration) || o->duration <= 0.0) throw UsageError("--duration: must be > 0 s");
    if (o->duration > 3600.0) throw UsageError("--duration: must be <= 3600 s");
    if (o->qp_files && o->out.empty()) throw UsageError("--qp-files: needs --out DIR");
    std::vector<std::string> files = o->scenarios;
    if (files.empty()) {
      for (const char* n : {"hover", "depth", "heading"}) files.push_back((scenario_dir() / (std::string(n) + ".toml")).string());
    }
    // --vehicle is the scenarios' key `vehicle` (as `uuvmpc run --vehicle`): read and checked
    // with each scenario, so a vehicle a scenario cannot use is refused naming both files.
    toml::table overrides;
    if (!o->vehicle.empty()) {
      overrides.insert_or_assign("vehicle", std::filesystem::absolute(o->vehicle).lexically_normal().string());
    }
    std::vector<Scenario> manoeuvres;
    for (const std::string& f : files) manoeuvres.push_back(io::load_scenario(f, overrides));
    QpStudyResult r;
    try {
      r = run_qp_study(manoeuvres, o->duration);
    } catch (const QpStudyInputError& e) {
      throw UsageError(e.what());
    }
    const nlohmann::json j = io::qp_study_to_json(r);
    fmt::print("{}", io::format_qp_study(r, j));
    if (o->out.empty()) return;
    io::ensure_directory(o->out);
    const std::filesystem::path dir(o->out);
    if (o->qp_files) {
      // One file per manoeuvre (every sample, in order), and active.qp: only the QPs with an
      // active constraint at the optimum, from all manoeuvres (the ones where solvers differ).
      for (std::size_t k = 0; k < r.manoeuvres.size(); ++k) {
        write_qps((dir / (r.manoeuvres[k].name + ".qp")).string(), r,
                  [k](const RecordedQp& q) { return q.manoeuvre == static_cast<int>(k); });
      }
      if (r.with_active_exact > 0) {
        write_qps((dir / "active.qp").string(), r, [](const RecordedQp& q) { return q.active_exact > 0; });
      }
    }
    const std::string path = (dir / "qp-study.json").string();
    io::write_json_file(path, j);
    fmt::print("wrote {}\n", path);
  });
}

}  // namespace uuvmpc::app
