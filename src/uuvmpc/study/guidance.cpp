#include "uuvmpc/study/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace uuvmpc {

LosGuidance::LosGuidance(const ReferenceSchedule& reference) : g_(reference.guidance) {
  wp_.push_back(reference.initial.head<3>());
  psi0_ = reference.initial[3];
  for (const Waypoint& w : reference.waypoints) {
    wp_.push_back(w.position);
    speed_.push_back(w.speed);
    hold_.push_back(w.hold);
  }
  reset();
}

void LosGuidance::reset() noexcept {
  leg_ = 0;
  s_ref_ = 0.0;
  hold_left_ = -1.0;
  last_t_ = 0.0;
  psi_prev_ = psi0_;
  alpha_prev_ = psi0_;
  started_ = false;
}

double LosGuidance::cross_track_error(int k, double xi, double eta) const noexcept {
  const Vec3 d = wp_[k + 1] - wp_[k];
  const double h = std::hypot(d[0], d[1]);
  if (h < 1e-9) return 0.0;
  const double a = std::atan2(d[1], d[0]);
  return -(xi - wp_[k][0]) * std::sin(a) + (eta - wp_[k][1]) * std::cos(a);
}

Vec4 LosGuidance::update(double t, const Vec4& y) noexcept {
  const double dt = started_ ? std::max(0.0, t - last_t_) : 0.0;
  started_ = true;
  last_t_ = t;
  if (leg_ >= legs()) {
    Vec4 r;
    r.head<3>() = wp_.back();
    r[3] = psi_prev_;
    return r;
  }
  const Vec3& a = wp_[leg_];
  const Vec3& b = wp_[leg_ + 1];
  const Vec3 d = b - a;
  const double L = d.norm();
  const double h = std::hypot(d[0], d[1]);
  const double alpha = h > 1e-9 ? std::atan2(d[1], d[0]) : alpha_prev_;
  // Along-track position of the vehicle on this leg (3-D, so that a dive leg progresses too).
  const Vec3 p(y[0], y[1], y[2]);
  const double s = L > 1e-9 ? (p - a).dot(d) / L : 0.0;
  double psi = alpha;
  if (h > 1e-9) {
    const double e = cross_track_error(leg_, y[0], y[1]);
    psi = alpha + std::atan(-e / g_.lookahead);
  }
  // Unwrap next to the last heading reference.
  psi = psi_prev_ + std::remainder(psi - psi_prev_, 2.0 * std::numbers::pi);
  // Turn first, then go: the reference advances at speed x max(0, cos(heading error)), so that
  // after a corner the vehicle turns onto the new leg before it is asked to move along it
  // (sideways on its weak sway thrusters, pushed by the current, otherwise).
  const double gate = h > 1e-9 ? std::max(0.0, std::cos(psi - y[3])) : 1.0;
  s_ref_ = std::min({s_ref_ + gate * speed_[leg_] * dt, std::max(s, 0.0) + g_.lookahead, L});
  Vec3 pos = L > 1e-9 ? Vec3(a + (s_ref_ / L) * d) : b;
  // Arrival and hold.
  if (s_ref_ >= L - 1e-9 && (p - b).norm() <= g_.acceptance_radius) {
    if (hold_left_ < 0.0) hold_left_ = hold_[leg_];
    else hold_left_ -= dt;
    if (hold_left_ <= 1e-9) {
      alpha_prev_ = alpha;
      ++leg_;
      s_ref_ = 0.0;
      hold_left_ = -1.0;
    }
  }
  psi_prev_ = psi;
  Vec4 r;
  r.head<3>() = pos;
  r[3] = psi;
  return r;
}

}  // namespace uuvmpc
