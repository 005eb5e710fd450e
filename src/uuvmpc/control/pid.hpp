#pragma once
// PID baseline (docs/baselines.md): one PID per output DOF [xi eta zeta psi] on the measured
// position/heading, heading error wrapped to (-pi, pi].
//
//   e      = r - y                                   (e_psi wrapped)
//   r_f    = first-order filter of r (time constant Tr, heading filtered on the wrapped increment)
//   e      = r_f - y        (the controller acts on the filtered reference)
//   P      = Kp e
//   D      = -Kd y'_f,      y'_f = first-order filtered difference quotient of y (time constant Tf)
//   I     += Ts (Ki e + (F_sat - F) / Tt)             (back-calculation anti-windup, tracking time Tt)
//   F      = P + I + D       (earth-frame demand: X, Y forces, Z force, N moment)
//   tau    = R1(psi)^T F     (eq. 3: earth-frame horizontal force into the body frame)
//   tau_sat = clamp(tau, thrust limits),  F_sat = R1(psi) tau_sat
// The reference prefilter 1/(Tr s + 1) with Tr = Ti = Kp/Ki cancels the set-point zero of the PI
// part exactly (it is then the I-PD / set-point-weight-0 form); Tr = 0 is the textbook PID.
//
// What y and y' are (`navigation`): "raw" takes the readings as they arrive, y' their filtered
// difference quotient (the paper's setting: every output measured at every sample). "filter" reads
// a navigation filter, as a vehicle's PID reads its navigation system's solution: the estimator of
// the model-based controllers (control/estimator.hpp: the declared sensors, fused when and as of
// when they describe), y its position and heading, y' its velocity turned into the earth frame
// (4-DOF kinematics: xi' = u cos psi - v sin psi, eta' = u sin psi + v cos psi, zeta' = w,
// psi' = r); Tf then does not apply. "auto" (the default) is "filter" when the scenario declares
// a sensor ([sensors], or the vehicle file's) and "raw" with only disturbance.noise_std.
#include <array>
#include <memory>
#include <optional>
#include <string_view>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/estimator.hpp"
#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/model/vehicle.hpp"

namespace uuvmpc {

/// Gains per DOF [xi eta zeta psi] (N/m, N/(m s), N s/m; N m/rad, ...).
struct PidGains {
  Vec4 kp = Vec4::Zero();
  Vec4 ki = Vec4::Zero();
  Vec4 kd = Vec4::Zero();
};

/// Pole placement on the 1-DOF linearised mass-damper  m_eff s^2 + d s  (m_eff with added mass,
/// d the linear damping): closed loop (derivative on measurement) m s^3 + (d + Kd) s^2 + Kp s + Ki
/// placed at a triple pole -omega: Kp = 3 m w^2, Ki = m w^3, Kd = 3 m w - d. A DOF whose damping
/// exceeds 3 m w gets Kd = 0 and the poles -w, -w, -(d/m - 2 w): Kp = m (w^2 + 2 w c),
/// Ki = m w^2 c with c = d/m - 2 w.
PidGains pid_pole_placement(const VehicleModel& model, const Vec4& omega);

enum class PidNavigation { kAuto, kRaw, kFilter };
inline constexpr std::array<ChoiceName<PidNavigation>, 3> kPidNavigationNames{{
    {"auto", PidNavigation::kAuto}, {"raw", PidNavigation::kRaw}, {"filter", PidNavigation::kFilter}}};

/// Settings of the PID. What is not given is computed from the vehicle and Ts when the
/// controller is built (control/default_tuning.hpp: pole placement at a bandwidth the vehicle's
/// thrust, mass, damping, thruster lag and the sample time allow; for Jiao-long at Ts = 0.5 s
/// omega = (0.2, 0.2, 0.25, 0.25) rad/s, Tr = (15, 15, 12, 12) s, Tf = 1 s).
struct PidSettings {
  std::optional<Vec4> kp, ki, kd;                 ///< gains per DOF; default pid_default_gains()
  std::optional<Vec4> derivative_filter_time;     ///< Tf, s (>= 0; 0 = raw difference); default 2 Ts
  std::optional<Vec4> reference_filter_time;      ///< Tr, s (>= 0; 0 = off); default Kp/Ki = 3/omega
  Vec4 tracking_time{5.0, 5.0, 5.0, 5.0};           ///< Tt of the back-calculation, s (> 0)
  /// Not a file key: how old the measurement of each output is (s), from the scenario's declared
  /// sensors (SensorSuite::output_delay); the default bandwidth allows for it as for the
  /// thruster lag. 0 (the shorthand's sensors) leaves the defaults as they were.
  Vec4 measurement_delay = Vec4::Zero();
  /// What the law reads (the header's comment): "auto", "raw" or "filter".
  PidNavigation navigation = PidNavigation::kAuto;
  /// Not a file key: the navigation filter's settings, told of the scenario's sensors
  /// (with_navigation() sets it). Required with navigation "filter".
  std::optional<EstimatorSettings> navigation_filter;
  /// Whether the law reads the navigation filter (navigation "filter"; "auto" not resolved by
  /// with_navigation() reads the raw readings).
  [[nodiscard]] bool uses_filter() const noexcept;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.optional_vector("kp", s.kp, Range::non_negative(), "N/m, N*m/rad");
    v.optional_vector("ki", s.ki, Range::non_negative(), "N/(m*s), N*m/(rad*s)");
    v.optional_vector("kd", s.kd, Range::non_negative(), "N*s/m, N*m*s/rad");
    v.optional_vector("derivative_filter_time", s.derivative_filter_time, Range::non_negative(), "s");
    v.optional_vector("reference_filter_time", s.reference_filter_time, Range::non_negative(), "s");
    v.vector("tracking_time", s.tracking_time, Range::positive(), "s");
    v.choice("navigation", s.navigation, kPidNavigationNames);
  }
  /// Throws SettingError naming the bad field.
  void validate() const;
  /// These settings with everything not given filled in from the vehicle and Ts (every
  /// optional set). Throws std::invalid_argument for Ts <= 0.
  [[nodiscard]] PidSettings completed(const VehicleModel& model, double Ts) const;
  /// The gains of completed settings.
  [[nodiscard]] PidGains gains() const;
};

