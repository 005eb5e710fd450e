#include "uuvmpc/control/mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "uuvmpc/control/default_tuning.hpp"
#include "uuvmpc/control/linear_loop.hpp"
#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {

namespace {

/// Adds the offset of the outputs used from the estimate's (MpcSettings::output) to every sample
/// of a stacked prediction [y(k+1); ...; y(k+Np)].
void add_output_offset(Eigen::VectorXd& Y, const Vec4& offset) noexcept {
  for (Eigen::Index i = 0; i < Y.size(); i += kDof) Y.segment<kDof>(i) += offset;
}

}  // namespace

IncrementalMpc::IncrementalMpc(const VehicleModel& model, double Ts, const MpcSettings& settings, int nu)
    : s_(settings.resolved(model, Ts)),
      Ts_(Ts),
      nu_(nu),
      lag_(s_.actuator_model == ActuatorModel::kLag && model.vehicle().thrusters.time_constant > 0.0),
      nz_(lag_ ? 12 : 8),
      estimator_(s_.estimator, model.vehicle().thrusters, Ts),
      prediction_(s_.Np, s_.Nc, nz_, nu),
      qp_(model, Ts, s_, nu),
      solver_(s_, qp_, nu),
      supervisor_(s_, Ts, qp_, nu) {
  if (nu < 1) throw std::invalid_argument("IncrementalMpc: at least one input");
  v_prev_ = Eigen::VectorXd::Zero(nu);
  v_ = Eigen::VectorXd::Zero(nu);
  xa_ = Eigen::VectorXd::Zero(nz_ + kDof);
  const int n = nu * s_.Nc, nv = static_cast<int>(qp_.linear().size());
  if (s_.formulation == MpcFormulation::kRti) rti_.emplace(model, Ts, s_.rti, s_.Np, s_.Nc, nu, lag_);
  moves_lin_ = Eigen::VectorXd::Zero(n);
  free_ = Eigen::VectorXd::Zero(kDof * s_.Np);
  trial_ = Eigen::VectorXd::Zero(nv);
  step_dir_ = Eigen::VectorXd::Zero(nv);
  work_nv_ = Eigen::VectorXd::Zero(nv);
  trial_y_ = Eigen::VectorXd::Zero(kDof * s_.Np);
  plan_v_prev_ = Eigen::VectorXd::Zero(nu);
  plan_moves_ = Eigen::VectorXd::Zero(n);
  plan_outputs_ = Eigen::VectorXd::Zero(kDof * s_.Np);
}

void IncrementalMpc::set_output_weight(const Vec4& Q) noexcept {
  s_.Q = Q;
  qp_.set_output_weight(Q);
  supervisor_.weigh(0.0, qp_);
  prepared_ = false;
}

MpcPrediction IncrementalMpc::prediction_at(const ActuatedModel& md) const {
  MpcPrediction p = prediction_;
  p.build(md);
  return p;
}

