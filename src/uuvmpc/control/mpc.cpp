#include "uuvmpc/control/mpc.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <type_traits>

#include <fmt/format.h>

#include "uuvmpc/control/default_tuning.hpp"
#include "uuvmpc/control/linear_loop.hpp"
#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {

namespace {
constexpr int kNy = 4;   // outputs xi eta zeta psi
constexpr int kNu = 4;   // inputs Tx Ty Tz Mz

}  // namespace

void SaturationPriority::validate() const {
  validate_fields(*this);
  if (!(leave < enter)) {
    SettingsValidator().fail("leave", fmt::format("must be < enter = {:g} (got {:g})", enter, leave));
  }
}

void MpcSettings::validate() const {
  validate_fields(*this);
  const SettingsValidator v;
  if (Np > 0 && Nc > Np) v.fail("Nc", fmt::format("must be <= Np = {} (got {})", Np, Nc));
  if (Q && !(Q->maxCoeff() > 0.0)) v.fail("Q", "at least one output weight must be > 0");
  if (output_limits.has_upper() && output_limits.has_lower() && !(output_limits.zeta_min < output_limits.upper())) {
    v.fail("output_limits.zeta_min", fmt::format("must be < the upper depth bound {:g} m (got {:g})",
                                                 output_limits.upper(), output_limits.zeta_min));
  }
}

MpcSettings MpcSettings::resolved(const VehicleModel& model, double Ts) const {
  validate();
  MpcSettings s = *this;
  const Vec4 rate = mpc_thrust_rate(model.vehicle().thrusters, s.rate_limit, s.rate_full_range_s);
  if (s.Np == 0) s.Np = std::max(mpc_default_horizon(model, Ts, rate), s.Nc);
  if (!s.Q) s.Q = mpc_default_output_weight(model.vehicle());
  if (!s.R) s.R = mpc_default_input_weight(model);
  if (!s.reference_time) s.reference_time = mpc_default_reference_time(model, rate);
  return s;
}

IncrementalMpc::IncrementalMpc(const VehicleModel& model, double Ts, const MpcSettings& settings, int nu)
    : s_(settings.resolved(model, Ts)),
      Ts_(Ts),
      nu_(nu),
      lag_(s_.actuator_model == ActuatorModel::kLag && model.vehicle().thrusters.time_constant > 0.0),
      nz_(lag_ ? 12 : 8),
      estimator_(s_.estimator, model.vehicle().thrusters, Ts),
      hildreth_(nu * s_.Nc + s_.output_limits.count(), 4 * nu * s_.Nc + s_.output_limits.count() * (s_.Np + 1),
                s_.hildreth),
      active_set_(nu * s_.Nc + s_.output_limits.count(), 4 * nu * s_.Nc + s_.output_limits.count() * (s_.Np + 1),
                  s_.active_set),
      stage1_(nu * s_.Nc + s_.output_limits.count(), 4 * nu * s_.Nc + s_.output_limits.count() * (s_.Np + 1),
              s_.active_set),
      stage2_(nu * s_.Nc + s_.output_limits.count(),
              4 * nu * s_.Nc + s_.output_limits.count() * (s_.Np + 1) + 2 * kNy * s_.Np, s_.active_set) {
  if (nu < 1) throw std::invalid_argument("IncrementalMpc: at least one input");
  const int np = s_.Np, nc = s_.Nc, n = nu * nc, na = nz_ + kNy;
  nb_ = s_.output_limits.count();
  const int nv = n + nb_, m = 4 * n + nb_ * (np + 1);  // QP unknowns [dU; eps] and rows
  // SaturationPriority's level filter gain and geometric ramp per sample (a ramp of 0 jumps).
  const SaturationPriority& sp = s_.saturation_priority;
  priority_gain_ = Ts_ / (sp.time_constant + Ts_);
  // The largest acceleration of each DOF (xi, eta: the weaker horizontal one, the earth frame
  // turns with the heading).
  const Vec4 u_max = model.vehicle().thrusters.smaller();
  const Mat4& Mm = model.mass_matrix();
  for (int i = 0; i < kNy; ++i) {
    const double T = (*s_.reference_time)[i];
    reference_pole_[i] = T > 0.0 ? std::exp(-Ts_ / T) : 0.0;
    preview_samples_[i] = s_.Np;
    const double a_max = i < 2 ? std::min(u_max[0] / Mm(0, 0), u_max[1] / Mm(1, 1)) : u_max[i] / Mm(i, i);
    preview_jump_[i] = a_max * Ts_ * Ts_;
    if (s_.preview_time) preview_samples_[i] = std::clamp(static_cast<int>(std::lround((*s_.preview_time)[i] / Ts_)), 1, s_.Np);
  }
  priority_ratio_ = sp.ramp_time > 0.0 ? std::pow(sp.weight_factor, Ts_ / sp.ramp_time) : 0.0;
  G_ = InputMatrix::Zero(kNy, nu);
  if (nu == kNu) G_.setIdentity();
  g_row_max_ = G_.cwiseAbs().rowwise().maxCoeff();
  identity_input_ = nu == kNu;
  Rv_ = Eigen::MatrixXd::Zero(nu, nu);
  const double inf = std::numeric_limits<double>::infinity();
  v_min_ = Eigen::VectorXd::Constant(nu, -inf);
  v_max_ = Eigen::VectorXd::Constant(nu, inf);
  dv_max_ = Eigen::VectorXd::Constant(nu, inf);
  v_prev_ = Eigen::VectorXd::Zero(nu);
  v_ = Eigen::VectorXd::Zero(nu);
  F_ = Eigen::MatrixXd::Zero(kNy * np, na);
  for (int i = 0; i < np; ++i) F_.block(kNy * i, nz_, kNy, kNy).setIdentity();  // F = [S_{i+1}  I]: the I are constant
  Phi_ = Eigen::MatrixXd::Zero(kNy * np, n);
  QM_ = Eigen::MatrixXd::Zero(kNy * np, nu);
  W_ = Eigen::MatrixXd::Zero(nu, nu);
  E_ = Eigen::MatrixXd::Zero(nv, nv);
  f_ = Eigen::VectorXd::Zero(nv);
  gamma_ = Eigen::VectorXd::Zero(m);
  err_ = Eigen::VectorXd::Zero(kNy * np);
  qerr_ = Eigen::VectorXd::Zero(kNy * np);
  rs_ = Eigen::VectorXd::Zero(kNy * np);
  xa_ = Eigen::VectorXd::Zero(na);
  BmG_ = Eigen::MatrixXd::Zero(nz_, nu);
  dU_ = Eigen::VectorXd::Zero(nv);
  lambda_prev_ = Eigen::VectorXd::Zero(m);
  Qbar_ = s_.Q->replicate(np, 1);
  Qbar_used_ = Qbar_;
  Rv_used_ = Rv_;
  // Eq. 15: M = [-C2; C2; -I; I], C2 block lower-triangular of identities. Constant.
  M_ = Eigen::MatrixXd::Zero(m, nv);
  for (int i = 0; i < nc; ++i) {
    for (int j = 0; j <= i; ++j) {
      M_.block(nu * i, nu * j, nu, nu) = -Eigen::MatrixXd::Identity(nu, nu);
      M_.block(n + nu * i, nu * j, nu, nu) = Eigen::MatrixXd::Identity(nu, nu);
    }
  }
  M_.block(2 * n, 0, n, n) = -Eigen::MatrixXd::Identity(n, n);
  M_.block(3 * n, 0, n, n) = Eigen::MatrixXd::Identity(n, n);
  // Soft output rows: -eps <= 0 (constant); the Phi rows are filled by build_qp. The slack
  // columns of the output rows are -1 (constant).
  for (int b = 0; b < nb_; ++b) {
    M_.block(4 * n + b * np, n + b, np, 1).setConstant(-1.0);
    M_(4 * n + nb_ * np + b, n + b) = -1.0;
  }
  // The solvers' constant row data now, not in the first step (without output limits M stays
  // as it is; with them its Phi rows change at each re-linearisation and are prepared then).
  if (nb_ == 0) {
    (void)hildreth_.prepare_constraints(M_);
    (void)active_set_.prepare_constraints(M_);
    (void)stage1_.prepare_constraints(M_);
  }
  // SaturationPriority's lexicographic stages: stage 2's rows start with M (its band rows are
  // written when the stages run).
  E1_ = Eigen::MatrixXd::Zero(nv, nv);
  f1_ = Eigen::VectorXd::Zero(nv);
  M2_ = Eigen::MatrixXd::Zero(m + 2 * kNy * np, nv);
  M2_.topRows(m) = M_;
  gamma2_ = Eigen::VectorXd::Ones(m + 2 * kNy * np);
  q1_ = Eigen::VectorXd::Zero(kNy * np);
  qphi_ = Eigen::MatrixXd::Zero(kNy * np, n);
  W1_ = Eigen::MatrixXd::Zero(n, n);
  y1_ = Eigen::VectorXd::Zero(kNy * np);
}

