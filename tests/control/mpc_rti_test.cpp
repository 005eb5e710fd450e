// The nonlinear MPC's prediction (control/mpc_rti.hpp): the discrete map and its exact derivative.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <Eigen/QR>

#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc_rti.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.5;

struct Case {
  bool lag;
  int substeps;
};

class RtiMap : public ::testing::TestWithParam<Case> {};

/// A moving, turning state with thrust lagging its command and a slow force.
void moving_state(Vec12& z, Vec4& u, Vec4& d) {
  z.setZero();
  z.head<4>() << 1.1, -0.3, 0.25, 0.08;        // u v w r
  z.segment<4>(4) << 3.0, -2.0, 5.0, 0.7;      // xi eta zeta psi
  z.tail<4>() << 4000.0, -1500.0, 2500.0, 900.0;  // delivered thrust
  u << 6000.0, 1000.0, -2000.0, -1500.0;
  d << 300.0, -200.0, 150.0, 80.0;
}

TEST_P(RtiMap, DerivativeIsTheCentralDifferenceOfTheMap) {
  // S = d z+/d [z, u, d] against central differences of advance() itself: a wrong term of the
  // variational equations shows as an O(1) relative error, the differences' own is about 1e-8.
  const VehicleModel model(test::jiaolong());
  RtiSettings rs;
  rs.substeps = GetParam().substeps;
  const RtiPrediction rti(model, kTs, rs, 4, 2, 4, GetParam().lag);
  Vec12 z0;
  Vec4 u0, d0;
  moving_state(z0, u0, d0);
  if (!GetParam().lag) z0.tail<4>().setZero();  // (the estimator's T states without the lag)
  RtiPrediction::Sensitivity S;
  Vec12 z = z0;
  rti.advance(model, z, u0, d0, &S);
  Vec12 plain = z0;
  rti.advance(model, plain, u0, d0, nullptr);
  EXPECT_TRUE((plain.array() == z.array()).all()) << "the map with and without its derivative";
  // The structure RtiPrediction's condensing relies on, exactly: xi, eta, zeta enter nothing
  // (their columns are I's), and T+ depends on T alone among the states, as e I.
  EXPECT_TRUE((S.middleCols<3>(kXi).array() == Eigen::Matrix<double, 12, 12>::Identity().middleCols<3>(kXi).array()).all());
  EXPECT_TRUE((S.block<4, 8>(8, 0).isZero(0.0)));
  const Mat4 TT = S.block<4, 4>(8, 8);
  EXPECT_TRUE((TT.array() == (TT(0, 0) * Mat4::Identity()).array()).all());
  Eigen::Matrix<double, 20, 1> p0;
  p0 << z0, u0, d0;
  const Eigen::Matrix<double, 20, 1> scale = p0.cwiseAbs().cwiseMax(1.0);
  for (int j = 0; j < 20; ++j) {
    const double h = 1e-6 * scale[j];
    auto at = [&](double sign) {
      Eigen::Matrix<double, 20, 1> p = p0;
      p[j] += sign * h;
      Vec12 zz = p.head<12>();
      rti.advance(model, zz, p.segment<4>(12), p.tail<4>(), nullptr);
      return zz;
    };
    const Vec12 fd = (at(1.0) - at(-1.0)) / (2.0 * h);
    for (int i = 0; i < 12; ++i) {
      const double tol = 1e-6 * (std::abs(fd[i]) + 1e-3 * (1.0 + S.row(i).cwiseAbs().maxCoeff()));
      EXPECT_NEAR(S(i, j), fd[i], tol) << "row " << i << ", column " << j;
    }
  }
}

TEST_P(RtiMap, TheLagIsIntegratedExactly) {
  // T(Ts) = u + (T - u) exp(-Ts / tau) for a held command, whatever the substeps.
  const VehicleModel model(test::jiaolong());
  RtiSettings rs;
  rs.substeps = GetParam().substeps;
  const RtiPrediction rti(model, kTs, rs, 4, 2, 4, GetParam().lag);
  Vec12 z;
  Vec4 u, d;
  moving_state(z, u, d);
  const Vec4 T0 = z.tail<4>();
  rti.advance(model, z, u, d, nullptr);
  const double tau = model.vehicle().thrusters.time_constant;
  const Vec4 expected = GetParam().lag ? Vec4(u + (T0 - u) * std::exp(-kTs / tau)) : u;
  EXPECT_LE((z.tail<4>() - expected).cwiseAbs().maxCoeff(), 1e-9 * u.cwiseAbs().maxCoeff());
}

