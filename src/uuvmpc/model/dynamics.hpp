#pragma once
// The 4-DOF nonlinear dynamics of HOV Jiao-long (paper eq. 4, as read in docs/equations.md,
// eq. 4) and its quasi-LPV state-space form (paper eq. 5; docs/equations.md, eq. 5).
//
// With nu = [u v w r], the dynamics are   M nu' = f_RB(nu) + f_H(nu_r) + g + tau,  where
//   M     = [m-Xu'   0      0      0    ]      general 4x4 mass matrix (rigid body + added mass);
//           [0       m-Yv'  0     -Yr'  ]      the sway/yaw coupling Yrdot = Nvdot keeps M
//           [0       0      m-Zw'  0    ]      symmetric; it must be positive definite.
//           [0      -Nv'    0      Iz-Nr']
//   f_RB  = [m v r, -m u r, 0, 0]              rigid-body Coriolis (origin at the centre of buoyancy)
//   f_H   = hydrodynamic terms of eq. 4 evaluated on the velocity relative to the water, nu_r:
//     X: Xrr r^2 + Xvr v r + Xuu u|u| + Xvv v^2 + Xww w^2 + Xu u
//     Y: Yur u r + Yrr r|r| + Yuv u v + Yvv v s + Yvw v w + Yv v            (s = sqrt(v^2+w^2))
//     Z: Zrr r^2 + Zvr v r + Zuw u w + Zuaw u|w| + Zww w s + Zvv v^2 + Zw w
//     N: Nrr r|r| + Nur u r + Nuv u v + Nvv v s + Nvw v w + Nr r
//     and, only when munk_moment is on, the added-mass Coriolis -C_A(nu_r) nu_r:
//     X: -(Yvdot v + Yrdot r) r,  Y: Xudot u r,  N: (Yvdot - Xudot) u v + Yrdot u r   (Munk moment).
//     These conserve kinetic energy as a set, so they are switched on together.
//   g     = [0, 0, W-B, 0]                     net buoyancy (heavy = +, i.e. sinking, zeta down)
//   nu_r  = nu - nu_c, nu_c the body-frame view of an earth-fixed, irrotational ocean current; the
//           added mass also feels its rotation in the body frame (M_A nu_c').
// The "u^2" of the scanned paper is read as u|u| so that drag always opposes motion.
//
// The quasi-LPV form (eq. 5) writes f_RB + f_H = D(nu) nu exactly (not a Jacobian); then
//   X' = [A(x) 0; R1(psi) 0] X + B U + d,  A(x) = M^-1 D(nu), B = [M^-1; 0], d = [M^-1 g; 0].
// With no sway/yaw coupling M is diagonal and B is the paper's diag(1/(m-Xu'), ...).
#include "uuvmpc/model/types.hpp"
#include "uuvmpc/model/vehicle.hpp"

namespace uuvmpc {

/// Ocean current: earth-frame velocity [xi' eta' zeta'] of the water, m/s.
using Current = Vec3;

/// The matrices of the quasi-LPV form at one state.
struct LpvModel {
  Mat8 A = Mat8::Zero();   ///< [A(x) 0; R1(psi) 0]
  Mat84 B = Mat84::Zero(); ///< [M^-1; 0]
  Vec8 d = Vec8::Zero();   ///< [M^-1 g; 0], constant affine term (net buoyancy)
};

class VehicleModel {
 public:
  /// Throws SettingError (a std::invalid_argument) for a field out of its range (Vehicle::validate)
  /// and std::invalid_argument if the mass matrix is not symmetric positive definite.
  explicit VehicleModel(Vehicle vehicle);

  [[nodiscard]] const Vehicle& vehicle() const noexcept { return vehicle_; }
  [[nodiscard]] const Mat4& mass_matrix() const noexcept { return M_; }
  [[nodiscard]] const Mat4& mass_matrix_inverse() const noexcept { return M_inv_; }
  /// Added-mass part M_A of the mass matrix.
  [[nodiscard]] const Mat4& added_mass_matrix() const noexcept { return M_A_; }

  /// f_RB(nu): rigid-body Coriolis forces.
  [[nodiscard]] Vec4 rigid_body_coriolis(const Vec4& nu) const noexcept;
  /// f_H(nu_r): hydrodynamic forces on the relative velocity (damping, cross terms, Munk).
  [[nodiscard]] Vec4 hydrodynamic_forces(const Vec4& nu_r) const noexcept;
  /// The damping and cross terms of eq. 4 on nu_r, without the Munk (added-mass Coriolis) terms.
  [[nodiscard]] Vec4 damping_forces(const Vec4& nu_r) const noexcept;
  /// g: constant restoring force from net buoyancy.
  [[nodiscard]] Vec4 restoring_forces() const noexcept;

  /// Full nonlinear right-hand side X' = f(X, U) (eqs. 3-4), with an optional ocean current.
  [[nodiscard]] Vec8 derivative(const Vec8& x, const Vec4& tau,
                                const Current& current = Current::Zero()) const noexcept;

  /// D(nu) with D(nu) nu = f_RB(nu) + f_H(nu) exactly (no current).
  [[nodiscard]] Mat4 damping_factorisation(const Vec4& nu) const noexcept;
  /// Eq. 5 at state x: A(x), B, d such that A x + B U + d = f(x, U) (no current).
  void lpv(const Vec8& x, LpvModel& out) const noexcept;
  /// The Jacobian d(f_RB + f_H)/d nu of the body forces of eq. 4 (no current), for the nonlinear
  /// MPC's sensitivities (control/mpc_rti.hpp). The terms in |u|, |r|, |w| and s = sqrt(v^2+w^2)
  /// are differentiated where they are smooth and by their one-sided limit 0 at the kink
  /// (d(v s)/dv = s + v^2/s -> 0 as s -> 0; d(u|w|)/dw = u sign(w), sign(0) = 0).
  [[nodiscard]] Mat4 force_jacobian(const Vec4& nu) const noexcept;

  /// Kinetic energy 1/2 nu^T M nu (rigid body + added mass), J.
  [[nodiscard]] double kinetic_energy(const Vec4& nu) const noexcept;

  /// Body-frame current velocity [u_c v_c w_c 0] at heading psi.
  [[nodiscard]] static Vec4 body_current(const Current& current, double psi) noexcept;

 private:
  /// D_H(nu) with D_H(nu) nu = f_H(nu); without the Munk terms when with_munk is false.
  [[nodiscard]] Mat4 hydrodynamic_factorisation(const Vec4& nu, bool with_munk = true) const noexcept;

  Vehicle vehicle_;
  Mat4 M_, M_inv_, M_A_;
};

}  // namespace uuvmpc
