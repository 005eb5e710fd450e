#include "uuvmpc/control/lqr.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "uuvmpc/control/default_tuning.hpp"
#include "uuvmpc/control/riccati.hpp"
#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {

LqrController::LqrController(std::shared_ptr<const VehicleModel> model, double Ts, const LqrSettings& settings)
    : Controller(std::move(model), Ts),
      settings_((settings.validate(), settings)),
      estimator_(settings.estimator, this->model().vehicle().thrusters, Ts) {
  Q_.diagonal().head<8>() = settings_.state_weight;
  Q_.diagonal().tail<4>() = settings_.integral_weight;
  settings_.input_weight = settings.input_weight.value_or(lqr_bryson_input_weight(this->model().vehicle()));
  R_ = settings_.input_weight->asDiagonal();
  u_eq_ = -this->model().restoring_forces();  // Bd u_eq + dd = 0 exactly (both are ZOH of M^-1 [.])
  reset(Vec8::Zero(), Vec4::Zero());
}

Vec4 LqrController::on_reset(const Vec8& x0, const Vec4& u0) {
  const ThrusterLimits& lim = model().vehicle().thrusters;
  const Vec4 u = u0.cwiseMax(lim.min).cwiseMin(lim.max);
  estimator_.reset(x0, u, discretise_actuated(model(), x0, sample_time(), true));
  q_.setZero();
  K_.setZero();
  r_f_ = x0.tail<4>();
  xm_ = x0;
  return u;
}

Eigen::Matrix<double, 4, 12> LqrController::gain_at(const Vec8& x) const {
  const double Ts = sample_time();
  const ActuatedModel am = discretise_actuated(model(), x, Ts, true);
  Mat12 A = Mat12::Identity();
  A.topLeftCorner<8, 8>() = am.Ad.topLeftCorner<8, 8>();
  A.block<4, 4>(8, 4) = Mat4::Identity() * Ts;
  Eigen::Matrix<double, 12, 4> B = Eigen::Matrix<double, 12, 4>::Zero();
  B.topRows<8>() = am.Bf.topRows<8>();
  Mat12 P = P_;
  const RiccatiResult r = solve_dare<12, 4>(A, B, Q_, R_, P, settings_.riccati_max_iterations, settings_.riccati_tolerance);
  if (!r.converged) throw std::runtime_error("lqr: the Riccati equation at the operating point did not converge");
  return dare_gain<12, 4>(A, B, R_, P);
}

StepResult LqrController::compute(const Measurement& m, const Vec4& reference) noexcept {
  const double Ts = sample_time();
  const Vec4 held = last_command();  // the command held when this step fails
  StepResult out;
  out.command = held;
  Vec4 dr = reference - r_f_;
  dr(3) = wrap_angle(dr(3));
  for (int i = 0; i < 4; ++i) r_f_(i) += Ts / (settings_.reference_filter_time(i) + Ts) * dr(i);
  const bool estimated = estimator_.correct(m) == EstimatorStatus::kOk;
  const Vec8 xh = estimator_.vehicle_state();
  // The estimator's model has the lag; the law's is its vehicle part, with the thrust acting at
  // once (the held-force map Bf is the lag-free Bd).
  const ActuatedModel am = discretise_actuated(model(), xh, Ts, true);
  DiscreteModel dm;
  dm.Ad = am.Ad.topLeftCorner<8, 8>();
  dm.Bd = am.Bf.topRows<8>();
  dm.dd = am.dd.head<8>();

  using Mat124 = Eigen::Matrix<double, 12, 4>;
  Mat12 A = Mat12::Identity();
  A.topLeftCorner<8, 8>() = dm.Ad;
  A.block<4, 4>(8, 4) = Mat4::Identity() * Ts;
  Mat124 B = Mat124::Zero();
  B.topRows<8>() = dm.Bd;

  riccati_ = solve_dare<12, 4>(A, B, Q_, R_, P_, settings_.riccati_max_iterations, settings_.riccati_tolerance);
  if (!riccati_.converged || !(riccati_.residual < 1e-6)) {
    out.info.status = StepStatus::kNumericalError;
    (void)estimator_.predict(am, held);  // keep estimating with the held command
    return out;
  }
  K_ = dare_gain<12, 4>(A, B, R_, P_);

  // 2-DOF law (lqr.hpp, docs/baselines.md). Reference model: the nominal closed loop of this
  // sample's model under the state part of K, driven by r_f; its command is the feedforward.
  const ThrusterLimits& lim = model().vehicle().thrusters;
  Vec8 em = xm_;
  em.tail<4>() -= r_f_;
  em(7) = wrap_angle(em(7));
  const Vec4 u_m = (u_eq_ - K_.leftCols<8>() * em).cwiseMax(lim.min).cwiseMin(lim.max);
  Eigen::Matrix<double, 12, 1> z;
  z.head<8>() = xh - xm_;
  z(7) = wrap_angle(z(7));
  z.tail<4>() = q_;
  const Vec4 u = u_m - K_ * z;
  const Vec4 u_sat = u.cwiseMax(lim.min).cwiseMin(lim.max);
  if (!u.allFinite() || !u_sat.allFinite()) {
    out.info.status = StepStatus::kNumericalError;
    (void)estimator_.predict(am, held);
    return out;
  }
  const bool saturated = (u_sat - u).cwiseAbs().maxCoeff() > 0.0;
  if (!saturated) {
    Vec4 e = xh.tail<4>() - xm_.tail<4>();  // the residual: estimated output minus reference-model output
    e(3) = wrap_angle(e(3));
    for (int i = 0; i < 4; ++i) {
      if (m.valid[i]) q_(i) += Ts * e(i);  // no integration on a predicted (invalid) channel
    }
  }
  xm_ = dm.Ad * xm_ + dm.Bd * u_m + dm.dd;  // x_m(k+1): reachable, the command was saturated
  const bool predicted = estimator_.predict(am, u_sat) == EstimatorStatus::kOk;
  out.command = u_sat;
  out.info.status = estimated && predicted ? StepStatus::kOk : StepStatus::kNumericalError;
  return out;
}

}  // namespace uuvmpc
