#include "uuvmpc/control/mpc_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "uuvmpc/control/mpc_solve.hpp"
#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {

MpcSupervisor::MpcSupervisor(const MpcSettings& s, double Ts, const MpcQp& qp, int nu)
    : p_(s.saturation_priority),
      np_(s.Np),
      nc_(s.Nc),
      nu_(nu),
      Ts_(Ts),
      stage1_(qp.linear().size(), qp.bounds().size(), s.active_set),
      stage2_(qp.linear().size(), qp.bounds().size() + 2 * kDof * s.Np, s.active_set) {
  const int np = np_, n = nu * nc_;
  const auto nv = qp.linear().size(), m = qp.bounds().size();
  // The level filter's gain and the geometric ramp per sample (a ramp of 0 jumps).
  gain_ = Ts_ / (p_.time_constant + Ts_);
  ratio_ = p_.ramp_time > 0.0 ? std::pow(p_.weight_factor, Ts_ / p_.ramp_time) : 0.0;
  v_end_ = Eigen::VectorXd::Zero(nu);
  if (qp.constant_constraints()) (void)stage1_.prepare_constraints(qp.constraints());
  // Stage 2's rows start with M (its band rows are written when the stages run).
  E1_ = Eigen::MatrixXd::Zero(nv, nv);
  f1_ = Eigen::VectorXd::Zero(nv);
  M2_ = Eigen::MatrixXd::Zero(m + 2 * kDof * np, nv);
  M2_.topRows(m) = qp.constraints();
  gamma2_ = Eigen::VectorXd::Ones(m + 2 * kDof * np);
  q1_ = Eigen::VectorXd::Zero(kDof * np);
  qphi_ = Eigen::MatrixXd::Zero(kDof * np, n);
  W1_ = Eigen::MatrixXd::Zero(n, n);
  qerr1_ = Eigen::VectorXd::Zero(kDof * np);
  y1_ = Eigen::VectorXd::Zero(kDof * np);
}

void MpcSupervisor::measure(const Vec4& reference, const Vec4& y) noexcept {
  e_prev_ = run_.error;
  to_body_ = rotation_4dof(y[3]).transpose();
  Vec4 e = reference - y;
  e[3] = wrap_angle(e[3]);
  run_.error.noalias() = to_body_ * e;
}

void MpcSupervisor::weigh(double psi, MpcQp& qp) const noexcept {
  const bool weighted = (run_.weight.array() < 1.0).any();
  if (!weighted && !qp.output_weighted()) return;  // Qbar is the configured one: leave it bit for bit
  Vec4 q = qp.configured_output_weight();
  if (weighted) {
    // The diagonal of R(psi) diag(w_X, w_Y) R(psi)^T on xi, eta (SaturationPriority).
    const double c = std::cos(psi), sn = std::sin(psi);
    const double wx = run_.weight[0], wy = run_.weight[1];
    q[0] *= c * c * wx + sn * sn * wy;
    q[1] *= sn * sn * wx + c * c * wy;
    q[2] *= run_.weight[2];
    q[3] *= run_.weight[3];
  }
  qp.set_horizon_output_weight(q, weighted);
}

