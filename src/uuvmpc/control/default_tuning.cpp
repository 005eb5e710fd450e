#include "uuvmpc/control/default_tuning.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace uuvmpc {
namespace {

void check_sample_time(double Ts) {
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw std::invalid_argument("default tuning: sample time Ts must be finite and > 0");
  }
}

/// u_max = min(max, -min) per DOF: the smaller of the two limits (reachable in both directions).
Vec4 smaller_limit(const ThrusterLimits& t) { return t.max.cwiseMin(-t.min); }

}  // namespace

PidBandwidthLimits pid_bandwidth_limits(const VehicleModel& model, double Ts) {
  check_sample_time(Ts);
  const Vehicle& v = model.vehicle();
  const Mat4& M = model.mass_matrix();
  const Vec4 d(-v.hydro.Xu, -v.hydro.Yv, -v.hydro.Zw, -v.hydro.Nr);       // linear damping
  const Vec4 dq(-v.hydro.Xuu, -v.hydro.Yvv, -v.hydro.Zww, -v.hydro.Nrr);  // quadratic damping
  const Vec4 u_max = smaller_limit(v.thrusters);
  // Peaks of the ideal step response omega^3/(s + omega)^3 (unit step, per omega^2 and omega).
  const double ka = (std::sqrt(2.0) - 1.0) * std::exp(std::sqrt(2.0) - 2.0);  // acceleration
  const double kv = 2.0 * std::exp(-2.0);                                     // velocity

  PidBandwidthLimits out;
  for (int i = 0; i < 4; ++i) {
    const double D = i == kYaw ? DefaultTuning::kNominalHeadingStep : DefaultTuning::kNominalTranslationStep;
    const double A = ka * M(i, i) * D + dq(i) * kv * kv * D * D;
    const double B = d(i) * kv * D;
    const double C = DefaultTuning::kThrustFraction * u_max(i);
    // Positive root of A w^2 + B w - C = 0, in the form without cancellation.
    out.thrust(i) = 2.0 * C / (B + std::sqrt(B * B + 4.0 * A * C));
  }
  const double horizontal = std::min(out.thrust(kSurge), out.thrust(kSway));
  out.thrust(kSurge) = horizontal;
  out.thrust(kSway) = horizontal;
  out.delay.setConstant(DefaultTuning::kDelayPhase / (0.5 * Ts + v.thrusters.time_constant));
  out.omega = out.thrust.cwiseMin(out.delay);
  return out;
}

Vec4 pid_default_bandwidth(const VehicleModel& model, double Ts) { return pid_bandwidth_limits(model, Ts).omega; }

PidGains pid_default_gains(const VehicleModel& model, double Ts) {
  return pid_pole_placement(model, pid_default_bandwidth(model, Ts));
}

Vec4 pid_default_reference_filter_time(const VehicleModel& model, double Ts) {
  return (3.0 / pid_default_bandwidth(model, Ts).array()).matrix();
}

Vec4 pid_default_derivative_filter_time(double Ts) {
  check_sample_time(Ts);
  return Vec4::Constant(DefaultTuning::kDerivativeFilterSamples * Ts);
}

PidSettings pid_default_settings(const VehicleModel& model, double Ts) {
  return PidSettings{}.completed(model, Ts);
}

Vec4 lqr_bryson_input_weight(const Vehicle& v) {
  const Vec4 u_max = smaller_limit(v.thrusters);
  return u_max.cwiseProduct(u_max).cwiseInverse();
}

}  // namespace uuvmpc