void IncrementalMpc::set_output_weight(const Vec4& Q) noexcept {
  s_.Q = Q;
  Qbar_ = Q.replicate(s_.Np, 1);
  qbar_weighted_ = false;
  apply_priority(0.0);
  hessian_current_ = false;
  prepared_ = false;
}

Vec4 IncrementalMpc::fit_output_weight_to_noise(const VehicleModel& model, const Vec8& x0, double budget,
                                                const Vec4& u_max) {
  // The prediction at x0 (the loop's operating point), as the first step would build it.
  const ActuatedModel prediction = discretise_actuated(model, x0, Ts_, lag_);
  build_prediction(prediction);
  const ActuatedModel plant = loop_plant(model, x0, Ts_);
  const Vec4 start = *s_.Q;
  const Vec4 floor = kNoiseFitFloor * start;
  Vec4 q = start, q_good = start;
  LoopAnalysis a = analyse_loop(mpc_loop(*this, prediction, plant, x0, q), Ts_, false);
  Vec4 noise = a.command_std;
  // Per output: its weight times (0.9 allowed / noise)^2 while the DOF is over its budget
  // (thrust noise grows about as the square root of the weight), never below the floor and
  // never into a loop that is not stable (a finite horizon with a very small Q can be).
  for (int round = 0; round < 16; ++round) {
    Vec4 next = q;
    bool changed = false;
    for (int i = 0; i < 4; ++i) {
      const double allowed = budget * u_max[i];
      if (noise[i] > allowed && q[i] > floor[i]) {
        next[i] = std::max(q[i] * std::clamp(std::pow(0.9 * allowed / noise[i], 2.0), 0.01, 0.9), floor[i]);
        changed = true;
      }
    }
    if (!changed) break;
    const LoopAnalysis b = analyse_loop(mpc_loop(*this, prediction, plant, x0, next), Ts_, false);
    if (!b.stable || b.max_pole_magnitude > kNoiseFitMaxPole) break;  // keep the last stable weights
    q = next;
    q_good = next;
    noise = b.command_std;
  }
  set_output_weight(q_good);
  prediction_current_ = false;  // the first step rebuilds it at its own estimate
  return noise;
}

Vec4 IncrementalMpc::fit_preview_time(const VehicleModel& model, const Vec8& x0) {
  using Eigen::MatrixXd;
  using Eigen::VectorXd;
  const ActuatedModel md = discretise_actuated(model, x0, Ts_, lag_);
  build_prediction(md);
  const int np = s_.Np, nu = nu_, nv = nu * s_.Nc, nz = nz_;
  const MatrixXd& P = Phi();
  const VectorXd qbar = s_.Q->replicate(np, 1);
  MatrixXd H = P.leftCols(nv).transpose() * qbar.asDiagonal() * P.leftCols(nv);
  for (int j = 0; j < s_.Nc; ++j) H.block(nu * j, nu * j, nu, nu) += Rv_;
  // The first move of eq. 14: dv = K1 (Rs - F x_a).
  const MatrixXd K1 = H.ldlt().solve(P.leftCols(nv).transpose() * qbar.asDiagonal()).topRows(nu);
  const MatrixXd KF = K1 * F_;
  const MatrixXd Ad = md.Ad.topLeftCorner(nz, nz);
  const int S = np + 2;  // the step's sample: first seen at lead Np (preview col i is r(k+1+i))
  const auto r_at = [&](int t) { return t >= S ? 1.0 : 0.0; };
  const auto wrong_way = [&](int d, int L) {
    VectorXd xa = VectorXd::Zero(nz + kNy), Rs(kNy * np);
    double worst = 0.0;
    for (int k = 0; k < S; ++k) {
      Rs.setZero();
      // The unit step is a jump: shown only once it is within L (as step() holds it).
      const int jump = S - (k + 1);  // its preview index
      double e = r_at(k) - xa[nz + d], a_i = 1.0;
      for (int i = 0; i < np; ++i) {
        a_i *= reference_pole_[d];
        const int shown = jump >= L ? std::min(i, jump - 1) : i;
        Rs[kNy * i + d] = r_at(k + 1 + shown) - a_i * e;
      }
      const VectorXd dv = K1 * Rs - KF * xa;
      const VectorXd dz = Ad * xa.head(nz) + BmG_ * dv;
      xa.head(nz) = dz;
      xa.tail<kNy>() += dz.segment<kNy>(kXi);
      worst = std::max(worst, -xa[nz + d]);
    }
    return worst;
  };
  Vec4 T;
  for (int d = 0; d < kNy; ++d) {
    int L = np;
    while (L > 1 && !(wrong_way(d, L) <= kPreviewWrongWay)) --L;
    preview_samples_[d] = L;
    T[d] = L * Ts_;
  }
  s_.preview_time = T;
  prediction_current_ = false;  // the first step rebuilds it at its own estimate
  return T;
}