TEST_P(RtiMap, IsClassicalRk4OfTheModelAtEveryTurnRate) {
  // One sample against RK4 written here on VehicleModel::derivative (eqs. 3-4, no current) with
  // the library's sine and cosine at every stage, the slow force turned into body axes and the
  // lag's thrust at the stage times: the map takes the heading's sine and cosine once a step
  // and turns them by a series (|delta| <= 0.2 rad) or by the library (faster turns). At
  // r = 0.35 rad/s (delta = 0.175 rad) a coefficient of the series up to delta^7 off by 1 %
  // shows (checked by mutation; the higher terms are below what the tolerance sees, as they are
  // below what the map needs); rounding differs at about 1e-15.
  const VehicleModel model(test::jiaolong());
  const int substeps = GetParam().substeps;
  RtiSettings rs;
  rs.substeps = substeps;
  const RtiPrediction rti(model, kTs, rs, 4, 2, 4, GetParam().lag);
  const double tau = model.vehicle().thrusters.time_constant;
  for (double r : {0.0, 0.08, -0.35, 0.35, 1.2}) {
    Vec12 z0;
    Vec4 u, d;
    moving_state(z0, u, d);
    z0[kR] = r;
    if (!GetParam().lag) z0.tail<4>() = u;
    Vec12 z = z0;
    rti.advance(model, z, u, d, nullptr);
    // The reference: T(t) = u + (T0 - u) exp(-t / tau) (without the lag T = u).
    const double h = kTs / substeps;
    Vec8 x = z0.head<8>();
    Vec4 T = z0.tail<4>();
    const auto rate = [&](const Vec8& xs, double t) {
      const Vec4 Tt = GetParam().lag ? Vec4(u + (T - u) * std::exp(-t / tau)) : u;
      const double c = std::cos(xs[kPsi]), s = std::sin(xs[kPsi]);
      const Vec4 db(c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2], d[3]);
      return model.derivative(xs, Tt + db, Current::Zero());
    };
    for (int i = 0; i < substeps; ++i) {
      const Vec8 k1 = rate(x, 0.0);
      const Vec8 k2 = rate(x + 0.5 * h * k1, 0.5 * h);
      const Vec8 k3 = rate(x + 0.5 * h * k2, 0.5 * h);
      const Vec8 k4 = rate(x + h * k3, h);
      x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      if (GetParam().lag) T = u + (T - u) * std::exp(-h / tau);
    }
    for (int i = 0; i < 8; ++i) {
      EXPECT_NEAR(z[i], x[i], 1e-12 * (1.0 + std::abs(x[i] - z0[i]))) << "state " << i << ", r = " << r;
    }
  }
}

/// Np = 12, Nc = 3 along a turning plan with the moving state; nu = 4 (G = I) or 7 (a thruster
/// layout's G, 4 x 7).
struct Plan {
  int nu;
  Vec16 z0;
  Eigen::VectorXd v_prev, dU;
  MpcPrediction::InputMatrix G;
};
Plan turning_plan(int nu) {
  Plan p;
  p.nu = nu;
  Vec12 z;
  Vec4 u, d;
  moving_state(z, u, d);
  p.z0 << z, d;
  p.G = MpcPrediction::InputMatrix::Zero(kDof, nu);
  if (nu == 4) {
    p.G.setIdentity();
  } else {
    for (int j = 0; j < nu; ++j) p.G.col(j) << std::cos(0.7 * j), std::sin(0.7 * j), (j % 2 ? 1.0 : -1.0), 2.0 - 0.5 * j;
  }
  const Eigen::VectorXd v = p.G.completeOrthogonalDecomposition().solve(u);
  p.v_prev = v;
  p.dU = Eigen::VectorXd::Zero(3 * nu);
  for (int j = 0; j < 3 * nu; ++j) p.dU[j] = 400.0 * std::sin(1.3 * j + 0.4);
  return p;
}

