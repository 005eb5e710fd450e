#pragma once
// Full-state observer of the paper's eq. 11 on the 8-state discrete model (predictor form):
//
//   x^(k+1) = Ad x^(k) + Bd u(k) + dd + K_ob (y(k) - C x^(k)),   C = [0 I]  (y = [xi eta zeta psi])
//
// The heading component of the innovation is wrapped to (-pi, pi], so the estimate may carry an
// unwrapped heading while the measurement is wrapped (or the other way round).
//
// The gain is the Kalman one-step predictor gain (the dual of LQR, Riccati equation solved by
// control/riccati.hpp) for  x(k+1) = Ad x + Bd u + dd + w,  y = C x + v,  with cov v = V =
// diag(measurement_weight) (the paper's R = diag(1e-4, 1e-5, 1e-4, 1e-6)) and cov w = W =
// diag(process_weight):
//   K_ob = Ad P C^T (C P C^T + V)^-1,   P+ = Ad P Ad^T - K_ob C P Ad^T + W.
// Because the control model is re-linearised every sample, two gain policies exist:
//   kRiccatiStep  (default) one covariance step per sample with the current (Ad, Bd): a
//                 time-varying Kalman predictor; for a fixed model it converges to the
//                 steady-state gain.
//   kSteadyState  the DARE is solved once (at reset, or on recompute_steady_state()) and K_ob
//                 is kept fixed.
// Both start from the steady-state covariance of the model given to reset().
//
// Velocity measurements (a DVL's u v w, a gyro's r; Measurement::measured_velocities): when a
// sample carries some, the output is y8 = [xi eta zeta psi u v w r] with C8 = [0 I; S 0], S the
// diagonal selector of the channels present (a zero row for each absent one, so it contributes
// nothing), V8 = diag(measurement_weight, velocity_measurement_weight), and the same predictor
// with the 8 x 8 gain K8 = Ad P C8^T (C8 P C8^T + V8)^-1. Without velocities the 4-output form
// above runs unchanged (bit-identical results).
#include <array>
#include <cstdint>

#include "uuvmpc/control/riccati.hpp"
#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/measurement.hpp"
#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

enum class GainUpdate {
  kRiccatiStep,  ///< one Riccati (Kalman covariance) step per sample with the current model
  kSteadyState,  ///< DARE solved at reset / on request, gain held
};

enum class ObserverStatus {
  kOk,
  kInvalidInput,    ///< non-finite u or y: estimate held (not propagated)
  kNumericalError,  ///< non-finite model or result: estimate and covariance held
};

/// Default process-noise weight (per state, per sample): velocities get 0.5 x the measurement
/// weight of their DOF ((m/s)^2, (rad/s)^2), positions 1e-3 x; see docs/baselines.md.
inline Vec8 default_observer_process_weight() {
  Vec8 w;
  w << 5e-5, 5e-6, 5e-5, 5e-7, 1e-7, 1e-8, 1e-7, 1e-9;
  return w;
}

struct ObserverSettings {
  /// V = diag(.): measurement noise covariance of [xi eta zeta psi] (m^2, rad^2), all > 0.
  Vec4 measurement_weight{1e-4, 1e-5, 1e-4, 1e-6};
  /// W = diag(.): process noise covariance of [u v w r xi eta zeta psi] per sample, all > 0.
  Vec8 process_weight = default_observer_process_weight();
  GainUpdate gain_update = GainUpdate::kRiccatiStep;
  /// V of the velocity channels [u v w r] when measured ((m/s)^2, (rad/s)^2), all > 0. The default
  /// is the noise of a typical DVL (0.01 m/s) and fibre-optic gyro (0.05 deg/s) squared.
  Vec4 velocity_measurement_weight{1e-4, 1e-4, 1e-4, 7.6e-7};

