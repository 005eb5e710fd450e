#include "uuvmpc/sim/plant.hpp"

#include <algorithm>
#include <array>
#include <numbers>
#include <utility>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace uuvmpc {

void Disturbances::validate() const {
  validate_fields(*this);
  const SettingsValidator v;
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(current.before[i]) <= kMaxCurrent)) {
      v.fail("current", fmt::format("must be finite and in [-{0:g}, {0:g}] m/s per axis (got {1:g})", kMaxCurrent,
                                    current.before[i]));
    }
    if (!(std::abs(current.after[i]) <= kMaxCurrent)) {
      v.fail("current_after", fmt::format("must be finite and in [-{0:g}, {0:g}] m/s per axis (got {1:g})",
                                          kMaxCurrent, current.after[i]));
    }
  }
  for (std::size_t i = 0; i < sensor_faults.size(); ++i) {
    try {
      sensor_faults[i].validate();
    } catch (const SettingError& e) {
      throw e.prefixed(fmt::format("sensor_fault[{}]", i));
    }
  }
  for (std::size_t i = 0; i < thruster_faults.size(); ++i) {
    try {
      thruster_faults[i].validate();
    } catch (const SettingError& e) {
      throw e.prefixed(fmt::format("thruster_fault[{}]", i));
    }
  }
  if (std::isnan(current.step_time) || current.step_time < 0.0) v.fail("current_step_time", "must be >= 0 s");
  for (std::size_t i = 0; i < current.series.size(); ++i) {
    const auto& p = current.series[i];
    if (!std::isfinite(p.time) || !p.value.allFinite()) v.fail("current", "series points must be finite");
    if (i > 0 && !(p.time > current.series[i - 1].time)) v.fail("current", "series times must increase");
  }
}

void PlantSettings::validate() const {
  validate_fields(*this);
  SettingsValidator().table("disturbance", disturbance);
  SettingsValidator().table("sensors", sensors);
  // An output is measured either by its declared sensor or by the shorthand, not by both.
  const std::array<std::pair<bool, const char*>, 4> served{{{sensors.position.enabled, "position"},
                                                            {sensors.position.enabled, "position"},
                                                            {sensors.depth.enabled, "depth"},
                                                            {sensors.heading.enabled, "heading"}}};
  for (int i = 0; i < 4; ++i) {
    const auto& [declared, name] = served[static_cast<std::size_t>(i)];
    if (declared && disturbance.noise_std[i] > 0.0) {
      throw SettingError(fmt::format("disturbance.noise_std[{}]", i),
                         fmt::format("must be 0 when [sensors.{0}] measures {1}: give its noise as sensors.{0}.noise_std",
                                     name, kOutputNames[i]));
    }
  }
}

double damping_stiffness(const VehicleModel& model, const Vec4& nu_r) noexcept {
  const Mat4 J = model.mass_matrix_inverse() * model.damping_factorisation(nu_r);
  return 2.0 * J.cwiseAbs().rowwise().sum().maxCoeff();
}

void check_integrable(const Vehicle& vehicle, const PlantSettings& settings) {
  const double tau = vehicle.thrusters.time_constant;
  // The thruster plant's lag is exact (no RK4 stability limit); the per-DOF lag is not.
  if (!settings.thruster_level && settings.thruster_lag && tau > 0.0 && settings.dt > kRk4StableStep * tau) {
    throw SettingError("dt", fmt::format("must be <= 2.5 x the vehicle's thrusters.time_constant = {:g} s, i.e. "
                                         "<= {:g} s, for the explicit RK4 to integrate the thruster lag stably "
                                         "(got {:g} s; or set thruster_lag = false)",
                                         tau, kRk4StableStep * tau, settings.dt));
  }
  std::optional<VehicleModel> model;
  try {
    model.emplace(vehicle);
  } catch (const std::invalid_argument&) {
    return;  // an invalid vehicle is refused where it is read, with its own key
  }
  if (settings.free_surface) {
    // A partly emerged hull oscillates in heave at omega_s = sqrt((B / h) / (m - Zwdot)).
    const FreeSurface surface = FreeSurface::of(vehicle, true);
    const double omega = std::sqrt(surface.buoyancy / surface.height / model->mass_matrix()(kHeave, kHeave));
    if (!(settings.dt * omega <= kRk4StableStep)) {
      throw SettingError("dt", fmt::format("with the free surface the hull (body.height = {:g} m) bobs in heave at "
                                           "{:g} rad/s; the RK4 step needs dt <= {:g} s (got {:g} s): check "
                                           "body.height, or set free_surface = false",
                                           surface.height, omega, kRk4StableStep / omega, settings.dt));
    }
  }
  // Linear damping only (nu = 0): its decay rate is there from the start, whatever the motion.
  const Mat4 J = model->mass_matrix_inverse() * model->damping_factorisation(Vec4::Zero());
  const double lambda = J.cwiseAbs().rowwise().sum().maxCoeff();
  const double dt_max = kRk4StableStep * kMaxPlantSubsteps / lambda;
  if (!(settings.dt <= dt_max)) {
    throw SettingError("dt", fmt::format("the vehicle's linear damping decays at up to {:g} 1/s (a time constant of "
                                         "{:g} s); with at most {} RK4 sub-steps per step the plant needs dt <= {:g} s "
                                         "(got {:g} s): check the vehicle's [linear_damping] and mass",
                                         lambda, 1.0 / lambda, kMaxPlantSubsteps, dt_max, settings.dt));
  }
}

