#include "uuvmpc/qp/result_fields.hpp"

namespace uuvmpc::qp {

std::string hessian_refusal(QpDefect defect, bool hildreth, std::string_view active_set) {
  std::string why;
  if (hildreth) {
    why = "Hildreth needs H symmetric positive definite; " + std::string(active_set) +
          " also takes a positive semidefinite H";
  } else if (defect == QpDefect::kNotSemidefinite) {
    why = "H must be symmetric positive semidefinite: H + 1e-6 max(H_ii) I is still not_positive_definite";
  } else {
    why = "H must be symmetric positive semidefinite";
  }
  return std::string(to_string(defect)) + " (" + why + ")";
}

}  // namespace uuvmpc::qp
