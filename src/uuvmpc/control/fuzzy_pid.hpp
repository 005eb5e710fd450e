#pragma once
// Self-tuning fuzzy PID baseline (docs/baselines.md): the PID of pid.hpp whose gains are
// corrected every sample, per DOF, by a fuzzy inference system
//   inputs   e_n  = clamp(e / error_scale, -1, 1),  de_n = clamp(e' / error_rate_scale, -1, 1)
//            (e = r_f - y, e' = r_f' - y'_f with the filtered reference and measurement rate)
//   sets     7 triangles NB NM NS ZO PS PM PB centred at -1, -2/3, ..., 1, half-width 1/3;
//            NB and PB saturate (shoulders) beyond -1 / +1
//   rules    the classical 7x7 self-tuning tables for dKp, dKi, dKd (kFuzzyRules*)
//   AND      min (default) or product
//   output   weighted average of the rule singletons (-1, -2/3, ..., 1) = centroid of singletons
//   gains    K = max(0, K0 + dK * scale), so K in [max(0, K0 - scale), K0 + scale]
#include <array>
#include <string_view>

#include "uuvmpc/control/pid.hpp"

namespace uuvmpc {

/// Linguistic value index: NB=0 NM=1 NS=2 ZO=3 PS=4 PM=5 PB=6 (singleton (i - 3) / 3).
using FuzzyTable = std::array<std::array<int, 7>, 7>;  ///< [e][de]
extern const FuzzyTable kFuzzyRulesKp;
extern const FuzzyTable kFuzzyRulesKi;
extern const FuzzyTable kFuzzyRulesKd;

enum class FuzzyAnd { kMin, kProduct };

struct FuzzyPidSettings {
  PidSettings pid;                                 ///< base gains K0 and the PID's filters
  Vec4 error_scale{1.0, 1.0, 1.0, 0.35};           ///< e giving e_n = 1 (m, m, m, rad), > 0
  Vec4 error_rate_scale{0.1, 0.1, 0.1, 0.02};      ///< e' giving de_n = 1 (m/s, rad/s), > 0
  double kp_scale_fraction = 0.3;                  ///< scale of dKp = this x Kp0, in [0, 1]
  double ki_scale_fraction = 0.3;                  ///< scale of dKi = this x Ki0, in [0, 1]
  double kd_scale_fraction = 0.3;                  ///< scale of dKd = this x Kd0, in [0, 1]
  FuzzyAnd conjunction = FuzzyAnd::kMin;

  static constexpr std::array<ChoiceName<FuzzyAnd>, 2> kConjunctionNames{
      {{"min", FuzzyAnd::kMin}, {"product", FuzzyAnd::kProduct}}};
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.table("pid", s.pid);
    v.vector("error_scale", s.error_scale, Range::positive(), "m, rad");
    v.vector("error_rate_scale", s.error_rate_scale, Range::positive(), "m/s, rad/s");
    v.number("kp_scale_fraction", s.kp_scale_fraction, Range::closed(0.0, 1.0));
    v.number("ki_scale_fraction", s.ki_scale_fraction, Range::closed(0.0, 1.0));
    v.number("kd_scale_fraction", s.kd_scale_fraction, Range::closed(0.0, 1.0));
    v.choice("conjunction", s.conjunction, kConjunctionNames);
  }
  /// Throws SettingError naming the bad field.
  void validate() const { validate_fields(*this); }
};

/// Membership degrees of x in the 7 sets (x clamped to [-1, 1]).
std::array<double, 7> fuzzy_memberships(double x) noexcept;
/// Weighted-average defuzzified output in [-1, 1] of one table for inputs (e_n, de_n).
double fuzzy_infer(const FuzzyTable& table, double e_n, double de_n, FuzzyAnd conj) noexcept;

class FuzzyPidController final : public Controller {
 public:
  /// Throws SettingError for Ts <= 0 or bad settings.
  FuzzyPidController(std::shared_ptr<const VehicleModel> model, double Ts, const FuzzyPidSettings& settings = {});
  /// Owns a copy of the model.
  FuzzyPidController(VehicleModel model, double Ts, const FuzzyPidSettings& settings = {})
      : FuzzyPidController(std::make_shared<const VehicleModel>(std::move(model)), Ts, settings) {}
  [[nodiscard]] std::string_view name() const noexcept override { return "fuzzy-pid"; }
  void warm_up(const Measurement& m, const Vec4& reference, const ReferencePreview* preview) const override {
    warm_up_copy(*this, m, reference, preview);
  }
  /// The base gains K0 (settings completed by the vehicle's defaults).
  [[nodiscard]] const PidGains& base_gains() const noexcept { return base_; }
  /// Gains used in the last step.
  [[nodiscard]] const PidGains& current_gains() const noexcept { return gains_; }
  /// Documented bounds of the gains: [lower, upper] per DOF.
  [[nodiscard]] PidGains gain_lower_bound() const noexcept;
  [[nodiscard]] PidGains gain_upper_bound() const noexcept;
  [[nodiscard]] const FuzzyPidSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] const Estimator* state_estimator() const noexcept override { return core_.navigation_filter(); }
  [[nodiscard]] Vec4 output_estimate() const noexcept override;

 private:
  Vec4 on_reset(const Vec8& x0, const Vec4& u0) override;
  [[nodiscard]] StepResult compute(const Measurement& m, const Vec4& reference) noexcept override;

  FuzzyPidSettings settings_;
  PidGains base_;
  PidCore core_;
  PidGains gains_;
  Vec4 r_f_prev_ = Vec4::Zero();
};

}  // namespace uuvmpc
