#pragma once
// Scripted sensor faults (a scenario's [[disturbance.sensor_fault]] tables): what the sensors do
// to the measurement of [xi eta zeta psi] for `duration` seconds from `time`.
//
//   kind = "nan"      the channel reads NaN; the sensor does not flag it (the controller must
//                     notice the non-finite value itself)
//   kind = "dropout"  no measurement: the value is NaN and the channel is flagged invalid
//   kind = "frozen"   the sensor repeats its last value before the fault, flagged invalid (stale)
//   kind = "jump"     an outlier: the value is offset by `value` (m; rad for psi, deg in files),
//                     flagged invalid by the sensor's quality check; with output = "all" the one
//                     number is metres on xi, eta, zeta and degrees on psi, as in files
//
// Controllers predict (observer) or hold invalid channels (control/controller.hpp); the closed
// loop logs which channels were faulted at each sample.
#include <array>
#include <cstdint>
#include <numbers>
#include <vector>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/measurement.hpp"

namespace uuvmpc {

enum class SensorFaultKind { kNan, kDropout, kFrozen, kJump };

struct SensorFault {
  static constexpr double kDegree = std::numbers::pi / 180.0;
  SensorFaultKind kind = SensorFaultKind::kDropout;
  double time = 0.0;      ///< s, start
  double duration = 0.0;  ///< s, > 0: the fault acts for time <= t < time + duration
  int output = -1;        ///< 0..3 = xi, eta, zeta, psi; -1 = all four
  /// Jump offset: m on xi, eta or zeta; rad on psi (degrees in files). For output "all" the
  /// file's one number, used as metres on xi, eta, zeta and as degrees on psi (offset()).
  double value = 0.0;

  static constexpr std::array<ChoiceName<SensorFaultKind>, 4> kKindNames{{{"nan", SensorFaultKind::kNan},
                                                                          {"dropout", SensorFaultKind::kDropout},
                                                                          {"frozen", SensorFaultKind::kFrozen},
                                                                          {"jump", SensorFaultKind::kJump}}};
  static constexpr std::array<ChoiceName<int>, 5> kOutputNames{
      {{"xi", 0}, {"eta", 1}, {"zeta", 2}, {"psi", 3}, {"all", -1}}};

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.choice("kind", s.kind, kKindNames);
    v.required_number("time", s.time, Range::closed(0.0, 1e9), "s");
    v.required_number("duration", s.duration, Range::left_open(0.0, 1e9), "s");
    v.choice("output", s.output, kOutputNames);  // before value: its unit depends on the output
    if (s.output == 3) {
      v.angle("value", s.value, Range::closed(-1e6 * kDegree, 1e6 * kDegree), "rad (deg in files)");
    } else {
      v.number("value", s.value, Range::closed(-1e6, 1e6), "m (for \"all\": deg on psi)");
    }
  }
  /// The jump's offset of each output [xi eta zeta psi] (m, rad); zero on outputs it does not affect.
  [[nodiscard]] Vec4 offset() const noexcept {
    Vec4 o = Vec4::Zero();
    if (output >= 0) {
      o[output] = value;
    } else {
      o.setConstant(value);
      o[3] = value * kDegree;
    }
    return o;
  }
  /// Throws SettingError ("value" for a jump of 0).
  void validate() const;
  [[nodiscard]] bool active(double t) const noexcept { return t >= time && t < time + duration; }
  [[nodiscard]] bool affects(int channel) const noexcept { return output < 0 || output == channel; }
};

/// Applies a list of scripted faults to successive measurements (keeps the frozen values).
class SensorFaultInjector {
 public:
  SensorFaultInjector() = default;
  explicit SensorFaultInjector(std::vector<SensorFault> faults) : faults_(std::move(faults)) {}
  /// Changes `m` in place; returns the channels faulted at m.t (bit i = channel i). No allocation.
  std::uint8_t apply(Measurement& m) noexcept;
  [[nodiscard]] bool empty() const noexcept { return faults_.empty(); }

 private:
  std::vector<SensorFault> faults_;
  Vec4 last_good_ = Vec4::Zero();  ///< last unfaulted value of each channel
  bool have_good_ = false;
};

}  // namespace uuvmpc
