#pragma once
// solve_qp of the Python module (python/qp_binding.cpp).
#include <pybind11/pybind11.h>

#include <string>

namespace uuvmpc::python {

/// The module's solve_qp(H, f, A, b, solver, max_sweeps, textbook, Aeq, beq, lb, ub): the
/// solution and the solver's report as a dict (what `uuvmpc qp` prints); ValueError for bad input.
pybind11::dict solve_qp(const pybind11::object& H_in, const pybind11::object& f_in, const pybind11::object& A_in,
                        const pybind11::object& b_in, const std::string& solver_name, int max_sweeps, bool textbook,
                        const pybind11::object& Aeq_in, const pybind11::object& beq_in, const pybind11::object& lb_in,
                        const pybind11::object& ub_in);

}  // namespace uuvmpc::python
