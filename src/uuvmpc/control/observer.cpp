#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#include "uuvmpc/control/observer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {

StateObserver::StateObserver(const ObserverSettings& settings) : settings_(settings) {
  settings_.validate();
  W_ = settings_.process_weight.asDiagonal();
  V_ = settings_.measurement_weight.asDiagonal();
}

Mat48 StateObserver::output_matrix() noexcept {
  Mat48 C = Mat48::Zero();
  C.rightCols<4>().setIdentity();
  return C;
}

bool StateObserver::recompute_steady_state(const DiscreteModel& model) noexcept {
  if (!model.Ad.allFinite() || !model.Bd.allFinite() || !model.dd.allFinite()) return false;
  const Mat8 At = model.Ad.transpose();
  const Mat84 Ct = output_matrix().transpose();
  Mat8 P;
  const RiccatiResult res = solve_dare<8, 4>(At, Ct, W_, V_, P, 80, 1e-13);
  if (!res.converged || res.residual > 1e-6) return false;
  P_ = P;
  K_ = dare_gain<8, 4>(At, Ct, V_, P_).transpose();
  return true;
}

void StateObserver::reset(const Vec8& x0, const DiscreteModel& model) {
  if (!x0.allFinite()) throw std::invalid_argument("observer: reset state x0 is not finite");
  if (!recompute_steady_state(model)) {
    throw std::runtime_error("observer: the Riccati equation for the reset model did not converge");
  }
  x_hat_ = x0;
  innovation_.setZero();
}

ObserverStatus StateObserver::update(const DiscreteModel& model, const Vec4& u, const Vec4& y) noexcept {
  if (!u.allFinite() || !y.allFinite()) return ObserverStatus::kInvalidInput;
  if (!model.Ad.allFinite() || !model.Bd.allFinite() || !model.dd.allFinite()) {
    return ObserverStatus::kNumericalError;
  }
  Vec4 e = y - x_hat_.tail<4>();
  e(3) = wrap_angle(e(3));

  Mat84 K = K_;
  Mat8 P_next = P_;
  if (settings_.gain_update == GainUpdate::kRiccatiStep) {
    // Dual Riccati step: with A = Ad^T, B = C^T the control-form step gives
    // K_dual = (V + C P C^T)^-1 C P Ad^T = K_ob^T and the predicted covariance.
    const Mat8 At = model.Ad.transpose();
    const Mat84 Ct = output_matrix().transpose();
    Mat48 K_dual;
    riccati_step<8, 4>(At, Ct, W_, V_, P_, P_next, K_dual);
    K = K_dual.transpose();
  }
  const Vec8 x_next = model.Ad * x_hat_ + model.Bd * u + model.dd + K * e;
  if (!x_next.allFinite() || !P_next.allFinite() || !K.allFinite()) return ObserverStatus::kNumericalError;
  x_hat_ = x_next;
  P_ = P_next;
  K_ = K;
  innovation_ = e;
  return ObserverStatus::kOk;
}

ObserverStatus StateObserver::update(const DiscreteModel& model, const Vec4& u, const Measurement& m) noexcept {
  const std::uint8_t channels = m.measured_velocities & 0x0FU;
  if (channels == 0) return update(model, u, m.y);
  if (!u.allFinite() || !m.y.allFinite() || !m.nu.allFinite()) return ObserverStatus::kInvalidInput;
  if (!model.Ad.allFinite() || !model.Bd.allFinite() || !model.dd.allFinite()) {
    return ObserverStatus::kNumericalError;
  }
  // y8 = C8 x + v with C8 = [0 I; S 0] (S selects the velocity channels present), V8 diagonal.
  Mat8 C8 = Mat8::Zero();
  C8.topRightCorner<4, 4>().setIdentity();
  for (int i = 0; i < 4; ++i) {
    if ((channels >> i) & 1U) C8(4 + i, i) = 1.0;
  }
  Mat8 V8 = Mat8::Zero();
  V8.topLeftCorner<4, 4>() = settings_.measurement_weight.asDiagonal();
  V8.bottomRightCorner<4, 4>() = settings_.velocity_measurement_weight.asDiagonal();
  Vec8 e = Vec8::Zero();
  e.head<4>() = m.y - x_hat_.tail<4>();
  e(3) = wrap_angle(e(3));
  for (int i = 0; i < 4; ++i) {
    if ((channels >> i) & 1U) e(4 + i) = m.nu[i] - x_hat_(i);
  }
  const Mat8 At = model.Ad.transpose();
  const Mat8 Ct = C8.transpose();
  Mat8 K8;
  Mat8 P_next;
  if (settings_.gain_update == GainUpdate::kRiccatiStep) {
    Mat8 K_dual;
    riccati_step<8, 8>(At, Ct, W_, V8, P_, P_next, K_dual);
    K8 = K_dual.transpose();
  } else {
    if (channels != steady_channels_) {
      Mat8 P;
      const RiccatiResult res = solve_dare<8, 8>(At, Ct, W_, V8, P, 80, 1e-13);
      if (!res.converged || res.residual > 1e-6) return ObserverStatus::kNumericalError;
      P8_ = P;
      K8_ = dare_gain<8, 8>(At, Ct, V8, P8_).transpose();
      steady_channels_ = channels;
    }
    K8 = K8_;
    P_next = P_;  // the held gain: the 4-output covariance is left as it was
  }
  const Vec8 x_next = model.Ad * x_hat_ + model.Bd * u + model.dd + K8 * e;
  if (!x_next.allFinite() || !P_next.allFinite() || !K8.allFinite()) return ObserverStatus::kNumericalError;
  x_hat_ = x_next;
  P_ = P_next;
  if (settings_.gain_update == GainUpdate::kRiccatiStep) K_ = K8.leftCols<4>();
  K_vel_ = K8.rightCols<4>();
  innovation_ = e.head<4>();
  return ObserverStatus::kOk;
}

}  // namespace uuvmpc
