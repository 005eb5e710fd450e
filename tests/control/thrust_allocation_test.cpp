// Thrust allocation: exact on attainable wrenches (against an independent brute-force QP and the
// KKT conditions), priorities on unattainable ones, failed thrusters, rate limits, no heap
// allocation in the loop, and where pseudo-inverse + clipping (common practice) goes wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include <Eigen/Dense>

#include "support/test_names.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/attainable_set.hpp"
#include "uuvmpc/control/thrust_allocation.hpp"

namespace uuvmpc {
namespace {

Eigen::VectorXd wrench(double x, double y, double z, double n) { return (Eigen::VectorXd(4) << x, y, z, n).finished(); }

/// Independent solver: min 1/2 f'Hf + g'f s.t. E f = e, lo <= f <= hi, by enumerating every
/// pattern (each variable free, at lo or at hi) and solving the equality-constrained KKT system
/// of the free variables by a complete orthogonal decomposition. Returns the best feasible point
/// (objective +inf when none is feasible).
struct BruteForce {
  Eigen::VectorXd f;
  double objective = std::numeric_limits<double>::infinity();
};
BruteForce brute_force_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& E,
                          const Eigen::VectorXd& e, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const int n = static_cast<int>(H.rows());
  const int k = static_cast<int>(E.rows());
  BruteForce best;
  int patterns = 1;
  for (int i = 0; i < n; ++i) patterns *= 3;
  const double scale = std::max({1.0, hi.cwiseAbs().maxCoeff(), lo.cwiseAbs().maxCoeff()});
  for (int p = 0; p < patterns; ++p) {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
    std::vector<int> free;
    int code = p;
    for (int i = 0; i < n; ++i, code /= 3) {
      const int s = code % 3;
      if (s == 0) free.push_back(i);
      else f[i] = s == 1 ? lo[i] : hi[i];
    }
    if (lo.cwiseEqual(hi).any()) {  // a fixed variable (failed thruster): only its "at lo" pattern
      bool skip = false;
      code = p;
      for (int i = 0; i < n; ++i, code /= 3) skip = skip || (lo[i] == hi[i] && code % 3 != 1);
      if (skip) continue;
    }
    const int nf = static_cast<int>(free.size());
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nf + k, nf + k);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nf + k);
    const Eigen::VectorXd Hf = H * f;
    for (int a = 0; a < nf; ++a) {
      for (int c = 0; c < nf; ++c) K(a, c) = H(free[a], free[c]);
      for (int j = 0; j < k; ++j) K(a, nf + j) = K(nf + j, a) = E(j, free[a]);
      rhs[a] = -g[free[a]] - Hf[free[a]];
    }
    for (int j = 0; j < k; ++j) rhs[nf + j] = e[j] - E.row(j).dot(f);
    const Eigen::VectorXd sol = K.completeOrthogonalDecomposition().solve(rhs);
    for (int a = 0; a < nf; ++a) f[free[a]] = sol[a];
    if (k > 0 && (E * f - e).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, e.cwiseAbs().maxCoeff())) continue;
    if ((f - hi).maxCoeff() > 1e-9 * scale || (lo - f).maxCoeff() > 1e-9 * scale) continue;
    const double obj = 0.5 * f.dot(H * f) + g.dot(f);
    if (obj < best.objective) {
      best.objective = obj;
      best.f = f;
    }
  }
  return best;
}

/// Random thrusts within the limits (uniform), hence an attainable wrench B f.
Eigen::VectorXd random_thrust(const ThrustAllocator& a, std::mt19937& rng, double fraction = 1.0) {
  Eigen::VectorXd f(a.num_thrusters());
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    if (a.lower()[i] == a.upper()[i]) {
      f[i] = a.lower()[i];
      continue;
    }
    std::uniform_real_distribution<double> u(fraction * a.lower()[i], fraction * a.upper()[i]);
    f[i] = u(rng);
  }
  return f;
}

double weighted_error(const ThrustAllocator& a, const Eigen::VectorXd& err, const std::vector<int>& rows) {
  double s = 0.0;
  for (int j : rows) s += err[j] * err[j] / (a.capacity()[j] * a.capacity()[j]);
  return s;
}

class AllocationVehicles : public ::testing::TestWithParam<test::ShippedVehicle> {};

