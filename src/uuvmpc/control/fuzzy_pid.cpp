#include "uuvmpc/control/fuzzy_pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {
namespace {
constexpr int NB = 0, NM = 1, NS = 2, ZO = 3, PS = 4, PM = 5, PB = 6;
}  // namespace

// Rows: e = NB .. PB; columns: de = NB .. PB.
const FuzzyTable kFuzzyRulesKp{{
    {PB, PB, PM, PM, PS, ZO, ZO},
    {PB, PB, PM, PS, PS, ZO, NS},
    {PM, PM, PM, PS, ZO, NS, NS},
    {PM, PM, PS, ZO, NS, NM, NM},
    {PS, PS, ZO, NS, NS, NM, NM},
    {PS, ZO, NS, NM, NM, NM, NB},
    {ZO, ZO, NM, NM, NM, NB, NB},
}};
const FuzzyTable kFuzzyRulesKi{{
    {NB, NB, NM, NM, NS, ZO, ZO},
    {NB, NB, NM, NS, NS, ZO, ZO},
    {NB, NM, NS, NS, ZO, PS, PS},
    {NM, NM, NS, ZO, PS, PM, PM},
    {NM, NS, ZO, PS, PS, PM, PB},
    {ZO, ZO, PS, PS, PM, PB, PB},
    {ZO, ZO, PS, PM, PM, PB, PB},
}};
const FuzzyTable kFuzzyRulesKd{{
    {PS, NS, NB, NB, NB, NM, PS},
    {PS, NS, NB, NM, NM, NS, ZO},
    {ZO, NS, NM, NM, NS, NS, ZO},
    {ZO, NS, NS, NS, NS, NS, ZO},
    {ZO, ZO, ZO, ZO, ZO, ZO, ZO},
    {PB, NS, PS, PS, PS, PS, PB},
    {PB, PM, PM, PM, PS, PS, PB},
}};

std::array<double, 7> fuzzy_memberships(double x) noexcept {
  std::array<double, 7> mu{};
  if (!std::isfinite(x)) x = 0.0;
  x = std::clamp(x, -1.0, 1.0);
  for (int i = 0; i < 7; ++i) {
    const double c = (i - 3) / 3.0;
    mu[i] = std::max(0.0, 1.0 - std::abs(x - c) * 3.0);
  }
  return mu;  // x clamped: NB = 1 for x <= -1, PB = 1 for x >= 1 (shoulders)
}

double fuzzy_infer(const FuzzyTable& table, double e_n, double de_n, FuzzyAnd conj) noexcept {
  const auto me = fuzzy_memberships(e_n);
  const auto md = fuzzy_memberships(de_n);
  double num = 0.0, den = 0.0;
  for (int i = 0; i < 7; ++i) {
    if (me[i] <= 0.0) continue;
    for (int j = 0; j < 7; ++j) {
      if (md[j] <= 0.0) continue;
      const double w = conj == FuzzyAnd::kMin ? std::min(me[i], md[j]) : me[i] * md[j];
      num += w * (table[i][j] - 3) / 3.0;
      den += w;
    }
  }
  return den > 0.0 ? num / den : 0.0;
}

namespace {
/// The settings with the base PID's defaults filled in from the vehicle.
FuzzyPidSettings completed(FuzzyPidSettings s, const VehicleModel& model, double Ts) {
  s.pid = s.pid.completed(model, Ts);
  return s;
}
}  // namespace

FuzzyPidController::FuzzyPidController(std::shared_ptr<const VehicleModel> model, double Ts,
                                       const FuzzyPidSettings& settings)
    : Controller(std::move(model), Ts),
      settings_(completed((settings.validate(), settings), this->model(), Ts)),
      base_(settings_.pid.gains()),
      core_(this->model(), Ts, settings_.pid),
      gains_(base_) {}

PidGains FuzzyPidController::gain_lower_bound() const noexcept {
  const PidGains& g = base_;
  PidGains lo;
  lo.kp = (g.kp * (1.0 - settings_.kp_scale_fraction)).cwiseMax(0.0);
  lo.ki = (g.ki * (1.0 - settings_.ki_scale_fraction)).cwiseMax(0.0);
  lo.kd = (g.kd * (1.0 - settings_.kd_scale_fraction)).cwiseMax(0.0);
  return lo;
}

PidGains FuzzyPidController::gain_upper_bound() const noexcept {
  const PidGains& g = base_;
  PidGains hi;
  hi.kp = g.kp * (1.0 + settings_.kp_scale_fraction);
  hi.ki = g.ki * (1.0 + settings_.ki_scale_fraction);
  hi.kd = g.kd * (1.0 + settings_.kd_scale_fraction);
  return hi;
}

Vec4 FuzzyPidController::output_estimate() const noexcept {
  const Estimator* e = core_.navigation_filter();
  return e ? Vec4(e->estimate().segment<4>(kXi)) : Controller::output_estimate();
}

Vec4 FuzzyPidController::on_reset(const Vec8& x0, const Vec4& u0) {
  core_.reset(x0, u0);
  gains_ = base_;
  r_f_prev_ = core_.filtered_reference();
  return core_.saturate(u0);
}

StepResult FuzzyPidController::compute(const Measurement& m, const Vec4& reference) noexcept {
  StepResult out;
  const bool navigated = core_.navigate(m);
  const Vec4& y = core_.output();
  const Vec4 r_f = core_.filter_reference(reference);
  Vec4 dr = r_f - r_f_prev_;
  dr(3) = wrap_angle(dr(3));
  r_f_prev_ = r_f;
  const Vec4 e = PidCore::error(r_f, y);
  const Vec4 de = dr / sample_time() - core_.rate();
  const PidGains& g0 = base_;
  for (int i = 0; i < 4; ++i) {
    const double en = std::clamp(e(i) / settings_.error_scale(i), -1.0, 1.0);
    const double den = std::clamp(de(i) / settings_.error_rate_scale(i), -1.0, 1.0);
    const FuzzyAnd c = settings_.conjunction;
    gains_.kp(i) = std::max(0.0, g0.kp(i) * (1.0 + settings_.kp_scale_fraction * fuzzy_infer(kFuzzyRulesKp, en, den, c)));
    gains_.ki(i) = std::max(0.0, g0.ki(i) * (1.0 + settings_.ki_scale_fraction * fuzzy_infer(kFuzzyRulesKi, en, den, c)));
    gains_.kd(i) = std::max(0.0, g0.kd(i) * (1.0 + settings_.kd_scale_fraction * fuzzy_infer(kFuzzyRulesKd, en, den, c)));
  }
  out.command = core_.command(y, r_f, gains_);
  const bool predicted = core_.applied(out.command);
  if (!navigated || !predicted) out.info.status = StepStatus::kNumericalError;
  return out;
}

}  // namespace uuvmpc
