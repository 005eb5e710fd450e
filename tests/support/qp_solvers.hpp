#pragma once
// Either dense QP solver by the name the tests use for it ("hildreth", "active_set").
#include <memory>
#include <string>

#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"

namespace uuvmpc::test {

inline std::unique_ptr<qp::QpSolver> make_solver(const std::string& kind, Eigen::Index n, Eigen::Index m) {
  if (kind == "hildreth") return std::make_unique<qp::HildrethSolver>(n, m);
  return std::make_unique<qp::ActiveSetSolver>(n, m);
}

}  // namespace uuvmpc::test