Vec4 IncrementalMpc::fit_output_weight_to_noise(const VehicleModel& model, const Vec8& x0, double budget,
                                                const Vec4& u_max) {
  // The prediction at x0 (the loop's operating point), as the first step would build it.
  const ActuatedModel prediction = discretise_actuated(model, x0, Ts_, lag_);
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
    for (int i = 0; i < kDof; ++i) {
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
  return noise;
}

Vec4 IncrementalMpc::fit_preview_time(const VehicleModel& model, const Vec8& x0) {
  using Eigen::MatrixXd;
  using Eigen::VectorXd;
  const ActuatedModel md = discretise_actuated(model, x0, Ts_, lag_);
  const MpcPrediction pred = prediction_at(md);
  const int np = s_.Np, nu = nu_, nv = nu * s_.Nc, nz = nz_;
  const MatrixXd& P = pred.Phi();
  const VectorXd qbar = s_.Q->replicate(np, 1);
  MatrixXd H = P.leftCols(nv).transpose() * qbar.asDiagonal() * P.leftCols(nv);
  for (int j = 0; j < s_.Nc; ++j) H.block(nu * j, nu * j, nu, nu) += qp_.input_weight();
  // The first move of eq. 14: dv = K1 (Rs - F x_a).
  const MatrixXd K1 = H.ldlt().solve(P.leftCols(nv).transpose() * qbar.asDiagonal()).topRows(nu);
  const MatrixXd KF = K1 * pred.F();
  const MatrixXd Ad = md.Ad.topLeftCorner(nz, nz);
  const MatrixXd& BmG = pred.input_effect();
  const Vec4& pole = qp_.reference_pole();
  const int S = np + 2;  // the step's sample: first seen at lead Np (preview col i is r(k+1+i))
  const auto r_at = [&](int t) { return t >= S ? 1.0 : 0.0; };
  const auto wrong_way = [&](int d, int L) {
    VectorXd xa = VectorXd::Zero(nz + kDof), Rs(kDof * np);
    double worst = 0.0;
    for (int k = 0; k < S; ++k) {
      Rs.setZero();
      // The unit step is a jump: shown only once it is within L (as step() holds it).
      const int jump = S - (k + 1);  // its preview index
      double e = r_at(k) - xa[nz + d], a_i = 1.0;
      for (int i = 0; i < np; ++i) {
        a_i *= pole[d];
        const int shown = jump >= L ? std::min(i, jump - 1) : i;
        Rs[kDof * i + d] = r_at(k + 1 + shown) - a_i * e;
      }
      const VectorXd dv = K1 * Rs - KF * xa;
      const VectorXd dz = Ad * xa.head(nz) + BmG * dv;
      xa.head(nz) = dz;
      xa.tail<kDof>() += dz.segment<kDof>(kXi);
      worst = std::max(worst, -xa[nz + d]);
    }
    return worst;
  };
  Vec4 T;
  std::array<int, kDof> samples{};
  for (int d = 0; d < kDof; ++d) {
    int L = np;
    while (L > 1 && !(wrong_way(d, L) <= kPreviewWrongWay)) --L;
    samples[static_cast<std::size_t>(d)] = L;
    T[d] = L * Ts_;
  }
  qp_.set_preview_samples(samples);
  s_.preview_time = T;
  return T;
}

void IncrementalMpc::set_input_matrix(const InputMatrix& G) noexcept {
  prediction_.set_input_matrix(G);
  prediction_current_ = false;
  if (rti_) rti_->forget();  // its Phi was condensed with the old G
  qp_.invalidate_hessian();
  u_prev_.noalias() = prediction_.input_matrix().lazyProduct(v_prev_);
}

void IncrementalMpc::set_previous_input(Eigen::Index i, double value) noexcept {
  if (i < 0 || i >= nu_) return;
  v_prev_[i] = value;
  u_prev_.noalias() = prediction_.input_matrix().lazyProduct(v_prev_);
}

Vec4 IncrementalMpc::reset(const VehicleModel& model, const Vec8& x0, const Eigen::VectorXd& v0) {
  if (v0.size() != nu_) throw std::invalid_argument("IncrementalMpc::reset: wrong input size");
  lin_.fixed_model = discretise_actuated(model, x0, Ts_, lag_);
  lin_.model = lin_.fixed_model;
  v_prev_ = v0.cwiseMax(qp_.v_min()).cwiseMin(qp_.v_max());
  u_prev_ = prediction_.identity_input() ? Vec4(v_prev_) : Vec4(prediction_.input_matrix() * v_prev_);
  // The command is taken as applied long enough to be delivered: T(0) = G v0.
  estimator_.reset(x0, u_prev_, lin_.fixed_model);
  output_bias_.setZero();
  supervisor_.reset();
  supervisor_.weigh(0.0, qp_);
  lin_.linearised = false;
  lin_.relinearised_pending = false;
  prediction_current_ = false;
  qp_.invalidate_hessian();
  prepared_ = false;
  solver_.reset();
  plan_valid_ = false;
  rti_relinearised_ = false;
  if (rti_) rti_->forget();
  return u_prev_;
}

IncrementalMpc::State IncrementalMpc::state() const {
  return {estimator_.state(), v_prev_, output_bias_, lin_, solver_.state(), supervisor_.state()};
}

bool IncrementalMpc::restore(const State& s) noexcept {
  if (s.v_prev.size() != nu_ || s.solver.lambda_prev.size() != solver_.state().lambda_prev.size() ||
      s.solver.dU.size() != solver_.state().dU.size()) {
    return false;
  }
  if (!estimator_.restore(s.estimator)) return false;
  (void)solver_.restore(s.solver);
  v_prev_ = s.v_prev;
  u_prev_.noalias() = prediction_.input_matrix().lazyProduct(v_prev_);
  lin_ = s.linearisation;
  output_bias_ = s.output_bias;
  supervisor_.restore(s.supervisor);
  prediction_current_ = false;  // rebuilt from the restored model at the next step
  qp_.invalidate_hessian();
  prepared_ = false;
  plan_valid_ = false;
  rti_relinearised_ = false;
  if (rti_) rti_->forget();  // the nonlinear MPC's next sample linearises along its plan
  return true;
}

bool IncrementalMpc::linearise(const VehicleModel& model, const Vec12& zhat) noexcept {
  if (s_.linearisation == Linearisation::kTimeVariant) {
    // Step 1, unless the kept linearisation is within relinearise_tolerance of A(x^) (eq. 5).
    LpvModel lpv;
    model.lpv(zhat.head<8>(), lpv);
    const double tol = s_.relinearise_tolerance;
    const bool keep = tol > 0.0 && lin_.linearised && linearised_vehicle_ == &model &&
                      Ts_ * (lpv.A - lin_.linearised_A).cwiseAbs().maxCoeff() <= tol;  // NaN: re-linearise
    if (!keep) {
      lin_.model = discretise_actuated(model, lpv, Ts_, lag_);
      lin_.linearised_A = lpv.A;
      linearised_vehicle_ = &model;
      lin_.linearised = tol > 0.0;
      prediction_current_ = false;
      lin_.relinearised_pending = true;
    }
  } else {
    lin_.model = lin_.fixed_model;
  }
  if (!lin_.model.Ad.allFinite() || !lin_.model.Bd.allFinite()) {
    lin_.linearised = false;
    prediction_current_ = false;
    return false;
  }
  return true;
}

bool IncrementalMpc::prepared_for(const VehicleModel& model, const Vec16& zhat) const noexcept {
  return prepared_ && prepared_vehicle_ == &model && (zhat.array() == prepared_zhat_.array()).all();
}

void IncrementalMpc::update_prediction() noexcept {
  if (prediction_current_) return;
  // F, Phi (and then E) of the model in use, kept while it is: the fixed model until
  // reset/restore, a time-variant one until the next re-linearisation.
  prediction_.build(lin_.model);
  qp_.invalidate_hessian();
  prediction_current_ = true;
}

bool IncrementalMpc::prepare_rti(const VehicleModel& model, const Vec16& z) noexcept {
  // The real-time iteration's linearisation point: the last plan one sample on (its move j + 1
  // is move j now; the last move 0), rolled out from z^(k|k-1).
  const int nu = nu_, n = nu * s_.Nc;
  const Eigen::VectorXd& last = solver_.moves();
  moves_lin_.head(n - nu) = last.segment(nu, n - nu);
  moves_lin_.tail(nu).setZero();
  rti_start_ = z;
  prediction_current_ = false;  // Phi is the nonlinear one
  // Each sample's sensitivities are kept while the plan's Jacobians there are within
  // relinearise_tolerance of those they were taken at; Phi and E (with the QP solver's factor)
  // while every sample's are (RtiPrediction::linearise).
  const bool finite = rti_->linearise(model, z, v_prev_, moves_lin_, prediction_.input_matrix(), prediction_,
                                      s_.relinearise_tolerance);
  if (!finite || !rti_->kept_phi()) {
    qp_.invalidate_hessian();
    rti_relinearised_ = true;
  }
  return finite;
}

void IncrementalMpc::prepare(const VehicleModel& model) noexcept {
  const Vec16 zhat = estimator_.estimate();
  if (prepared_for(model, zhat)) return;  // once is enough
  if (!linearise(model, zhat.head<12>())) return;  // the step does it again and reports it
  if (rti_) {
    if (!prepare_rti(model, zhat)) return;
  } else {
    update_prediction();
  }
  // E with the weights as they stand: the step rebuilds it only if its measurement changes them
  // (SaturationPriority). The QP solver factorises it (MpcSolver::prepare).
  qp_.update_hessian(prediction_);
  solver_.prepare(qp_);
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
  const Vec16 zhat = estimator_.estimate();
  const bool prepared = prepared_for(model, zhat);
  prepared_ = false;
  plan_valid_ = false;
  iterations_ = 0;
  const bool finite = prepared || (linearise(model, zhat.head<12>()) && (!rti_ || prepare_rti(model, zhat)));
  out.info.relinearised = rti_ ? rti_relinearised_ : lin_.relinearised_pending;
  lin_.relinearised_pending = false;
  rti_relinearised_ = false;
  if (!finite) {
    // Keep estimating with the held command (the model of the last good sample).
    (void)estimator_.correct(m);
    (void)estimator_.predict(lin_.model, u_prev_);
    out.info.status = StepStatus::kNumericalError;
    return out;
  }
  if (!rti_) update_prediction();
  // Step 6 first half: this sample's readings into the estimate, z^(k|k) (control/estimator.hpp).
  const bool estimated = estimator_.correct(m) == EstimatorStatus::kOk;
  const Vec16& z_now = estimator_.estimate();
  xa_.head(nz_) = (z_now - estimator_.previous_estimate()).head(nz_);
  Vec4 y = z_now.segment<kDof>(kXi);
  if (s_.output == MpcOutput::kMeasurement) {
    y = m.y;
    if (s_.output_filter_time > 0.0) {
      // Complementary filter (MpcSettings::output_filter_time): model-based estimate plus the
      // low-passed innovation. The estimate's heading may be unwrapped; the innovation is wrapped.
      const Vec4 yhat = zhat.segment<kDof>(kXi);
      Vec4 d = m.y - yhat;
      d[3] = wrap_angle(d[3]);
      const double a = Ts_ / (s_.output_filter_time + Ts_);
      output_bias_ += a * (d - output_bias_);
      y = yhat + output_bias_;
    }
  }
  xa_.tail<kDof>() = y;
  supervisor_.weigh(y[3], qp_);  // SaturationPriority: no change while nothing is saturated
  supervisor_.measure(reference, y);
  // Heading: aim at the reference by the short way round.
  Vec4 r = reference;
  r[3] = y[3] + wrap_angle(reference[3] - y[3]);
  // Steps 4-5: Rs (eq. 12, or the preview; then the reference trajectory) and the QP.
  if (preview == nullptr) {
    qp_.hold_reference(r);
  } else {
    qp_.preview_reference(reference, r, *preview);
  }
  if (qp_.shaped()) qp_.shape_reference(r - y);  // the heading's r is continuous with y[3]
  if (rti_) {
    // The feedback: the plan's outputs moved to first order by the correction of the estimate,
    // and by the offset of the outputs used from the estimate's (output = "measurement").
    rti_->free_response(prediction_, z_now - rti_start_, free_);
    y_offset_ = y - z_now.segment<kDof>(kXi);
    add_output_offset(free_, y_offset_);
    qp_.build_from_free_response(prediction_, free_, v_prev_);
  } else {
    qp_.build(prediction_, xa_, v_prev_);
  }
  const auto t_qp = std::chrono::steady_clock::now();
  StepStatus status = solver_.solve(qp_, out.info);
  iterations_ = 1;
  bool staged = false;
  if (usable(status) && supervisor_.any_given_up() &&
      supervisor_.solve_stages(prediction_, qp_, solver_.moves(), out.info)) {
    solver_.set_moves(supervisor_.stage_moves());
    staged = true;
  }
  // SQP: further iterations from z^(k|k) (not while a lexicographic stage's answer stands).
  if (rti_ && s_.rti.max_iterations > 1 && usable(status) && !staged) {
    status = iterate_sqp(model, z_now, status, out.info);
  }
  out.info.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_qp).count();
  const Eigen::VectorXd& dU = solver_.moves();
  Vec4 u = u_prev_;
  bool moved = false;
  if (usable(status)) {
    // Clipping only removes round-off (and a kApply answer's violation): the QP respects both.
    v_ = v_prev_ + dU.head(nu_).cwiseMax(-qp_.dv_max()).cwiseMin(qp_.dv_max());
    v_ = v_.cwiseMax(qp_.v_min()).cwiseMin(qp_.v_max());
    if (prediction_.identity_input()) {
      u = v_;
    } else {
      u.noalias() = prediction_.input_matrix().lazyProduct(v_);
    }
    if (!v_.allFinite() || !u.allFinite()) {
      u = u_prev_;
      status = StepStatus::kNumericalError;
    } else {
      moved = true;
    }
  }
  // Step 6 second half: to the next sample with the command applied.
  const bool predicted = estimator_.predict(lin_.model, u) == EstimatorStatus::kOk;
  if (!(estimated && predicted) && status == StepStatus::kOk) {
    status = StepStatus::kNumericalError;  // the command stands; the estimate was held
  }
  if (moved) {
    // The plan (MpcPlan): its start, input and moves, and the outputs its prediction expects,
    // (Rs - err) + Phi dU (err = Rs - F x_a, or Rs - the free response).
    plan_valid_ = true;
    plan_start_ = z_now;
    plan_v_prev_ = v_prev_;
    plan_moves_ = dU.head(nu_ * s_.Nc);
    plan_outputs_.noalias() = prediction_.Phi() * plan_moves_;
    plan_outputs_ += qp_.reference();
    plan_outputs_ -= qp_.prediction_error();
    v_prev_ = v_;
  }
  supervisor_.update(prediction_, qp_, dU, moved, v_prev_, u);
  u_prev_ = u;
  out.command = u;
  out.info.status = status;
  return out;
}

