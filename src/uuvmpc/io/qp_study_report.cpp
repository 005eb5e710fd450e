#include "uuvmpc/io/qp_study_report.hpp"

#include <cmath>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

namespace uuvmpc::io {
namespace {

nlohmann::json stats_json(const QpSolverConfiguration& c, const QpStudyStats& s) {
  std::vector<double> it(s.iterations.begin(), s.iterations.end());
  nlohmann::json j;
  j["name"] = c.name;
  j["solver"] = c.solver;
  if (c.solver == "hildreth") {
    j["max_sweeps"] = c.hildreth.max_sweeps;
    j["stop_rule"] = c.hildreth.stop_rule == qp::HildrethStopRule::kKkt ? "kkt" : "multiplier_change";
    j["polish"] = c.hildreth.polish;
  }
  j["warm_start"] = c.warm;
  j["warm_start_shifted"] = c.shifted;
  j["qps"] = s.qps;
  j["with_active_constraints"] = s.with_active;
  j["cap_hit"] = s.cap_hit;
  j["solved"] = s.solved;
  j["solved_not_optimal"] = s.solved_not_optimal;
  j["infeasible_or_invalid"] = s.infeasible_or_invalid;
  j["first_move_error_max"] = maximum_of(s.first_move_error);
  j["first_move_error_median"] = median_of(s.first_move_error);
  j["first_move_error_over_1pct"] = s.visible;
  j["move_error_max"] = maximum_of(s.move_error);
  j["max_violation"] = s.max_violation;
  j["objective_excess_max"] = s.objective_excess_max;
  j["iterations_median"] = median_of(it);
  j["iterations_max"] = it.empty() ? 0 : static_cast<int>(maximum_of(it));
  j["solve_time_mean_us"] = s.qps > 0 ? 1e6 * s.time_sum_s / s.qps : 0.0;
  return j;
}

std::string qp_study_table(const nlohmann::json& results) {
  std::string s;
  s += fmt::format("{:<26} {:>5} {:>6} {:>7} {:>7} {:>11} {:>10} {:>10} {:>5} {:>9} {:>8} {:>8} {:>8}\n", "configuration",
             "QPs", "active", "cap hit", "solved", "solved!=opt", "1st max", "1st med", ">1%", "max viol", "iter med",
             "iter max", "mean us");
  for (const auto& r : results) {
    s += fmt::format("{:<26} {:>5} {:>6} {:>7} {:>7} {:>11} {:>10.2e} {:>10.2e} {:>5} {:>9.2e} {:>8} {:>8} {:>8.1f}\n",
               r["name"].get<std::string>(), r["qps"].get<int>(), r["with_active_constraints"].get<int>(),
               r["cap_hit"].get<int>(), r["solved"].get<int>(), r["solved_not_optimal"].get<int>(),
               r["first_move_error_max"].get<double>(), r["first_move_error_median"].get<double>(),
               r["first_move_error_over_1pct"].get<int>(), r["max_violation"].get<double>(),
               r["iterations_median"].get<double>(), r["iterations_max"].get<int>(),
               r["solve_time_mean_us"].get<double>());
  }
  return s;
}

}  // namespace

nlohmann::json qp_study_to_json(const QpStudyResult& r) {
  nlohmann::json runs = nlohmann::json::array();
  for (const QpStudyManoeuvre& m : r.manoeuvres) {
    runs.push_back({{"name", m.name},
                    {"reference", {m.reference[0], m.reference[1], m.reference[2], m.reference[3]}},
                    {"samples", m.samples},
                    {"steps_not_ok", m.steps_not_ok},
                    {"final_position", {m.final_position[0], m.final_position[1], m.final_position[2],
                                        m.final_position[3]}}});
  }
  nlohmann::json results = nlohmann::json::array();
  for (const QpStudyResult::Row& row : r.rows) {
    nlohmann::json j = stats_json(row.configuration, row.all);
    j["on_qps_with_active_constraints"] = stats_json(row.configuration, row.active);
    results.push_back(std::move(j));
  }
  const MpcSettings& s = r.settings;
  nlohmann::json j;
  j["vehicle"] = r.vehicle;
  j["settings"] = {{"Ts", r.sample_time},
                   {"Np", s.Np},
                   {"Nc", s.Nc},
                   {"R", {(*s.R)[0], (*s.R)[1], (*s.R)[2], (*s.R)[3]}},
                   {"du_max", {r.du_max[0], r.du_max[1], r.du_max[2], r.du_max[3]}},
                   {"n", r.n},
                   {"m", r.m},
                   {"duration_per_manoeuvre", r.duration},
                   {"loop_solver", "active_set"},
                   {"optimal_tolerance", kQpStudyOptimalTolerance},
                   {"errors", "|x - x*| / du_max of the DOF; first move = dU[0:4]"}};
  j["manoeuvres"] = runs;
  j["qps"] = static_cast<int>(r.qps.size());
  j["qps_with_active_constraints"] = r.with_active_exact;
  j["reference"] = {{"solver", "active_set (cold)"},
                    {"not_solved", r.reference_not_solved},
                    {"max_violation", r.reference_violation},
                    {"max_stationarity_relative", r.reference_stationarity},
                    {"max_complementarity_relative", r.reference_complementarity},
                    {"loop_applied_error_max", r.loop_applied_error}};
  j["configurations"] = results;
  return j;
}

std::string format_qp_study(const QpStudyResult& r, const nlohmann::json& j) {
  const double deg = std::numbers::pi / 180.0;
  std::string s = fmt::format(
      "qp-study: {} with default MPC settings (Ts = {} s, Np = {}, Nc = {}: n = {}, m = {}), "
      "loop driven by the active-set solver\n",
      r.vehicle, r.sample_time, r.settings.Np, r.settings.Nc, r.n, r.m);
  for (const QpStudyManoeuvre& m : r.manoeuvres) {
    s += fmt::format("  {:<8} {} samples, final xi,eta,zeta,psi = {:.3f}, {:.3f}, {:.3f}, {:.2f} deg\n", m.name,
                     m.samples, m.final_position[0], m.final_position[1], m.final_position[2],
                     m.final_position[3] / deg);
  }
  s += fmt::format("{} QPs, {} with an active constraint at the exact optimum; dU limit per DOF {:.1f}, {:.1f}, "
                   "{:.1f}, {:.1f}\nerrors: |x - x*| / dU limit of the DOF (first move = dU[0:4]); solved!=opt: "
                   "'solved' but some entry off by > {:g}\n\n",
                   r.qps.size(), r.with_active_exact, r.du_max[0], r.du_max[1], r.du_max[2], r.du_max[3],
                   kQpStudyOptimalTolerance);
  s += qp_study_table(j["configurations"]);
  nlohmann::json active = nlohmann::json::array();
  for (const auto& c : j["configurations"]) active.push_back(c["on_qps_with_active_constraints"]);
  s += fmt::format("\nthe {} QPs with an active constraint at the exact optimum only:\n", r.with_active_exact);
  s += qp_study_table(active);
  s += fmt::format("\nreference (active set, cold): {} not solved, max violation {:.2e}, stationarity {:.2e}, "
                   "complementarity {:.2e} (relative); loop's applied dU vs reference: {:.2e}\n",
                   r.reference_not_solved, r.reference_violation, r.reference_stationarity,
                   r.reference_complementarity, r.loop_applied_error);
  return s;
}


}  // namespace uuvmpc::io
