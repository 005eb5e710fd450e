#pragma once
// The interface every controller implements (MPC, PID, fuzzy PID, adaptive LQR, and a user's own).
//
// One shape for all of them: a controller is built from the vehicle model (shared, so it can
// never dangle), the sample time Ts (its only home) and its settings struct; the constructor
// validates (std::invalid_argument / SettingError naming the setting) and may allocate. After
// that, step() is the real-time path: it allocates nothing, never throws, and returns a
// StepResult whose status the caller must look at ([[nodiscard]]).
//
// The bookkeeping common to every controller is done here, once: a non-finite time or reference
// is refused (kInvalidInput); a measurement channel that is flagged invalid or not finite is
// replaced by the controller's own estimate of it (output_estimate(): the estimator's prediction
// for MPC and LQR, the last valid value for the PIDs), the controller is told which channels were
// invalid (Measurement::valid) so that it skips correction and integration on them, and a step
// that was otherwise kOk is kMeasurementFault; a step whose status is not usable() or whose
// command is not finite holds the last command, and the last command is remembered.
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/model/measurement.hpp"
#include "uuvmpc/model/types.hpp"

namespace uuvmpc {
class Estimator;
/// Future references, one column [xi eta zeta psi] per sample.
using ReferencePreview = Eigen::Matrix<double, 4, Eigen::Dynamic>;

/// Outcome of one controller step.
enum class StepStatus {
  kOk,                 ///< command computed as designed
  kQpNotConverged,     ///< iterative QP stopped at its limit; command is its (feasible-checked) answer
  kQpFallback,         ///< primary QP failed; the exact solver's answer was applied instead
  kQpInfeasible,       ///< no command satisfies the constraints; the last command is held
  kNumericalError,     ///< non-finite data or a failed factorisation; the last command is held
  kInvalidInput,       ///< non-finite time or reference; the last command is held
  kMeasurementFault,   ///< a measurement channel was invalid (fault, dropout, NaN): it was
                       ///< predicted or held (StepInfo::invalid_outputs), the command is usable
};
/// The number of StepStatus values (the last one is kMeasurementFault).
inline constexpr int kStepStatusCount = static_cast<int>(StepStatus::kMeasurementFault) + 1;

const char* to_string(StepStatus s) noexcept;

/// True when the command of a step is the controller's designed answer (possibly by fallback).
constexpr bool usable(StepStatus s) noexcept {
  return s == StepStatus::kOk || s == StepStatus::kQpFallback || s == StepStatus::kQpNotConverged ||
         s == StepStatus::kMeasurementFault;
}

/// Diagnostics of one step.
struct StepInfo {
  StepStatus status = StepStatus::kOk;
  int qp_iterations = 0;        ///< sweeps (Hildreth) or active-set changes; 0 when no QP
  int active_constraints = 0;   ///< constraints active at the applied answer
  double solve_time_s = 0.0;    ///< wall time of the optimisation inside step(), s
  double qp_max_violation = 0.0;///< largest constraint violation of the QP answer (>= 0)
  bool qp_verified = false;     ///< the applied QP answer was checked: finite and feasible (MPC)
  std::uint8_t invalid_outputs = 0;  ///< bit i set: measurement channel i was invalid (predicted/held)
  bool relinearised = false;    ///< the prediction model was re-linearised this sample (MPC)
  /// MPC, SaturationPriority's lexicographic stage: bit i set, output i (xi eta zeta psi) was held
  /// on stage 1's prediction this sample (0: the single QP's answer stands).
  std::uint8_t held_outputs = 0;
  bool priority_failed = false; ///< a lexicographic stage failed; the single QP's answer was applied
};

struct [[nodiscard]] StepResult {
  Vec4 command = Vec4::Zero();  ///< generalised thrust to apply, [Tx Ty Tz Mz] (N, N*m)
  StepInfo info;
};

class Controller {
 public:
  virtual ~Controller() = default;
  Controller(const Controller&) = default;
  Controller& operator=(const Controller&) = default;

  /// Sample time the controller was designed for, s.
  [[nodiscard]] double sample_time() const noexcept { return Ts_; }
  [[nodiscard]] const VehicleModel& model() const noexcept { return *model_; }
  [[nodiscard]] const std::shared_ptr<const VehicleModel>& shared_model() const noexcept { return model_; }
  /// Short name for tables ("mpc", "pid", ...).
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;

  /// Start from a known state (estimate) and last applied command (not real-time). Throws
  /// std::invalid_argument if either is not finite.
  void reset(const Vec8& x0, const Vec4& u0);

  /// One sample: measurement and reference [xi eta zeta psi] in, command [Tx Ty Tz Mz] out.
  /// No allocation, no exceptions.
  [[nodiscard]] StepResult step(const Measurement& m, const Vec4& reference) noexcept;

