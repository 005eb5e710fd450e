#pragma once
// The interface every controller implements (MPC, PID, fuzzy PID, adaptive LQR).
//
// A controller is built once from validated settings (the constructor may allocate and throw
// std::invalid_argument with a message naming the bad setting). After that, step() is the
// real-time path: it allocates nothing, never throws, and returns a StepResult whose status
// the caller must look at ([[nodiscard]]).
#include <string_view>

#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

/// Outcome of one controller step.
enum class StepStatus {
  kOk,                 ///< command computed as designed
  kQpNotConverged,     ///< iterative QP stopped at its limit; command is its (feasible-checked) answer
  kQpFallback,         ///< primary QP failed; the exact solver's answer was applied instead
  kQpInfeasible,       ///< no command satisfies the constraints; the last command is held
  kNumericalError,     ///< non-finite data or a failed factorisation; the last command is held
  kInvalidInput,       ///< non-finite measurement or reference; the last command is held
};

const char* to_string(StepStatus s) noexcept;

/// True when the command of a step is the controller's designed answer (possibly by fallback).
constexpr bool usable(StepStatus s) noexcept {
  return s == StepStatus::kOk || s == StepStatus::kQpFallback || s == StepStatus::kQpNotConverged;
}

/// What a controller measures each sample: earth-frame position and heading (paper eq. 11's y).
struct Measurement {
  double t = 0.0;  ///< time of the sample, s
  Vec4 y = Vec4::Zero();  ///< [xi eta zeta psi], m and rad
};

/// Diagnostics of one step.
struct StepInfo {
  StepStatus status = StepStatus::kOk;
  int qp_iterations = 0;        ///< sweeps (Hildreth) or active-set changes; 0 when no QP
  int active_constraints = 0;   ///< constraints active at the applied answer
  double solve_time_s = 0.0;    ///< wall time of the optimisation inside step(), s
  double qp_max_violation = 0.0;///< largest constraint violation of the QP answer (>= 0)
};

struct [[nodiscard]] StepResult {
  Vec4 command = Vec4::Zero();  ///< generalised thrust to apply, [Tx Ty Tz Mz] (N, N*m)
  StepInfo info;
};

class Controller {
 public:
  virtual ~Controller() = default;
  /// Sample time the controller was designed for, s.
  [[nodiscard]] virtual double sample_time() const noexcept = 0;
  /// Short name for tables ("mpc", "pid", ...).
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
  /// Start from a known state estimate and last applied command (not real-time).
  virtual void reset(const Vec8& x0, const Vec4& u0) = 0;
  /// One sample: measurement and reference [xi eta zeta psi] in, command out. No allocation,
  /// no exceptions.
  [[nodiscard]] virtual StepResult step(const Measurement& m, const Vec4& reference) noexcept = 0;
};

}  // namespace uuvmpc
