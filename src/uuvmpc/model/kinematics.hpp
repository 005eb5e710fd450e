#pragma once
// Kinematics of the paper, eqs. 1-3. Earth frame E-xi eta zeta with zeta positive down; body frame
// at the centre of buoyancy. Angles in radians.
#include <cmath>
#include <numbers>

#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

/// Eq. 1: rotation R(phi, theta, psi) (z-y-x Euler angles) taking body velocities [u v w] to earth
/// position rates [xi' eta' zeta'].
inline Mat3 rotation_body_to_earth(double phi, double theta, double psi) noexcept {
  const double cf = std::cos(phi), sf = std::sin(phi);
  const double ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(psi), sp = std::sin(psi);
  Mat3 R;
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,
       sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,
       -st, ct * sf, ct * cf;
  return R;
}

/// Eq. 2: T(phi, theta) taking body rates [p q r] to Euler angle rates [phi' theta' psi'].
/// Singular at theta = +-pi/2 (sec theta): the 4-DOF model never gets there (theta = 0).
inline Mat3 euler_rate_matrix(double phi, double theta) noexcept {
  const double cf = std::cos(phi), sf = std::sin(phi);
  const double ct = std::cos(theta), tt = std::tan(theta);
  Mat3 T;
  T << 1.0, sf * tt, cf * tt,
       0.0, cf, -sf,
       0.0, sf / ct, cf / ct;
  return T;
}

/// Eq. 3 / the R1(psi) block of eq. 5: the 4-DOF reduction of eqs. 1-2 with phi = theta = 0,
/// [xi' eta' zeta' psi'] = R1(psi) [u v w r].
inline Mat4 rotation_4dof(double psi) noexcept {
  const double c = std::cos(psi), s = std::sin(psi);
  Mat4 R1;
  R1 << c, -s, 0, 0,
        s, c, 0, 0,
        0, 0, 1, 0,
        0, 0, 0, 1;
  return R1;
}

/// Wraps an angle to (-pi, pi]; used for heading errors.
inline double wrap_angle(double a) noexcept {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

}  // namespace uuvmpc
