#pragma once
// Conversions between Python objects and Eigen of the Python module, shared by its sources.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <string>

#include <Eigen/Core>
#include <fmt/format.h>

namespace uuvmpc::python {

namespace py = pybind11;

/// A finite vector of exactly N numbers from any sequence or array; ValueError naming `what`.
template <int N>
Eigen::Matrix<double, N, 1> to_vec(py::handle obj, const std::string& what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a || a.ndim() != 1 || a.shape(0) != N) {
    throw py::value_error(fmt::format("{}: must be a sequence of {} numbers", what, N));
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    v[i] = a.at(i);
    if (!std::isfinite(v[i])) throw py::value_error(fmt::format("{}[{}]: must be finite", what, i));
  }
  return v;
}

/// A vector (compile-time one column) as a 1-D array, anything else as a 2-D array; copied once.
template <class Derived>
py::array_t<double> to_numpy(const Eigen::MatrixBase<Derived>& m) {
  if constexpr (Derived::ColsAtCompileTime == 1) {
    py::array_t<double> a(m.size());
    auto r = a.mutable_unchecked<1>();
    for (Eigen::Index i = 0; i < m.size(); ++i) r(i) = m(i);
    return a;
  } else {
    py::array_t<double> a({m.rows(), m.cols()});
    auto r = a.mutable_unchecked<2>();
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
    }
    return a;
  }
}

}  // namespace uuvmpc::python
