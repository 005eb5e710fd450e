#include "uuvmpc/control/pid.hpp"

#include <algorithm>
#include <cmath>

#include "uuvmpc/control/default_tuning.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {

bool PidSettings::uses_filter() const noexcept { return navigation == PidNavigation::kFilter; }

PidSettings with_navigation(PidSettings s, const SensorSuite& declared, const EstimatorSettings& filter, double Ts) {
  if (s.navigation == PidNavigation::kAuto) {
    s.navigation = declared.any_declared() ? PidNavigation::kFilter : PidNavigation::kRaw;
  }
  if (s.navigation == PidNavigation::kFilter) {
    s.navigation_filter = filter;
    // The filter's estimate is of the present sample (a late reading is fused as of when it
    // describes and carried forward by the model): no measurement delay to allow for.
    s.measurement_delay = Vec4::Zero();
  } else {
    s.navigation_filter.reset();
    s.measurement_delay = declared.output_delay(Ts);
  }
  return s;
}

void PidSettings::validate() const {
  validate_fields(*this);
  if (navigation_filter) navigation_filter->validate();
}

PidGains pid_pole_placement(const VehicleModel& model, const Vec4& omega) {
  const Vehicle& v = model.vehicle();
  const Mat4& M = model.mass_matrix();
  const Vec4 d(-v.hydro.Xu, -v.hydro.Yv, -v.hydro.Zw, -v.hydro.Nr);
  PidGains g;
  for (int i = 0; i < 4; ++i) {
    const double m = M(i, i), w = omega(i);
    if (d(i) <= 3.0 * m * w) {
      g.kp(i) = 3.0 * m * w * w;
      g.ki(i) = m * w * w * w;
      g.kd(i) = 3.0 * m * w - d(i);
    } else {
      // The damping alone is more than the triple pole needs (Kd would be negative): Kd = 0, a
      // double pole at -w and the third where the damping puts it, c = d/m - 2w (> w). With
      // Kd = 0 kept at the triple pole's Kp, Ki the slow pair would be underdamped (zeta =
      // 1.5 sqrt(m w / d)) and the step overshoot. Continuous at d = 3 m w (c = w).
      const double c = d(i) / m - 2.0 * w;
      g.kp(i) = m * (w * w + 2.0 * w * c);
      g.ki(i) = m * w * w * c;
      g.kd(i) = 0.0;
    }
  }
  return g;
}

PidSettings PidSettings::completed(const VehicleModel& model, double Ts) const {
  PidSettings s = *this;
  if (!kp || !ki || !kd) {
    const PidGains g = pid_default_gains(model, Ts, measurement_delay);
    if (!kp) s.kp = g.kp;
    if (!ki) s.ki = g.ki;
    if (!kd) s.kd = g.kd;
  }
  if (!derivative_filter_time) s.derivative_filter_time = pid_default_derivative_filter_time(Ts);
  if (!reference_filter_time) s.reference_filter_time = pid_default_reference_filter_time(model, Ts, measurement_delay);
  return s;
}

PidGains PidSettings::gains() const {
  PidGains g;
  g.kp = kp.value_or(Vec4::Zero());
  g.ki = ki.value_or(Vec4::Zero());
  g.kd = kd.value_or(Vec4::Zero());
  return g;
}

PidCore::PidCore(const VehicleModel& model, double Ts, const PidSettings& settings)
    : model_(&model), limits_(model.vehicle().thrusters), Ts_(Ts),
      Tf_(settings.derivative_filter_time.value_or(Vec4::Zero())),
      Tr_(settings.reference_filter_time.value_or(Vec4::Zero())), Tt_(settings.tracking_time) {
  if (settings.uses_filter()) {
    // A scenario's "filter" is given its settings by with_navigation(); a PidSettings built by
    // hand must set them.
    if (!settings.navigation_filter) {
      throw SettingError("navigation", "is \"filter\", but no navigation filter was given (with_navigation() sets "
                                       "it from the sensors)");
    }
    nav_.emplace(*settings.navigation_filter, limits_, Ts);
  }
}

void PidCore::reset(const Vec8& x0, const Vec4& u0) {
  if (nav_) nav_->reset(x0, saturate(u0), discretise_actuated(*model_, x0, Ts_, true));
  y_ = x0.tail<4>();
  y_prev_ = x0.tail<4>();
  have_prev_ = true;
  valid_ = {true, true, true, true};
  r_f_ = x0.tail<4>();
  have_ref_ = true;
  const Mat4 R1 = rotation_4dof(x0(kPsi));
  rate_ = R1 * x0.head<4>();
  integral_ = R1 * saturate(u0);  // bumpless: the integral carries the last command
}