TEST_P(AllocationVehicles, AttainableWrenchesAreExactWithinLimitsAndOptimal) {
  ThrustAllocator a(GetParam().make().thruster_layout);
  std::mt19937 rng(7);
  const Eigen::MatrixXd& B = a.matrix();
  const Eigen::Index n = a.num_thrusters();
  int checked_brute = 0, within_pinv = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd tau = B * random_thrust(a, rng);
    ASSERT_EQ(a.allocate(tau), AllocationStatus::kExact) << trial;
    const Eigen::VectorXd& f = a.thrust();
    const double tau_scale = std::max(1.0, tau.cwiseAbs().maxCoeff());
    EXPECT_LE((B * f - tau).cwiseAbs().maxCoeff(), 1e-9 * tau_scale) << trial;
    EXPECT_LE((a.error()).cwiseAbs().maxCoeff(), 1e-9 * tau_scale);
    EXPECT_TRUE((f.array() >= a.lower().array()).all() && (f.array() <= a.upper().array()).all());
    // KKT of min 1/2|f|^2 s.t. Bf = tau, lo <= f <= hi:  f + B'nu + mu = 0 with mu_i >= 0 at the
    // upper bound, <= 0 at the lower bound, 0 in between. nu from the free thrusters.
    const double tol = 1e-7 * std::max(1.0, a.upper().maxCoeff());
    std::vector<Eigen::Index> free;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (f[i] > a.lower()[i] + tol && f[i] < a.upper()[i] - tol) free.push_back(i);
    }
    Eigen::MatrixXd Bf(B.rows(), static_cast<Eigen::Index>(free.size()));
    Eigen::VectorXd ff(static_cast<Eigen::Index>(free.size()));
    for (std::size_t c = 0; c < free.size(); ++c) {
      Bf.col(static_cast<Eigen::Index>(c)) = B.col(free[c]);
      ff[static_cast<Eigen::Index>(c)] = f[free[c]];
    }
    if (!free.empty()) {
    const Eigen::VectorXd nu = (-Bf.transpose()).completeOrthogonalDecomposition().solve(ff);
    EXPECT_LE((ff + Bf.transpose() * nu).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, ff.cwiseAbs().maxCoeff()));
    const Eigen::VectorXd mu = -(f + B.transpose() * nu);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (f[i] >= a.upper()[i] - tol) {
        EXPECT_GE(mu[i], -1e-6 * a.upper()[i]) << trial << " thruster " << i;
      } else if (f[i] <= a.lower()[i] + tol) {
        EXPECT_LE(mu[i], 1e-6 * a.upper()[i]) << trial << " thruster " << i;
      }
    }
    }
    // When the unconstrained minimum-norm answer B^+ tau is within the limits, it is the answer.
    const Eigen::VectorXd pinv = B.completeOrthogonalDecomposition().solve(tau);
    if ((pinv.array() >= a.lower().array()).all() && (pinv.array() <= a.upper().array()).all()) {
      EXPECT_LE((pinv - f).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, f.cwiseAbs().maxCoeff()));
      ++within_pinv;
    }
    // An independent QP (enumeration of every active set) agrees, on the first 15 wrenches.
    if (trial < 15) {
      const BruteForce bf = brute_force_qp(Eigen::MatrixXd::Identity(n, n), Eigen::VectorXd::Zero(n), B, tau,
                                           a.lower(), a.upper());
      ASSERT_TRUE(std::isfinite(bf.objective));
      EXPECT_LE((bf.f - f).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, a.upper().maxCoeff())) << trial;
      ++checked_brute;
    }
  }
  EXPECT_EQ(checked_brute, 15);
  EXPECT_GT(within_pinv, 0);
}

