#pragma once
// A QP instance and a plain-text format, so that QPs recorded from closed-loop runs
// (`uuvmpc qp-study --qp-files`) can be replayed by the benchmarks and the tests. Random QPs with
// a known solution, for tests and benchmarks only, are in tests/support/random_qp.hpp.
#include <iosfwd>
#include <string>

#include <Eigen/Core>

namespace uuvmpc::qp {

struct QpProblem {
  std::string name;
  Eigen::MatrixXd H;
  Eigen::VectorXd f;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Eigen::VectorXd x_star;       ///< known optimum (empty when unknown, e.g. a recorded QP)
  Eigen::VectorXd lambda_star;  ///< multipliers that certify x_star (empty when unknown)
  int num_active = 0;           ///< |W| of a generated problem's construction
};

/// Text format (whitespace separated, '#' starts a comment line):
///   uuvmpc-qp 1
///   n m
///   H (n x n, row by row)  f (n)  A (m x n, row by row)  b (m)
void write_qp_text(std::ostream& out, const QpProblem& problem);
/// Reads one problem in the format above; false (problem unspecified) on a malformed input.
bool read_qp_text(std::istream& in, QpProblem& problem);

}  // namespace uuvmpc::qp