TEST_P(RtiMap, PhiAndGammaAreTheCentralDifferencesOfTheRollOut) {
  // Phi = dY/dU and Gamma = dY/dz0 (free_response) against central differences of roll_out():
  // the condensing's structure (the lag's closed form, the held input, the moves that have not
  // reached a sample) is checked as a whole, for a square and a wide input matrix.
  const VehicleModel model(test::jiaolong());
  RtiSettings rs;
  rs.substeps = GetParam().substeps;
  for (int nu : {4, 7}) {
    Plan plan = turning_plan(nu);
    if (!GetParam().lag) plan.z0.segment<4>(8).setZero();
    const int np = 12, nc = 3, n = nu * nc;
    RtiPrediction rti(model, kTs, rs, np, nc, nu, GetParam().lag);
    MpcPrediction p(np, nc, 12, nu);
    ASSERT_TRUE(rti.linearise(model, plan.z0, plan.v_prev, plan.dU, plan.G, p));
    EXPECT_EQ(rti.renewed_samples(), np);
    const Eigen::MatrixXd Phi = p.Phi().leftCols(n);
    Eigen::VectorXd Yp(kDof * np), Ym(kDof * np);
    for (int j = 0; j < n; ++j) {
      const double h = 1.0;  // N: the outputs are smooth on this scale (moves of hundreds of N)
      Eigen::VectorXd a = plan.dU, b = plan.dU;
      a[j] += h;
      b[j] -= h;
      ASSERT_TRUE(rti.roll_out(model, plan.z0, plan.v_prev, a, plan.G, Yp));
      ASSERT_TRUE(rti.roll_out(model, plan.z0, plan.v_prev, b, plan.G, Ym));
      const Eigen::VectorXd fd = (Yp - Ym) / (2.0 * h);
      EXPECT_LE((Phi.col(j) - fd).cwiseAbs().maxCoeff(), 1e-6 * (1e-3 + Phi.col(j).cwiseAbs().maxCoeff()))
          << "nu " << nu << ", move column " << j;
    }
    Eigen::VectorXd f0(kDof * np), f1(kDof * np);
    rti.free_response(p, Vec16::Zero(), f0);
    const Vec16 scale = (Vec16() << Vec12::Constant(1e-4), Vec4::Constant(1.0)).finished();
    for (int k = 0; k < 16; ++k) {
      if (!GetParam().lag && k >= 8 && k < 12) continue;  // (no delivered-thrust state without the lag)
      const double h = scale[k];
      Vec16 a = plan.z0, b = plan.z0, dz = Vec16::Zero();
      a[k] += h;
      b[k] -= h;
      dz[k] = h;
      ASSERT_TRUE(rti.roll_out(model, a, plan.v_prev, plan.dU, plan.G, Yp));
      ASSERT_TRUE(rti.roll_out(model, b, plan.v_prev, plan.dU, plan.G, Ym));
      rti.free_response(p, dz, f1);
      const Eigen::VectorXd gamma = (f1 - f0) / h, fd = (Yp - Ym) / (2.0 * h);
      EXPECT_LE((gamma - fd).cwiseAbs().maxCoeff(), 1e-5 * (1e-6 + gamma.cwiseAbs().maxCoeff()))
          << "nu " << nu << ", start entry " << k;
    }
  }
}

