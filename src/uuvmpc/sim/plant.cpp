#include "uuvmpc/sim/plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace uuvmpc {

Plant::Plant(const VehicleModel& model, const PlantSettings& settings, const Vec8& x0, const Vec4& thrust0)
    : model_(model), settings_(settings), x_(x0), thrust_(thrust0), rng_(settings.seed) {
  if (!(settings.dt > 0.0) || !std::isfinite(settings.dt)) throw std::invalid_argument("plant dt must be > 0");
  if (!(settings.noise_std.array() >= 0.0).all() || !settings.noise_std.allFinite()) {
    throw std::invalid_argument("measurement noise standard deviations must be finite and >= 0");
  }
  if (settings.fault.dof < -1 || settings.fault.dof > 3 || !(settings.fault.efficiency >= 0.0) ||
      settings.fault.efficiency > 1.0) {
    throw std::invalid_argument("thruster fault: dof must be -1..3 and efficiency in [0, 1]");
  }
  if (!x0.allFinite() || !thrust0.allFinite()) throw std::invalid_argument("initial state must be finite");
}

Vec4 Plant::saturate(const Vec4& command) const noexcept {
  if (!settings_.saturate) return command;
  const ThrusterLimits& lim = model_.vehicle().thrusters;
  return command.cwiseMax(lim.min).cwiseMin(lim.max);
}

Vec4 Plant::fault_scale(double t) const noexcept {
  Vec4 k = Vec4::Ones();
  if (settings_.fault.dof >= 0 && t >= settings_.fault.time) k[settings_.fault.dof] = settings_.fault.efficiency;
  return k;
}

Plant::Vec12 Plant::rhs(double t, const Vec12& s, const Vec4& target) const noexcept {
  const Vec4 thrust = s.tail<4>();
  Vec12 ds;
  ds.head<8>() = model_.derivative(s.head<8>(), fault_scale(t).cwiseProduct(thrust), settings_.current.at(t));
  const double tau = model_.vehicle().thrusters.time_constant;
  if (settings_.thruster_lag && tau > 0.0) {
    ds.tail<4>() = (target - thrust) / tau;
  } else {
    ds.tail<4>().setZero();  // ideal thrusters: the state is set to the target in step()
  }
  return ds;
}

void Plant::step(const Vec4& command, double h) noexcept {
  const Vec4 target = saturate(command);
  const double tau = model_.vehicle().thrusters.time_constant;
  if (!settings_.thruster_lag || tau <= 0.0) thrust_ = target;
  Vec12 s;
  s << x_, thrust_;
  const Vec12 k1 = rhs(t_, s, target);
  const Vec12 k2 = rhs(t_ + 0.5 * h, s + 0.5 * h * k1, target);
  const Vec12 k3 = rhs(t_ + 0.5 * h, s + 0.5 * h * k2, target);
  const Vec12 k4 = rhs(t_ + h, s + h * k3, target);
  s += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  x_ = s.head<8>();
  thrust_ = s.tail<4>();
  t_ += h;
}

void Plant::advance(const Vec4& command, double duration) noexcept {
  const double dt = settings_.dt;
  // Whole steps, with a tolerance so that e.g. 0.1 / 0.01 gives exactly 10 steps.
  const auto n = static_cast<long>(std::floor(duration / dt + 1e-9));
  const double t_end = t_ + duration;
  for (long i = 0; i < n; ++i) step(command, dt);
  const double rest = t_end - t_;
  if (rest > 1e-12 * std::max(1.0, std::abs(t_end))) step(command, rest);
  t_ = t_end;  // no drift of the clock over long runs
}

Measurement Plant::measure() noexcept {
  Measurement m;
  m.t = t_;
  m.y = x_.tail<4>();
  for (int i = 0; i < 4; ++i) {
    if (settings_.noise_std[i] > 0.0) m.y[i] += settings_.noise_std[i] * normal_(rng_);
  }
  return m;
}

}  // namespace uuvmpc