Plant::Plant(std::shared_ptr<const VehicleModel> model, const PlantSettings& settings, const Vec8& x0,
             const Vec4& thrust0)
    : model_(std::move(model)), settings_(settings), x_(x0), thrust_(thrust0),
      sensors_(settings.sensors, settings.disturbance.noise_std, settings.disturbance.seed,
               settings.scale.sensor_noise, x0),
      current_rng_(settings.disturbance.random_current.seed) {
  if (!model_) throw std::invalid_argument("plant: no vehicle model");
  settings_.validate();
  if (!settings_.scale.identity()) {
    model_ = std::make_shared<const VehicleModel>(scaled_vehicle(model_->vehicle(), settings_.scale));
  }
  if (settings_.model == PlantModel::k6Dof) {
    six_ = std::make_shared<const SixDofModel>(model_->vehicle());
    x6_ = SixDofModel::from_4dof(x0);
  }
  surface_ = FreeSurface::of(model_->vehicle(), settings_.free_surface);
  check_integrable(model_->vehicle(), settings_);
  if (!x0.allFinite() || !thrust0.allFinite()) throw std::invalid_argument("plant: initial state must be finite");
  const auto& faults = settings_.disturbance.thruster_faults;
  if (!settings_.thruster_level) {
    if (!faults.empty()) {
      throw SettingError("disturbance.thruster_fault",
                         "needs thruster-level actuation ([actuation] mode = \"allocated\" or \"thruster-mpc\")");
    }
    return;
  }
  ThrusterLayout layout = model_->vehicle().thruster_layout;
  if (layout.empty()) {
    throw SettingError("actuation.mode", fmt::format("thruster-level actuation needs [[thruster]] entries in the plant's "
                                                     "vehicle file ({} has only the per-DOF box); use \"wrench-box\"",
                                                     model_->vehicle().name));
  }
  if (settings_.disturbance.fault.dof >= 0) {
    throw SettingError("disturbance.fault", "a per-DOF fault does not apply to thruster-level actuation; use "
                                            "[[disturbance.thruster_fault]] with a thruster's name");
  }
  if (!thrust0.isZero(0.0)) throw std::invalid_argument("plant: thruster-level actuation starts from zero thrust");
  if (!settings_.thruster_lag) {
    for (Thruster& t : layout.thrusters) t.time_constant = 0.0;
  }
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const auto index = layout.index(faults[i].name);
    if (!index) {
      throw SettingError(fmt::format("disturbance.thruster_fault[{}].name", i),
                         fmt::format("'{}' is no thruster of {} (allowed: {})", faults[i].name,
                                     model_->vehicle().name, fmt::join(layout.names(), ", ")));
    }
    thruster_faults_.push_back({faults[i].time, *index, faults[i].efficiency});
  }
  std::stable_sort(thruster_faults_.begin(), thruster_faults_.end(),
                   [](const PendingThrusterFault& a, const PendingThrusterFault& b) { return a.time < b.time; });
  thrusters_ = std::make_unique<ThrusterPlant>(std::move(layout));
  apply_thruster_faults();
  thrust_ = thrusters_->wrench4();
}

Vec4 Plant::saturate(const Vec4& command) const noexcept {
  if (!settings_.saturate) return command;
  const ThrusterLimits& lim = model_->vehicle().thrusters;
  return command.cwiseMax(lim.min).cwiseMin(lim.max);
}

Vec4 Plant::fault_scale(double t) const noexcept {
  Vec4 k = Vec4::Ones();
  if (settings_.disturbance.fault.dof >= 0 && t >= settings_.disturbance.fault.time) k[settings_.disturbance.fault.dof] = settings_.disturbance.fault.efficiency;
  return k;
}

