#include "uuvmpc/study/qp_study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/study/closed_loop.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 == 1 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

double maximum_of(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

namespace {

/// Largest |a_i - b_i| / du_max(i mod 4) over the first `count` entries.
double scaled_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Vec4& du_max, Eigen::Index count) {
  double e = 0.0;
  for (Eigen::Index i = 0; i < count; ++i) e = std::max(e, std::abs(a[i] - b[i]) / du_max[i % 4]);
  return e;
}

/// The previous sample's multipliers as MpcController's warm_start = "shifted" hands them on,
/// with any rows beyond the four groups zero.
Eigen::VectorXd shifted(const Eigen::VectorXd& lambda, int nc) {
  Eigen::VectorXd out = lambda;
  shift_multipliers(out, 4, nc);
  out.tail(out.size() - 16 * nc).setZero();
  return out;
}

QpStudyResult::Row evaluate(const QpSolverConfiguration& c, const std::vector<RecordedQp>& qps, const Vec4& du_max, int nc) {
  using Clock = std::chrono::steady_clock;
  QpStudyResult::Row ev;
  ev.configuration = c;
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
    if (c.warm && have_previous) solver->set_warm_start(c.shifted ? shifted(previous_lambda, nc) : previous_lambda);
    const auto t0 = Clock::now();
    const qp::QpStatus status = solver->solve(q.H, q.f, q.A, q.b);
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const qp::QpResult& r = solver->result();
    const bool usable_answer = status != qp::QpStatus::kInvalid && status != qp::QpStatus::kInfeasible;
    const double e_all = usable_answer ? scaled_error(r.x, q.x_exact, du_max, n) : 0.0;
    const double e_first = usable_answer ? scaled_error(r.x, q.x_exact, du_max, 4) : 0.0;
    auto add = [&](QpStudyStats& st) {
      ++st.qps;
      st.time_sum_s += seconds;
      if (!usable_answer) {
        ++st.infeasible_or_invalid;
        return;
      }
      if (r.active_constraints > 0) ++st.with_active;
      if (status == qp::QpStatus::kMaxIterations || status == qp::QpStatus::kTimeLimit) ++st.cap_hit;
      if (status == qp::QpStatus::kSolved) {
        ++st.solved;
        if (e_all > kQpStudyOptimalTolerance) ++st.solved_not_optimal;
      }
      if (e_first > kQpStudyVisibleError) ++st.visible;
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

}  // namespace

std::vector<QpSolverConfiguration> qp_study_configurations() {
  std::vector<QpSolverConfiguration> out;
  for (const bool warm : {false, true}) {
    const std::string suffix = warm ? "_warm" : "_cold";
    out.push_back({"hildreth_textbook" + suffix, "hildreth", qp::HildrethSettings::textbook(), warm});
    out.push_back({"hildreth_default" + suffix, "hildreth", qp::HildrethSettings{}, warm});
    // The sweeps alone (no polishing), as the procedure stands in the paper, at three caps.
    for (const int cap : {500, 2000, 10000}) {
      qp::HildrethSettings hs;
      hs.max_sweeps = cap;
      hs.polish = false;
      out.push_back({(cap == 500 ? std::string("hildreth_sweeps") : fmt::format("hildreth_sweeps_{}", cap)) + suffix,
                     "hildreth", hs, warm});
    }
    out.push_back({"active_set" + suffix, "active_set", {}, warm});
  }
  // The MPC's other warm start, from the shifted multipliers.
  out.push_back({"hildreth_default_shifted", "hildreth", qp::HildrethSettings{}, true, true});
  out.push_back({"active_set_shifted", "active_set", {}, true, true});
  // Group each solver's cold and warm rows together in the table.
  std::stable_sort(out.begin(), out.end(), [](const QpSolverConfiguration& a, const QpSolverConfiguration& b) {
    auto key = [](const QpSolverConfiguration& c) { return c.name.substr(0, c.name.rfind('_')); };
    auto rank = [](const std::string& k) {
      const char* order[] = {"hildreth_textbook", "hildreth_default", "hildreth_sweeps", "hildreth_sweeps_2000",
                             "hildreth_sweeps_10000", "active_set"};
      for (int i = 0; i < 6; ++i) {
        if (k == order[i]) return i;
      }
      return 6;
    };
    return rank(key(a)) < rank(key(b));
  });
  return out;
}

QpStudyResult run_qp_study(const std::vector<Scenario>& manoeuvres, double duration) {
  if (manoeuvres.empty()) throw QpStudyInputError("qp-study: no manoeuvres");
  QpStudyResult out;
  const Scenario& first = manoeuvres.front();
  out.vehicle = first.vehicle.name;
  out.settings = first.mpc;
  out.settings.solver = QpSolverChoice::kActiveSet;  // the exact MPC drives the loop
  out.sample_time = first.sample_time;
  out.duration = duration;
  if (!(duration >= first.sample_time)) {
    throw QpStudyInputError(fmt::format("--duration: must be >= the sample time {} s", first.sample_time));
  }
  for (std::size_t k = 0; k < manoeuvres.size(); ++k) {
    const Scenario& sc = manoeuvres[k];
    if (sc.actuation.thruster_level()) {
      throw QpStudyInputError(fmt::format("qp-study: scenario '{}' has thruster-level actuation; the study "
                                              "measures the wrench MPC's QPs (actuation.mode = \"wrench-box\")",
                                              sc.name));
    }
    MpcSettings settings = sc.mpc;
    settings.solver = QpSolverChoice::kActiveSet;
    settings.estimator = sc.estimator_settings();
    const auto model = std::make_shared<const VehicleModel>(sc.vehicle);
    MpcController mpc(model, sc.sample_time, settings);
    mpc.reset(sc.initial_state, Vec4::Zero());
    if (k == 0) {
      out.settings = mpc.settings();  // Np, Q and R as resolved from the vehicle
      out.du_max = mpc.du_max();
      out.n = mpc.qp_hessian().rows();
      out.m = mpc.qp_constraints().rows();
    } else if (mpc.qp_hessian().rows() != out.n || mpc.qp_constraints().rows() != out.m) {
      throw QpStudyInputError(fmt::format("qp-study: scenario '{}' poses QPs of another size than '{}'", sc.name,
                                              first.name));
    }
    Plant plant = scenario_plant(sc);  // the scenario's plant and loop, as every experiment's
    QpStudyManoeuvre run;
    run.name = sc.name;
    run.reference = sc.reference.at(duration);
    int sample = 0;
    ClosedLoopOptions options = scenario_loop_options(sc, {});
    options.on_sample = [&](const Measurement& m, const StepResult& res, const Controller&) {
      if (res.info.status != StepStatus::kOk) ++run.steps_not_ok;
      RecordedQp q;
      q.manoeuvre = static_cast<int>(k);
      q.sample = sample++;
      q.t = m.t;
      q.H = mpc.qp_hessian();
      q.f = mpc.qp_linear();
      q.A = mpc.qp_constraints();
      q.b = mpc.qp_bounds();
      q.applied = mpc.last_move_sequence();
      out.qps.push_back(std::move(q));
    };
    const ClosedLoopResult loop = run_closed_loop(plant, mpc, sc.reference, duration, options);
    run.samples = sample;
    run.final_position = loop.samples.back().x.tail<4>();
    out.manoeuvres.push_back(run);
  }

  // Exact reference: the active-set solver from a cold start; its KKT quality is reported too.
  qp::ActiveSetSolver exact(out.n, out.m);
  for (RecordedQp& q : out.qps) {
    if (exact.solve(q.H, q.f, q.A, q.b) != qp::QpStatus::kSolved) ++out.reference_not_solved;
    const qp::QpResult& r = exact.result();
    q.x_exact = r.x;
    q.objective_exact = r.objective;
    q.active_exact = r.active_constraints;
    if (r.active_constraints > 0) ++out.with_active_exact;
    // Stationarity relative to the size of its terms (|f| sets the scale of H x and A^T lambda).
    out.reference_stationarity =
        std::max(out.reference_stationarity, r.kkt_residual / std::max(1.0, q.f.cwiseAbs().maxCoeff()));
    out.reference_violation = std::max(out.reference_violation, r.max_violation);
    out.reference_complementarity =
        std::max(out.reference_complementarity, r.complementarity / std::max(1.0, std::abs(r.objective)));
    out.loop_applied_error =
        std::max(out.loop_applied_error, scaled_error(q.applied, q.x_exact, out.du_max, q.x_exact.size()));
  }
  for (const QpSolverConfiguration& c : qp_study_configurations()) {
    out.rows.push_back(evaluate(c, out.qps, out.du_max, out.settings.Nc));
  }
  return out;
}

}  // namespace uuvmpc
