#pragma once
// The checks a problem passes before a solver works on it (sizes, finite data, H symmetric and
// positive definite), and the bit-for-bit comparison with which solvers that keep H's factor or
// A's prepared rows between solves recognise data they have validated before.
#include <Eigen/Core>

#include "uuvmpc/qp/cholesky_factor.hpp"
#include "uuvmpc/qp/qp_types.hpp"

namespace uuvmpc::qp {

/// Checks sizes (against n, m), finiteness, symmetry of H and positive definiteness by
/// factorising H = L L^T into `cholesky` (sized n x n). Returns QpDefect::kNone when the problem
/// is acceptable; never throws, allocates nothing.
QpDefect validate_problem(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& f,
                          const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Index n, Eigen::Index m,
                          CholeskyFactor& cholesky) noexcept;

/// True when X has the cache's size and every entry compares equal (Eigen's == on the values,
/// without its cost). `cache` must be finite (the solvers and the MPC cache only validated data):
/// then a NaN in X never matches. Contiguous data are compared with one memcmp first, else (and
/// for +0 against -0) column by column with an early exit: caches are compared every solve.
[[nodiscard]] bool same_entries(const Eigen::Ref<const Eigen::MatrixXd>& X,
                                const Eigen::Ref<const Eigen::MatrixXd>& cache) noexcept;

/// validate_problem for a solver that keeps its factor between solves: when `h_valid` and H is
/// bit for bit `h_cache` (validated before: finite, symmetric, positive definite), only the sizes
/// and the finiteness of f, A and b are checked and `cholesky` stays; otherwise validate_problem
/// runs, and on success H is copied to `h_cache`. Sets `refactorised` when it factorised.
/// `a_validated`: A is bit for bit a matrix that passed before (PreparedRows::holds), so its
/// finiteness is not checked again.
QpDefect validate_problem_cached(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                 const Eigen::Ref<const Eigen::VectorXd>& f,
                                 const Eigen::Ref<const Eigen::MatrixXd>& A,
                                 const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Index n, Eigen::Index m,
                                 bool a_validated,
                                 CholeskyFactor& cholesky, Eigen::MatrixXd& h_cache, bool& h_valid,
                                 bool& refactorised) noexcept;

/// The H part of validate_problem_cached, for a solver preparing H before its problem is
/// complete (QpSolver::prepare_hessian): the same checks of H (size, finite, symmetric, positive
/// definite) and the same factor and cache, so that the solve() that follows with this H finds it
/// in the cache bit for bit and does not factorise again. On a defect the cache is invalid and
/// solve() validates (and reports) the whole problem as usual.
QpDefect validate_hessian_cached(const Eigen::Ref<const Eigen::MatrixXd>& H, Eigen::Index n,
                                 CholeskyFactor& cholesky, Eigen::MatrixXd& h_cache, bool& h_valid,
                                 bool& refactorised) noexcept;

}  // namespace uuvmpc::qp
