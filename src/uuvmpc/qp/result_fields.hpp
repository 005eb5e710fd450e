#pragma once
// One solve's answer as the tool reports it: the fields `uuvmpc qp` prints as JSON and Python's
// solve_qp returns as a dict, named and ordered once here, and the reason a solver refused H.
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "uuvmpc/qp/qp_types.hpp"

namespace uuvmpc::qp {

/// Calls put(key, value) for each field of the answer, in order: solver, status, defect (only for
/// kInvalid), x, lambda, lambda_eq, lambda_bounds, iterations, objective, max_violation,
/// kkt_residual, active_constraints, degenerate_rows. Values are const char*, const
/// Eigen::VectorXd&, int or double.
template <class Put>
void put_result_fields(const char* solver, QpStatus status, const QpResult& r, Put&& put) {
  put("solver", solver);
  put("status", to_string(status));
  if (status == QpStatus::kInvalid) put("defect", to_string(r.defect));  // numerical_failure
  put("x", r.x);
  put("lambda", r.lambda);
  put("lambda_eq", r.lambda_eq);
  put("lambda_bounds", r.lambda_bounds);
  put("iterations", r.iterations);
  put("objective", r.objective);
  put("max_violation", r.max_violation);
  put("kkt_residual", r.kkt_residual);
  put("active_constraints", r.active_constraints);
  put("degenerate_rows", r.degenerate_rows);
}

/// Why a solve refused H (status kInvalid with a defect other than a numerical failure), e.g.
/// "not_positive_definite (Hildreth needs H symmetric positive definite; --solver active-set also
/// takes a positive semidefinite H)"; `active_set` is how the caller picks the active-set solver.
[[nodiscard]] std::string hessian_refusal(QpDefect defect, bool hildreth, std::string_view active_set);

}  // namespace uuvmpc::qp