Vec4 Plant::thrust_rate(const Vec4& thrust, const Vec4& target) const noexcept {
  const double tau = model_->vehicle().thrusters.time_constant;
  if (settings_.thruster_lag && tau > 0.0) return (target - thrust) / tau;
  return Vec4::Zero();  // ideal thrusters: the state is set to the target in step()
}

Vec4 Plant::with_surface(const Vec8& x, Vec4 tau) const noexcept {
  const double lost = surface_.lost_buoyancy(x[kZeta]);
  if (lost > 0.0) tau[kHeave] += lost;
  return tau;
}

Vec12 Plant::derivative6(const Vec12& x, const Vec6& tau, const Current& c) const noexcept {
  const double lost = surface_.lost_buoyancy(x[k6Zeta]);
  if (!(lost > 0.0)) return six_->derivative_wrench(x, tau, c);
  const double phi = x[k6Phi], theta = x[k6Theta];
  Vec6 w = tau;
  w[k6U] += -lost * std::sin(theta);
  w[k6V] += lost * std::cos(theta) * std::sin(phi);
  w[k6W] += lost * std::cos(theta) * std::cos(phi);
  return six_->derivative_wrench(x, w, c);
}

Vec12 Plant::derivative6(const Vec12& x, const Vec4& tau, const Current& c) const noexcept {
  if (!(surface_.lost_buoyancy(x[k6Zeta]) > 0.0)) return six_->derivative(x, tau, c);
  Vec6 w = Vec6::Zero();
  w[k6U] = tau[kSurge];
  w[k6V] = tau[kSway];
  w[k6W] = tau[kHeave];
  w[k6R] = tau[kYaw];
  return derivative6(x, w, c);
}

Vec12 Plant::rhs(double t, const Vec12& s, const Vec4& target) const noexcept {
  const Vec4 thrust = s.tail<4>();
  const Vec8 x = s.head<8>();
  Vec12 ds;
  ds.head<8>() = model_->derivative(x, with_surface(x, fault_scale(t).cwiseProduct(thrust)),
                                    settings_.disturbance.current.at(t) + random_current_);
  ds.tail<4>() = thrust_rate(thrust, target);
  return ds;
}

Plant::Vec16 Plant::rhs6(double t, const Vec16& s, const Vec4& target) const noexcept {
  const Vec4 thrust = s.tail<4>();
  Vec16 ds;
  ds.head<12>() = derivative6(s.head<12>(), Vec4(fault_scale(t).cwiseProduct(thrust)),
                              settings_.disturbance.current.at(t) + random_current_);
  ds.tail<4>() = thrust_rate(thrust, target);
  return ds;
}

namespace {
/// One classical RK4 step of y' = f(t, y) (fixed-size y: no allocation), for both plant models.
template <class F, class V>
V rk4_step(const F& f, double t, const V& y, double h) noexcept {
  const V k1 = f(t, y);
  const V k2 = f(t + 0.5 * h, y + 0.5 * h * k1);
  const V k3 = f(t + 0.5 * h, y + 0.5 * h * k2);
  const V k4 = f(t + h, y + h * k3);
  return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}
}  // namespace

int Plant::substeps(double h) noexcept {
  if (failed_) return 0;
  // Stiff damping (a large quadratic coefficient at speed) is integrated with sub-steps short
  // enough for RK4's stability; the rate is taken at the state the step starts from.
  const Vec4 nu_r = x_.head<4>() - VehicleModel::body_current(current(), x_[kPsi]);
  const double needed = h * damping_stiffness(*model_, nu_r) / kRk4StableStep;
  if (!(needed <= kMaxPlantSubsteps)) {
    failed_ = true;
    fmt::format_to_n(failure_reason_.data(), failure_reason_.size() - 1,
                     "the vehicle's damping became too stiff to integrate at t = {:g} s (decay rate {:g} 1/s at "
                     "the body velocity [{:g}, {:g}, {:g}, {:g}]: more than {} RK4 sub-steps of dt = {:g} s)",
                     t_, needed * kRk4StableStep / h, nu_r[0], nu_r[1], nu_r[2], nu_r[3], kMaxPlantSubsteps, h);
    return 0;
  }
  const int n = std::max(1, static_cast<int>(std::ceil(needed)));
  max_substeps_ = std::max(max_substeps_, n);
  return n;
}

void Plant::step(const Vec4& command, double h) noexcept {
  const int n = substeps(h);
  if (n == 0) return;
  const Vec4 target = saturate(command);
  const double tau = model_->vehicle().thrusters.time_constant;
  if (!settings_.thruster_lag || tau <= 0.0) thrust_ = target;
  const double hs = h / n;
  for (int i = 0; i < n; ++i) rk4_substep(target, hs);
  update_random_current(h);
}