TEST_P(AllocationVehicles, UnattainableWrenchesHoldHeaveAndYawFirst) {
  ThrustAllocator a(GetParam().make().thruster_layout);
  std::mt19937 rng(11);
  const Eigen::MatrixXd& B = a.matrix();
  const Eigen::Index n = a.num_thrusters();
  int saturated = 0;
  for (int trial = 0; trial < 60; ++trial) {
    // Heave and yaw from thrusts within the limits (attainable alone); surge and sway far beyond.
    Eigen::VectorXd tau = B * random_thrust(a, rng, 0.9);
    std::uniform_real_distribution<double> big(1.5, 3.0);
    tau[0] = (trial % 2 ? 1 : -1) * big(rng) * a.capacity()[0];
    tau[1] = (trial % 3 ? 1 : -1) * big(rng) * a.capacity()[1];
    ASSERT_FALSE(a.reachable(tau));
    ASSERT_EQ(a.allocate(tau), AllocationStatus::kSaturated) << trial;
    ++saturated;
    const Eigen::VectorXd& f = a.thrust();
    EXPECT_TRUE((f.array() >= a.lower().array()).all() && (f.array() <= a.upper().array()).all());
    // Level 1 (Z, N) delivered exactly.
    for (int j : {2, 3}) EXPECT_LE(std::abs(a.error()[j]), 1e-9 * std::max(1.0, std::abs(tau[j]))) << trial << " row " << j;
    // Level 2 (X, Y): the smallest weighted error with Z, N held, against the independent QP.
    const Eigen::MatrixXd E = B.middleRows(2, 2);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for (int j : {0, 1}) {
      const double w = 1.0 / (a.capacity()[j] * a.capacity()[j]);
      H += w * B.row(j).transpose() * B.row(j);
      g -= w * tau[j] * B.row(j).transpose();
    }
    H.diagonal().array() += 1e-12 * H.diagonal().maxCoeff();
    if (trial < 6) {
      const BruteForce bf = brute_force_qp(H, g, E, tau.segment(2, 2), a.lower(), a.upper());
      ASSERT_TRUE(std::isfinite(bf.objective));
      const Eigen::VectorXd bf_err = tau - B * bf.f;
      const double ours = weighted_error(a, a.error(), {0, 1}), best = weighted_error(a, bf_err, {0, 1});
      EXPECT_LE(ours, best * (1 + 1e-6) + 1e-12) << trial;
    }
    // And never worse than pseudo-inverse + clipping on the high-priority rows.
    const Eigen::VectorXd pc = B * pseudo_inverse_clipped(a, tau);
    EXPECT_LE(weighted_error(a, a.error(), {2, 3}), weighted_error(a, tau - pc, {2, 3}) + 1e-18);
  }
  EXPECT_EQ(saturated, 60);
}

TEST_P(AllocationVehicles, FailedThrustersGetZeroAndTheRestDeliver) {
  ThrustAllocator a(GetParam().make().thruster_layout);
  std::mt19937 rng(3);
  for (Eigen::Index failed = 0; failed < a.num_thrusters(); ++failed) {
    a.reset_health();
    a.set_efficiency(failed, 0.0);
    EXPECT_EQ(a.lower()[failed], 0.0);
    EXPECT_EQ(a.upper()[failed], 0.0);
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd f0 = random_thrust(a, rng);  // within the reduced limits: failed one 0
      const Eigen::VectorXd tau = a.matrix() * f0;
      ASSERT_EQ(a.allocate(tau), AllocationStatus::kExact);
      EXPECT_EQ(a.thrust()[failed], 0.0);
      EXPECT_LE(a.error().cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, tau.cwiseAbs().maxCoeff()));
      const Eigen::VectorXd big = 3.0 * a.capacity();
      ASSERT_NE(a.allocate(big), AllocationStatus::kFailed);
      EXPECT_EQ(a.thrust()[failed], 0.0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Vehicles, AllocationVehicles,
                         ::testing::ValuesIn(test::kShippedVehicles), test::FileMemberParamName{});

TEST(Allocation, JiaolongLayoutGivesThePerDofBox) {
  ThrustAllocator a(test::jiaolong().thruster_layout);
  const auto e = attainable_axis_extents(a);
  const double box[4] = {3490, 870, 1750, 2790};
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(e[static_cast<std::size_t>(j)].upper, j == 3 ? 2792 : box[j], 1e-6 * box[j]) << j;
    EXPECT_NEAR(e[static_cast<std::size_t>(j)].lower, j == 3 ? -2792 : -box[j], 1e-6 * box[j]) << j;
    EXPECT_GE(e[static_cast<std::size_t>(j)].upper, box[j]);  // the box is inside on every axis
  }
}

