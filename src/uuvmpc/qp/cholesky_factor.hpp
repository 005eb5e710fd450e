#pragma once
// The Cholesky factor H = L L^T of the solvers' Hessian, and the inverse of its transpose.
#include <Eigen/Core>

namespace uuvmpc::qp {

/// H = L L^T for a symmetric positive definite n x n H, of which only the lower triangle is read
/// (Golub & Van Loan, Matrix Computations, algorithm 4.2.1, by columns: column j of L is column j
/// of H less the combination of the columns before it that row j of L picks, then scaled by its
/// pivot). Storage is sized at construction; compute() allocates nothing. The solvers use it rather
/// than Eigen's LLT, whose blocking, copy of the whole H and 1-norm are more work than the
/// factorisation itself at the MPC's small sizes, and run on every re-linearised sample.
class CholeskyFactor {
 public:
  explicit CholeskyFactor(Eigen::Index n) : L_(Eigen::MatrixXd::Zero(n, n)) {}
  /// False when a pivot is not positive (or not a number): H is not positive definite. H must be
  /// n x n and finite.
  bool compute(const Eigen::Ref<const Eigen::MatrixXd>& H) noexcept;
  /// L in the lower triangle (the strict upper one is zero).
  [[nodiscard]] const Eigen::MatrixXd& matrixLLT() const noexcept { return L_; }
  [[nodiscard]] auto matrixL() const noexcept { return L_.triangularView<Eigen::Lower>(); }
  [[nodiscard]] auto matrixU() const noexcept { return L_.transpose().triangularView<Eigen::Upper>(); }
  /// x <- H^{-1} x.
  template <typename Vector>
  void solveInPlace(Vector& x) const noexcept {
    matrixL().solveInPlace(x);
    matrixU().solveInPlace(x);
  }

 private:
  Eigen::MatrixXd L_;
};

/// Xt = L^{-T} for the lower triangular Cholesky factor L (only L's lower triangle is read; Xt is
/// n x n), by forward substitution, row by row of L^{-1}, each row written as a column of Xt (the
/// upper triangular form both solvers use: the active set's J0, Hildreth's H^{-1} = Xt Xt^T):
/// n^3/6 multiply-adds in all rather than the n^3/2 of a triangular solve against a full identity.
void lower_inverse_transpose(const Eigen::MatrixXd& L, Eigen::MatrixXd& Xt) noexcept;

}  // namespace uuvmpc::qp