void Plant::rk4_substep(const Vec4& target, double h) noexcept {
  if (six_) {
    Vec16 s;
    s << x6_, thrust_;
    s = rk4_step([this, &target](double t, const Vec16& y) { return rhs6(t, y, target); }, t_, s, h);
    x6_ = s.head<12>();
    x_ = SixDofModel::to_4dof(x6_);
    thrust_ = s.tail<4>();
  } else {
    Vec12 s;
    s << x_, thrust_;
    s = rk4_step([this, &target](double t, const Vec12& y) { return rhs(t, y, target); }, t_, s, h);
    x_ = s.head<8>();
    thrust_ = s.tail<4>();
  }
  t_ += h;
}

void Plant::update_random_current(double h) noexcept {
  const GaussMarkovCurrent& gm = settings_.disturbance.random_current;
  if (gm.active()) {
    const double a = std::exp(-h / gm.time_constant), b = std::sqrt(1.0 - a * a);
    for (int i = 0; i < 3; ++i) random_current_[i] = a * random_current_[i] + gm.stddev[i] * b * current_normal_(current_rng_);
  }
}

void Plant::step_thrusters(const Eigen::Ref<const Eigen::VectorXd>& command, double h) noexcept {
  if (!thrusters_) return;
  const int n = substeps(h);
  if (n == 0) return;
  apply_thruster_faults();
  // The wrench held over the step: the thrusters' mean over it (exact for their lag). A bad
  // command (wrong size, non-finite) holds the thrusters' state.
  const Vec6 w = thrusters_->step(command, h) ? thrusters_->mean_wrench() : thrusters_->wrench();
  const Current c0 = random_current_;
  const double hs = h / n;
  const double t0 = t_;
  for (int i = 0; i < n; ++i) {
    const double ti = t0 + i * hs;
    if (six_) {
      x6_ = rk4_step([this, &w, &c0](double t, const Vec12& y) {
                       return derivative6(y, w, settings_.disturbance.current.at(t) + c0);
                     }, ti, x6_, hs);
      x_ = SixDofModel::to_4dof(x6_);
    } else {
      const Vec4 w4(w[kWrenchX], w[kWrenchY], w[kWrenchZ], w[kWrenchN]);
      x_ = rk4_step([this, &w4, &c0](double t, const Vec8& y) {
                      return model_->derivative(y, with_surface(y, w4), settings_.disturbance.current.at(t) + c0);
                    }, ti, x_, hs);
    }
  }
  thrust_ = thrusters_->wrench4();
  t_ = t0 + h;
  update_random_current(h);
}

void Plant::apply_thruster_faults() noexcept {
  // Faults due by now (a tolerance so that a fault at 60 s is not one step late from rounding).
  while (next_thruster_fault_ < thruster_faults_.size() && thruster_faults_[next_thruster_fault_].time <= t_ + 1e-9) {
    const PendingThrusterFault& f = thruster_faults_[next_thruster_fault_++];
    thrusters_->set_efficiency(f.thruster, f.efficiency);
  }
}

void Plant::advance_thrusters(const Eigen::Ref<const Eigen::VectorXd>& command, double duration) noexcept {
  if (!thrusters_) return;
  advance_in_steps(duration, [&](double h) { step_thrusters(command, h); });
  apply_thruster_faults();  // what is delivered at t_end already knows a fault at t_end
  thrust_ = thrusters_->wrench4();
}

Vec4 Plant::roll_pitch() const noexcept {
  if (!six_) return Vec4::Zero();
  return Vec4(x6_[k6P], x6_[k6Q], x6_[k6Phi], x6_[k6Theta]);
}

void Plant::set_roll_pitch(const Vec4& p_q_phi_theta) {
  if (!six_) throw std::invalid_argument("plant: roll and pitch need the 6-DOF plant (plant.model = \"6dof\")");
  if (!p_q_phi_theta.allFinite()) throw std::invalid_argument("plant: roll and pitch must be finite");
  if (std::abs(p_q_phi_theta[3]) >= 80.0 * std::numbers::pi / 180.0) {
    throw std::invalid_argument("plant: |theta| must be < 80 deg (the Euler angles are singular at 90 deg)");
  }
  x6_[k6P] = p_q_phi_theta[0];
  x6_[k6Q] = p_q_phi_theta[1];
  x6_[k6Phi] = p_q_phi_theta[2];
  x6_[k6Theta] = p_q_phi_theta[3];
}

void Plant::advance(const Vec4& command, double duration) noexcept {
  advance_in_steps(duration, [&](double h) { step(command, h); });
}

}  // namespace uuvmpc