/// Jiao-long, saturated with yaw held: surge and sway (level 2) share one weighted error
/// (e_X / 3490)^2 + (e_Y / 870)^2. With the stern at its limit, b N of bow thrust takes 3.2 b of
/// the yaw off the stern pair and gives 4 b more surge, so e_X = e0 - 4 b, e_Y = b, and the
/// optimum is b = 4 870^2 e0 / (3490^2 + 16 870^2).
double bow_share(double e0) { return 4 * 870.0 * 870.0 * e0 / (3490.0 * 3490.0 + 16 * 870.0 * 870.0); }

TEST(Allocation, JiaolongSurgeAndYawShareTheSternThrusters) {
  ThrustAllocator a(test::jiaolong().thruster_layout);
  // Full surge and 1000 N m of yaw: not attainable (the X-N slice is the diamond
  // |X|/3490 + |N|/2792 <= 1). Yaw (level 1) is held; without the bow, surge would get
  // 3490 (1 - 1000/2792) = 2240 N; e0 = 1250 N.
  ASSERT_EQ(a.allocate(wrench(3490, 0, 0, 1000)), AllocationStatus::kSaturated);
  const double b = bow_share(1250.0);  // 155.80 N
  EXPECT_NEAR(a.achieved()[3], 1000.0, 1e-6);
  EXPECT_NEAR(a.achieved()[0], 2240.0 + 4 * b, 1e-3);
  EXPECT_NEAR(a.achieved()[1], b, 1e-3);
  // Pseudo-inverse + clipping loses half the yaw moment instead: p = 1185 N is clipped to 872.5 N.
  const Eigen::VectorXd pc = a.matrix() * pseudo_inverse_clipped(a, wrench(3490, 0, 0, 1000));
  EXPECT_NEAR(pc[3], 500.0, 1e-6);
  EXPECT_NEAR(pc[0], 2865.0, 1e-6);
}

TEST(Allocation, JiaolongBowSwayWithYawAgainstIt) {
  ThrustAllocator a(test::jiaolong().thruster_layout);
  // Full bow sway makes 3.2 m x 870 N = 2784 N m of yaw; asking for -500 N m on top needs 3284 N m
  // from the stern (it has 2792). Yaw is held; sway drops to (2792 - 500) / 3.2 = 716.25 N.
  const Eigen::VectorXd tau = wrench(0, 870, 0, -500);
  ASSERT_EQ(a.allocate(tau), AllocationStatus::kSaturated);
  EXPECT_NEAR(a.achieved()[3], -500.0, 1e-6);
  EXPECT_NEAR(a.achieved()[1], (2792.0 - 500.0) / 3.2, 1e-4);
  // Pseudo-inverse + clipping keeps the sway and misses the yaw by 492 N m (it delivers -8 N m).
  const Eigen::VectorXd pc = a.matrix() * pseudo_inverse_clipped(a, tau);
  EXPECT_NEAR(pc[1], 870.0, 1e-6);
  EXPECT_NEAR(pc[3], 2784.0 - 2792.0, 1e-6);
  EXPECT_GT(std::abs(tau[3] - pc[3]), 490.0);
  // Pure bow sway is attainable (the stern cancels the 2784 N m): exact.
  ASSERT_EQ(a.allocate(wrench(0, 870, 0, 0)), AllocationStatus::kExact);
  EXPECT_NEAR(a.thrust()[6], 870.0, 1e-9);
}

TEST(Allocation, PseudoInverseClippingFailsOnAttainableWrenchesWithAsymmetricThrusters) {
  // BlueROV2 Heavy: 51.5 N forward, 40.2 N reverse. Surge 125 N is attainable (the forward-facing
  // pair pushes harder than the reverse pair: up to 0.7071 (2 x 51.5 + 2 x 40.2) = 129.7 N), but
  // the pseudo-inverse splits it equally (44.2 N each) and clipping the reverse pair to 40.2 N
  // loses 5.7 N of surge.
  ThrustAllocator a(test::bluerov2_heavy().thruster_layout);
  const Eigen::VectorXd tau = wrench(125, 0, 0, 0);
  ASSERT_EQ(a.allocate(tau), AllocationStatus::kExact);
  EXPECT_LE(a.error().cwiseAbs().maxCoeff(), 1e-9 * 125);
  const Eigen::VectorXd pc = a.matrix() * pseudo_inverse_clipped(a, tau);
  EXPECT_NEAR(tau[0] - pc[0], 125 - 0.70711 * (2 * 125 / (4 * 0.70711) + 2 * 40.2), 0.01);
  EXPECT_GT(tau[0] - pc[0], 5.0);
}