  static constexpr std::array<ChoiceName<GainUpdate>, 2> kGainUpdateNames{
      {{"riccati-step", GainUpdate::kRiccatiStep}, {"steady-state", GainUpdate::kSteadyState}}};
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.vector("measurement_weight", s.measurement_weight, Range::positive(), "m^2, rad^2");
    v.vector("process_weight", s.process_weight, Range::positive(), "(m/s)^2, (rad/s)^2, m^2, rad^2");
    v.choice("gain_update", s.gain_update, kGainUpdateNames);
    v.vector("velocity_measurement_weight", s.velocity_measurement_weight, Range::positive(), "(m/s)^2, (rad/s)^2");
  }
  /// Throws SettingError naming the bad field (non-finite or <= 0 weight).
  void validate() const { validate_fields(*this); }
};

class StateObserver {
 public:
  /// The observer's run state: what changes from sample to sample (copy to save, restore()
  /// to go back; no allocation).
  struct State {
    Vec8 x_hat = Vec8::Zero();
    Mat8 P = Mat8::Zero();
    Mat84 K = Mat84::Zero();
    Vec4 innovation = Vec4::Zero();
  };

  /// Validates the settings (std::invalid_argument).
  explicit StateObserver(const ObserverSettings& settings);

  /// Sets x^ = x0 and the covariance/gain to the steady state of `model` (DARE).
  /// Throws std::runtime_error if the DARE does not converge (not real-time).
  void reset(const Vec8& x0, const DiscreteModel& model);

  /// Re-solves the DARE for `model` and installs the steady-state covariance and gain
  /// (allocation-free; false, and nothing changed, if the DARE fails).
  bool recompute_steady_state(const DiscreteModel& model) noexcept;

  /// One sample of eq. 11: uses y(k), u(k) applied over [k, k+1) and the model of this sample;
  /// afterwards estimate() is x^(k+1). No allocation.
  ObserverStatus update(const DiscreteModel& model, const Vec4& u, const Vec4& y) noexcept;
  /// The same with a Measurement: y and the velocities it carries (measured_velocities); with
  /// none it is update(model, u, m.y). No allocation.
  ObserverStatus update(const DiscreteModel& model, const Vec4& u, const Measurement& m) noexcept;

  /// Overwrites the estimate (e.g. re-initialising the positions); covariance untouched.
  void set_estimate(const Vec8& x) noexcept { x_hat_ = x; }

  [[nodiscard]] const Vec8& estimate() const noexcept { return x_hat_; }
  [[nodiscard]] const Mat84& gain() const noexcept { return K_; }
  [[nodiscard]] const Mat8& covariance() const noexcept { return P_; }
  [[nodiscard]] const ObserverSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] State state() const noexcept { return {x_hat_, P_, K_, innovation_}; }
  void restore(const State& s) noexcept {
    x_hat_ = s.x_hat;
    P_ = s.P;
    K_ = s.K;
    innovation_ = s.innovation;
  }
  /// Gain of the velocity channels [u v w r] in the last update that had any (zero columns for
  /// the channels it lacked; zero before).
  [[nodiscard]] const Mat84& velocity_gain() const noexcept { return K_vel_; }
  /// Innovation y - C x^ (heading wrapped) of the last successful update.
  [[nodiscard]] const Vec4& innovation() const noexcept { return innovation_; }

  /// C = [0 I] as a matrix.
  [[nodiscard]] static Mat48 output_matrix() noexcept;

 private:
  ObserverSettings settings_;
  Mat8 W_ = Mat8::Zero();
  Mat4 V_ = Mat4::Zero();
  Vec8 x_hat_ = Vec8::Zero();
  Mat8 P_ = Mat8::Zero();
  Mat84 K_ = Mat84::Zero();
  Vec4 innovation_ = Vec4::Zero();
  Mat84 K_vel_ = Mat84::Zero();
  std::uint8_t steady_channels_ = 0;  ///< velocity channels the steady-state gain K8 is for
  Mat8 K8_ = Mat8::Zero();            ///< steady-state 8-output gain (kSteadyState with velocities)
  Mat8 P8_ = Mat8::Zero();            ///< its covariance
};

}  // namespace uuvmpc