TEST(RtiKeep, KeepsWhatIsWithinTheToleranceAndOnlyThat) {
  // linearise() with relinearise_tolerance: the same plan keeps every sample's sensitivities
  // and Phi bit for bit; the plan one sample on (the real-time iteration's shift) keeps them
  // one index on, and its Phi is the fresh one bit for bit (the same states, the same
  // tangents); a start far off takes every sample anew. The outputs are always the nonlinear
  // roll-out's.
  const VehicleModel model(test::jiaolong());
  const RtiSettings rs;
  const int np = 12, nc = 3, nu = 4;
  const Plan plan = turning_plan(nu);
  const double tol = 1e-4;
  RtiPrediction rti(model, kTs, rs, np, nc, nu, true);
  MpcPrediction p(np, nc, 12, nu);
  ASSERT_TRUE(rti.linearise(model, plan.z0, plan.v_prev, plan.dU, plan.G, p, tol));
  EXPECT_EQ(rti.renewed_samples(), np) << "nothing to keep yet";
  const Eigen::MatrixXd Phi0 = p.Phi();
  const Eigen::VectorXd Y0 = rti.outputs();

  ASSERT_TRUE(rti.linearise(model, plan.z0, plan.v_prev, plan.dU, plan.G, p, tol));
  EXPECT_EQ(rti.renewed_samples(), 0);
  EXPECT_TRUE(rti.kept_phi());
  EXPECT_TRUE((p.Phi().array() == Phi0.array()).all());
  EXPECT_TRUE((rti.outputs().array() == Y0.array()).all());

  // A start within the tolerance: kept, and the outputs are the new roll-out's.
  Vec16 near = plan.z0;
  near[0] += 1e-6;
  ASSERT_TRUE(rti.linearise(model, near, plan.v_prev, plan.dU, plan.G, p, tol));
  EXPECT_TRUE(rti.kept_phi());
  Eigen::VectorXd Y(kDof * np);
  ASSERT_TRUE(rti.roll_out(model, near, plan.v_prev, plan.dU, plan.G, Y));
  EXPECT_TRUE((rti.outputs().array() == Y.array()).all());

  // The plan one sample on: its start is the roll-out's state after a sample, its inputs the
  // same from there (v_prev + dU_0, the moves shifted, the last 0).
  const Eigen::VectorXd v1 = plan.v_prev + plan.dU.head(nu);
  Vec12 z1 = plan.z0.head<12>();
  rti.advance(model, z1, plan.G.lazyProduct(v1), plan.z0.tail<4>(), nullptr);
  Vec16 start1;
  start1 << z1, plan.z0.tail<4>();
  Eigen::VectorXd dU1 = Eigen::VectorXd::Zero(nc * nu);
  dU1.head((nc - 1) * nu) = plan.dU.tail((nc - 1) * nu);
  ASSERT_TRUE(rti.linearise(model, plan.z0, plan.v_prev, plan.dU, plan.G, p, 0.0));  // back to the plan's own
  ASSERT_TRUE(rti.linearise(model, start1, v1, dU1, plan.G, p, tol));
  EXPECT_FALSE(rti.kept_phi());
  EXPECT_LE(rti.renewed_samples(), 1) << "only the last sample has no earlier one";
  RtiPrediction fresh(model, kTs, rs, np, nc, nu, true);
  MpcPrediction pf(np, nc, 12, nu);
  ASSERT_TRUE(fresh.linearise(model, start1, v1, dU1, plan.G, pf));
  EXPECT_TRUE((p.Phi().array() == pf.Phi().array()).all());
  EXPECT_TRUE((rti.outputs().array() == fresh.outputs().array()).all());

  // Far off: every sample anew, and then the same as a fresh linearisation.
  Vec16 far = plan.z0;
  far[0] += 0.2;
  ASSERT_TRUE(rti.linearise(model, far, plan.v_prev, plan.dU, plan.G, p, tol));
  EXPECT_EQ(rti.renewed_samples(), np);
  ASSERT_TRUE(fresh.linearise(model, far, plan.v_prev, plan.dU, plan.G, pf));
  EXPECT_TRUE((p.Phi().array() == pf.Phi().array()).all());

  // Within the tolerance the kept Phi is the fresh one to first order in the change.
  Vec16 close = far;
  close[1] += 1e-7;
  ASSERT_TRUE(rti.linearise(model, close, plan.v_prev, plan.dU, plan.G, p, tol));
  EXPECT_TRUE(rti.kept_phi());
  ASSERT_TRUE(fresh.linearise(model, close, plan.v_prev, plan.dU, plan.G, pf));
  EXPECT_LE((p.Phi() - pf.Phi()).cwiseAbs().maxCoeff(), 1e-5 * pf.Phi().cwiseAbs().maxCoeff());
  EXPECT_GT((p.Phi() - pf.Phi()).cwiseAbs().maxCoeff(), 0.0) << "(kept, not taken anew)";

  // Another vehicle (or forget()) keeps nothing.
  rti.forget();
  ASSERT_TRUE(rti.linearise(model, close, plan.v_prev, plan.dU, plan.G, p, tol));
  EXPECT_EQ(rti.renewed_samples(), np);
}

INSTANTIATE_TEST_SUITE_P(Cases, RtiMap,
                         ::testing::Values(Case{true, 1}, Case{true, 3}, Case{false, 1}, Case{false, 2}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.lag ? "Lag" : "NoLag") + std::to_string(i.param.substeps);
                         });

}  // namespace
}  // namespace uuvmpc