TEST(Allocation, OneSternThrusterLostKeepsYawAndTradesSurgeForSway) {
  ThrusterLayout layout = test::jiaolong().thruster_layout;
  ThrustAllocator a(layout);
  a.set_efficiency(*layout.index("stern_port_upper"), 0.0);
  // Port side: one thruster left, starboard: two. N = 0 needs equal port and starboard thrust, so
  // X <= 2 x 872.5 = 1745 N.
  ASSERT_EQ(a.allocate(wrench(1700, 0, 0, 0)), AllocationStatus::kExact);
  EXPECT_EQ(a.thrust()[0], 0.0);
  // 2000 N: yaw held at 0; the bow thruster lets the starboard pair push harder than the port
  // one (e0 = 2000 - 1745 = 255 N, see bow_share).
  ASSERT_EQ(a.allocate(wrench(2000, 0, 0, 0)), AllocationStatus::kSaturated);
  EXPECT_NEAR(a.achieved()[3], 0.0, 1e-6);
  EXPECT_NEAR(a.achieved()[0], 1745.0 + 4 * bow_share(255.0), 1e-3);
  EXPECT_NEAR(a.achieved()[1], bow_share(255.0), 1e-3);
  EXPECT_EQ(a.thrust()[0], 0.0);
  // A partly failed thruster (efficiency 0.5) delivers half of its command.
  a.reset_health();
  a.set_efficiency(0, 0.5);
  ASSERT_EQ(a.allocate(wrench(1000, 0, 0, 0)), AllocationStatus::kExact);
  double x = 0.0;
  for (int i = 0; i < 7; ++i) x += layout.matrix()(0, i) * (i == 0 ? 0.5 : 1.0) * a.thrust()[i];
  EXPECT_NEAR(x, 1000.0, 1e-6);
}

TEST(Allocation, RateLimitFromTheTimeConstant) {
  ThrustAllocator a(test::jiaolong().thruster_layout);
  const double dt = 0.05;
  const double rate = (872.5 + 872.5) / 0.3;  // full forward to full reverse within one time constant
  ASSERT_TRUE(a.set_previous(Eigen::VectorXd::Zero(7), dt));
  ASSERT_EQ(a.allocate(wrench(3490, 0, 0, 0)), AllocationStatus::kSaturated);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(a.thrust()[i], rate * dt, 1e-6);
  EXPECT_NEAR(a.achieved()[0], 4 * rate * dt, 1e-5);
  // Previous thrusts beyond the limits are clamped first; bad input is refused.
  EXPECT_FALSE(a.set_previous(Eigen::VectorXd::Zero(6), dt));
  EXPECT_FALSE(a.set_previous(Eigen::VectorXd::Zero(7), 0.0));
  a.clear_previous();
  ASSERT_EQ(a.allocate(wrench(3490, 0, 0, 0)), AllocationStatus::kExact);
  // An explicit rate_limit replaces the derived one.
  ThrusterLayout l = test::jiaolong().thruster_layout;
  for (Thruster& t : l.thrusters) t.rate_limit = 100.0;
  ThrustAllocator b(l);
  ASSERT_TRUE(b.set_previous(Eigen::VectorXd::Constant(7, 500.0), 1.0));
  ASSERT_EQ(b.allocate(wrench(0, 0, 0, 0)), AllocationStatus::kSaturated);
  EXPECT_NEAR(b.thrust()[0], 400.0, 1e-9);
}