Vec4 PidCore::saturate(const Vec4& tau) const noexcept {
  return tau.cwiseMax(limits_.min).cwiseMin(limits_.max);
}

void PidCore::measure(const Vec4& y, const std::array<bool, 4>& valid) noexcept {
  valid_ = valid;
  if (!have_prev_) {
    y_prev_ = y;
    have_prev_ = true;
  }
  Vec4 dy = y - y_prev_;
  dy(3) = wrap_angle(dy(3));
  for (int i = 0; i < 4; ++i) {
    if (!valid_[i]) continue;  // held channel: rate and previous value stay
    const double a = Tf_(i) / (Tf_(i) + Ts_);
    rate_(i) = a * rate_(i) + (1.0 - a) * dy(i) / Ts_;
    y_prev_(i) = y(i);
  }
}

bool PidCore::navigate(const Measurement& m) noexcept {
  if (!nav_) {
    measure(m.y, m.valid);
    y_ = m.y;  // an invalid channel holds the controller's substitute (Controller::step)
    return true;
  }
  const bool ok = nav_->correct(m) == EstimatorStatus::kOk;
  const Vec8 x = nav_->vehicle_state();
  y_ = x.tail<4>();
  rate_ = rotation_4dof(x(kPsi)) * x.head<4>();  // earth-frame rates (the header's kinematics)
  valid_ = {true, true, true, true};             // the filter predicts through a missing reading
  return ok;
}

bool PidCore::applied(const Vec4& tau) noexcept {
  if (!nav_) return true;
  return nav_->predict(discretise_actuated(*model_, nav_->vehicle_state(), Ts_, true), tau) == EstimatorStatus::kOk;
}

Vec4 PidCore::error(const Vec4& reference, const Vec4& y) noexcept {
  Vec4 e = reference - y;
  e(3) = wrap_angle(e(3));
  return e;
}

const Vec4& PidCore::filter_reference(const Vec4& reference) noexcept {
  if (!have_ref_) {
    r_f_ = reference;
    have_ref_ = true;
    return r_f_;
  }
  Vec4 dr = reference - r_f_;
  dr(3) = wrap_angle(dr(3));
  for (int i = 0; i < 4; ++i) {
    const double a = Ts_ / (Tr_(i) + Ts_);
    r_f_(i) += a * dr(i);
  }
  return r_f_;
}

Vec4 PidCore::command(const Vec4& y, const Vec4& r_f, const PidGains& g) noexcept {
  const Vec4 e = error(r_f, y);
  const Vec4 F = g.kp.cwiseProduct(e) + integral_ - g.kd.cwiseProduct(rate_);
  const Mat4 R1 = rotation_4dof(y(3));
  const Vec4 tau = saturate(R1.transpose() * F);
  const Vec4 F_sat = R1 * tau;
  for (int i = 0; i < 4; ++i) {
    if (valid_[i]) integral_(i) += Ts_ * (g.ki(i) * e(i) + (F_sat(i) - F(i)) / Tt_(i));
  }
  return tau;
}

PidController::PidController(std::shared_ptr<const VehicleModel> model, double Ts, const PidSettings& settings)
    : Controller(std::move(model), Ts),
      settings_((settings.validate(), settings.completed(this->model(), Ts))),
      gains_(settings_.gains()),
      core_(this->model(), Ts, settings_) {}

Vec4 PidController::output_estimate() const noexcept {
  const Estimator* e = core_.navigation_filter();
  return e ? Vec4(e->estimate().segment<4>(kXi)) : Controller::output_estimate();
}

Vec4 PidController::on_reset(const Vec8& x0, const Vec4& u0) {
  core_.reset(x0, u0);
  return core_.saturate(u0);
}

StepResult PidController::compute(const Measurement& m, const Vec4& reference) noexcept {
  StepResult out;
  const bool navigated = core_.navigate(m);
  const Vec4& r_f = core_.filter_reference(reference);
  out.command = core_.command(core_.output(), r_f, gains_);
  const bool predicted = core_.applied(out.command);
  if (!navigated || !predicted) out.info.status = StepStatus::kNumericalError;
  return out;
}

}  // namespace uuvmpc
