#pragma once
// Row norms that neither overflow nor underflow, and the power-of-two scaling of rows whose norm
// is far from 1 (the solvers' rows and their tolerances assume rows of moderate size).
#include <Eigen/Core>

namespace uuvmpc::qp {

/// ||a_i||_2 of row i of A without overflow or underflow: the plain norm when it lies in
/// [1e-150, 1e150], else s ||a_i / s|| with s = max_j |a_ij|.
double stable_row_norm(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Index i) noexcept;

/// Row equilibration for extreme rows. For each row, scale_i = 1 when 1e-8 <= ||a_i|| <= 1e8
/// (and for zero rows), otherwise the power of two 2^-e that brings ||a_i|| into [1, 2). Writes
/// As = diag(scale) A, bs = diag(scale) b and norms_i = ||As_i|| (norms computed as
/// A.rowwise().norm() for the unscaled rows). Powers of two are exact, so ordinary rows are
/// copied bit for bit and the solvers' results on them do not change. All outputs must already
/// have their sizes (m, m x n); nothing is allocated.
void equilibrate_rows(const Eigen::Ref<const Eigen::MatrixXd>& A,
                      const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> scale,
                      Eigen::Ref<Eigen::MatrixXd> As, Eigen::Ref<Eigen::VectorXd> bs,
                      Eigen::Ref<Eigen::VectorXd> norms) noexcept;

}  // namespace uuvmpc::qp
