// `uuvmpc qp-study`: how good is Hildreth's answer on the QPs the MPC actually poses?
//
// 1. Closed-loop manoeuvres (hover, depth step, heading step) with the default MpcSettings, the
//    loop driven by the exact active-set solver, so that the trajectory - and therefore the
//    sequence of QPs - is the exact MPC's. After every step the QP of that sample (E, f, M, gamma)
//    is copied from the controller's accessors.
// 2. Every recorded QP is solved by an exact reference (active set, cold) and by each solver
//    configuration: Hildreth textbook (38 sweeps, delta-lambda rule), Hildreth with the KKT rule
//    and caps 500 / 2000 / 10000, and the active-set solver, each cold and warm-started from its
//    own answer of the previous sample, shifted one move forward (as MpcController does).
// 3. Per configuration: cap hits, "solved" answers that are not optimal, the error of the first
//    move dU[0:4] (what is applied) relative to the dU limit of each DOF, constraint violation,
//    iterations and solve time.
//
// Not real-time code: it allocates freely.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/qp/qp_problem.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc::app {
namespace {

/// An answer counts as optimal when every entry of dU is within this fraction of its DOF's dU
/// limit of the exact answer.
constexpr double kOptimalTolerance = 1e-6;
/// First-move errors above this fraction of the dU limit are counted separately (they are visible
/// in the applied command).
constexpr double kVisibleError = 0.01;

struct Manoeuvre {
  std::string name;
  Vec4 reference;  ///< [xi eta zeta psi], applied from t = 0 (the vehicle starts at rest at 0)
};

struct RecordedQp {
  int manoeuvre = 0;
  int sample = 0;
  double t = 0.0;
  Eigen::MatrixXd H;
  Eigen::VectorXd f;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Eigen::VectorXd applied;  ///< the loop's dU (active set, warm-started by the controller)
  // Exact reference (active set, cold).
  Eigen::VectorXd x_exact;
  double objective_exact = 0.0;
  int active_exact = 0;
};

struct Configuration {
  std::string name;
  std::string solver;  ///< "hildreth" | "active_set"
  qp::HildrethSettings hildreth;
  bool warm = false;
};

struct Stats {
  int qps = 0;
  int with_active = 0;  ///< answers with some lambda_i > 0
  int cap_hit = 0;
  int solved = 0;
  int solved_not_optimal = 0;
  int visible = 0;  ///< first-move error > kVisibleError
  int infeasible_or_invalid = 0;
  std::vector<double> first_move_error;
  std::vector<double> move_error;  ///< whole dU
  std::vector<int> iterations;
  double max_violation = 0.0;
  double objective_excess_max = 0.0;  ///< (J - J*) / max(1, |J*|)
  double time_sum_s = 0.0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 == 1 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

double maximum(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

/// Largest |a_i - b_i| / du_max(i mod 4) over the first `count` entries.
double scaled_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Vec4& du_max, Eigen::Index count) {
  double e = 0.0;
  for (Eigen::Index i = 0; i < count; ++i) e = std::max(e, std::abs(a[i] - b[i]) / du_max[i % 4]);
  return e;
}

/// The previous sample's multipliers moved one block of 4 forward in each of the four row groups
/// [-C2; C2; -I; I] (the warm start MpcController uses).
Eigen::VectorXd shifted(const Eigen::VectorXd& lambda, int nc) {
  const Eigen::Index n = 4 * nc;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(lambda.size());
  for (int g = 0; g < 4; ++g) {
    for (int j = 0; j + 1 < nc; ++j) out.segment<4>(g * n + 4 * j) = lambda.segment<4>(g * n + 4 * (j + 1));
  }
  return out;
}

std::vector<RecordedQp> record(const VehicleModel& model, const MpcSettings& settings,
                               const std::vector<Manoeuvre>& manoeuvres, double duration, nlohmann::json& runs) {
  std::vector<RecordedQp> qps;
  for (std::size_t k = 0; k < manoeuvres.size(); ++k) {
    MpcController mpc(model, settings);
    Plant plant(model, PlantSettings{}, Vec8::Zero());
    const auto samples = static_cast<int>(std::floor(duration / settings.Ts + 1e-9));
    int status_not_ok = 0;
    Vec4 command = plant.delivered_thrust();
    for (int s = 0; s < samples; ++s) {
      const Measurement m = plant.measure();
      const StepResult res = mpc.step(m, manoeuvres[k].reference);
      if (res.info.status != StepStatus::kOk) ++status_not_ok;
      if (usable(res.info.status) && res.command.allFinite()) command = res.command;
      RecordedQp q;
      q.manoeuvre = static_cast<int>(k);
      q.sample = s;
      q.t = m.t;
      q.H = mpc.qp_hessian();
      q.f = mpc.qp_linear();
      q.A = mpc.qp_constraints();
      q.b = mpc.qp_bounds();
      q.applied = mpc.last_move_sequence();
      qps.push_back(std::move(q));
      plant.advance(command, settings.Ts);
    }
    const Vec8& x = plant.state();
    runs.push_back({{"name", manoeuvres[k].name},
                    {"reference", {manoeuvres[k].reference[0], manoeuvres[k].reference[1],
                                   manoeuvres[k].reference[2], manoeuvres[k].reference[3]}},
                    {"samples", samples},
                    {"steps_not_ok", status_not_ok},
                    {"final_position", {x[kXi], x[kEta], x[kZeta], x[kPsi]}}});
  }
  return qps;
}

/// Statistics over all QPs, and over those with an active constraint at the exact optimum.
struct Evaluation {
  Stats all, active;
};

Evaluation evaluate(const Configuration& c, const std::vector<RecordedQp>& qps, const Vec4& du_max, int nc) {
  using Clock = std::chrono::steady_clock;
  Evaluation ev;
  if (qps.empty()) return ev;
  const Eigen::Index n = qps.front().H.rows(), m = qps.front().A.rows();
  std::unique_ptr<qp::QpSolver> solver;
  if (c.solver == "hildreth") {
    solver = std::make_unique<qp::HildrethSolver>(n, m, c.hildreth);
  } else {
    solver = std::make_unique<qp::ActiveSetSolver>(n, m);
  }
  Eigen::VectorXd previous_lambda = Eigen::VectorXd::Zero(m);
  bool have_previous = false;
  for (std::size_t i = 0; i < qps.size(); ++i) {
    const RecordedQp& q = qps[i];
    if (i > 0 && q.manoeuvre != qps[i - 1].manoeuvre) have_previous = false;  // a new run starts cold
    solver->clear_warm_start();
    if (c.warm && have_previous) solver->set_warm_start(shifted(previous_lambda, nc));
    const auto t0 = Clock::now();
    const qp::QpStatus status = solver->solve(q.H, q.f, q.A, q.b);
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const qp::QpResult& r = solver->result();
    const bool usable_answer = status != qp::QpStatus::kInvalid && status != qp::QpStatus::kInfeasible;
    const double e_all = usable_answer ? scaled_error(r.x, q.x_exact, du_max, n) : 0.0;
    const double e_first = usable_answer ? scaled_error(r.x, q.x_exact, du_max, 4) : 0.0;
    auto add = [&](Stats& st) {
      ++st.qps;
      st.time_sum_s += seconds;
      if (!usable_answer) {
        ++st.infeasible_or_invalid;
        return;
      }
      if (r.active_constraints > 0) ++st.with_active;
      if (status == qp::QpStatus::kMaxIterations) ++st.cap_hit;
      if (status == qp::QpStatus::kSolved) {
        ++st.solved;
        if (e_all > kOptimalTolerance) ++st.solved_not_optimal;
      }
      if (e_first > kVisibleError) ++st.visible;
      st.first_move_error.push_back(e_first);
      st.move_error.push_back(e_all);
      st.iterations.push_back(r.iterations);
      st.max_violation = std::max(st.max_violation, r.max_violation);
      st.objective_excess_max = std::max(st.objective_excess_max, (r.objective - q.objective_exact) /
                                                                      std::max(1.0, std::abs(q.objective_exact)));
    };
    add(ev.all);
    if (q.active_exact > 0) add(ev.active);
    have_previous = usable_answer;
    if (usable_answer) previous_lambda = r.lambda;
  }
  return ev;
}

nlohmann::json stats_json(const Configuration& c, const Stats& s) {
  std::vector<double> it(s.iterations.begin(), s.iterations.end());
  nlohmann::json j;
  j["name"] = c.name;
  j["solver"] = c.solver;
  if (c.solver == "hildreth") {
    j["max_sweeps"] = c.hildreth.max_sweeps;
    j["stop_rule"] = c.hildreth.stop_rule == qp::HildrethStopRule::kKkt ? "kkt" : "multiplier_change";
  }
  j["warm_start"] = c.warm;
  j["qps"] = s.qps;
  j["with_active_constraints"] = s.with_active;
  j["cap_hit"] = s.cap_hit;
  j["solved"] = s.solved;
  j["solved_not_optimal"] = s.solved_not_optimal;
  j["infeasible_or_invalid"] = s.infeasible_or_invalid;
  j["first_move_error_max"] = maximum(s.first_move_error);
  j["first_move_error_median"] = median(s.first_move_error);
  j["first_move_error_over_1pct"] = s.visible;
  j["move_error_max"] = maximum(s.move_error);
  j["max_violation"] = s.max_violation;
  j["objective_excess_max"] = s.objective_excess_max;
  j["iterations_median"] = median(it);
  j["iterations_max"] = it.empty() ? 0 : static_cast<int>(maximum(it));
  j["solve_time_mean_us"] = s.qps > 0 ? 1e6 * s.time_sum_s / s.qps : 0.0;
  return j;
}

std::vector<Configuration> configurations() {
  std::vector<Configuration> out;
  for (const bool warm : {false, true}) {
    const std::string suffix = warm ? "_warm" : "_cold";
    out.push_back({"hildreth_textbook" + suffix, "hildreth", qp::HildrethSettings::textbook(), warm});
    for (const int cap : {500, 2000, 10000}) {
      qp::HildrethSettings hs;
      hs.max_sweeps = cap;
      out.push_back({(cap == 500 ? std::string("hildreth_default") : fmt::format("hildreth_{}", cap)) + suffix,
                     "hildreth", hs, warm});
    }
    out.push_back({"active_set" + suffix, "active_set", {}, warm});
  }
  // Group each solver's cold and warm rows together in the table.
  std::stable_sort(out.begin(), out.end(), [](const Configuration& a, const Configuration& b) {
    auto key = [](const Configuration& c) { return c.name.substr(0, c.name.rfind('_')); };
    auto rank = [](const std::string& k) {
      const char* order[] = {"hildreth_textbook", "hildreth_default", "hildreth_2000", "hildreth_10000", "active_set"};
      for (int i = 0; i < 5; ++i) {
        if (k == order[i]) return i;
      }
      return 5;
    };
    return rank(key(a)) < rank(key(b));
  });
  return out;
}

void print_table(const nlohmann::json& results) {
  fmt::print("{:<24} {:>5} {:>6} {:>7} {:>7} {:>11} {:>10} {:>10} {:>5} {:>9} {:>8} {:>8} {:>8}\n", "configuration",
             "QPs", "active", "cap hit", "solved", "solved!=opt", "1st max", "1st med", ">1%", "max viol", "iter med",
             "iter max", "mean us");
  for (const auto& r : results) {
    fmt::print("{:<24} {:>5} {:>6} {:>7} {:>7} {:>11} {:>10.2e} {:>10.2e} {:>5} {:>9.2e} {:>8} {:>8} {:>8.1f}\n",
               r["name"].get<std::string>(), r["qps"].get<int>(), r["with_active_constraints"].get<int>(),
               r["cap_hit"].get<int>(), r["solved"].get<int>(), r["solved_not_optimal"].get<int>(),
               r["first_move_error_max"].get<double>(), r["first_move_error_median"].get<double>(),
               r["first_move_error_over_1pct"].get<int>(), r["max_violation"].get<double>(),
               r["iterations_median"].get<double>(), r["iterations_max"].get<int>(),
               r["solve_time_mean_us"].get<double>());
  }
}

}  // namespace

void add_qp_study_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "qp-study", "Record the MPC's QPs along closed-loop manoeuvres and measure Hildreth's answers against the exact ones");
  struct Options {
    std::string vehicle = "vehicles/jiaolong.toml", out;
    double duration = 90.0;
    bool qp_files = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--vehicle", o->vehicle, "vehicle file (TOML)")->capture_default_str();
  cmd->add_option("--duration", o->duration, "simulated time of each manoeuvre, s")->capture_default_str();
  cmd->add_option("--out", o->out, "output directory (gets qp-study.json)");
  cmd->add_flag("--qp-files", o->qp_files,
                "also write the recorded QPs: <manoeuvre>.qp (every sample) and active.qp (those with an active constraint); "
                "replay: UUVMPC_QP_BENCH_DIR=DIR qp_bench");
  cmd->callback([o] {
    if (!std::isfinite(o->duration) || o->duration <= 0.0) throw UsageError("--duration: must be > 0 s");
    if (o->duration > 3600.0) throw UsageError("--duration: must be <= 3600 s");
    if (o->qp_files && o->out.empty()) throw UsageError("--qp-files: needs --out DIR");
    const VehicleModel model(io::load_vehicle(o->vehicle));
    MpcSettings settings;  // the defaults, with the exact solver driving the loop
    settings.solver = QpSolverChoice::kActiveSet;
    if (settings.Ts > o->duration) throw UsageError(fmt::format("--duration: must be >= Ts = {} s", settings.Ts));
    const double deg = std::numbers::pi / 180.0;
    const std::vector<Manoeuvre> manoeuvres = {
        {"hover", Vec4(2.0, 1.0, 1.0, 10.0 * deg)},
        {"depth", Vec4(0.0, 0.0, 1.0, 0.0)},
        {"heading", Vec4(0.0, 0.0, 0.0, 20.0 * deg)},
    };
    nlohmann::json runs = nlohmann::json::array();
    std::vector<RecordedQp> qps = record(model, settings, manoeuvres, o->duration, runs);
    const MpcController probe(model, settings);
    const Vec4 du_max = probe.du_max();

    // Exact reference: the active-set solver from a cold start; its KKT quality is reported too.
    int with_active_exact = 0;
    double ref_violation = 0.0, ref_stationarity = 0.0, ref_complementarity = 0.0, applied_error = 0.0;
    int ref_not_solved = 0;
    {
      qp::ActiveSetSolver exact(qps.front().H.rows(), qps.front().A.rows());
      for (RecordedQp& q : qps) {
        if (exact.solve(q.H, q.f, q.A, q.b) != qp::QpStatus::kSolved) ++ref_not_solved;
        const qp::QpResult& r = exact.result();
        q.x_exact = r.x;
        q.objective_exact = r.objective;
        q.active_exact = r.active_constraints;
        if (r.active_constraints > 0) ++with_active_exact;
        // Stationarity relative to the size of its terms (|f| sets the scale of H x and A^T lambda).
        ref_stationarity = std::max(ref_stationarity, r.kkt_residual / std::max(1.0, q.f.cwiseAbs().maxCoeff()));
        ref_violation = std::max(ref_violation, r.max_violation);
        ref_complementarity = std::max(ref_complementarity, r.complementarity / std::max(1.0, std::abs(r.objective)));
        applied_error = std::max(applied_error, scaled_error(q.applied, q.x_exact, du_max, q.x_exact.size()));
      }
    }

    nlohmann::json results = nlohmann::json::array(), results_active = nlohmann::json::array();
    for (const Configuration& c : configurations()) {
      const Evaluation ev = evaluate(c, qps, du_max, settings.Nc);
      nlohmann::json r = stats_json(c, ev.all);
      results_active.push_back(stats_json(c, ev.active));
      r["on_qps_with_active_constraints"] = results_active.back();
      results.push_back(std::move(r));
    }

    const Eigen::Index n = qps.front().H.rows(), m = qps.front().A.rows();
    nlohmann::json j;
    j["vehicle"] = model.vehicle().name;
    j["settings"] = {{"Ts", settings.Ts},
                     {"Np", settings.Np},
                     {"Nc", settings.Nc},
                     {"R", {settings.R[0], settings.R[1], settings.R[2], settings.R[3]}},
                     {"du_max", {du_max[0], du_max[1], du_max[2], du_max[3]}},
                     {"n", n},
                     {"m", m},
                     {"duration_per_manoeuvre", o->duration},
                     {"loop_solver", "active_set"},
                     {"optimal_tolerance", kOptimalTolerance},
                     {"errors", "|x - x*| / du_max of the DOF; first move = dU[0:4]"}};
    j["manoeuvres"] = runs;
    j["qps"] = static_cast<int>(qps.size());
    j["qps_with_active_constraints"] = with_active_exact;
    j["reference"] = {{"solver", "active_set (cold)"},
                      {"not_solved", ref_not_solved},
                      {"max_violation", ref_violation},
                      {"max_stationarity_relative", ref_stationarity},
                      {"max_complementarity_relative", ref_complementarity},
                      {"loop_applied_error_max", applied_error}};
    j["configurations"] = results;

    fmt::print("qp-study: {} with default MPC settings (Ts = {} s, Np = {}, Nc = {}: n = {}, m = {}), "
               "loop driven by the active-set solver\n",
               model.vehicle().name, settings.Ts, settings.Np, settings.Nc, n, m);
    for (const auto& r : runs) {
      fmt::print("  {:<8} {} samples, final xi,eta,zeta,psi = {:.3f}, {:.3f}, {:.3f}, {:.2f} deg\n",
                 r["name"].get<std::string>(), r["samples"].get<int>(), r["final_position"][0].get<double>(),
                 r["final_position"][1].get<double>(), r["final_position"][2].get<double>(),
                 r["final_position"][3].get<double>() / deg);
    }
    fmt::print("{} QPs, {} with an active constraint at the exact optimum; dU limit per DOF {:.1f}, {:.1f}, {:.1f}, "
               "{:.1f}\nerrors: |x - x*| / dU limit of the DOF (first move = dU[0:4]); solved!=opt: 'solved' but some "
               "entry off by > {:g}\n\n",
               qps.size(), with_active_exact, du_max[0], du_max[1], du_max[2], du_max[3], kOptimalTolerance);
    print_table(results);
    fmt::print("\nthe {} QPs with an active constraint at the exact optimum only:\n", with_active_exact);
    print_table(results_active);
    fmt::print("\nreference (active set, cold): {} not solved, max violation {:.2e}, stationarity {:.2e}, "
               "complementarity {:.2e} (relative); loop's applied dU vs reference: {:.2e}\n",
               ref_not_solved, ref_violation, ref_stationarity, ref_complementarity, applied_error);

    if (!o->out.empty()) {
      io::ensure_directory(o->out);
      const std::filesystem::path dir(o->out);
      if (o->qp_files) {
        // One file per manoeuvre (every sample, in order), and active.qp: only the QPs with an
        // active constraint at the optimum, from all manoeuvres (the ones where solvers differ).
        auto write_qps = [&](const std::string& file, auto&& keep) {
          std::ostringstream text;
          for (const RecordedQp& q : qps) {
            if (!keep(q)) continue;
            qp::QpProblem p;
            p.name = fmt::format("{} sample {} t = {:.2f} s (active at optimum: {})",
                                 manoeuvres[static_cast<std::size_t>(q.manoeuvre)].name, q.sample, q.t,
                                 q.active_exact);
            p.H = q.H;
            p.f = q.f;
            p.A = q.A;
            p.b = q.b;
            qp::write_qp_text(text, p);
          }
          const std::string path = (dir / file).string();
          io::write_text_file(path, text.str());
          fmt::print("wrote {}\n", path);
        };
        for (std::size_t k = 0; k < manoeuvres.size(); ++k) {
          write_qps(manoeuvres[k].name + ".qp", [k](const RecordedQp& q) { return q.manoeuvre == static_cast<int>(k); });
        }
        if (with_active_exact > 0) write_qps("active.qp", [](const RecordedQp& q) { return q.active_exact > 0; });
      }
      const std::string path = (dir / "qp-study.json").string();
      io::write_json_file(path, j);
      fmt::print("wrote {}\n", path);
    }
  });
}

}  // namespace uuvmpc::app
