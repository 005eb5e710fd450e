#pragma once
// The MPC's observer: eq. 11 (control/observer.hpp) extended in two ways.
//
// 1. The thrusters' lag. The estimated state is z = [x; T] (12 states), T the delivered thrust,
//    with the model of model/discretise.hpp (ActuatedModel), input the commanded thrust u:
//      z^(k+1) = Ad z^(k) + Bd u(k) + dd + K (y(k) - C z^(k)).
//    Without the lag (ActuatedModel::lag false) the T states are decoupled zeros: the gain has
//    zero T rows, the covariance stays block-diagonal, and the x part is exactly control/observer's
//    8-state predictor (tests/control/extended_observer_test.cpp).
// 2. Velocity measurements. The output is y = [xi eta zeta psi u v w r] (8 channels); the body
//    velocities of a DVL and a yaw-rate gyro are optional per channel
//    (Measurement::measured_velocities). An unmeasured channel has a zero row in C, hence a zero
//    column in the gain (K = A P C^T (C P C^T + V)^-1 with C P C^T block-diagonal between the
//    channels present and absent), and contributes nothing: the fixed 8-channel form handles any
//    subset without changing sizes (no allocation).
// The gain is the Kalman one-step predictor's, as in control/observer.hpp (riccati-step or
// steady-state), with W = diag(process_weight, (thrust_process_fraction * (max - min))^2) and
// V = diag(measurement_weight, velocity_measurement_weight).
#include <array>
#include <cstdint>

#include "uuvmpc/control/observer.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/measurement.hpp"
#include "uuvmpc/model/vehicle.hpp"

namespace uuvmpc {

/// ObserverSettings (with velocity_measurement_weight) plus the thrust states' process noise.
struct ExtendedObserverSettings : ObserverSettings {
  /// Per-sample standard deviation of the delivered thrust's process noise, as a fraction of each
  /// DOF's range max - min (the T states, used only with the lag model), > 0. It lets the
  /// estimate of T follow a plant whose lag differs from the model's.
  double thrust_process_fraction = 0.01;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    ObserverSettings::fields(s, v);
    v.number("thrust_process_fraction", s.thrust_process_fraction, Range::left_open(0.0, 10.0));
  }
  void validate() const { validate_fields(*this); }
};

class ExtendedObserver {
 public:
  using Mat12x8 = Eigen::Matrix<double, 12, 8>;
  using Mat8x12 = Eigen::Matrix<double, 8, 12>;
  struct State {
    Vec12 z_hat = Vec12::Zero();
    Mat12 P = Mat12::Zero();
    Mat12x8 K = Mat12x8::Zero();
    Vec8 innovation = Vec8::Zero();
    std::uint8_t channels = 0;
  };

  /// Validates the settings (SettingError); `thrusters` scales the T process noise.
  ExtendedObserver(const ExtendedObserverSettings& settings, const ThrusterLimits& thrusters);

  /// z^ = [x0; T0], covariance and gain the steady state of `model` with positions and heading
  /// measured. Throws std::runtime_error if the DARE does not converge.
  void reset(const Vec8& x0, const Vec4& T0, const ActuatedModel& model);
  /// Re-solves the DARE for `model` and the channels given (bit i: velocity i measured).
  bool recompute_steady_state(const ActuatedModel& model, std::uint8_t channels) noexcept;
  /// One sample: y(k) (and the velocities it carries), u(k) over [k, k+1); afterwards
  /// estimate() is x^(k+1). No allocation.
  ObserverStatus update(const ActuatedModel& model, const Vec4& u, const Measurement& m) noexcept;

  [[nodiscard]] Vec8 estimate() const noexcept { return z_hat_.head<8>(); }
  [[nodiscard]] Vec4 thrust_estimate() const noexcept { return z_hat_.tail<4>(); }
  [[nodiscard]] const Vec12& extended_estimate() const noexcept { return z_hat_; }
  [[nodiscard]] const Mat12x8& gain() const noexcept { return K_; }
  [[nodiscard]] const Mat12& covariance() const noexcept { return P_; }
  [[nodiscard]] const Vec8& innovation() const noexcept { return innovation_; }
  [[nodiscard]] State state() const noexcept { return {z_hat_, P_, K_, innovation_, channels_}; }
  void restore(const State& s) noexcept {
    z_hat_ = s.z_hat;
    P_ = s.P;
    K_ = s.K;
    innovation_ = s.innovation;
    channels_ = s.channels;
  }
  /// C for the given velocity channels: rows [xi eta zeta psi u v w r] of z, zero rows for the
  /// velocities not measured.
  [[nodiscard]] static Mat8x12 output_matrix(std::uint8_t channels) noexcept;

 private:
  ExtendedObserverSettings settings_;
  Mat12 W_ = Mat12::Zero();
  Eigen::Matrix<double, 8, 8> V_ = Eigen::Matrix<double, 8, 8>::Zero();
  Vec12 z_hat_ = Vec12::Zero();
  Mat12 P_ = Mat12::Zero();
  Mat12x8 K_ = Mat12x8::Zero();
  Vec8 innovation_ = Vec8::Zero();
  std::uint8_t channels_ = 0;  ///< the velocity channels the gain was computed for
};

}  // namespace uuvmpc
