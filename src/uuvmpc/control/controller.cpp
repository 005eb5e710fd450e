#include "uuvmpc/control/controller.hpp"

namespace uuvmpc {

const char* to_string(StepStatus s) noexcept {
  switch (s) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kQpNotConverged: return "qp_not_converged";
    case StepStatus::kQpFallback: return "qp_fallback";
    case StepStatus::kQpInfeasible: return "qp_infeasible";
    case StepStatus::kNumericalError: return "numerical_error";
    case StepStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

}  // namespace uuvmpc
