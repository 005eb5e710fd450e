#pragma once
// Random strictly convex QPs with a known solution, for the tests and the benchmarks (target
// uuvmpc_test_support; not part of the installed library).
//
// Known-solution construction: pick H = Q diag(s) Q^T (Q random orthogonal, s log-spaced in
// [1, condition]), A, x*, an active set W and lambda*_i > 0 for i in W (0 elsewhere); then
//     b_i = a_i x*             (i in W)       b_i = a_i x* + slack_i, slack_i > 0   (i not in W)
//     f   = -H x* - A^T lambda*
// so (x*, lambda*) satisfies the KKT conditions with strict complementarity, and x* is the
// unique optimum (H positive definite). The rows of W are linearly independent and well
// conditioned (column-pivoted QR of A_W^T with relative pivot threshold 1e-3).
#include <random>

#include "uuvmpc/qp/qp_problem.hpp"

namespace uuvmpc::test {

using qp::QpProblem;

/// Dense random rows a_i ~ N(0, I); up to `num_active` of them active (capped at min(n, m)).
QpProblem make_random_qp(std::mt19937_64& rng, int n, int m, int num_active, double condition);

/// MPC-shaped QP in the increments dU of `block` inputs over n / block moves (block must divide
/// n): rows [-C2; C2; -I; I] (m = 4n), i.e. the input bounds umin <= u_prev + C2 dU <= umax and
/// the increment bounds -dmax <= dU <= dmax as pairs of rows (reading-notes section 4).
/// Up to `num_active` bounds are active (at most one row of a pair, independent rows only).
QpProblem make_box_pair_qp(std::mt19937_64& rng, int n, int block, int num_active,
                           double condition);

/// ||x - reference||_inf / (1 + ||reference||_inf): how far an answer is from a reference one.
double relative_distance(const Eigen::VectorXd& x, const Eigen::VectorXd& reference);

}  // namespace uuvmpc::test