double IncrementalMpc::nonlinear_cost(const Eigen::VectorXd& Y, Eigen::VectorXd& x) const noexcept {
  // J = (Rs - Y)^T Qbar (Rs - Y) + dU^T Rbar dU + sum_b (penalty eps_b + slack_weight eps_b^2)
  // (eq. 13 with the soft output limits), eps_b the largest violation of bound b along Y.
  const int nu = nu_, n = nu * s_.Nc, np = s_.Np;
  const Eigen::VectorXd& Rs = qp_.reference();
  const Eigen::VectorXd& Qbar = qp_.horizon_output_weight();
  double J = 0.0;
  for (int i = 0; i < kDof * np; ++i) J += Qbar[i] * (Rs[i] - Y[i]) * (Rs[i] - Y[i]);
  const Eigen::MatrixXd& Rv = qp_.input_weight();
  for (int j = 0; j < s_.Nc; ++j) {
    for (int a = 0; a < nu; ++a) {
      for (int c = 0; c < nu; ++c) J += x[nu * j + a] * Rv(a, c) * x[nu * j + c];
    }
  }
  const OutputLimits& ol = s_.output_limits;
  ol.for_each_bound([&](int b, int sign, double bound) {
    double eps = 0.0;
    for (int i = 0; i < np; ++i) eps = std::max(eps, sign * (Y[kDof * i + 2] - bound));
    x[n + b] = eps;
    J += ol.penalty * eps + ol.slack_weight * eps * eps;
  });
  return J;
}

