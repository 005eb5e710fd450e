// The 6-DOF truth model (model/six_dof.hpp): its reduction to the 4-DOF model, the skew symmetry
// of the Coriolis terms, energy, and the restoring moments.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "support/vehicles.hpp"
#include "uuvmpc/model/kinematics.hpp"
#include "uuvmpc/model/six_dof.hpp"

namespace uuvmpc {
namespace {

// Every optional term of eq. 4 non-zero, sway-yaw added-mass coupling, the Munk terms on.
Vehicle fully_coupled() {
  Vehicle v = test::fully_coupled_jiaolong();
  v.hydro.Zwdot = -30000.0;  // Yvdot != Zwdot: the Munk roll moment (Zwdot - Yvdot) v w is not zero
  return v;
}

Vec12 random_state(std::mt19937& rng, bool roll_pitch) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Vec12 x = Vec12::Zero();
  for (int i = 0; i < 3; ++i) x[i] = U(rng);
  x[k6R] = 0.2 * U(rng);
  for (int i = k6Xi; i <= k6Zeta; ++i) x[i] = 50.0 * U(rng);
  x[k6Psi] = 4.0 * U(rng);
  if (roll_pitch) {
    x[k6P] = 0.1 * U(rng);
    x[k6Q] = 0.1 * U(rng);
    x[k6Phi] = 0.5 * U(rng);
    x[k6Theta] = 0.5 * U(rng);
  }
  return x;
}

TEST(SixDof, JiaolongHasRollAndPitchData) {
  const Vehicle v = test::jiaolong();
  EXPECT_GT(v.Ix, 0.0);
  EXPECT_GT(v.Iy, 0.0);
  EXPECT_GT(v.zG, 0.0);
  EXPECT_NO_THROW(SixDofModel{v});
}

TEST(SixDof, NeedsRollAndPitchInertias) {
  Vehicle v = test::jiaolong();
  v.Ix = 0.0;
  try {
    SixDofModel m(v);
    FAIL() << "no error";
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "body.Ix");
  }
}

// Without roll and pitch (phi = theta = p = q = 0, zG = 0) the surge, sway, heave and yaw
// equations are the 4-DOF model's, term for term, and nothing drives roll or pitch (Munk off).
TEST(SixDof, ReducesToTheFourDofModelWithoutRollAndPitch) {
  for (bool munk : {false, true}) {
    Vehicle v = fully_coupled();
    v.zG = 0.0;
    v.munk_moment = munk;
    const SixDofModel six(v);
    const VehicleModel& four = six.model4();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int trial = 0; trial < 200; ++trial) {
      const Vec12 x = random_state(rng, false);
      const Vec4 tau(3000 * U(rng), 800 * U(rng), 1700 * U(rng), 2700 * U(rng));
      const Current c(0.3 * U(rng), 0.3 * U(rng), 0.1 * U(rng));
      const Vec12 d6 = six.derivative(x, tau, c);
      const Vec8 d4 = four.derivative(SixDofModel::to_4dof(x), tau, c);
      const Vec8 d6as4 = SixDofModel::to_4dof(d6);
      for (int i = 0; i < 8; ++i) {
        EXPECT_NEAR(d6as4[i], d4[i], 1e-12 * (1.0 + std::abs(d4[i]))) << "munk " << munk << " state " << i;
      }
      EXPECT_EQ(d6[k6Phi], 0.0);
      EXPECT_EQ(d6[k6Theta], 0.0);
      if (!munk) {  // zero but for the round-off of the 6x6 inverse (~1e-17)
        EXPECT_LE(std::abs(d6[k6P]), 1e-14);
        EXPECT_LE(std::abs(d6[k6Q]), 1e-14);
      }
    }
  }
}

