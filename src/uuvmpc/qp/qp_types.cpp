#include "uuvmpc/qp/qp_types.hpp"

namespace uuvmpc::qp {

const char* to_string(QpStatus status) noexcept {
  switch (status) {
    case QpStatus::kSolved: return "solved";
    case QpStatus::kMaxIterations: return "max_iterations";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kInvalid: return "invalid";
    case QpStatus::kTimeLimit: return "time_limit";
  }
  return "invalid";
}

const char* to_string(QpDefect defect) noexcept {
  switch (defect) {
    case QpDefect::kNone: return "none";
    case QpDefect::kSizeMismatch: return "size_mismatch";
    case QpDefect::kNonFinite: return "non_finite";
    case QpDefect::kNotSymmetric: return "not_symmetric";
    case QpDefect::kNotPositiveDefinite: return "not_positive_definite";
    case QpDefect::kNumericalFailure: return "numerical_failure";
    case QpDefect::kNotPrepared: return "not_prepared";
    case QpDefect::kNotSemidefinite: return "not_positive_semidefinite";
    case QpDefect::kBadBounds: return "bad_bounds";
  }
  return "none";
}

}  // namespace uuvmpc::qp