/// `s` for a run with the scenario's declared sensors (before the shorthand fills the outputs
/// they do not serve) and the estimator settings of its model-based controllers: navigation
/// "auto" resolved, the navigation filter's settings and the measurement delay the default
/// bandwidth allows for (the declared sensors' age with "raw"; 0 with "filter", whose estimate is
/// of the present sample).
[[nodiscard]] PidSettings with_navigation(PidSettings s, const SensorSuite& declared, const EstimatorSettings& filter,
                                          double Ts);

/// The PID law shared by PidController and FuzzyPidController (gains given per step).
class PidCore {
 public:
  /// `settings` must be completed(). The model is the navigation filter's (settings.uses_filter()).
  PidCore(const VehicleModel& model, double Ts, const PidSettings& settings);
  /// Throws std::runtime_error when the navigation filter cannot start at x0.
  void reset(const Vec8& x0, const Vec4& u0);
  /// This sample's y and y' from the readings m, as the settings' navigation says: the raw
  /// readings through measure(), or the navigation filter's estimate. Call once per sample first;
  /// false if the filter failed (it then holds its estimate). No allocation.
  bool navigate(const Measurement& m) noexcept;
  /// The y navigate() settled on (raw: the readings as step() passed them; filter: the estimate).
  [[nodiscard]] const Vec4& output() const noexcept { return y_; }
  /// Tells the navigation filter the command applied over the coming sample (no-op for raw);
  /// false if its prediction failed.
  bool applied(const Vec4& tau) noexcept;
  [[nodiscard]] const Estimator* navigation_filter() const noexcept { return nav_ ? &*nav_ : nullptr; }
  /// Updates the filtered measurement derivative (earth frame); call once per sample first.
  /// An invalid channel (valid[i] false: y_i is the held last value) keeps its rate and, in
  /// command(), its integral: the PID holds that channel's action.
  void measure(const Vec4& y, const std::array<bool, 4>& valid = {true, true, true, true}) noexcept;
  /// Filtered dy/dt, earth frame [xi' eta' zeta' psi'].
  [[nodiscard]] const Vec4& rate() const noexcept { return rate_; }
  /// e = r - y with the heading wrapped.
  [[nodiscard]] static Vec4 error(const Vec4& reference, const Vec4& y) noexcept;
  /// Advances the reference prefilter by one sample and returns r_f.
  const Vec4& filter_reference(const Vec4& reference) noexcept;
  [[nodiscard]] const Vec4& filtered_reference() const noexcept { return r_f_; }
  /// The law above with the given gains and the filtered reference r_f (from filter_reference);
  /// returns the saturated body-frame command and updates the integral.
  [[nodiscard]] Vec4 command(const Vec4& y, const Vec4& r_f, const PidGains& gains) noexcept;
  [[nodiscard]] const Vec4& integral() const noexcept { return integral_; }
  [[nodiscard]] Vec4 saturate(const Vec4& tau) const noexcept;

 private:
  const VehicleModel* model_;
  ThrusterLimits limits_;
  double Ts_;
  Vec4 Tf_, Tr_, Tt_;
  std::optional<Estimator> nav_;
  Vec4 y_ = Vec4::Zero();
  Vec4 r_f_ = Vec4::Zero();
  bool have_ref_ = false;
  Vec4 y_prev_ = Vec4::Zero();
  Vec4 rate_ = Vec4::Zero();
  Vec4 integral_ = Vec4::Zero();
  bool have_prev_ = false;
  std::array<bool, 4> valid_{true, true, true, true};  ///< of the last measure()
};

class PidController final : public Controller {
 public:
  /// Throws SettingError for Ts <= 0 or bad settings.
  PidController(std::shared_ptr<const VehicleModel> model, double Ts, const PidSettings& settings = {});
  /// Owns a copy of the model.
  PidController(VehicleModel model, double Ts, const PidSettings& settings = {})
      : PidController(std::make_shared<const VehicleModel>(std::move(model)), Ts, settings) {}
  [[nodiscard]] std::string_view name() const noexcept override { return "pid"; }
  void warm_up(const Measurement& m, const Vec4& reference, const ReferencePreview* preview) const override {
    warm_up_copy(*this, m, reference, preview);
  }
  /// The settings in use: those given, completed by the vehicle's defaults.
  [[nodiscard]] const PidSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] const PidGains& gains() const noexcept { return gains_; }
  [[nodiscard]] const Estimator* state_estimator() const noexcept override { return core_.navigation_filter(); }
  [[nodiscard]] Vec4 output_estimate() const noexcept override;

 private:
  Vec4 on_reset(const Vec8& x0, const Vec4& u0) override;
  [[nodiscard]] StepResult compute(const Measurement& m, const Vec4& reference) noexcept override;

  PidSettings settings_;
  PidGains gains_;
  PidCore core_;
};

}  // namespace uuvmpc