void MpcSupervisor::update(const MpcPrediction& pred, const MpcQp& qp, const Eigen::VectorXd& dU, bool moved,
                           const Eigen::VectorXd& v, const Vec4& u) noexcept {
  const SaturationPriority& p = p_;
  if (!p.enabled) return;
  {
    // The plan's error at the end of the horizon (r(k+Np) - y(k+Np) = err - Phi dU, last block),
    // per body DOF at the present heading: what the constrained QP expects to achieve.
    const int last = kDof * (np_ - 1);
    Vec4 ep = qp.prediction_error().segment<4>(last);
    if (moved) {
      // Phi's last block row times dU (block j: M_{Np-1-j} when Phi is Toeplitz), summed column
      // by column in order.
      Vec4 planned = Vec4::Zero();
      const auto last_row = pred.Phi().middleRows<4>(last);
      for (int j = 0; j < nc_; ++j) {
        for (int k = 0; k < nu_; ++k) planned += last_row.col(nu_ * j + k) * dU[nu_ * j + k];
      }
      ep -= planned;
    }
    run_.plan_error.noalias() = to_body_ * ep;
    run_.plan_valid = moved;
  }
  const Vec4& e_prev = e_prev_;
  const MpcPrediction::InputMatrix& G = pred.input_matrix();
  const double a = gain_, ratio = ratio_;
  // DOF i is at a limit under the command w (wrench G w) when it is pushed (the sign of its wrench
  // component) and every decision variable that pushes it that way sits at its bound in that
  // direction (G = I: u_i at its own limit).
  const auto at_limit_under = [&](int i, const Eigen::VectorXd& w, double wrench_i) {
    const double dir = wrench_i > 0.0 ? 1.0 : (wrench_i < 0.0 ? -1.0 : 0.0);
    if (dir == 0.0) return false;
    const double gmax = pred.input_row_max()[i];
    int contributing = 0;
    for (int j = 0; j < nu_ && gmax > 0.0; ++j) {
      const double g = dir * G(i, j);
      if (std::abs(g) <= 1e-6 * gmax) continue;
      ++contributing;
      const double tol = p.tolerance * (qp.v_max()[j] - qp.v_min()[j]);
      if (g > 0.0 ? !(w[j] >= qp.v_max()[j] - tol) : !(w[j] <= qp.v_min()[j] + tol)) return false;
    }
    return contributing > 0;
  };
  // The lexicographic stage also looks at the plan: its input once the Nc moves are made,
  // v + dU_1 + ... + dU_{Nc-1}, and that input's wrench.
  Vec4 u_end = u;
  if (p.lexicographic && run_.plan_valid) {
    v_end_ = v;
    for (int j = 1; j < nc_; ++j) v_end_ += dU.segment(nu_ * j, nu_);
    u_end = pred.identity_input() ? Vec4(v_end_) : Vec4(G.lazyProduct(v_end_));
  }
  for (int i = 0; i < kDof; ++i) {
    bool at_limit = at_limit_under(i, v, u[i]);
    // ... and losing ground: the error it pushes against is not shrinking (a long turn or transit
    // at full thrust, whose error shrinks, is a transient, not a reference the thrust cannot hold).
    at_limit = at_limit && std::abs(run_.error[i]) > std::abs(e_prev[i]);
    // ... and the QP's own plan, at these limits, does not bring it back: its error at the end of
    // the horizon is no closer to zero along the present error (a braking overshoot after a
    // thruster fault is at its limit with a growing error too, but its plan returns).
    const double e = run_.error[i];
    at_limit = at_limit && run_.plan_valid && run_.plan_error[i] * e >= e * e;
    run_.level[i] += a * ((at_limit ? 1.0 : 0.0) - run_.level[i]);
    const auto k = static_cast<std::size_t>(i);
    if (p.lexicographic) {
      // The lexicographic stage gives the DOF up at once (a trade made now cannot be undone by a
      // weight ramp seconds later), and before the command reaches the limit when the plan does:
      // its input after the Nc moves is at the limit and its error at the end of the horizon is
      // no smaller than the present one (the thrust it plans cannot bring the DOF back; a transit
      // or a braking transient at full thrust plans its error down). It takes the DOF back with
      // the level's hysteresis, and no sooner than time_constant after the last sample at which
      // either held (the plan's test comes and goes on the way to the limit).
      const bool planned = run_.plan_valid && at_limit_under(i, v_end_, u_end[i]) && std::abs(run_.plan_error[i]) >= std::abs(e) &&
                           std::abs(e) > 0.0;
      int& hold = run_.given_up_hold[k];
      if (at_limit || planned) {
        hold = std::max(1, static_cast<int>(std::lround(p.time_constant / Ts_)));
      } else if (hold > 0) {
        --hold;
      }
      run_.given_up[k] = hold > 0 || (run_.given_up[k] && run_.level[i] > p.leave);
    }
    if (!run_.saturated[k] && run_.level[i] >= p.enter) run_.saturated[k] = true;
    if (run_.saturated[k] && run_.level[i] <= p.leave) run_.saturated[k] = false;
    double& w = run_.weight[i];
    if (run_.saturated[k]) {
      w = std::max(p.weight_factor, w * ratio);
    } else if (w < 1.0) {
      w = ratio > 0.0 ? std::min(1.0, w / ratio) : 1.0;
    }
  }
}