void IncrementalMpc::set_input_matrix(const InputMatrix& G) noexcept {
  G_ = G;
  g_row_max_ = G_.cwiseAbs().rowwise().maxCoeff();  // changes only with the thrusters' health
  identity_input_ = false;
  prediction_current_ = false;
  hessian_current_ = false;
  u_prev_.noalias() = G_.lazyProduct(v_prev_);
}

void IncrementalMpc::set_limits(const Eigen::VectorXd& v_min, const Eigen::VectorXd& v_max,
                                const Eigen::VectorXd& dv_max) noexcept {
  v_min_ = v_min;
  v_max_ = v_max;
  dv_max_ = dv_max;
}

void IncrementalMpc::set_previous_input(Eigen::Index i, double value) noexcept {
  if (i < 0 || i >= nu_) return;
  v_prev_[i] = value;
  u_prev_.noalias() = G_.lazyProduct(v_prev_);
}

Vec4 IncrementalMpc::reset(const VehicleModel& model, const Vec8& x0, const Eigen::VectorXd& v0) {
  if (v0.size() != nu_) throw std::invalid_argument("IncrementalMpc::reset: wrong input size");
  fixed_model_ = discretise_actuated(model, x0, Ts_, lag_);
  model_d_ = fixed_model_;
  v_prev_ = v0.cwiseMax(v_min_).cwiseMin(v_max_);
  u_prev_ = identity_input_ ? Vec4(v_prev_) : Vec4(G_ * v_prev_);
  // The command is taken as applied long enough to be delivered: T(0) = G v0.
  estimator_.reset(x0, u_prev_, fixed_model_);
  lambda_prev_.setZero();
  dU_.setZero();
  output_bias_.setZero();
  saturation_level_.setZero();
  priority_error_.setZero();
  plan_error_.setZero();
  plan_valid_ = false;
  priority_weight_.setOnes();
  saturated_ = {};
  given_up_ = {};
  given_up_hold_ = {};
  apply_priority(0.0);
  linearised_ = false;
  prediction_current_ = false;
  hessian_current_ = false;
  prepared_ = false;
  relinearised_pending_ = false;
  last_qp_unconstrained_ = false;
  hildreth_.clear_warm_start();
  active_set_.clear_warm_start();
  return u_prev_;
}

IncrementalMpc::State IncrementalMpc::state() const {
  return {estimator_.state(), v_prev_,                             fixed_model_,     model_d_,
          linearised_A_,     linearised_,       lambda_prev_,      dU_,              output_bias_,
          saturation_level_, priority_weight_,  saturated_,        priority_error_,  given_up_,        given_up_hold_,   relinearised_pending_, last_qp_unconstrained_};
}

bool IncrementalMpc::restore(const State& s) noexcept {
  if (s.lambda_prev.size() != lambda_prev_.size() || s.dU.size() != dU_.size() || s.v_prev.size() != nu_) {
    return false;
  }
  if (!estimator_.restore(s.estimator)) return false;
  v_prev_ = s.v_prev;
  u_prev_.noalias() = G_.lazyProduct(v_prev_);
  fixed_model_ = s.fixed_model;
  model_d_ = s.model;
  linearised_A_ = s.linearised_A;
  linearised_ = s.linearised;
  lambda_prev_ = s.lambda_prev;
  dU_ = s.dU;
  output_bias_ = s.output_bias;
  saturation_level_ = s.saturation_level;
  priority_weight_ = s.priority_weight;
  saturated_ = s.saturated;
  priority_error_ = s.priority_error;
  given_up_ = s.given_up;
  given_up_hold_ = s.given_up_hold;
  relinearised_pending_ = s.relinearised_pending;
  last_qp_unconstrained_ = s.last_qp_unconstrained;
  prediction_current_ = false;  // rebuilt from the restored model at the next step
  hessian_current_ = false;
  prepared_ = false;
  return true;
}

void IncrementalMpc::apply_priority(double psi) noexcept {
  const bool weighted = (priority_weight_.array() < 1.0).any();
  if (!weighted && !qbar_weighted_) return;  // Qbar is the configured one: leave it bit for bit
  Vec4 q = *s_.Q;
  if (weighted) {
    // The diagonal of R(psi) diag(w_X, w_Y) R(psi)^T on xi, eta (SaturationPriority).
    const double c = std::cos(psi), sn = std::sin(psi);
    const double wx = priority_weight_[0], wy = priority_weight_[1];
    q[0] *= c * c * wx + sn * sn * wy;
    q[1] *= sn * sn * wx + c * c * wy;
    q[2] *= priority_weight_[2];
    q[3] *= priority_weight_[3];
  }
  for (int i = 0; i < s_.Np; ++i) Qbar_.segment<4>(kNy * i) = q;
  qbar_weighted_ = weighted;
}

