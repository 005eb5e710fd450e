#include "uuvmpc/control/default_tuning.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <stdexcept>

namespace uuvmpc {
namespace {

void check_sample_time(double Ts) {
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw std::invalid_argument("default tuning: sample time Ts must be finite and > 0");
  }
}

}  // namespace

PidBandwidthLimits pid_bandwidth_limits(const VehicleModel& model, double Ts, const Vec4& measurement_delay) {
  check_sample_time(Ts);
  const Vehicle& v = model.vehicle();
  const Mat4& M = model.mass_matrix();
  const Vec4 d(-v.hydro.Xu, -v.hydro.Yv, -v.hydro.Zw, -v.hydro.Nr);       // linear damping
  const Vec4 dq(-v.hydro.Xuu, -v.hydro.Yvv, -v.hydro.Zww, -v.hydro.Nrr);  // quadratic damping
  const Vec4 u_max = v.thrusters.smaller();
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
  for (int i = 0; i < 4; ++i) {
    out.delay(i) = DefaultTuning::kDelayPhase / (0.5 * Ts + v.thrusters.time_constant + std::max(measurement_delay(i), 0.0));
  }
  out.omega = out.thrust.cwiseMin(out.delay);
  return out;
}

Vec4 pid_default_bandwidth(const VehicleModel& model, double Ts, const Vec4& measurement_delay) {
  return pid_bandwidth_limits(model, Ts, measurement_delay).omega;
}

PidGains pid_default_gains(const VehicleModel& model, double Ts, const Vec4& measurement_delay) {
  return pid_pole_placement(model, pid_default_bandwidth(model, Ts, measurement_delay));
}

Vec4 pid_default_reference_filter_time(const VehicleModel& model, double Ts, const Vec4& measurement_delay) {
  // Kp/Ki: the prefilter cancels the set-point zero (3/omega at the triple pole).
  const PidGains g = pid_default_gains(model, Ts, measurement_delay);
  return (g.kp.array() / g.ki.array()).matrix();
}

Vec4 pid_default_derivative_filter_time(double Ts) {
  check_sample_time(Ts);
  return Vec4::Constant(DefaultTuning::kDerivativeFilterSamples * Ts);
}

PidSettings pid_default_settings(const VehicleModel& model, double Ts) {
  return PidSettings{}.completed(model, Ts);
}

Vec4 lqr_bryson_input_weight(const Vehicle& v) {
  const Vec4 u_max = v.thrusters.smaller();
  return u_max.cwiseProduct(u_max).cwiseInverse();
}

Vec4 mpc_default_output_weight(const Vehicle& v) {
  const double D = DefaultTuning::kNominalTranslationStep, H = DefaultTuning::kNominalHeadingStep;
  const double arm = 0.5 * v.length;
  return Vec4(1.0 / (D * D), 1.0 / (D * D), 1.0 / (D * D), std::max(1.0 / (H * H), arm * arm / (D * D)));
}

Vec4 mpc_default_input_weight(const VehicleModel& model) {
  const Vehicle& v = model.vehicle();
  const Vec4 u_max = v.thrusters.smaller();
  const Vec4 D(DefaultTuning::kNominalTranslationStep, DefaultTuning::kNominalTranslationStep,
               DefaultTuning::kNominalTranslationStep, DefaultTuning::kNominalHeadingStep);
  Vec4 a;
  for (int i = 0; i < 4; ++i) a[i] = u_max[i] / (model.mass_matrix()(i, i) * D[i]);
  const double a_min = a.minCoeff();
  Vec4 R;
  for (int i = 0; i < 4; ++i) R[i] = MpcDefaultTuning::kMpcMoveWeight * (a[i] / a_min) / (u_max[i] * u_max[i]);
  return R;
}

