// `uuvmpc qp FILE.json`: solve one QP  min 1/2 x'Hx + f'x  s.t.  Ax <= b, Aeq x = beq, lb <= x <= ub
// with either solver.
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/io/qp_file.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/qp/result_fields.hpp"

namespace uuvmpc::app {

void add_qp_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "qp", "Solve a QP  min 1/2 x'Hx + f'x  s.t.  Ax <= b, Aeq x = beq, lb <= x <= ub  read from JSON (docs/qp.md)");
  struct Options {
    std::string file, solver = "active-set";
    int max_sweeps = 0;
    double max_time = 0.0;
    bool textbook = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("FILE", o->file,
                  "JSON file {\"H\": [[...]], \"f\": [...], \"A\": [[...]], \"b\": [...], \"Aeq\": [[...]], \"beq\": [...], "
                  "\"lb\": [...], \"ub\": [...]}; all but H and f optional (null in lb / ub: no bound)")
      ->required();
  cmd->add_option("--solver", o->solver,
                  "hildreth | active-set (the active set also takes a positive semidefinite H, by a proximal iteration)")
      ->check(CLI::IsMember({"hildreth", "active-set"}))
      ->capture_default_str();
  cmd->add_option("--max-sweeps", o->max_sweeps, "Hildreth's sweep cap (default 500; textbook 38)")
      ->check(CLI::Range(1, 100000000));  // checked whichever solver, so that 0 or -1 is never taken silently
  cmd->add_option("--max-time", o->max_time, "wall-time budget of the solve, s (status time_limit when it runs out; "
                  "checked every sweep / iteration; default: none)");
  cmd->add_flag("--textbook", o->textbook, "Hildreth exactly as Wang's textbook: 38 sweeps, stop on small change of lambda");
  cmd->callback([o] {
    const io::QpFileProblem p = io::read_qp_file(o->file);
    const Eigen::Index n = p.f.size();
    if (!std::isfinite(o->max_time) || o->max_time < 0.0 || o->max_time > 3600.0) {
      throw UsageError("--max-time: must be in [0, 3600] s (0: no budget)");
    }
    // The problem form of qp_types.hpp (the MPC's inequality-only entry solve(H, f, A, b) is not
    // needed here: a cold general solve forms the active set's L^-T only when a constraint enters).
    const qp::QpSize size{n, p.A.rows(), p.Aeq.rows(), p.lb.size() > 0};
    std::unique_ptr<qp::QpSolver> solver;
    const bool hildreth = o->solver == "hildreth";
    if (hildreth) {
      qp::HildrethSettings hs = o->textbook ? qp::HildrethSettings::textbook() : qp::HildrethSettings{};
      if (o->max_sweeps < 0) throw UsageError("--max-sweeps: must be >= 1");
      if (o->max_sweeps > 0) hs.max_sweeps = o->max_sweeps;
      hs.max_time_s = o->max_time;
      solver = std::make_unique<qp::HildrethSolver>(size, hs);
    } else {
      qp::ActiveSetSettings as;
      as.max_time_s = o->max_time;
      as.semidefinite = true;
      solver = std::make_unique<qp::ActiveSetSolver>(size, as);
    }
    const qp::QpStatus st = solver->solve(qp::QpData{p.H, p.f, p.A, p.b, p.Aeq, p.beq, p.lb, p.ub});
    const qp::QpResult& r = solver->result();
    if (st == qp::QpStatus::kInvalid && r.defect != qp::QpDefect::kNumericalFailure) {
      throw UsageError(fmt::format("{}: key 'H': {}", o->file, qp::hessian_refusal(r.defect, hildreth, "--solver active-set")));
    }
    nlohmann::json out;
    qp::put_result_fields(solver->name(), st, r, [&](const char* key, const auto& value) {
      if constexpr (std::is_same_v<std::decay_t<decltype(value)>, Eigen::VectorXd>) {
        out[key] = std::vector<double>(value.data(), value.data() + value.size());
      } else {
        out[key] = value;
      }
    });
    fmt::print("{}\n", out.dump(2));
  });
}

}  // namespace uuvmpc::app
