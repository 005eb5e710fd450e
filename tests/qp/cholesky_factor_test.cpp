// The QP solvers' Cholesky factor (qp/qp_types.hpp, CholeskyFactor): H = L L^T to round-off,
// Eigen's LLT to round-off, only the lower triangle read, refusal of matrices that are not
// positive definite, and no allocation.
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "uuvmpc/qp/qp_types.hpp"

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