StepStatus IncrementalMpc::iterate_sqp(const VehicleModel& model, const Vec16& z, StepStatus status,
                                       StepInfo& info) noexcept {
  const RtiSettings& rs = s_.rti;
  const int nu = nu_, n = nu * s_.Nc;
  const Eigen::VectorXd& dv_max = qp_.dv_max();
  const Vec16 no_change = Vec16::Zero();
  StepInfo qp_info;
  for (int it = 1; it < rs.max_iterations; ++it) {
    // Linearise along the present iterate x_i from z^(k|k) itself (no embedding needed).
    trial_ = solver_.moves();
    if (!rti_->linearise(model, z, v_prev_, trial_, prediction_.input_matrix(), prediction_)) break;
    rti_start_ = z;
    rti_->free_response(prediction_, no_change, free_);
    add_output_offset(free_, y_offset_);
    trial_y_ = rti_->outputs();
    add_output_offset(trial_y_, y_offset_);
    const double J0 = nonlinear_cost(trial_y_, trial_);
    step_dir_ = trial_;  // x_i with its slacks
    qp_.invalidate_hessian();
    qp_.build_from_free_response(prediction_, free_, v_prev_);
    const StepStatus st = solver_.solve(qp_, qp_info);
    info.qp_iterations += qp_info.qp_iterations;
    ++iterations_;
    if (!usable(st) || !solver_.moves().allFinite()) {
      solver_.set_moves(step_dir_);  // keep the last accepted iterate
      break;
    }
    // The QP model's decrease from x_i to its answer (the Gauss-Newton model is exact at x_i).
    const Eigen::MatrixXd& E = qp_.hessian();
    const Eigen::VectorXd& f = qp_.linear();
    const Eigen::VectorXd& xq = solver_.moves();
    work_nv_.noalias() = E * step_dir_;
    const double q0 = 0.5 * step_dir_.dot(work_nv_) + f.dot(step_dir_);
    work_nv_.noalias() = E * xq;
    const double q1 = 0.5 * xq.dot(work_nv_) + f.dot(xq);
    const double predicted = std::max(q0 - q1, 0.0);
    // Backtracking from the full step: accept a when J(x_i + a p) <= J(x_i) - armijo a predicted.
    trial_ = xq - step_dir_;  // p
    step_dir_.swap(trial_);   // step_dir_ = p, trial_ = x_i
    double a = 1.0;
    bool accepted = false;
    Eigen::VectorXd& x = trial_;
    while (a >= rs.min_step) {
      x = solver_.moves() - (1.0 - a) * step_dir_;  // x_i + a p
      if (rti_->roll_out(model, z, v_prev_, x, prediction_.input_matrix(), trial_y_)) {
        add_output_offset(trial_y_, y_offset_);
        if (nonlinear_cost(trial_y_, x) <= J0 - rs.armijo * a * predicted) {
          accepted = true;
          break;
        }
      }
      a *= 0.5;
    }
    if (!accepted) {
      x = solver_.moves() - step_dir_;  // x_i: no step decreases the cost enough; stop there
      solver_.set_moves(x);
      break;
    }
    solver_.set_moves(x);
    status = st == StepStatus::kOk ? status : st;
    info.active_constraints = qp_info.active_constraints;
    info.qp_max_violation = std::max(info.qp_max_violation, qp_info.qp_max_violation);
    info.qp_verified = info.qp_verified && qp_info.qp_verified;
    double largest = 0.0;
    for (int i = 0; i < n; ++i) {
      const double scale = std::isfinite(dv_max[i % nu]) && dv_max[i % nu] > 0.0 ? dv_max[i % nu] : 1.0;
      largest = std::max(largest, a * std::abs(step_dir_[i]) / scale);
    }
    if (largest <= rs.tolerance) break;
  }
  return status;
}

