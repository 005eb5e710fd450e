#pragma once
// A 6-DOF truth model of a vehicle (surge, sway, heave, roll, pitch, yaw) for the plant: the
// controllers keep the 4-DOF model (dynamics.hpp) and give the 4-DOF generalised thrust
// [X Y Z N]; the thrusters make no roll or pitch moment (K = M = 0).
//
// State X6 = [nu; eta], nu = [u v w p q r] (body frame), eta = [xi eta zeta phi theta psi] (earth
// frame, zeta down; z-y-x Euler angles). Body origin at the centre of buoyancy (CB); the centre
// of gravity is r_g = [0, 0, zG] below it. With M = M_RB + M_A (Fossen 2011, chs. 3 and 6):
//
//   M nu' = -C_RB(nu) nu - C_A(nu_r) nu_r + f_D(nu_r) + g(eta) + tau + M_A [nu_c'; 0]
//   eta'  = J(eta) nu,  J = diag(R(phi, theta, psi), T(phi, theta))          (paper eqs. 1-2)
//
//   M_RB  = [m I, -m S(r_g); m S(r_g), diag(Ix, Iy, Iz)]      (inertias about the CB, as given)
//   M_A   = -[Xudot 0 0 0 0 0; 0 Yvdot 0 0 0 Yrdot; 0 0 Zwdot 0 0 0; 0 0 0 Kpdot 0 0;
//             0 0 0 0 Mqdot 0; 0 Nvdot 0 0 0 Nrdot]
//   C(nu) of a symmetric M = [M11 M12; M21 M22] (Fossen 2011, Theorem 3.2; C_A likewise from M_A, ch. 6):
//          C(nu) = [0, -S(a); -S(a), -S(b)],  a = M11 nu1 + M12 nu2,  b = M21 nu1 + M22 nu2,
//          so -C(nu) nu = [a x nu2; a x nu1 + b x nu2]. C_RB uses M_RB; C_A uses M_A and is included
//          only when the vehicle's munk_moment is on (as in the 4-DOF model, whose Munk terms are
//          its p = q = 0 reduction).
//   f_D   = the 4-DOF damping and cross terms of eq. 4 (dynamics.hpp) on [u_r v_r w_r r] in X Y Z N,
//          and K = Kp p + Kpp p|p|, M = Mq q + Mqq q|q| (current: irrotational, no angular part)
//   g     = the restoring forces on the vehicle (Fossen 2011, ch. 4, a submerged vehicle, whose g(eta)
//          stands on the left-hand side) with r_b = 0, r_g = [0 0 zG], W = m g0:
//          [-(W-B) s_th, (W-B) c_th s_ph, (W-B) c_th c_ph, -zG W c_th s_ph, -zG W s_th, 0]
//          (a submerged body: the metacentric heights are GM_T = GM_L = zG)
//   nu_r  = nu - [R^T v_c; 0], v_c the earth-frame current; nu_c' = nu_c x omega (constant v_c).
//
// With phi = theta = p = q = 0 and zG = 0 nothing excites roll or pitch and the surge, sway, heave
// and yaw equations are exactly those of the 4-DOF model (tests/model/six_dof_test.cpp).
#include <Eigen/Core>

#include "uuvmpc/model/dynamics.hpp"

namespace uuvmpc {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Index of each state in X6.
enum SixDofIndex : int {
  k6U = 0, k6V = 1, k6W = 2, k6P = 3, k6Q = 4, k6R = 5,
  k6Xi = 6, k6Eta = 7, k6Zeta = 8, k6Phi = 9, k6Theta = 10, k6Psi = 11
};

/// Standard gravity, m/s^2 (the weight W = m g0 of the restoring moments).
inline constexpr double kGravity = 9.80665;

class SixDofModel {
 public:
  /// Throws SettingError ("body.Ix": the 6-DOF model needs Ix, Iy > 0) or the errors of
  /// VehicleModel; std::invalid_argument if the 6x6 mass matrix is not positive definite.
  explicit SixDofModel(Vehicle vehicle);

  [[nodiscard]] const Vehicle& vehicle() const noexcept { return model4_.vehicle(); }
  /// The 4-DOF model of the same vehicle (its damping terms are shared).
  [[nodiscard]] const VehicleModel& model4() const noexcept { return model4_; }
  [[nodiscard]] const Mat6& mass_matrix() const noexcept { return M_; }
  [[nodiscard]] const Mat6& rigid_body_mass_matrix() const noexcept { return M_RB_; }
  [[nodiscard]] const Mat6& added_mass_matrix() const noexcept { return M_A_; }
  /// Weight W = m g0, N.
  [[nodiscard]] double weight() const noexcept { return vehicle().mass * kGravity; }

  /// -C_RB(nu) nu, the rigid-body Coriolis and centripetal forces on the vehicle.
  [[nodiscard]] Vec6 rigid_body_coriolis(const Vec6& nu) const noexcept;
  /// -C_A(nu_r) nu_r, the added-mass Coriolis forces (whatever munk_moment says).
  [[nodiscard]] Vec6 added_mass_coriolis(const Vec6& nu_r) const noexcept;
  /// f_D(nu_r): damping and the cross terms of eq. 4 (no added-mass terms).
  [[nodiscard]] Vec6 damping_forces(const Vec6& nu_r) const noexcept;
  /// g(eta): net buoyancy and the restoring moments on the vehicle at (phi, theta).
  [[nodiscard]] Vec6 restoring_forces(double phi, double theta) const noexcept;

  /// X6' = f(X6, tau) with tau = [X Y Z N] (no roll or pitch moment), optional ocean current.
  [[nodiscard]] Vec12 derivative(const Vec12& x, const Vec4& tau,
                                 const Current& current = Current::Zero()) const noexcept;
  /// The same with the full wrench tau = [X Y Z K M N] (e.g. B f of a thruster layout, whose
  /// roll and pitch moments act too; model/thrusters.hpp).
  [[nodiscard]] Vec12 derivative_wrench(const Vec12& x, const Vec6& wrench,
                                        const Current& current = Current::Zero()) const noexcept;

  /// Kinetic energy 1/2 nu^T M nu, J.
  [[nodiscard]] double kinetic_energy(const Vec6& nu) const noexcept { return 0.5 * nu.dot(M_ * nu); }
  /// Potential energy of gravity and buoyancy, -(W-B) zeta - W zG cos(phi) cos(theta) (+ const), J.
  [[nodiscard]] double potential_energy(const Vec12& x) const noexcept;

  /// [u v w r xi eta zeta psi] of a 6-DOF state (the 4-DOF controllers' view).
  [[nodiscard]] static Vec8 to_4dof(const Vec12& x) noexcept;
  /// The 6-DOF state with phi = theta = p = q = 0.
  [[nodiscard]] static Vec12 from_4dof(const Vec8& x) noexcept;

 private:
  /// [a x nu2; a x nu1 + b x nu2] for the symmetric matrix M (Fossen 2011, Theorem 3.2).
  [[nodiscard]] static Vec6 coriolis(const Mat6& M, const Vec6& nu) noexcept;

  VehicleModel model4_;
  Mat6 M_RB_, M_A_, M_, M_inv_;
};

}  // namespace uuvmpc