void IncrementalMpc::update_priority(const Eigen::VectorXd& v, const Vec4& u, const Vec4& e_prev) noexcept {
  const SaturationPriority& p = s_.saturation_priority;
  if (!p.enabled) return;
  const double a = priority_gain_, ratio = priority_ratio_;
  // DOF i is at a limit under the command w (wrench G w) when it is pushed (the sign of its wrench
  // component) and every decision variable that pushes it that way sits at its bound in that
  // direction (G = I: u_i at its own limit).
  const auto at_limit_under = [&](int i, const Eigen::VectorXd& w, double wrench_i) {
    const double dir = wrench_i > 0.0 ? 1.0 : (wrench_i < 0.0 ? -1.0 : 0.0);
    if (dir == 0.0) return false;
    const double gmax = g_row_max_[i];
    int contributing = 0;
    for (int j = 0; j < nu_ && gmax > 0.0; ++j) {
      const double g = dir * G_(i, j);
      if (std::abs(g) <= 1e-6 * gmax) continue;
      ++contributing;
      const double tol = p.tolerance * (v_max_[j] - v_min_[j]);
      if (g > 0.0 ? !(w[j] >= v_max_[j] - tol) : !(w[j] <= v_min_[j] + tol)) return false;
    }
    return contributing > 0;
  };
  // The lexicographic stage also looks at the plan: its input once the Nc moves are made,
  // v + dU_1 + ... + dU_{Nc-1} (in v_, free after the step), and that input's wrench.
  Vec4 u_end = u;
  if (p.lexicographic && plan_valid_) {
    v_ = v;
    for (int j = 1; j < s_.Nc; ++j) v_ += dU_.segment(nu_ * j, nu_);
    u_end = identity_input_ ? Vec4(v_) : Vec4(G_.lazyProduct(v_));
  }
  for (int i = 0; i < kNy; ++i) {
    bool at_limit = at_limit_under(i, v, u[i]);
    // ... and losing ground: the error it pushes against is not shrinking (a long turn or transit
    // at full thrust, whose error shrinks, is a transient, not a reference the thrust cannot hold).
    at_limit = at_limit && std::abs(priority_error_[i]) > std::abs(e_prev[i]);
    // ... and the QP's own plan, at these limits, does not bring it back: its error at the end of
    // the horizon is no closer to zero along the present error (a braking overshoot after a
    // thruster fault is at its limit with a growing error too, but its plan returns).
    const double e = priority_error_[i];
    at_limit = at_limit && plan_valid_ && plan_error_[i] * e >= e * e;
    saturation_level_[i] += a * ((at_limit ? 1.0 : 0.0) - saturation_level_[i]);
    const auto k = static_cast<std::size_t>(i);
    if (p.lexicographic) {
      // The lexicographic stage gives the DOF up at once (a trade made now cannot be undone by a
      // weight ramp seconds later), and before the command reaches the limit when the plan does:
      // its input after the Nc moves is at the limit and its error at the end of the horizon is
      // no smaller than the present one (the thrust it plans cannot bring the DOF back; a transit
      // or a braking transient at full thrust plans its error down). It takes the DOF back with
      // the level's hysteresis, and no sooner than time_constant after the last sample at which
      // either held (the plan's test comes and goes on the way to the limit).
      const bool planned = plan_valid_ && at_limit_under(i, v_, u_end[i]) && std::abs(plan_error_[i]) >= std::abs(e) &&
                           std::abs(e) > 0.0;
      int& hold = given_up_hold_[k];
      if (at_limit || planned) {
        hold = std::max(1, static_cast<int>(std::lround(p.time_constant / Ts_)));
      } else if (hold > 0) {
        --hold;
      }
      given_up_[k] = hold > 0 || (given_up_[k] && saturation_level_[i] > p.leave);
    }
    if (!saturated_[k] && saturation_level_[i] >= p.enter) saturated_[k] = true;
    if (saturated_[k] && saturation_level_[i] <= p.leave) saturated_[k] = false;
    double& w = priority_weight_[i];
    if (saturated_[k]) {
      w = std::max(p.weight_factor, w * ratio);
    } else if (w < 1.0) {
      w = ratio > 0.0 ? std::min(1.0, w / ratio) : 1.0;
    }
  }
}


namespace {

/// True when Am (the z block of Ad, states ordered nu, eta[, T]) has the block pattern of the
/// vehicle models:  Am = [Avv 0 AvT; Aev I AeT; 0 0 diag(a)]  (the T rows and block only for
/// NZ = 12). The body velocities do not depend on the position or the heading (eq. 5's A has no
/// eta columns in its nu rows), eta integrates the velocities (eta block exactly I), and each
/// thrust state lags on its own. The matrix exponential keeps these zeros and ones exactly at
/// every state tried; a model that couples the blocks takes the general product instead.
template <int NZ>
bool has_vehicle_pattern(const Eigen::Matrix<double, NZ, NZ>& Am) noexcept {
  if (!Am.template block<4, 4>(0, 4).isZero(0.0)) return false;
  if (Am.template block<4, 4>(4, 4) != Eigen::Matrix4d::Identity()) return false;
  if constexpr (NZ == 12) {
    if (!Am.template block<4, 8>(8, 0).isZero(0.0)) return false;
    const Eigen::Matrix4d T = Am.template block<4, 4>(8, 8);
    if (T != Eigen::Matrix4d(T.diagonal().asDiagonal())) return false;
  }
  return true;
}

/// One step of P_{k+1} = P_k Am on the vehicle pattern (has_vehicle_pattern): P's eta block
/// stays I (P_1 = Cm Am has it, and I Aee = I), so only
///   Pv <- Pv Avv + Aev,   PT <- Pv AvT + AeT + PT diag(a),
/// 2 x 64 multiply-adds and 16 scalings instead of the 4 x 12 x 12 of the general product. The
/// terms are summed in the general product's order (the dropped ones are exact zeros), so the
/// result is the same.
template <int NZ>
void advance_on_pattern(Eigen::Matrix<double, 4, NZ>& P, const Eigen::Matrix<double, NZ, NZ>& Am) noexcept {
  Eigen::Matrix<double, 4, NZ> next;
  for (int c = 0; c < 4; ++c) {
    Eigen::Vector4d acc = P.col(0) * Am(0, c);
    for (int k = 1; k < 4; ++k) acc += P.col(k) * Am(k, c);
    next.col(c) = acc + Am.template block<4, 1>(4, c);
  }
  next.template middleCols<4>(4) = P.template middleCols<4>(4);  // I
  if constexpr (NZ == 12) {
    for (int c = 8; c < 12; ++c) {
      Eigen::Vector4d acc = P.col(0) * Am(0, c);
      for (int k = 1; k < 4; ++k) acc += P.col(k) * Am(k, c);
      acc += Am.template block<4, 1>(4, c);
      next.col(c) = acc + P.col(c) * Am(c, c);
    }
  }
  P = next;
}

/// Eqs. 8-10 by structure, for an n-state model z (NZ = n, fixed so that the 4 x n products
/// below are unrolled). With Aa = [Am 0; Cm Am I], Ba = [Bm; Cm Bm], Ca = [0 I]:
///   Aa^i = [Am^i 0; Cm (Am + ... + Am^i) I],  so  Ca Aa^i = [S_i  I],  S_i = sum_{k=1..i} Cm Am^k,
///   Markov parameter M_i = Ca Aa^i Ba G = (Cm + S_i) Bm G.
/// One 4 x n by n x n product per sample (P_k = Cm Am^k by P_{k+1} = P_k Am, on Am's block
/// pattern where it has it) instead of the (n + 4)-square powers of Aa. F's block row i is
/// Ca Aa^{i+1} = [S_{i+1}  I] (the I blocks are written once, at construction); the Markov
/// parameters [M_0; ...; M_{Np-1}] are the first block column of Phi, Phi(i, j) = M_{i-j}.
/// NU: the number of decision inputs when fixed (4, the wrench MPC), else Eigen::Dynamic; the
/// 4-row blocks written per sample are fixed-size, so Eigen copies them unrolled (with its
/// assertions on, the dynamic-size copies cost as much as the products).
template <int NZ, int NU>
void predict_by_structure(const ActuatedModel& md, const Eigen::MatrixXd& BmG_dynamic, int np, int nu,
                          Eigen::MatrixXd& F, Eigen::MatrixXd& Phi) noexcept {
  using Row = Eigen::Matrix<double, 4, NZ>;
  using Input = std::conditional_t<NU == Eigen::Dynamic, const Eigen::MatrixXd&, const Eigen::Matrix<double, NZ, NU>>;
  const Input BmG = BmG_dynamic;
  const Eigen::Matrix<double, NZ, NZ> Am = md.Ad.template topLeftCorner<NZ, NZ>();
  const bool pattern = has_vehicle_pattern<NZ>(Am);
  Row P = Am.template middleRows<4>(4);  // Cm Am (Cm picks z(4..7))
  Row S = P;                             // S_1
  const auto CmBmG = BmG.template middleRows<4>(4);
  Phi.template block<4, NU>(0, 0, 4, nu) = CmBmG;  // M_0 = Cm Bm G
  F.template block<4, NZ>(0, 0) = S;
  for (int i = 1; i < np; ++i) {
    auto markov = Phi.template block<4, NU>(4 * i, 0, 4, nu);
    markov.noalias() = S.lazyProduct(BmG);
    markov += CmBmG;  // (Cm + S_i) Bm G
    if (pattern) {
      advance_on_pattern<NZ>(P, Am);
    } else {
      P = P.lazyProduct(Am).eval();  // coefficient-wise: Eigen would send a 4 x 12 x 12 product to its GEMM
    }
    S += P;  // S_{i+1}
    F.template block<4, NZ>(4 * i, 0) = S;
  }
}

}  // namespace

