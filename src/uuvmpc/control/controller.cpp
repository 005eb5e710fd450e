#include "uuvmpc/control/controller.hpp"

#include <cmath>
#include <stdexcept>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/discretise.hpp"

namespace uuvmpc {

const char* to_string(StepStatus s) noexcept {
  switch (s) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kQpNotConverged: return "qp_not_converged";
    case StepStatus::kQpFallback: return "qp_fallback";
    case StepStatus::kQpInfeasible: return "qp_infeasible";
    case StepStatus::kNumericalError: return "numerical_error";
    case StepStatus::kInvalidInput: return "invalid_input";
    case StepStatus::kMeasurementFault: return "measurement_fault";
  }
  return "unknown";
}

Controller::Controller(std::shared_ptr<const VehicleModel> model, double Ts) : model_(std::move(model)), Ts_(Ts) {
  if (!model_) throw std::invalid_argument("controller: no vehicle model");
  SettingsValidator().number("sample_time", Ts, kSampleTimeRange, "s");
}

void Controller::reset(const Vec8& x0, const Vec4& u0) {
  if (!x0.allFinite() || !u0.allFinite()) throw std::invalid_argument("reset: state and command must be finite");
  last_ = on_reset(x0, u0);
  last_valid_y_ = x0.tail<4>();
}

template <class Compute>
StepResult Controller::checked_step(const Measurement& m, const Vec4& reference, bool inputs_finite,
                                    Compute&& compute_step) noexcept {
  if (!inputs_finite || !std::isfinite(m.t) || !reference.allFinite() ||
      (m.measured_velocities != 0 && !m.nu.allFinite())) {
    StepResult held;
    held.command = last_;
    held.info.status = StepStatus::kInvalidInput;
    return held;
  }
  // Invalid channels (flagged, or not finite) are replaced by the controller's estimate.
  Measurement used = m;
  std::uint8_t invalid = 0;
  bool estimated = false;
  Vec4 estimate = Vec4::Zero();
  for (int i = 0; i < 4; ++i) {
    used.valid[i] = m.valid[i] && std::isfinite(m.y[i]);
    if (used.valid[i]) continue;
    invalid = static_cast<std::uint8_t>(invalid | (1u << i));
    if (!estimated) {
      estimate = output_estimate();
      estimated = true;
    }
    used.y[i] = std::isfinite(estimate[i]) ? estimate[i] : last_valid_y_[i];
  }
  StepResult r = compute_step(used);
  for (int i = 0; i < 4; ++i) {
    if (used.valid[i]) last_valid_y_[i] = m.y[i];
  }
  r.info.invalid_outputs = invalid;
  if (invalid != 0 && r.info.status == StepStatus::kOk) r.info.status = StepStatus::kMeasurementFault;
  if (usable(r.info.status) && !r.command.allFinite()) r.info.status = StepStatus::kNumericalError;
  if (!usable(r.info.status)) r.command = last_;
  last_ = r.command;
  return r;
}

StepResult Controller::step(const Measurement& m, const Vec4& reference) noexcept {
  return checked_step(m, reference, true, [&](const Measurement& used) noexcept { return compute(used, reference); });
}

StepResult Controller::step(const Measurement& m, const Vec4& reference, const ReferencePreview& preview) noexcept {
  const bool ok = preview.cols() >= preview_samples() && preview.allFinite();
  return checked_step(m, reference, ok, [&](const Measurement& used) noexcept { return compute_with_preview(used, reference, preview); });
}

}  // namespace uuvmpc
