#include "support/random_qp.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <Eigen/QR>

namespace uuvmpc::test {

namespace {

Eigen::MatrixXd random_normal(std::mt19937_64& rng, int rows, int cols) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd M(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) M(i, j) = normal(rng);
  }
  return M;
}

Eigen::MatrixXd random_spd(std::mt19937_64& rng, int n, double condition) {
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(random_normal(rng, n, n))
                                .householderQ() * Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd spectrum(n);
  for (int i = 0; i < n; ++i) {
    const double fraction = n > 1 ? static_cast<double>(i) / (n - 1) : 0.0;
    spectrum(i) = std::pow(condition, fraction);
  }
  Eigen::MatrixXd H = Q * spectrum.asDiagonal() * Q.transpose();
  return 0.5 * (H + H.transpose());  // exactly symmetric
}

/// Picks rows of A from `candidates` (in order) while they stay linearly independent.
std::vector<int> independent_rows(const Eigen::MatrixXd& A, const std::vector<int>& candidates,
                                  int wanted) {
  std::vector<int> chosen;
  for (int i : candidates) {
    if (static_cast<int>(chosen.size()) >= wanted) break;
    Eigen::MatrixXd rows(chosen.size() + 1, A.cols());
    for (std::size_t k = 0; k < chosen.size(); ++k) rows.row(k) = A.row(chosen[k]);
    rows.row(chosen.size()) = A.row(i);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(rows.transpose());
    qr.setThreshold(1e-3);  // keeps the active rows well conditioned, so x* is well determined
    if (qr.rank() == static_cast<Eigen::Index>(chosen.size() + 1)) chosen.push_back(i);
  }
  return chosen;
}

void complete_problem(std::mt19937_64& rng, QpProblem& p, const std::vector<int>& active) {
  const Eigen::Index m = p.A.rows();
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> multiplier(0.1, 2.0);
  std::uniform_real_distribution<double> slack(0.1, 1.0);
  p.x_star = Eigen::VectorXd::NullaryExpr(p.A.cols(), [&] { return normal(rng); });
  p.lambda_star = Eigen::VectorXd::Zero(m);
  for (int i : active) p.lambda_star(i) = multiplier(rng);
  p.b = p.A * p.x_star;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (p.lambda_star(i) == 0.0) p.b(i) += slack(rng) * std::max(1.0, p.A.row(i).norm());
  }
  p.f = -p.H * p.x_star - p.A.transpose() * p.lambda_star;
  p.num_active = static_cast<int>(active.size());
}

}  // namespace

QpProblem make_random_qp(std::mt19937_64& rng, int n, int m, int num_active, double condition) {
  QpProblem p;
  p.name = "random_n" + std::to_string(n) + "_m" + std::to_string(m);
  p.H = random_spd(rng, n, condition);
  p.A = random_normal(rng, m, n);
  std::vector<int> order(static_cast<std::size_t>(m));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  complete_problem(rng, p, independent_rows(p.A, order, std::min({num_active, n, m})));
  return p;
}

QpProblem make_box_pair_qp(std::mt19937_64& rng, int n, int block, int num_active,
                           double condition) {
  QpProblem p;
  p.name = "box_pair_n" + std::to_string(n);
  p.H = random_spd(rng, n, condition);
  // C2: block lower-triangular matrix of identities (u_k = u_prev + sum_{j<=k} du_j).
  Eigen::MatrixXd C2 = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = i % block; j <= i; j += block) C2(i, j) = 1.0;
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  p.A.resize(4 * n, n);
  p.A << -C2, C2, -I, I;
  // Candidate active rows: one side of each pair, chosen at random.
  std::vector<int> pair_order(static_cast<std::size_t>(2 * n));
  std::iota(pair_order.begin(), pair_order.end(), 0);
  std::shuffle(pair_order.begin(), pair_order.end(), rng);
  std::bernoulli_distribution upper_side(0.5);
  std::vector<int> candidates;
  for (int pair : pair_order) {
    const int group = pair / n;  // 0: input bounds, 1: increment bounds
    const int row = pair % n;
    candidates.push_back(2 * n * group + (upper_side(rng) ? n : 0) + row);
  }
  complete_problem(rng, p, independent_rows(p.A, candidates, std::min(num_active, n)));
  return p;
}

double relative_distance(const Eigen::VectorXd& x, const Eigen::VectorXd& reference) {
  return (x - reference).lpNorm<Eigen::Infinity>() / (1.0 + reference.lpNorm<Eigen::Infinity>());
}

}  // namespace uuvmpc::test