void IncrementalMpc::build_prediction(const ActuatedModel& md) noexcept {
  const int nz = nz_, nu = nu_;
  // The decision variables enter through G: Bm G (G = I for the wrench MPC: Bm itself).
  if (identity_input_) {
    BmG_ = md.Bd.topLeftCorner(nz, kNu);
  } else {
    BmG_.noalias() = md.Bd.topRows(nz).lazyProduct(G_);
  }
  if (nz == 12) {
    if (nu == kNu) {
      predict_by_structure<12, kNu>(md, BmG_, s_.Np, nu, F_, Phi_);
    } else {
      predict_by_structure<12, Eigen::Dynamic>(md, BmG_, s_.Np, nu, F_, Phi_);
    }
  } else if (nu == kNu) {
    predict_by_structure<8, kNu>(md, BmG_, s_.Np, nu, F_, Phi_);
  } else {
    predict_by_structure<8, Eigen::Dynamic>(md, BmG_, s_.Np, nu, F_, Phi_);
  }
  phi_filled_ = false;  // Phi's other block columns: on request (Phi()), the step needs only M_i
  hessian_current_ = false;
}

const Eigen::MatrixXd& IncrementalMpc::Phi() const noexcept {
  if (!phi_filled_) {
    // Phi(i, j) = M_{i-j}: block column j is block column 0 moved down j blocks (zeros above).
    const int nu = nu_;
    for (int j = 1; j < s_.Nc; ++j) {
      Phi_.block(kNy * j, nu * j, kNy * (s_.Np - j), nu) = Phi_.block(0, 0, kNy * (s_.Np - j), nu);
    }
    phi_filled_ = true;
  }
  return Phi_;
}

void IncrementalMpc::update_hessian() noexcept {
  // qp::same_entries, not Eigen's ==: with assertions on that cost about 2 k instructions on Qbar
  // and Rv, and prepare() and the step each ask.
  if (hessian_current_ && qp::same_entries(Qbar_, Qbar_used_) && qp::same_entries(Rv_, Rv_used_)) return;
  const int nu = nu_;
  const int np = s_.Np, nc = s_.Nc;
  // Block Toeplitz Phi(i, j) = M_{i-j}: for k >= j, with d = k - j,
  //   E(j, k)/2 = sum_{i=k..Np-1} M_{i-j}^T Q M_{i-k} + [j = k] Rv = W_d(Np-1-k) + [d = 0] Rv,
  //   W_d(L) = sum_{l=0..L} M_{l+d}^T Q M_l,
  // so each diagonal d of blocks is one running sum: W_d(Np - Nc) for the last block column,
  // then one 4-row term more per block up the diagonal (Nc Np small products in all, instead
  // of the 4Np x nv x nv product Phi^T Qbar Phi). E is symmetric bit for bit by construction.
  const auto Mv = Phi_.leftCols(nu);
  QM_.noalias() = Qbar_.asDiagonal() * Mv;
  for (int d = 0; d < nc; ++d) {
    const int len = kNy * (np - nc + 1);
    W_.noalias() = Mv.middleRows(kNy * d, len).transpose().lazyProduct(QM_.topRows(len));
    for (int k = nc - 1;; --k) {
      const int j = k - d;
      auto block = E_.block(nu * j, nu * k, nu, nu);
      if (d == 0) {
        block = W_ + W_.transpose();  // 2 W, symmetric bit for bit (a + b = b + a)
        block += Rv_ + Rv_.transpose();
      } else {
        block = 2.0 * W_;
        E_.block(nu * k, nu * j, nu, nu) = block.transpose();
      }
      if (k == d) break;
      const int l = np - k;  // the next block up the diagonal sums l = 0..Np-k
      W_.noalias() += Mv.middleRows(kNy * (l + d), kNy).transpose().lazyProduct(QM_.middleRows(kNy * l, kNy));
    }
  }
  Qbar_used_ = Qbar_;
  Rv_used_ = Rv_;
  hessian_current_ = true;
}

void IncrementalMpc::build_qp(const Eigen::Ref<const Eigen::VectorXd>& xa, const Vec4& reference,
                              const Eigen::Ref<const Eigen::VectorXd>& v_prev) noexcept {
  for (int i = 0; i < s_.Np; ++i) rs_.segment<4>(kNy * i) = reference;  // eq. 12
  build_qp_preview(xa, rs_, v_prev);
}

void IncrementalMpc::build_qp_preview(const Eigen::Ref<const Eigen::VectorXd>& xa,
                                      const Eigen::Ref<const Eigen::VectorXd>& Rs,
                                      const Eigen::Ref<const Eigen::VectorXd>& v_prev) noexcept {
  const int nu = nu_, n = nu * s_.Nc;
  // Eqs. 12-13: err = Rs - F x_a;  E = 2 (Phi^T Qbar Phi + Rbar);  f = -2 Phi^T Qbar err.
  err_.noalias() = -F_ * xa;
  err_ += Rs;
  const int np = s_.Np, nc = s_.Nc;
  update_hessian();
  // f_j = -2 sum_{i>=j} M_{i-j}^T Q err_i  (block row j of -2 Phi^T Qbar err).
  qerr_ = Qbar_.cwiseProduct(err_);
  for (int j = 0; j < nc; ++j) {
    const int len = kNy * (np - j);
    f_.segment(nu * j, nu).noalias() = -2.0 * (Phi_.leftCols(nu).topRows(len).transpose() * qerr_.segment(kNy * j, len));
  }
  // Soft output limits: the depth rows of Phi and of F x_a (= Rs - err) for every predicted sample.
  const OutputLimits& ol = s_.output_limits;
  int b = 0;
  for (int sign : {+1, -1}) {
    if ((sign > 0 && !ol.has_upper()) || (sign < 0 && !ol.has_lower())) continue;
    const double bound = sign > 0 ? ol.upper() : ol.zeta_min;
    const int row0 = 4 * n + b * s_.Np;
    for (int i = 0; i < s_.Np; ++i) {
      const int r = kNy * i + 2;  // zeta
      // Row r of Phi: M_{i-j}'s row 2 in block column j <= i (zeros beyond: set at construction).
      for (int j = 0; j <= std::min(i, nc - 1); ++j) {
        M_.row(row0 + i).segment(nu * j, nu) = static_cast<double>(sign) * Phi_.row(r - kNy * j).head(nu);
      }
      gamma_[row0 + i] = sign * (bound - (Rs[r] - err_[r]));
    }
    E_(n + b, n + b) = 2.0 * ol.slack_weight;
    f_[n + b] = ol.penalty;
    gamma_[4 * n + nb_ * s_.Np + b] = 0.0;
    ++b;
  }
  // Eq. 15: gamma = [-Umin + C1 u(k-1); Umax - C1 u(k-1); -dUmin; dUmax], dUmin = -dUmax.
  for (int j = 0; j < s_.Nc; ++j) {
    gamma_.segment(nu * j, nu) = v_prev - v_min_;
    gamma_.segment(n + nu * j, nu) = v_max_ - v_prev;
    gamma_.segment(2 * n + nu * j, nu) = dv_max_;
    gamma_.segment(3 * n + nu * j, nu) = dv_max_;
  }
}