TEST(Allocation, AllocatesNothingInTheLoop) {
  ThrusterLayout layout = test::jiaolong().thruster_layout;
  ThrustAllocator a(layout);
  const std::vector<Eigen::VectorXd> wrenches = {wrench(1000, 200, 300, 400), wrench(3490, 870, 1750, 2790),
                                                 wrench(0, 870, 0, -500), wrench(-5000, 0, 0, 0)};
  Eigen::VectorXd previous = Eigen::VectorXd::Zero(7);
  int exact = 0, saturated = 0;
  // Any allocation inside trips Eigen's assertion and aborts the test program.
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 40; ++k) {
    if (k == 20) a.set_efficiency(1, 0.0);
    if (k % 2 == 1) (void)a.set_previous(previous, 0.1);
    else a.clear_previous();
    const AllocationStatus s = a.allocate(wrenches[static_cast<std::size_t>(k) % wrenches.size()]);
    exact += s == AllocationStatus::kExact ? 1 : 0;
    saturated += s == AllocationStatus::kSaturated ? 1 : 0;
    previous = a.thrust();
    (void)a.reachable(wrenches[0]);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(exact, 0);
  EXPECT_GT(saturated, 0);
  EXPECT_EQ(exact + saturated, 40);
}

TEST(Allocation, BadInputFailsWithoutThrowing) {
  ThrustAllocator a(test::jiaolong().thruster_layout);
  EXPECT_EQ(a.allocate(Eigen::VectorXd::Zero(3)), AllocationStatus::kFailed);
  EXPECT_EQ(a.allocate(wrench(std::nan(""), 0, 0, 0)), AllocationStatus::kFailed);
  EXPECT_EQ(a.thrust().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(ThrustAllocator(ThrusterLayout{}), SettingError);
  EXPECT_THROW(ThrustAllocator(test::jiaolong().thruster_layout, std::vector<int>{0, 0}), SettingError);
  AllocationSettings s;
  s.priority[0] = 1.5;
  EXPECT_THROW(ThrustAllocator(test::jiaolong().thruster_layout, s), SettingError);
}

TEST(Allocation, SixRowsHoldRollAndPitchOnBlueRov) {
  // All six rows: BlueROV2 Heavy's 8 thrusters control roll and pitch too.
  ThrustAllocator a(test::bluerov2_heavy().thruster_layout, std::vector<int>{0, 1, 2, 3, 4, 5});
  Eigen::VectorXd tau(6);
  tau << 20, -10, 30, 1.5, -2.0, 3.0;
  ASSERT_EQ(a.allocate(tau), AllocationStatus::kExact);
  EXPECT_LE(a.error().cwiseAbs().maxCoeff(), 1e-9 * 30);
}

TEST(AttainableSet, BoundaryPointsAreReachableAndOnePercentOutsideAreNot) {
  for (const test::ShippedVehicle& vehicle : test::kShippedVehicles) {
    ThrustAllocator a(vehicle.make().thruster_layout);
    for (int other = 0; other < 3; ++other) {
      const AttainableSlice s = attainable_slice(a, other, 3, 48);
      ASSERT_EQ(s.boundary.size(), 48u);
      for (const Eigen::Vector2d& p : s.boundary) {
        Eigen::VectorXd w = Eigen::VectorXd::Zero(4);
        w[other] = p.x();
        w[3] = p.y();
        EXPECT_TRUE(a.reachable(w * (1 - 1e-9))) << vehicle.file << " " << p.transpose();
        EXPECT_FALSE(a.reachable(w * 1.01)) << vehicle.file << " " << p.transpose();
      }
    }
  }
}

TEST(AttainableSet, JiaolongSlicesHaveTheirClosedForms) {
  ThrustAllocator a(test::jiaolong().thruster_layout);
  // X-N: the diamond |X|/3490 + |N|/2792 = 1; Y-N: |Y| <= 870, |N - 3.2 Y| <= 2792; Z-N: the box.
  const AttainableSlice xn = attainable_slice(a, 0, 3, 72);
  for (const auto& p : xn.boundary) EXPECT_NEAR(std::abs(p.x()) / 3490 + std::abs(p.y()) / 2792, 1.0, 1e-9);
  const AttainableSlice yn = attainable_slice(a, 1, 3, 72);
  for (const auto& p : yn.boundary) {
    const double m = std::max(std::abs(p.x()) / 870, std::abs(p.y() - 3.2 * p.x()) / 2792);
    EXPECT_NEAR(m, 1.0, 1e-9) << p.transpose();
  }
  const AttainableSlice zn = attainable_slice(a, 2, 3, 72);
  for (const auto& p : zn.boundary) EXPECT_NEAR(std::max(std::abs(p.x()) / 1750, std::abs(p.y()) / 2792), 1.0, 1e-9);
}

}  // namespace
}  // namespace uuvmpc