// -C(nu) nu does no work: nu^T (-C_RB(nu) nu) = 0 and the same for C_A (Fossen 2011, eq. 3.46
// gives a skew-symmetric C for a symmetric M).
TEST(SixDof, CoriolisTermsDoNoWork) {
  Vehicle v = fully_coupled();
  v.zG = 0.2;
  const SixDofModel six(v);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec6 nu = random_state(rng, true).head<6>();
    const double scale = nu.squaredNorm() * six.mass_matrix().norm() * nu.norm();
    EXPECT_NEAR(nu.dot(six.rigid_body_coriolis(nu)), 0.0, 1e-13 * scale);
    EXPECT_NEAR(nu.dot(six.added_mass_coriolis(nu)), 0.0, 1e-13 * scale);
  }
}

// With the damping removed and no thrust or current, kinetic + potential energy is conserved by
// the dynamics (dE/dt = 0 at any state); with damping it decreases.
TEST(SixDof, EnergyRateIsThePowerOfTheDamping) {
  Vehicle v = fully_coupled();
  v.zG = 0.2;
  v.net_buoyancy = 300.0;
  const SixDofModel six(v);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec12 x = random_state(rng, true);
    const Vec12 d = six.derivative(x, Vec4::Zero());
    // dE/dt = nu^T M nu' + grad U . eta'
    const Vec6 nu = x.head<6>();
    const double dT = nu.dot(six.mass_matrix() * d.head<6>());
    const double W = six.weight(), zG = v.zG, phi = x[k6Phi], th = x[k6Theta];
    const double dU = -v.net_buoyancy * d[k6Zeta] + W * zG * (std::sin(phi) * std::cos(th) * d[k6Phi] +
                                                               std::cos(phi) * std::sin(th) * d[k6Theta]);
    const Vec6 damping_power_terms = six.damping_forces(nu);
    const double P_damping = nu.dot(damping_power_terms);
    const double scale = std::abs(dT) + std::abs(dU) + std::abs(P_damping) + 1.0;
    EXPECT_NEAR(dT + dU, P_damping, 1e-10 * scale) << trial;
  }
}

// Jiao-long's damping (no cross terms) only dissipates, in every DOF.
TEST(SixDof, JiaolongDampingDissipates) {
  const SixDofModel six(test::jiaolong());
  std::mt19937 rng(9);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec6 nu = random_state(rng, true).head<6>();
    const Vec6 f = six.damping_forces(nu);
    for (int i = 0; i < 6; ++i) EXPECT_LE(f[i] * nu[i], 0.0) << "dof " << i;
    EXPECT_LT(nu.dot(f), 0.0);
  }
}

// The restoring moments: W zG sin(phi) in roll, W zG sin(theta) in pitch, opposing the angle, and
// the net buoyancy along the earth's vertical seen in the body frame.
TEST(SixDof, RestoringForcesAreGravityAndBuoyancyInTheBodyFrame) {
  Vehicle v = test::jiaolong();
  v.net_buoyancy = 250.0;
  const SixDofModel six(v);
  const double W = v.mass * kGravity;
  for (double phi : {-0.4, 0.0, 0.3}) {
    for (double theta : {-0.2, 0.0, 0.5}) {
      const Vec6 g = six.restoring_forces(phi, theta);
      const Vec3 down_in_body = rotation_body_to_earth(phi, theta, 0.7).transpose() * Vec3(0, 0, 1);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(g[i], v.net_buoyancy * down_in_body[i], 1e-9 * W);
      // moment of the weight at r_g = [0 0 zG]: r_g x (W down_in_body)
      const Vec3 moment = Vec3(0, 0, v.zG).cross(W * down_in_body);
      EXPECT_NEAR(g[3], moment[0], 1e-9 * W);
      EXPECT_NEAR(g[4], moment[1], 1e-9 * W);
      EXPECT_EQ(g[5], 0.0);
      if (phi != 0.0) {
        EXPECT_LT(g[3] * phi, 0.0);
      }
      if (theta != 0.0) {
        EXPECT_LT(g[4] * theta, 0.0);
      }
    }
  }
}

}  // namespace
}  // namespace uuvmpc
