// solve_qp of the Python module: one QP through the library's solvers, as `uuvmpc qp` solves it.
#include "qp_binding.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include <fmt/format.h>

#include "conversions.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/qp/result_fields.hpp"
#include "uuvmpc/qp/qp_types.hpp"

namespace uuvmpc::python {

namespace {

/// obj as a C-ordered array of doubles, or an empty handle when it is not one.
py::array_t<double, py::array::c_style | py::array::forcecast> qp_array(const py::object& obj) {
  try {
    return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
    return {};
  }
}

Eigen::MatrixXd qp_matrix(const py::object& obj, const char* key, Eigen::Index cols) {
  const auto a = qp_array(obj);
  if (!a || a.ndim() != 2) throw py::value_error(fmt::format("solve_qp: key '{}': must be an array of rows", key));
  if (a.shape(1) != cols) {
    throw py::value_error(fmt::format("solve_qp: key '{}': row 0 must be an array of {} numbers", key, cols));
  }
  Eigen::MatrixXd M(a.shape(0), cols);
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    for (Eigen::Index k = 0; k < cols; ++k) {
      M(i, k) = a.at(i, k);
      if (!std::isfinite(M(i, k))) throw py::value_error(fmt::format("solve_qp: key '{}[{}][{}]': must be finite", key, i, k));
    }
  }
  return M;
}

Eigen::VectorXd qp_vector(const py::object& obj, const char* key) {
  const auto a = qp_array(obj);
  if (!a || a.ndim() != 1) throw py::value_error(fmt::format("solve_qp: key '{}': must be an array of numbers", key));
  Eigen::VectorXd v(a.shape(0));
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    v[i] = a.at(i);
    if (!std::isfinite(v[i])) throw py::value_error(fmt::format("solve_qp: key '{}[{}]': must be finite", key, i));
  }
  return v;
}

/// lb or ub: None (no bounds), or n numbers; `missing` (-inf for lb, +inf for ub) means "no bound".
Eigen::VectorXd qp_bounds(const py::object& obj, const char* key, Eigen::Index n, double missing) {
  if (obj.is_none()) return Eigen::VectorXd::Constant(n, missing);
  const auto a = qp_array(obj);
  if (!a || a.ndim() != 1) throw py::value_error(fmt::format("solve_qp: key '{}': must be an array of numbers", key));
  if (a.shape(0) != n) {
    throw py::value_error(fmt::format("solve_qp: key '{}': must have {} elements to match f (got {})", key, n, a.shape(0)));
  }
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    v[i] = a.at(i);
    if (!std::isfinite(v[i]) && v[i] != missing) {
      throw py::value_error(fmt::format("solve_qp: key '{}[{}]': must be finite or {}inf (no bound)", key, i, missing < 0 ? "-" : "+"));
    }
  }
  return v;
}

/// Rows M x (<= or =) v: both given or neither.
void qp_rows(const py::object& M_in, const py::object& v_in, const char* mkey, const char* vkey, Eigen::Index n,
             Eigen::MatrixXd& M, Eigen::VectorXd& v) {
  if (M_in.is_none() != v_in.is_none()) throw py::value_error(fmt::format("solve_qp: keys '{}' and '{}' go together", mkey, vkey));
  M.resize(0, n);
  v.resize(0);
  if (M_in.is_none()) return;
  v = qp_vector(v_in, vkey);
  M = qp_matrix(M_in, mkey, n);
  if (M.rows() != v.size()) {
    throw py::value_error(fmt::format("solve_qp: key '{}': has {} rows but '{}' has {} elements", mkey, M.rows(), vkey, v.size()));
  }
}

}  // namespace

py::dict solve_qp(const py::object& H_in, const py::object& f_in, const py::object& A_in, const py::object& b_in,
                  const std::string& solver_name, int max_sweeps, bool textbook, const py::object& Aeq_in,
                  const py::object& beq_in, const py::object& lb_in, const py::object& ub_in) {
  if (solver_name != "hildreth" && solver_name != "active-set") {
    throw py::value_error(fmt::format("solve_qp: solver '{}': must be one of hildreth, active-set", solver_name));
  }
  const Eigen::VectorXd f = qp_vector(f_in, "f");
  const Eigen::Index n = f.size();
  if (n == 0) throw py::value_error("solve_qp: key 'f': must have at least one element");
  const Eigen::MatrixXd H = qp_matrix(H_in, "H", n);
  if (H.rows() != n) throw py::value_error(fmt::format("solve_qp: key 'H': must be {} x {} to match f", n, n));
  Eigen::MatrixXd A, Aeq;
  Eigen::VectorXd b, beq;
  qp_rows(A_in, b_in, "A", "b", n, A, b);
  qp_rows(Aeq_in, beq_in, "Aeq", "beq", n, Aeq, beq);
  const bool bounds = !lb_in.is_none() || !ub_in.is_none();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Eigen::VectorXd lb = bounds ? qp_bounds(lb_in, "lb", n, -kInf) : Eigen::VectorXd(0);
  const Eigen::VectorXd ub = bounds ? qp_bounds(ub_in, "ub", n, kInf) : Eigen::VectorXd(0);
  // As `uuvmpc qp` (app/cmd_qp.cpp): the problem form with equalities and bounds, the active set
  // taking a positive semidefinite H.
  const qp::QpSize size{n, A.rows(), Aeq.rows(), bounds};
  std::unique_ptr<qp::QpSolver> solver;
  const bool hildreth = solver_name == "hildreth";
  if (hildreth) {
    qp::HildrethSettings hs = textbook ? qp::HildrethSettings::textbook() : qp::HildrethSettings{};
    if (max_sweeps < 0) throw py::value_error("solve_qp: max_sweeps: must be >= 1");
    if (max_sweeps > 0) hs.max_sweeps = max_sweeps;
    solver = std::make_unique<qp::HildrethSolver>(size, hs);
  } else {
    qp::ActiveSetSettings as;
    as.semidefinite = true;
    solver = std::make_unique<qp::ActiveSetSolver>(size, as);
  }
  qp::QpStatus st;
  {
    py::gil_scoped_release release;
    st = solver->solve(qp::QpData{H, f, A, b, Aeq, beq, lb, ub});
  }
  const qp::QpResult& r = solver->result();
  if (st == qp::QpStatus::kInvalid && r.defect != qp::QpDefect::kNumericalFailure) {
    throw py::value_error(fmt::format("solve_qp: key 'H': {}", qp::hessian_refusal(r.defect, hildreth, "solver='active-set'")));
  }
  py::dict out;
  qp::put_result_fields(solver->name(), st, r, [&](const char* key, const auto& value) {
    if constexpr (std::is_same_v<std::decay_t<decltype(value)>, Eigen::VectorXd>) {
      out[key] = to_numpy(value);
    } else {
      out[key] = value;
    }
  });
  return out;
}

}  // namespace uuvmpc::python