bool IncrementalMpc::verified_optimal(const qp::QpResult& r, bool check_complementarity,
                                      const Eigen::VectorXd& gamma) noexcept {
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

void shift_multipliers(Eigen::Ref<Eigen::VectorXd> lambda, int nu, int nc) noexcept {
  const int n = nu * nc;
  for (int g = 0; g < 4; ++g) {
    auto block = lambda.segment(g * n, n);
    for (int j = 0; j + 1 < nc; ++j) block.segment(nu * j, nu) = block.segment(nu * (j + 1), nu);
    block.tail(nu).setZero();
  }
}

void IncrementalMpc::solve_priority_stages(StepInfo& info) noexcept {
  const SaturationPriority& p = s_.saturation_priority;
  // The outputs held: those of the DOFs not given up (X or Y takes both horizontal positions,
  // which the heading mixes).
  std::array<bool, kNy> held{};
  held[0] = held[1] = !(given_up_[0] || given_up_[1]);
  held[2] = !given_up_[2];
  held[3] = !given_up_[3];
  std::uint8_t mask = 0;
  for (int o = 0; o < kNy; ++o) mask |= held[static_cast<std::size_t>(o)] ? std::uint8_t(1u << o) : std::uint8_t(0);
  if (mask == 0) return;  // nothing left to hold first
  const int np = s_.Np, nc = s_.Nc, nu = nu_, n = nu * nc, m = static_cast<int>(gamma_.size());
  const Eigen::MatrixXd& P = Phi();
  // Stage 1: E1 = 2 (Phi^T Q1 Phi + Rbar), f1 = -2 Phi^T Q1 err (eq. 13 with Q1), the slacks'
  // terms as in E and f.
  for (int i = 0; i < np; ++i) {
    for (int o = 0; o < kNy; ++o) q1_[kNy * i + o] = held[static_cast<std::size_t>(o)] ? Qbar_[kNy * i + o] : 0.0;
  }
  qphi_.noalias() = q1_.asDiagonal() * P;
  W1_.noalias() = P.transpose().lazyProduct(qphi_);
  E1_ = E_;
  E1_.topLeftCorner(n, n) = W1_ + W1_.transpose();  // symmetric bit for bit
  for (int j = 0; j < nc; ++j) E1_.block(nu * j, nu * j, nu, nu) += Rv_ + Rv_.transpose();
  f1_ = f_;
  qerr_ = q1_.cwiseProduct(err_);
  f1_.head(n).noalias() = -2.0 * P.transpose().lazyProduct(qerr_);
  stage1_.clear_warm_start();
  qp::QpStatus st = nb_ == 0 ? stage1_.solve_prepared(E1_, f1_, gamma_) : stage1_.solve(E1_, f1_, M_, gamma_);
  const qp::QpResult& r1 = stage1_.result();
  info.qp_iterations += r1.iterations;
  if (st != qp::QpStatus::kSolved || !verified_optimal(r1, false, gamma_)) {
    info.priority_failed = true;
    return;
  }
  info.held_outputs = mask;
  // Does the first QP's answer already keep the held outputs on stage 1's prediction?
  y1_.noalias() = P.lazyProduct(r1.x.head(n));
  qerr_.noalias() = P.lazyProduct(dU_.head(n));  // (qerr_ is free: f1 is built)
  y1_ -= qerr_;
  const double band_pos = p.band_m, band_psi = p.band_deg * std::numbers::pi / 180.0;
  bool within = true;
  for (int i = 0; i < np && within; ++i) {
    for (int o = 0; o < kNy; ++o) {
      if (held[static_cast<std::size_t>(o)] && !(std::abs(y1_[kNy * i + o]) <= (o == 3 ? band_psi : band_pos))) {
        within = false;
        break;
      }
    }
  }
  if (within) return;  // it is stage 2's optimum too
  // Stage 2: the QP of this sample with the band rows  +-Phi_r dU <= +-Phi_r dU1 + band.
  if (nb_ > 0) M2_.topRows(m) = M_;  // its soft-output rows follow Phi
  gamma2_.head(m) = gamma_;
  y1_ += qerr_;  // Phi dU1
  for (int o = 0, row = m; o < kNy; ++o) {
    const bool h = held[static_cast<std::size_t>(o)];
    const double band = o == 3 ? band_psi : band_pos;
    for (int i = 0; i < np; ++i, row += 2) {
      const int r = kNy * i + o;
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
  st = stage2_.solve(E_, f_, M2_, gamma2_);
  const qp::QpResult& r2 = stage2_.result();
  info.qp_iterations += r2.iterations;
  if (st != qp::QpStatus::kSolved || !verified_optimal(r2, false, gamma2_)) {
    info.priority_failed = true;
    info.held_outputs = 0;
    return;
  }
  dU_ = r2.x;
  info.active_constraints = r2.active_constraints;
  info.qp_max_violation = std::max(info.qp_max_violation, r2.max_violation);
}

qp::QpStatus IncrementalMpc::solve_on(qp::QpSolver& solver) noexcept {
  // Without output limits M is constant and was prepared at construction: the solver uses its
  // copy instead of comparing M with it at every sample (the same answer, bit for bit).
  return nb_ == 0 ? solver.solve_prepared(E_, f_, gamma_) : solver.solve(E_, f_, M_, gamma_);
}

StepStatus IncrementalMpc::solve_qp(StepInfo& info) noexcept {
  if (s_.warm_start == WarmStart::kShifted) shift_multipliers(lambda_prev_, nu_, s_.Nc);
  qp::QpSolver* primary = &primary_solver();
  primary->clear_warm_start();
  if (s_.warm_start != WarmStart::kNone) primary->set_warm_start(lambda_prev_);
  qp::QpStatus st = solve_on(*primary);
  const qp::QpResult* res = &primary->result();
  info.qp_iterations = res->iterations;
  info.qp_verified = false;
  StepStatus status = StepStatus::kOk;
  // Hildreth's own "solved" may only mean "the multipliers stopped moving" (the textbook rule,
  // which is scale-dependent): accept it only if the answer is verifiably optimal. An active-set
  // "solved" is checked too (finite, feasible): no step is kOk on an unverified answer.
  if (st == qp::QpStatus::kSolved && !verified_optimal(*res, primary == &hildreth_)) {
    st = qp::QpStatus::kMaxIterations;
  }
  if ((st == qp::QpStatus::kMaxIterations || st == qp::QpStatus::kTimeLimit) && primary == &hildreth_) {
    switch (s_.on_unconverged) {
      case UnconvergedPolicy::kFallbackExact:
        active_set_.set_warm_start(res->lambda);
        st = solve_on(active_set_);
        res = &active_set_.result();
        info.qp_iterations += res->iterations;
        status = StepStatus::kQpFallback;
        if (st == qp::QpStatus::kSolved && !verified_optimal(*res, false)) {
          dU_.setZero();  // hold the last command: nothing verified to apply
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
        dU_.setZero();
        return StepStatus::kQpNotConverged;
    }
  }
  info.qp_max_violation = res->max_violation;
  info.active_constraints = res->active_constraints;
  switch (st) {
    case qp::QpStatus::kSolved:
      dU_ = res->x;
      lambda_prev_ = res->lambda;
      last_qp_unconstrained_ = res->active_constraints == 0;
      info.qp_verified = status != StepStatus::kQpNotConverged;  // kApply applies unverified x
      return status;
    case qp::QpStatus::kInfeasible:
      return StepStatus::kQpInfeasible;
    case qp::QpStatus::kMaxIterations:
    case qp::QpStatus::kTimeLimit:
      dU_.setZero();  // (an unverified active-set answer) hold the last command
      return StepStatus::kQpNotConverged;
    case qp::QpStatus::kInvalid:
      return StepStatus::kNumericalError;
  }
  return StepStatus::kNumericalError;
}

bool IncrementalMpc::linearise(const VehicleModel& model, const Vec12& zhat) noexcept {
  if (s_.linearisation == Linearisation::kTimeVariant) {
    // Step 1, unless the kept linearisation is within relinearise_tolerance of A(x^) (eq. 5).
    LpvModel lpv;
    model.lpv(zhat.head<8>(), lpv);
    const double tol = s_.relinearise_tolerance;
    const bool keep = tol > 0.0 && linearised_ && linearised_vehicle_ == &model &&
                      Ts_ * (lpv.A - linearised_A_).cwiseAbs().maxCoeff() <= tol;  // NaN: re-linearise
    if (!keep) {
      model_d_ = discretise_actuated(model, lpv, Ts_, lag_);
      linearised_A_ = lpv.A;
      linearised_vehicle_ = &model;
      linearised_ = tol > 0.0;
      prediction_current_ = false;
      relinearised_pending_ = true;
    }
  } else {
    model_d_ = fixed_model_;
  }
  if (!model_d_.Ad.allFinite() || !model_d_.Bd.allFinite()) {
    linearised_ = false;
    prediction_current_ = false;
    return false;
  }
  return true;
}

bool IncrementalMpc::prepared_for(const VehicleModel& model, const Vec12& zhat) const noexcept {
  return prepared_ && prepared_vehicle_ == &model && (zhat.array() == prepared_zhat_.array()).all();
}

void IncrementalMpc::prepare(const VehicleModel& model) noexcept {
  const Vec12 zhat = estimator_.estimate().head<12>();
  if (prepared_for(model, zhat)) return;  // once is enough
  if (!linearise(model, zhat)) return;    // the step does it again and reports it
  if (!prediction_current_) {
    build_prediction(model_d_);
    prediction_current_ = true;
  }
  // E with the weights as they stand: the step rebuilds it only if its measurement changes them
  // (SaturationPriority). The QP solver factorises it, and prepares for active constraints
  // (Hildreth's dual data) unless the last QP solved had none (near a settled operating point
  // the next one will not either, while a start after reset is usually a transient) or soft
  // output rows are in M (they follow Phi, so the step's M is not yet the one to prepare with).
  update_hessian();
  (void)primary_solver().prepare_hessian(E_, !last_qp_unconstrained_ && nb_ == 0);  // a defect: the solve reports it
  prepared_zhat_ = zhat;
  prepared_vehicle_ = &model;
  prepared_ = true;
}

StepResult IncrementalMpc::step(const VehicleModel& model, const Measurement& m, const Vec4& reference,
                                const ReferencePreview* preview) noexcept {
  StepResult out;
  out.command = u_prev_;
  // Steps 1-2 (model and prediction at x^(k|k-1), the estimator's prediction): done by prepare()
  // between the samples when it was called for this estimate, else here.
  const Vec12 zhat = estimator_.estimate().head<12>();
  const bool prepared = prepared_for(model, zhat);
  prepared_ = false;
  const bool finite = prepared || linearise(model, zhat);
  out.info.relinearised = relinearised_pending_;
  relinearised_pending_ = false;
  if (!finite) {
    // Keep estimating with the held command (the model of the last good sample).
    (void)estimator_.correct(m);
    (void)estimator_.predict(model_d_, u_prev_);
    out.info.status = StepStatus::kNumericalError;
    return out;
  }
  if (!prediction_current_) {
    // F, Phi (and then E, in build_qp) of model_d_, kept while it is: the fixed model until
    // reset/restore, a time-variant one until the next re-linearisation.
    build_prediction(model_d_);
    prediction_current_ = true;
  }
  // Step 6 first half: this sample's readings into the estimate, z^(k|k) (control/estimator.hpp).
  const bool estimated = estimator_.correct(m) == EstimatorStatus::kOk;
  const Vec16& z_now = estimator_.estimate();
  xa_.head(nz_) = (z_now - estimator_.previous_estimate()).head(nz_);
  Vec4 y = z_now.segment<4>(kXi);
  if (s_.output == MpcOutput::kMeasurement) {
    y = m.y;
    if (s_.output_filter_time > 0.0) {
      // Complementary filter (MpcSettings::output_filter_time): model-based estimate plus the
      // low-passed innovation. The estimate's heading may be unwrapped; the innovation is wrapped.
      const Vec4 yhat = zhat.segment<4>(kXi);
      Vec4 d = m.y - yhat;
      d[3] = wrap_angle(d[3]);
      const double a = Ts_ / (s_.output_filter_time + Ts_);
      output_bias_ += a * (d - output_bias_);
      y = yhat + output_bias_;
    }
  }
  xa_.tail<4>() = y;
  apply_priority(y[3]);  // SaturationPriority: no change while nothing is saturated
  const Vec4 e_prev = priority_error_;
  // SaturationPriority's errors per body DOF: R(psi)^T (eq. 3's rotation) on the earth-frame ones.
  const Mat4 to_body = rotation_4dof(y[3]).transpose();
  {
    Vec4 e = reference - y;
    e[3] = wrap_angle(e[3]);
    priority_error_.noalias() = to_body * e;
  }
  // Heading: aim at the reference by the short way round.
  Vec4 r = reference;
  r[3] = y[3] + wrap_angle(reference[3] - y[3]);
  const bool shaped = reference_pole_.maxCoeff() > 0.0;
  if (preview == nullptr && !shaped) {
    build_qp(xa_, r, v_prev_);
  } else {
    if (preview == nullptr) {
      for (int i = 0; i < s_.Np; ++i) rs_.segment<4>(kNy * i) = r;  // eq. 12
    } else {
      // r(k+i) from the preview; the heading continues from r's by the previewed changes, each
      // the short way round, so a turn through +-pi stays continuous over the horizon.
      // Per output, the first jump at or beyond its preview_time: the reference from there on is
      // held at its value before the jump (MpcSettings::preview_time).
      std::array<int, 4> hold{};
      for (int d = 0; d < kNy; ++d) {
        hold[d] = s_.Np;
        for (int i = std::max(preview_samples_[d], 1); i < s_.Np; ++i) {
          const double before = i >= 2 ? (*preview)(d, i - 2) : reference[d];
          double d1 = (*preview)(d, i) - (*preview)(d, i - 1), d0 = (*preview)(d, i - 1) - before;
          if (d == 3) {
            d1 = wrap_angle(d1);
            d0 = wrap_angle(d0);
          }
          if (std::abs(d1 - d0) > preview_jump_[d]) {
            hold[d] = i;
            break;
          }
        }
      }
      Vec4 prev_value = reference, prev_r = r;
      for (int i = 0; i < s_.Np; ++i) {
        Vec4 p;  // r(k+1+i), held from a jump beyond each output's preview_time
        for (int d = 0; d < kNy; ++d) p[d] = (*preview)(d, std::min(i, hold[d] - 1));
        Vec4 ri = p;
        ri[3] = prev_r[3] + wrap_angle(p[3] - prev_value[3]);
        rs_.segment<4>(kNy * i) = ri;
        prev_value = p;
        prev_r = ri;
      }
    }
    if (shaped) {
      // The reference trajectory (MpcSettings::reference_time): the present error decays,
      // w(k+i) = r(k+i) - a^i (r(k) - y(k)); a previewed or moving reference is kept as it is.
      // The heading's r is continuous with y[3] (the short way round, above).
      Vec4 e = r - y;
      for (int i = 0; i < s_.Np; ++i) {
        e = reference_pole_.cwiseProduct(e);
        rs_.segment<4>(kNy * i) -= e;
      }
    }
    build_qp_preview(xa_, rs_, v_prev_);
  }
  const auto t_qp = std::chrono::steady_clock::now();
  StepStatus status = solve_qp(out.info);
  if (usable(status) && (given_up_[0] || given_up_[1] || given_up_[2] || given_up_[3])) {
    solve_priority_stages(out.info);
  }
  out.info.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_qp).count();
  Vec4 u = u_prev_;
  bool moved = false;
  if (usable(status)) {
    // Clipping only removes round-off (and a kApply answer's violation): the QP respects both.
    v_ = v_prev_ + dU_.head(nu_).cwiseMax(-dv_max_).cwiseMin(dv_max_);
    v_ = v_.cwiseMax(v_min_).cwiseMin(v_max_);
    if (identity_input_) {
      u = v_;
    } else {
      u.noalias() = G_.lazyProduct(v_);
    }
    if (!v_.allFinite() || !u.allFinite()) {
      u = u_prev_;
      status = StepStatus::kNumericalError;
    } else {
      moved = true;
    }
  }
  // Step 6 second half: to the next sample with the command applied.
  const bool predicted = estimator_.predict(model_d_, u) == EstimatorStatus::kOk;
  if (!(estimated && predicted) && status == StepStatus::kOk) {
    status = StepStatus::kNumericalError;  // the command stands; the estimate was held
  }
  if (moved) v_prev_ = v_;
  if (s_.saturation_priority.enabled) {
    // The plan's error at the end of the horizon (r(k+Np) - y(k+Np) = err - Phi dU, last block),
    // per body DOF at the present heading: what the constrained QP expects to achieve.
    const int last = kNy * (s_.Np - 1);
    Vec4 ep = err_.segment<4>(last);
    if (moved) {
      // Phi's last block row times dU, sum_j M_{Np-1-j} dU_j, summed column by column in order.
      Vec4 planned = Vec4::Zero();
      for (int j = 0; j < s_.Nc; ++j) {
        const auto Mj = Phi_.middleRows<4>(kNy * (s_.Np - 1 - j));
        for (int k = 0; k < nu_; ++k) planned += Mj.col(k) * dU_[nu_ * j + k];
      }
      ep -= planned;
    }
    plan_error_.noalias() = to_body * ep;
    plan_valid_ = moved;
  }
  update_priority(v_prev_, u, e_prev);
  u_prev_ = u;
  out.command = u;
  out.info.status = status;
  return out;
}

MpcController::MpcController(std::shared_ptr<const VehicleModel> model, double Ts, const MpcSettings& settings)
    : Controller(std::move(model), Ts), core_(this->model(), Ts, settings, kNu) {
  const ThrusterLimits& lim = this->model().vehicle().thrusters;
  const MpcSettings& s = core_.settings();
  Vec4 du_max;
  const Vec4 rate = mpc_thrust_rate(lim, s.rate_limit, s.rate_full_range_s);
  for (int i = 0; i < kNu; ++i) du_max[i] = rate[i] * sample_time();
  core_.set_limits(s.thrust_margin * lim.min, s.thrust_margin * lim.max, du_max);
  core_.set_input_weight(Eigen::MatrixXd(s.R->asDiagonal()));
  reset(Vec8::Zero(), Vec4::Zero());
  if (!settings.Q && s.noise_budget > 0.0) {
    (void)core_.fit_output_weight_to_noise(this->model(), Vec8::Zero(), s.noise_budget, lim.smaller());
    reset(Vec8::Zero(), Vec4::Zero());
  }
  if (!settings.preview_time && s.preview) {
    (void)core_.fit_preview_time(this->model(), Vec8::Zero());
    reset(Vec8::Zero(), Vec4::Zero());
  }
}

Vec4 MpcController::on_reset(const Vec8& x0, const Vec4& u0) {
  return core_.reset(model(), x0, Eigen::VectorXd(u0));
}

bool MpcController::restore(const State& s) noexcept {
  if (!core_.restore(s)) return false;
  set_last_command(core_.command());
  return true;
}

}  // namespace uuvmpc
