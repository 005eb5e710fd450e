#pragma once
// QP instances for tests and benchmarks: random strictly convex QPs with a known solution, and a
// plain-text format so that QPs recorded from closed-loop runs can be replayed.
//
// Known-solution construction: pick H = Q diag(s) Q^T (Q random orthogonal, s log-spaced in
// [1, condition]), A, x*, an active set W and lambda*_i > 0 for i in W (0 elsewhere); then
//     b_i = a_i x*             (i in W)       b_i = a_i x* + slack_i, slack_i > 0   (i not in W)
//     f   = -H x* - A^T lambda*
// so (x*, lambda*) satisfies the KKT conditions with strict complementarity, and x* is the
// unique optimum (H positive definite). The rows of W are linearly independent and well
// conditioned (column-pivoted QR of A_W^T with relative pivot threshold 1e-3).
#include <iosfwd>
#include <random>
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
  int num_active = 0;           ///< |W| of the construction
};

/// Dense random rows a_i ~ N(0, I); up to `num_active` of them active (capped at min(n, m)).
QpProblem make_random_qp(std::mt19937_64& rng, int n, int m, int num_active, double condition);

/// MPC-shaped QP in the increments dU of `block` inputs over n / block moves (block must divide
/// n): rows [-C2; C2; -I; I] (m = 4n), i.e. the input bounds umin <= u_prev + C2 dU <= umax and
/// the increment bounds -dmax <= dU <= dmax as pairs of rows (docs/equations.md, eq. 15).
/// Up to `num_active` bounds are active (at most one row of a pair, independent rows only).
QpProblem make_box_pair_qp(std::mt19937_64& rng, int n, int block, int num_active,
                           double condition);

/// Text format (whitespace separated, '#' starts a comment line):
///   uuvmpc-qp 1
///   n m
///   H (n x n, row by row)  f (n)  A (m x n, row by row)  b (m)
void write_qp_text(std::ostream& out, const QpProblem& problem);
/// Reads one problem in the format above; false (problem unspecified) on a malformed input.
bool read_qp_text(std::istream& in, QpProblem& problem);

}  // namespace uuvmpc::qp