namespace {

// t such that v(t) = 0 for m v' = T_d - b v - a v|v|, T_d the lagged (tau) delivery of the
// command ramping from +F to -F at rate r, starting at the steady speed v1 with T_d = F.
double ramped_braking_time(double m, double F, double b, double a, double v1, double r, double tau, double t_guess) {
  const double horizon = t_guess + 2.0 * F / r + 5.0 * tau;
  const int n = 2000;
  const double h = horizon / n;
  const auto command = [&](double t) { return std::max(F - r * t, -F); };
  const auto f = [&](double t, double v, double Td) {
    const double dv = (Td - b * v - a * v * std::abs(v)) / m;
    const double dT = tau > 0.0 ? (command(t) - Td) / tau : 0.0;
    return std::pair{dv, dT};
  };
  double t = 0.0, v = v1, Td = F;
  for (int k = 0; k < 4 * n; ++k) {  // 4 x the estimate at most: a hard stop
    const double Tin = tau > 0.0 ? Td : command(t);
    const auto [k1v, k1T] = f(t, v, Tin);
    const double T2 = tau > 0.0 ? Td + 0.5 * h * k1T : command(t + 0.5 * h);
    const auto [k2v, k2T] = f(t + 0.5 * h, v + 0.5 * h * k1v, T2);
    const double T3 = tau > 0.0 ? Td + 0.5 * h * k2T : command(t + 0.5 * h);
    const auto [k3v, k3T] = f(t + 0.5 * h, v + 0.5 * h * k2v, T3);
    const double T4 = tau > 0.0 ? Td + h * k3T : command(t + h);
    const auto [k4v, k4T] = f(t + h, v + h * k3v, T4);
    const double v_next = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (tau > 0.0) Td += h / 6.0 * (k1T + 2.0 * k2T + 2.0 * k3T + k4T);
    if (v_next <= 0.0) return t + h * v / (v - v_next);  // linear interpolation of the crossing
    v = v_next;
    t += h;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

Vec4 mpc_thrust_rate(const ThrusterLimits& limits, const Vec4& rate_limit, double rate_full_range_s) {
  Vec4 r;
  for (int i = 0; i < 4; ++i) r[i] = rate_limit[i] > 0.0 ? rate_limit[i] : (limits.max[i] - limits.min[i]) / rate_full_range_s;
  return r;
}

Vec4 braking_times(const VehicleModel& model, const Vec4& thrust_rate) {
  const Vehicle& v = model.vehicle();
  const Mat4& M = model.mass_matrix();
  const Vec4 d(-v.hydro.Xu, -v.hydro.Yv, -v.hydro.Zw, -v.hydro.Nr);
  const Vec4 dq(-v.hydro.Xuu, -v.hydro.Yvv, -v.hydro.Zww, -v.hydro.Nrr);
  const Vec4 u_max = v.thrusters.smaller();
  Vec4 t = Vec4::Zero();
  for (int i = 0; i < 4; ++i) {
    const double m = M(i, i), F = u_max(i), a = std::max(dq(i), 0.0), b = std::max(d(i), 0.0);
    // The steady speed F = b v + a v^2, then t = m * integral_0^v1 dv / (F + b v + a v^2).
    if (a <= 0.0 && b <= 0.0) {
      t(i) = std::numeric_limits<double>::infinity();  // no damping: no steady speed
      continue;
    }
    const double v1 = a > 0.0 ? 2.0 * F / (b + std::sqrt(b * b + 4.0 * a * F)) : F / b;
    if (a <= 0.0) {
      t(i) = m / b * std::log((F + b * v1) / F);
      continue;
    }
    // a v^2 + b v + F has no real root (b^2 < 4 a F) or two negative ones.
    const double disc = 4.0 * a * F - b * b;
    if (disc > 0.0) {
      const double s = std::sqrt(disc);
      t(i) = m * 2.0 / s * (std::atan((2.0 * a * v1 + b) / s) - std::atan(b / s));
    } else {
      const double s = std::sqrt(-disc);
      const auto primitive = [&](double x) { return std::log(std::abs((2.0 * a * x + b - s) / (2.0 * a * x + b + s))) / s; };
      t(i) = m * (primitive(v1) - primitive(0.0));
    }
    if (thrust_rate(i) > 0.0 && std::isfinite(thrust_rate(i))) {
      t(i) = ramped_braking_time(m, F, b, a, v1, thrust_rate(i), std::max(v.thrusters.time_constant, 0.0), t(i));
    }
  }
  return t;
}

int mpc_default_horizon(const VehicleModel& model, double Ts, const Vec4& thrust_rate) {
  check_sample_time(Ts);
  const double t = braking_times(model, thrust_rate).maxCoeff();
  if (!std::isfinite(t)) return MpcDefaultTuning::kMaxHorizon;
  const double n = std::ceil(MpcDefaultTuning::kHorizonBrakingTimes * t / Ts - 1e-9);
  return static_cast<int>(std::clamp(n, double(MpcDefaultTuning::kMinHorizon), double(MpcDefaultTuning::kMaxHorizon)));
}

Vec4 mpc_default_reference_time(const VehicleModel& model, const Vec4& thrust_rate) {
  return MpcDefaultTuning::kReferenceTimeFraction * braking_times(model, thrust_rate);
}

}  // namespace uuvmpc
