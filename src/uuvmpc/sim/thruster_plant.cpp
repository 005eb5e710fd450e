#include "uuvmpc/sim/thruster_plant.hpp"

#include <algorithm>
#include <cmath>

namespace uuvmpc {

ThrusterPlant::ThrusterPlant(ThrusterLayout layout)
    : layout_((layout.validate(), std::move(layout))),
      B_(layout_.matrix()),
      state_(Eigen::VectorXd::Zero(layout_.size())),
      delivered_(Eigen::VectorXd::Zero(layout_.size())),
      efficiency_(Eigen::VectorXd::Ones(layout_.size())),
      mean_(Eigen::VectorXd::Zero(layout_.size())) {}

void ThrusterPlant::reset() noexcept {
  state_.setZero();
  delivered_.setZero();
  mean_.setZero();
}

bool ThrusterPlant::reset(const Eigen::Ref<const Eigen::VectorXd>& thrust) noexcept {
  if (thrust.size() != size() || !thrust.allFinite()) return false;
  for (Eigen::Index i = 0; i < size(); ++i) {
    const Thruster& t = layout_.thrusters[static_cast<std::size_t>(i)];
    state_[i] = std::clamp(thrust[i], -t.max_reverse, t.max_forward);
  }
  delivered_ = efficiency_.cwiseProduct(state_);
  mean_ = delivered_;
  return true;
}

bool ThrusterPlant::step(const Eigen::Ref<const Eigen::VectorXd>& command, double dt) noexcept {
  if (command.size() != size() || !command.allFinite() || !std::isfinite(dt) || !(dt > 0.0)) return false;
  for (Eigen::Index i = 0; i < size(); ++i) {
    const Thruster& t = layout_.thrusters[static_cast<std::size_t>(i)];
    double c = std::clamp(command[i], -t.max_reverse, t.max_forward);
    if (std::abs(c) < t.dead_band) c = 0.0;
    if (t.has_curve()) {
      const double n = std::min(std::sqrt(std::abs(c) / t.kt), t.max_rpm);
      c = std::copysign(t.kt * n * n, c);
    }
    const double old = state_[i];
    double s = c, mean = c;
    if (t.time_constant > 0.0) {
      const double a = 1.0 - std::exp(-dt / t.time_constant);
      s = old + a * (c - old);
      mean = c + (old - c) * (t.time_constant / dt) * a;  // the exact mean of the lag over dt
    }
    if (t.rate_limit > 0.0) {
      const double limited = std::clamp(s, old - t.rate_limit * dt, old + t.rate_limit * dt);
      if (limited != s) mean = 0.5 * (old + limited);
      s = limited;
    }
    state_[i] = s;
    delivered_[i] = efficiency_[i] * s;
    mean_[i] = efficiency_[i] * mean;
  }
  return true;
}

void ThrusterPlant::set_efficiency(Eigen::Index i, double efficiency) noexcept {
  if (i < 0 || i >= size()) return;
  efficiency_[i] = std::isfinite(efficiency) ? std::clamp(efficiency, 0.0, 1.0) : 0.0;
  delivered_[i] = efficiency_[i] * state_[i];
}

bool ThrusterPlant::set_efficiency(std::string_view name, double efficiency) noexcept {
  for (Eigen::Index i = 0; i < size(); ++i) {
    if (layout_.thrusters[static_cast<std::size_t>(i)].name == name) {
      set_efficiency(i, efficiency);
      return true;
    }
  }
  return false;
}

Vec6 ThrusterPlant::wrench() const noexcept {
  Vec6 w = Vec6::Zero();
  for (Eigen::Index i = 0; i < size(); ++i) w += B_.col(i) * delivered_[i];
  return w;
}

Vec6 ThrusterPlant::mean_wrench() const noexcept {
  Vec6 w = Vec6::Zero();
  for (Eigen::Index i = 0; i < size(); ++i) w += B_.col(i) * mean_[i];
  return w;
}

Vec4 ThrusterPlant::wrench4() const noexcept {
  const Vec6 w = wrench();
  return Vec4(w[kWrenchX], w[kWrenchY], w[kWrenchZ], w[kWrenchN]);
}

}  // namespace uuvmpc
