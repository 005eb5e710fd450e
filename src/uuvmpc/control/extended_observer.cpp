#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#include "uuvmpc/control/extended_observer.hpp"

#include <array>
#include <stdexcept>

#include "uuvmpc/control/riccati.hpp"
#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {

ExtendedObserver::ExtendedObserver(const ExtendedObserverSettings& settings, const ThrusterLimits& thrusters)
    : settings_(settings) {
  settings_.validate();
  W_.topLeftCorner<8, 8>() = settings_.process_weight.asDiagonal();
  for (int i = 0; i < 4; ++i) {
    const double sd = settings_.thrust_process_fraction * (thrusters.max[i] - thrusters.min[i]);
    W_(8 + i, 8 + i) = sd * sd;
  }
  V_.topLeftCorner<4, 4>() = settings_.measurement_weight.asDiagonal();
  V_.bottomRightCorner<4, 4>() = settings_.velocity_measurement_weight.asDiagonal();
}

ExtendedObserver::Mat8x12 ExtendedObserver::output_matrix(std::uint8_t channels) noexcept {
  Mat8x12 C = Mat8x12::Zero();
  for (int i = 0; i < 4; ++i) {
    C(i, 4 + i) = 1.0;                              // xi eta zeta psi
    if ((channels >> i) & 1U) C(4 + i, i) = 1.0;    // u v w r when measured
  }
  return C;
}

bool ExtendedObserver::recompute_steady_state(const ActuatedModel& model, std::uint8_t channels) noexcept {
  if (!model.Ad.allFinite() || !model.Bd.allFinite() || !model.dd.allFinite()) return false;
  const Mat12 At = model.Ad.transpose();
  const Mat12x8 Ct = output_matrix(channels).transpose();
  Mat12 P;
  const RiccatiResult res = solve_dare<12, 8>(At, Ct, W_, V_, P, 80, 1e-13);
  if (!res.converged || res.residual > 1e-6) return false;
  P_ = P;
  K_ = dare_gain<12, 8>(At, Ct, V_, P_).transpose();
  channels_ = channels;
  return true;
}

void ExtendedObserver::reset(const Vec8& x0, const Vec4& T0, const ActuatedModel& model) {
  if (!x0.allFinite() || !T0.allFinite()) throw std::invalid_argument("observer: reset state is not finite");
  if (!recompute_steady_state(model, 0)) {
    throw std::runtime_error("observer: the Riccati equation for the reset model did not converge");
  }
  z_hat_.head<8>() = x0;
  z_hat_.tail<4>() = model.lag ? T0 : Vec4::Zero();
  innovation_.setZero();
}

ObserverStatus ExtendedObserver::update(const ActuatedModel& model, const Vec4& u, const Measurement& m) noexcept {
  const std::uint8_t channels = m.measured_velocities & 0x0FU;
  if (!u.allFinite() || !m.y.allFinite() || (channels != 0 && !m.nu.allFinite())) return ObserverStatus::kInvalidInput;
  if (!model.Ad.allFinite() || !model.Bd.allFinite() || !model.dd.allFinite()) {
    return ObserverStatus::kNumericalError;
  }
  Vec8 e = Vec8::Zero();
  e.head<4>() = m.y - z_hat_.segment<4>(4);
  e(3) = wrap_angle(e(3));
  for (int i = 0; i < 4; ++i) {
    if ((channels >> i) & 1U) e(4 + i) = m.nu[i] - z_hat_(i);
  }
  Mat12x8 K = K_;
  Mat12 P_next = P_;
  if (settings_.gain_update == GainUpdate::kRiccatiStep) {
    // Dually, B = C^T: C picks xi eta zeta psi (z 4..7) and the measured velocities (z 0..3).
    const Mat12 At = model.Ad.transpose();
    std::array<int, 8> picked{4, 5, 6, 7, -1, -1, -1, -1};
    for (int i = 0; i < 4; ++i) {
      if ((channels >> i) & 1U) picked[static_cast<std::size_t>(4 + i)] = i;
    }
    Mat8x12 K_dual;
    riccati_step_selected<12, 8>(At, picked, W_, V_, P_, P_next, K_dual);
    K = K_dual.transpose();
  } else {
    if (channels != channels_ && !recompute_steady_state(model, channels)) return ObserverStatus::kNumericalError;
    K = K_;
    P_next = P_;
  }
  const Vec12 z_next = model.Ad * z_hat_ + model.Bd * u + model.dd + K * e;
  if (!z_next.allFinite() || !P_next.allFinite() || !K.allFinite()) return ObserverStatus::kNumericalError;
  z_hat_ = z_next;
  if (settings_.gain_update == GainUpdate::kRiccatiStep) {
    P_ = P_next;
    K_ = K;
    channels_ = channels;
  }
  innovation_ = e;
  return ObserverStatus::kOk;
}

}  // namespace uuvmpc