  /// Between samples, after step() has returned its command (and after reset()): the work for
  /// the next sample that needs no measurement, so that the next step(), from measurement to
  /// command, does not wait for it. The MPC re-linearises at its estimator's estimate and builds
  /// its prediction, Hessian and QP factor here (the preparation phase of a real-time iteration
  /// scheme: Diehl, Bock and Schloeder, SIAM J. Control Optim. 43(5), 2005). Optional: a step()
  /// without it does that work itself, and answers bit for bit the same either way. No
  /// allocation, no exceptions; a failure is reported by the step() that follows. Default:
  /// nothing to prepare.
  virtual void prepare() noexcept {}

  /// How many future samples of the reference the controller can use (0: none, the default).
  /// When the reference is known ahead, the closed loop passes them to the step() below.
  [[nodiscard]] virtual int preview_samples() const noexcept { return 0; }
  /// How long before a step of the reference the controller is shown it and may start to
  /// anticipate it, s per output [xi eta zeta psi] (0: it is not shown; the MPC: preview_time).
  [[nodiscard]] virtual Vec4 step_anticipation() const noexcept { return Vec4::Zero(); }
  /// One sample with the reference known ahead: column j of `preview` is the reference at sample
  /// k + 1 + j (at least preview_samples() columns; more are ignored). Same guarantees as step().
  [[nodiscard]] StepResult step(const Measurement& m, const Vec4& reference, const ReferencePreview& preview) noexcept;

  /// Setup, before the first sample of a run (allocates; not real-time): a copy of this
  /// controller runs prepare() and step() twice with `m`, `reference` and, when given, `preview`
  /// (as the loop will pass them) and is discarded. The code and the tables of the real-time
  /// path are then loaded and cached when the first sample comes: without it, the first step of
  /// a process pays for the page faults and cache misses of code never run before. Changes
  /// nothing in this controller. Default: nothing.
  virtual void warm_up(const Measurement& /*m*/, const Vec4& /*reference*/, const ReferencePreview* /*preview*/) const {}

  /// The command of the last step (or of reset()).
  [[nodiscard]] const Vec4& last_command() const noexcept { return last_; }
  /// The controller's estimate of the measured outputs [xi eta zeta psi] now, used in place of
  /// invalid channels. Default: the last valid measurement of each channel (a hold).
  [[nodiscard]] virtual Vec4 output_estimate() const noexcept { return last_valid_y_; }
  /// Per-thruster forces (N, one per thruster of the layout) decided by the last step, when the
  /// controller's decision variables are the thrusters themselves (thruster-level MPC). Empty for
  /// a controller that commands a wrench (the closed loop then allocates it or applies it as is).
  [[nodiscard]] virtual std::span<const double> thruster_command() const noexcept { return {}; }
  /// The controller's estimator (control/estimator.hpp), or nullptr for one without a model
  /// (PID, fuzzy PID, a user's own).
  [[nodiscard]] virtual const Estimator* state_estimator() const noexcept { return nullptr; }
  /// Thruster health as the controller should now believe it (efficiency per thruster in [0, 1],
  /// 0 = lost), told by the closed loop after a fault's detection delay. No allocation, no
  /// throw. Default: ignored (a wrench controller does not know thrusters).
  virtual void set_thruster_health(std::span<const double> /*efficiency*/) noexcept {}

 protected:
  /// Throws SettingError for a null model or Ts outside kSampleTimeRange (key "sample_time").
  Controller(std::shared_ptr<const VehicleModel> model, double Ts);

  /// The controller's own reset; returns the command it considers applied (u0, clipped to
  /// its limits).
  virtual Vec4 on_reset(const Vec8& x0, const Vec4& u0) = 0;
  /// The controller's own step, called with finite inputs only. A status that is not usable()
  /// makes step() hold the last command whatever `command` says.
  [[nodiscard]] virtual StepResult compute(const Measurement& m, const Vec4& reference) noexcept = 0;
  /// With a reference preview (finite, at least preview_samples() columns); by default ignored.
  [[nodiscard]] virtual StepResult compute_with_preview(const Measurement& m, const Vec4& reference,
                                                        const ReferencePreview& /*preview*/) noexcept {
    return compute(m, reference);
  }
  /// For restoring a saved run state.
  void set_last_command(const Vec4& u) noexcept { last_ = u; }
  /// warm_up() for a copyable final class: `Self twin(self)`, stepped and discarded.
  template <class Self>
  static void warm_up_copy(const Self& self, const Measurement& m, const Vec4& reference,
                           const ReferencePreview* preview) {
    Self twin(self);
    for (int k = 0; k < 2; ++k) {
      twin.prepare();
      (void)(preview != nullptr ? twin.step(m, reference, *preview) : twin.step(m, reference));
    }
  }

 private:
  template <class Compute>
  StepResult checked_step(const Measurement& m, const Vec4& reference, bool inputs_finite, Compute&& compute) noexcept;

  std::shared_ptr<const VehicleModel> model_;
  double Ts_;
  Vec4 last_ = Vec4::Zero();

 protected:
  Vec4 last_valid_y_ = Vec4::Zero();  ///< last valid value of each measurement channel
};

}  // namespace uuvmpc
