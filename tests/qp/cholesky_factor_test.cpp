// The QP solvers' Cholesky factor (qp/qp_types.hpp, CholeskyFactor): H = L L^T to round-off,
// Eigen's LLT to round-off, the one-column algorithm's factor bit for bit, only the lower
// triangle read, refusal of matrices that are not positive definite, and no allocation; the
// inverse factor lower_inverse_transpose; validate_problem's finiteness and symmetry tests at
// every entry.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "uuvmpc/qp/cholesky_factor.hpp"
#include "uuvmpc/qp/validation.hpp"

namespace uuvmpc::qp {
namespace {

Eigen::MatrixXd random_spd(std::mt19937& rng, Eigen::Index n, double condition) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::MatrixXd X = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return g(rng); });
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
  const Eigen::MatrixXd Q = qr.householderQ();
  Eigen::VectorXd d(n);
  for (Eigen::Index i = 0; i < n; ++i) d(i) = std::pow(condition, -static_cast<double>(i) / std::max<Eigen::Index>(1, n - 1));
  Eigen::MatrixXd H = Q * d.asDiagonal() * Q.transpose();
  return 0.5 * (H + H.transpose());
}

TEST(CholeskyFactor, ReproducesHAndEigensFactor) {
  std::mt19937 rng(11);
  for (Eigen::Index n : {1, 2, 5, 20, 41}) {
    for (double condition : {1.0, 1e4, 1e10}) {
      const Eigen::MatrixXd H = random_spd(rng, n, condition);
      CholeskyFactor f(n);
      ASSERT_TRUE(f.compute(H)) << "n " << n << ", condition " << condition;
      const Eigen::MatrixXd L = f.matrixLLT();
      EXPECT_TRUE(L.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().isZero(0.0));
      // Backward stable: ||L L^T - H|| a few unit round-offs of ||H||, whatever the condition.
      EXPECT_LE((L * L.transpose() - H).norm(), 1e-14 * H.norm()) << "n " << n;
      const Eigen::LLT<Eigen::MatrixXd> eigen(H);
      const Eigen::MatrixXd Le = eigen.matrixL();
      EXPECT_LE((L - Le).norm(), 1e-15 * condition * Le.norm()) << "n " << n << ", condition " << condition;
      // solveInPlace is H^{-1}: the residual of H x = b is round-off times the condition.
      const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
      Eigen::VectorXd x = b;
      f.solveInPlace(x);
      EXPECT_LE((H * x - b).norm(), 1e-14 * condition * b.norm()) << "n " << n;
    }
  }
}

/// Golub & Van Loan's algorithm 4.2.1 by columns, one earlier column at a time: what
/// CholeskyFactor computes two columns at a time, in the same order of operations.
Eigen::MatrixXd one_column_factor(const Eigen::MatrixXd& H) {
  const Eigen::Index n = H.rows();
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j; i < n; ++i) L(i, j) = H(i, j);
    for (Eigen::Index k = 0; k < j; ++k) {
      for (Eigen::Index i = j; i < n; ++i) L(i, j) -= L(i, k) * L(j, k);
    }
    L(j, j) = std::sqrt(L(j, j));
    for (Eigen::Index i = j + 1; i < n; ++i) L(i, j) /= L(j, j);
  }
  return L;
}

/// A positive definite H whose factor has zeros (the branches that skip a zero multiplier):
/// every third variable coupled only to itself.
Eigen::MatrixXd spd_with_zeros(std::mt19937& rng, Eigen::Index n) {
  Eigen::MatrixXd H = random_spd(rng, n, 1e3);
  for (Eigen::Index i = 0; i < n; i += 3) {
    const double d = H(i, i);
    H.row(i).setZero();
    H.col(i).setZero();
    H(i, i) = d;
  }
  return H;
}

TEST(CholeskyFactor, IsTheOneColumnAlgorithmsFactorBitForBit) {
  std::mt19937 rng(3);
  for (Eigen::Index n : {1, 2, 3, 4, 5, 20, 41}) {
    for (const Eigen::MatrixXd& H : {random_spd(rng, n, 1e6), spd_with_zeros(rng, n)}) {
      CholeskyFactor f(n);
      ASSERT_TRUE(f.compute(H)) << "n " << n;
      EXPECT_TRUE(f.matrixLLT() == one_column_factor(H)) << "n " << n;
    }
  }
}

/// L^{-1} by forward substitution on each column of the identity, one earlier row at a time
/// (the textbook order: X(i, j) = (delta_ij - sum_{k=j..i-1} L(i, k) X(k, j)) / L(i, i)).
Eigen::MatrixXd substitution_inverse(const Eigen::MatrixXd& L) {
  const Eigen::Index n = L.rows();
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j; i < n; ++i) {
      double x = i == j ? 1.0 : 0.0;
      for (Eigen::Index k = j; k < i; ++k) x -= X(k, j) * L(i, k);
      X(i, j) = x / L(i, i);
    }
  }
  return X;
}