bool MpcSupervisor::solve_stages(const MpcPrediction& pred, const MpcQp& qp, const Eigen::VectorXd& dU,
                                 StepInfo& info) noexcept {
  const SaturationPriority& p = p_;
  // The outputs held: those of the DOFs not given up (X or Y takes both horizontal positions,
  // which the heading mixes).
  std::array<bool, kDof> held{};
  held[0] = held[1] = !(run_.given_up[0] || run_.given_up[1]);
  held[2] = !run_.given_up[2];
  held[3] = !run_.given_up[3];
  std::uint8_t mask = 0;
  for (int o = 0; o < kDof; ++o) mask |= held[static_cast<std::size_t>(o)] ? std::uint8_t(1u << o) : std::uint8_t(0);
  if (mask == 0) return false;  // nothing left to hold first
  const int np = np_, nc = nc_, nu = nu_, n = nu * nc, m = static_cast<int>(qp.bounds().size());
  const Eigen::MatrixXd& P = pred.Phi();
  const Eigen::VectorXd& Qbar = qp.horizon_output_weight();
  const Eigen::VectorXd& err = qp.prediction_error();
  const Eigen::MatrixXd& Rv = qp.input_weight();
  // Stage 1: E1 = 2 (Phi^T Q1 Phi + Rbar), f1 = -2 Phi^T Q1 err (eq. 13 with Q1), the slacks'
  // terms as in E and f.
  for (int i = 0; i < np; ++i) {
    for (int o = 0; o < kDof; ++o) q1_[kDof * i + o] = held[static_cast<std::size_t>(o)] ? Qbar[kDof * i + o] : 0.0;
  }
  qphi_.noalias() = q1_.asDiagonal() * P;
  W1_.noalias() = P.transpose().lazyProduct(qphi_);
  E1_ = qp.hessian();
  E1_.topLeftCorner(n, n) = W1_ + W1_.transpose();  // symmetric bit for bit
  for (int j = 0; j < nc; ++j) E1_.block(nu * j, nu * j, nu, nu) += Rv + Rv.transpose();
  f1_ = qp.linear();
  qerr1_ = q1_.cwiseProduct(err);
  f1_.head(n).noalias() = -2.0 * P.transpose().lazyProduct(qerr1_);
  stage1_.clear_warm_start();
  qp::QpStatus st = qp.constant_constraints() ? stage1_.solve_prepared(E1_, f1_, qp.bounds())
                                                  : stage1_.solve(E1_, f1_, qp.constraints(), qp.bounds());
  const qp::QpResult& r1 = stage1_.result();
  info.qp_iterations += r1.iterations;
  if (st != qp::QpStatus::kSolved || !verified_optimal(r1, false, qp.bounds())) {
    info.priority_failed = true;
    return false;
  }
  info.held_outputs = mask;
  // Does the first QP's answer already keep the held outputs on stage 1's prediction?
  y1_.noalias() = P.lazyProduct(r1.x.head(n));
  qerr1_.noalias() = P.lazyProduct(dU.head(n));  // (qerr1_ is free: f1 is built)
  y1_ -= qerr1_;
  const double band_pos = p.band_m, band_psi = p.band_deg * std::numbers::pi / 180.0;
  bool within = true;
  for (int i = 0; i < np && within; ++i) {
    for (int o = 0; o < kDof; ++o) {
      if (held[static_cast<std::size_t>(o)] && !(std::abs(y1_[kDof * i + o]) <= (o == 3 ? band_psi : band_pos))) {
        within = false;
        break;
      }
    }
  }
  if (within) return false;  // it is stage 2's optimum too
  // Stage 2: the QP of this sample with the band rows  +-Phi_r dU <= +-Phi_r dU1 + band.
  if (!qp.constant_constraints()) M2_.topRows(m) = qp.constraints();  // its soft-output rows follow Phi
  gamma2_.head(m) = qp.bounds();
  y1_ += qerr1_;  // Phi dU1
  for (int o = 0, row = m; o < kDof; ++o) {
    const bool h = held[static_cast<std::size_t>(o)];
    const double band = o == 3 ? band_psi : band_pos;
    for (int i = 0; i < np; ++i, row += 2) {
      const int r = kDof * i + o;
      if (h) {
        M2_.row(row).head(n) = P.row(r);
        M2_.row(row + 1).head(n) = -P.row(r);
        gamma2_[row] = y1_[r] + band;
        gamma2_[row + 1] = -y1_[r] + band;
      } else {
        M2_.row(row).setZero();  // not held: a row 0 <= 1, always met
        M2_.row(row + 1).setZero();
        gamma2_[row] = gamma2_[row + 1] = 1.0;
      }
    }
  }
  stage2_.clear_warm_start();
  st = stage2_.solve(qp.hessian(), qp.linear(), M2_, gamma2_);
  const qp::QpResult& r2 = stage2_.result();
  info.qp_iterations += r2.iterations;
  if (st != qp::QpStatus::kSolved || !verified_optimal(r2, false, gamma2_)) {
    info.priority_failed = true;
    info.held_outputs = 0;
    return false;
  }
  info.active_constraints = r2.active_constraints;
  info.qp_max_violation = std::max(info.qp_max_violation, r2.max_violation);
  return true;
}

}  // namespace uuvmpc