MpcPlan IncrementalMpc::plan() const {
  MpcPlan p;
  const int np = s_.Np, nu = nu_;
  p.valid = plan_valid_;
  p.start = plan_start_;
  p.thrust = Eigen::MatrixXd::Zero(np, kDof);
  p.outputs = Eigen::MatrixXd::Zero(np, kDof);
  p.previous_input = plan_v_prev_;
  p.moves = plan_moves_;
  if (!plan_valid_) return p;
  Eigen::VectorXd v = plan_v_prev_;
  for (int t = 0; t < np; ++t) {
    if (t < s_.Nc) v += plan_moves_.segment(nu * t, nu);
    p.thrust.row(t) = (prediction_.input_matrix() * v).transpose();
    p.outputs.row(t) = plan_outputs_.segment<kDof>(kDof * t).transpose();
  }
  return p;
}

MpcController::MpcController(std::shared_ptr<const VehicleModel> model, double Ts, const MpcSettings& settings)
    : Controller(std::move(model), Ts), core_(this->model(), Ts, settings, kDof) {
  const ThrusterLimits& lim = this->model().vehicle().thrusters;
  const MpcSettings& s = core_.settings();
  Vec4 du_max;
  const Vec4 rate = mpc_thrust_rate(lim, s.rate_limit, s.rate_full_range_s);
  for (int i = 0; i < kDof; ++i) du_max[i] = rate[i] * sample_time();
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