TEST(LowerInverse, IsTheSubstitutionInverseTransposedBitForBit) {
  std::mt19937 rng(17);
  for (Eigen::Index n : {1, 2, 3, 5, 20, 41}) {
    for (const Eigen::MatrixXd& H : {random_spd(rng, n, 1e4), spd_with_zeros(rng, n)}) {
      CholeskyFactor f(n);
      ASSERT_TRUE(f.compute(H));
      const Eigen::MatrixXd& L = f.matrixLLT();
      Eigen::MatrixXd Xt = Eigen::MatrixXd::Constant(n, n, 7.0);  // overwritten entirely
      lower_inverse_transpose(L, Xt);
      EXPECT_TRUE(Xt == substitution_inverse(L).transpose()) << "n " << n;
      EXPECT_TRUE(Xt.triangularView<Eigen::StrictlyLower>().toDenseMatrix().isZero(0.0));
      // A triangular inverse is accurate to round-off times the factor's condition (<= 1e2 here).
      EXPECT_LE((L * Xt.transpose() - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff(), 1e-12) << "n " << n;
    }
  }
}

TEST(ValidateProblem, RefusesANonFiniteHessianEntryWhereverItIs) {
  // The scan visits the pairs (i, j), i > j, and the diagonal: odd and even n, every position,
  // NaN and infinity.
  std::mt19937 rng(23);
  for (Eigen::Index n : {1, 2, 5, 6}) {
    const Eigen::MatrixXd H = random_spd(rng, n, 10.0);
    const Eigen::VectorXd f = Eigen::VectorXd::Ones(n);
    const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
    CholeskyFactor chol(n);
    ASSERT_EQ(validate_problem(H, f, A, b, n, n, chol), QpDefect::kNone);
    for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
      for (Eigen::Index j = 0; j < n; ++j) {
        for (Eigen::Index i = 0; i < n; ++i) {
          Eigen::MatrixXd Hb = H;
          Hb(i, j) = bad;
          EXPECT_EQ(validate_problem(Hb, f, A, b, n, n, chol), QpDefect::kNonFinite) << "n " << n << " at " << i << ", " << j;
        }
      }
    }
  }
}

TEST(ValidateProblem, RefusesAnAsymmetryBeyondItsToleranceWhereverItIs) {
  // |H_ij - H_ji| > 1e-10 max|H| in either triangle, at every pair, is kNotSymmetric; one at
  // a third of the tolerance is accepted (and the largest entry may be the perturbed one).
  std::mt19937 rng(24);
  for (Eigen::Index n : {2, 5, 6}) {
    const Eigen::MatrixXd H = random_spd(rng, n, 10.0);
    const double h_max = H.cwiseAbs().maxCoeff();
    const Eigen::VectorXd f = Eigen::VectorXd::Ones(n);
    const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
    CholeskyFactor chol(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        if (i == j) continue;
        Eigen::MatrixXd Hb = H;
        Hb(i, j) += 3e-10 * h_max;
        EXPECT_EQ(validate_problem(Hb, f, A, b, n, n, chol), QpDefect::kNotSymmetric) << "n " << n << " at " << i << ", " << j;
        Hb(i, j) = H(i, j) + 0.3e-10 * h_max;
        EXPECT_EQ(validate_problem(Hb, f, A, b, n, n, chol), QpDefect::kNone) << "n " << n << " at " << i << ", " << j;
      }
    }
  }
}

TEST(CholeskyFactor, ReadsOnlyTheLowerTriangle) {
  std::mt19937 rng(5);
  const Eigen::MatrixXd H = random_spd(rng, 12, 100.0);
  Eigen::MatrixXd garbage = H;
  garbage.triangularView<Eigen::StrictlyUpper>().setConstant(std::nan(""));
  CholeskyFactor a(12), b(12);
  ASSERT_TRUE(a.compute(H));
  ASSERT_TRUE(b.compute(garbage));
  EXPECT_TRUE(a.matrixLLT() == b.matrixLLT());
}

TEST(CholeskyFactor, RefusesWhatIsNotPositiveDefinite) {
  CholeskyFactor f(3);
  Eigen::Matrix3d indefinite;
  indefinite << 2, 0, 0, 0, -1, 0, 0, 0, 3;
  EXPECT_FALSE(f.compute(indefinite));
  Eigen::Matrix3d singular;  // rank 2: the third pivot is exactly 0
  singular << 1, 1, 0, 1, 1, 0, 0, 0, 1;
  EXPECT_FALSE(f.compute(singular));
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(1, 1) = std::nan("");
  EXPECT_FALSE(f.compute(nan));
  EXPECT_TRUE(f.compute(Eigen::Matrix3d::Identity()));  // usable again after a refusal
  EXPECT_TRUE(f.matrixLLT().isIdentity(0.0));
}

TEST(CholeskyFactor, AllocatesNothing) {
  std::mt19937 rng(2);
  const Eigen::MatrixXd H = random_spd(rng, 20, 1e3);
  CholeskyFactor f(20);
  Eigen::VectorXd x = Eigen::VectorXd::Ones(20);
  Eigen::internal::set_is_malloc_allowed(false);  // Eigen's guard: an allocation asserts
  const bool ok = f.compute(H);
  f.solveInPlace(x);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(ok);
  EXPECT_TRUE(x.allFinite());
}

}  // namespace
}  // namespace uuvmpc::qp
