#include "uuvmpc/control/mpc_solve.hpp"

#include <algorithm>
#include <cmath>

namespace uuvmpc {

void shift_multipliers(Eigen::Ref<Eigen::VectorXd> lambda, int nu, int nc) noexcept {
  const int n = nu * nc;
  for (int g = 0; g < 4; ++g) {
    auto block = lambda.segment(g * n, n);
    for (int j = 0; j + 1 < nc; ++j) block.segment(nu * j, nu) = block.segment(nu * (j + 1), nu);
    block.tail(nu).setZero();
  }
}

bool verified_optimal(const qp::QpResult& r, bool check_complementarity, const Eigen::VectorXd& gamma) noexcept {
  // Every answer: finite, and feasible to 1e-6 of the largest bound (thrust in N). The `<=`
  // forms are false for NaN. Hildreth's x(lambda) is stationary and lambda >= 0 by
  // construction; what remains of its KKT conditions is complementarity (1e-9 of the cost
  // scale). The active-set solver's answer satisfies complementarity by construction.
  if (!r.x.allFinite() || !std::isfinite(r.objective)) return false;
  const double gamma_scale = std::max(1.0, gamma.cwiseAbs().maxCoeff());
  if (!(r.max_violation <= 1e-6 * gamma_scale)) return false;
  return !check_complementarity ||
         r.complementarity <= 1e-9 * std::max(1.0, std::abs(r.objective));
}

MpcSolver::MpcSolver(const MpcSettings& s, const MpcQp& qp, int nu)
    : choice_(s.solver),
      on_unconverged_(s.on_unconverged),
      warm_start_(s.warm_start),
      nu_(nu),
      nc_(s.Nc),
      hildreth_(qp.linear().size(), qp.bounds().size(), s.hildreth),
      active_set_(qp.linear().size(), qp.bounds().size(), s.active_set) {
  run_.lambda_prev = Eigen::VectorXd::Zero(qp.bounds().size());
  run_.dU = Eigen::VectorXd::Zero(qp.linear().size());
  // The solvers' constant row data now, not in the first step (with soft output limits M's Phi
  // rows change at each re-linearisation and are prepared then).
  if (qp.constant_constraints()) {
    (void)hildreth_.prepare_constraints(qp.constraints());
    (void)active_set_.prepare_constraints(qp.constraints());
  }
}

void MpcSolver::reset() noexcept {
  run_.lambda_prev.setZero();
  run_.dU.setZero();
  run_.last_qp_unconstrained = false;
  hildreth_.clear_warm_start();
  active_set_.clear_warm_start();
}

void MpcSolver::prepare(const MpcQp& qp) noexcept {
  // A defect: the solve reports it.
  (void)primary_solver().prepare_hessian(qp.hessian(), !run_.last_qp_unconstrained && qp.constant_constraints());
}

bool MpcSolver::restore(const State& s) noexcept {
  if (s.lambda_prev.size() != run_.lambda_prev.size() || s.dU.size() != run_.dU.size()) return false;
  run_.lambda_prev = s.lambda_prev;
  run_.dU = s.dU;
  run_.last_qp_unconstrained = s.last_qp_unconstrained;
  return true;
}

qp::QpStatus MpcSolver::solve_on(qp::QpSolver& solver, const MpcQp& qp) noexcept {
  // Without output limits M is constant and was prepared at construction: the solver uses its
  // copy instead of comparing M with it at every sample (the same answer, bit for bit).
  return qp.constant_constraints() ? solver.solve_prepared(qp.hessian(), qp.linear(), qp.bounds())
                                   : solver.solve(qp.hessian(), qp.linear(), qp.constraints(), qp.bounds());
}

StepStatus MpcSolver::solve(const MpcQp& qp, StepInfo& info) noexcept {
  if (warm_start_ == WarmStart::kShifted) shift_multipliers(run_.lambda_prev, nu_, nc_);
  qp::QpSolver* primary = &primary_solver();
  primary->clear_warm_start();
  if (warm_start_ != WarmStart::kNone) primary->set_warm_start(run_.lambda_prev);
  qp::QpStatus st = solve_on(*primary, qp);
  const qp::QpResult* res = &primary->result();
  info.qp_iterations = res->iterations;
  info.qp_verified = false;
  StepStatus status = StepStatus::kOk;
  // Hildreth's own "solved" may only mean "the multipliers stopped moving" (the textbook rule,
  // which is scale-dependent): accept it only if the answer is verifiably optimal. An active-set
  // "solved" is checked too (finite, feasible): no step is kOk on an unverified answer.
  if (st == qp::QpStatus::kSolved && !verified_optimal(*res, primary == &hildreth_, qp.bounds())) {
    st = qp::QpStatus::kMaxIterations;
  }
  if ((st == qp::QpStatus::kMaxIterations || st == qp::QpStatus::kTimeLimit) && primary == &hildreth_) {
    switch (on_unconverged_) {
      case UnconvergedPolicy::kFallbackExact:
        active_set_.set_warm_start(res->lambda);
        st = solve_on(active_set_, qp);
        res = &active_set_.result();
        info.qp_iterations += res->iterations;
        status = StepStatus::kQpFallback;
        if (st == qp::QpStatus::kSolved && !verified_optimal(*res, false, qp.bounds())) {
          run_.dU.setZero();  // hold the last command: nothing verified to apply
          info.qp_max_violation = res->max_violation;
          return StepStatus::kNumericalError;
        }
        break;
      case UnconvergedPolicy::kApply:
        status = StepStatus::kQpNotConverged;
        st = qp::QpStatus::kSolved;  // applied below after clipping
        break;
      case UnconvergedPolicy::kHold:
        info.qp_max_violation = res->max_violation;
        run_.dU.setZero();
        return StepStatus::kQpNotConverged;
    }
  }
  info.qp_max_violation = res->max_violation;
  info.active_constraints = res->active_constraints;
  switch (st) {
    case qp::QpStatus::kSolved:
      run_.dU = res->x;
      run_.lambda_prev = res->lambda;
      run_.last_qp_unconstrained = res->active_constraints == 0;
      info.qp_verified = status != StepStatus::kQpNotConverged;  // kApply applies unverified x
      return status;
    case qp::QpStatus::kInfeasible:
      return StepStatus::kQpInfeasible;
    case qp::QpStatus::kMaxIterations:
    case qp::QpStatus::kTimeLimit:
      run_.dU.setZero();  // (an unverified active-set answer) hold the last command
      return StepStatus::kQpNotConverged;
    case qp::QpStatus::kInvalid:
      return StepStatus::kNumericalError;
  }
  return StepStatus::kNumericalError;
}

}  // namespace uuvmpc
