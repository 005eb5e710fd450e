#include "uuvmpc/model/six_dof.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {
namespace {

Vehicle checked_for_six_dof(Vehicle v) {
  const SettingsValidator body("body");
  if (!(v.Ix > 0.0)) body.fail("Ix", "the 6-DOF plant needs the roll inertia: must be > 0 (got " + std::to_string(v.Ix) + ")");
  if (!(v.Iy > 0.0)) body.fail("Iy", "the 6-DOF plant needs the pitch inertia: must be > 0 (got " + std::to_string(v.Iy) + ")");
  return v;
}

}  // namespace

SixDofModel::SixDofModel(Vehicle vehicle) : model4_(checked_for_six_dof(std::move(vehicle))) {
  const Vehicle& v = model4_.vehicle();
  const HydroCoefficients& h = v.hydro;
  const double m = v.mass, mz = m * v.zG;
  // M_RB about the CB with r_g = [0 0 zG]: [m I, -m S(r_g); m S(r_g), I_o].
  M_RB_.setZero();
  M_RB_.diagonal() << m, m, m, v.Ix, v.Iy, v.Iz;
  M_RB_(k6U, k6Q) = M_RB_(k6Q, k6U) = mz;
  M_RB_(k6V, k6P) = M_RB_(k6P, k6V) = -mz;
  M_A_.setZero();
  M_A_.diagonal() << -h.Xudot, -h.Yvdot, -h.Zwdot, -h.Kpdot, -h.Mqdot, -h.Nrdot;
  M_A_(k6V, k6R) = -h.Yrdot;
  M_A_(k6R, k6V) = -h.Nvdot;
  M_ = M_RB_ + M_A_;
  Eigen::LLT<Mat6> llt(M_);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument("6-DOF mass matrix (rigid body + added mass) is not positive definite");
  }
  M_inv_ = llt.solve(Mat6::Identity());
}

Vec6 SixDofModel::coriolis(const Mat6& M, const Vec6& nu) noexcept {
  const Vec3 nu1 = nu.head<3>(), nu2 = nu.tail<3>();
  const Vec3 a = M.topLeftCorner<3, 3>() * nu1 + M.topRightCorner<3, 3>() * nu2;
  const Vec3 b = M.bottomLeftCorner<3, 3>() * nu1 + M.bottomRightCorner<3, 3>() * nu2;
  Vec6 f;
  f.head<3>() = a.cross(nu2);
  f.tail<3>() = a.cross(nu1) + b.cross(nu2);
  return f;
}

Vec6 SixDofModel::rigid_body_coriolis(const Vec6& nu) const noexcept { return coriolis(M_RB_, nu); }

Vec6 SixDofModel::added_mass_coriolis(const Vec6& nu_r) const noexcept { return coriolis(M_A_, nu_r); }

Vec6 SixDofModel::damping_forces(const Vec6& nu_r) const noexcept {
  const HydroCoefficients& h = vehicle().hydro;
  const Vec4 f4 = model4_.damping_forces(Vec4(nu_r[k6U], nu_r[k6V], nu_r[k6W], nu_r[k6R]));
  const double p = nu_r[k6P], q = nu_r[k6Q];
  Vec6 f;
  f << f4[kSurge], f4[kSway], f4[kHeave], h.Kp * p + h.Kpp * p * std::abs(p), h.Mq * q + h.Mqq * q * std::abs(q),
      f4[kYaw];
  return f;
}

Vec6 SixDofModel::restoring_forces(double phi, double theta) const noexcept {
  const double W = weight(), WB = vehicle().net_buoyancy, zG = vehicle().zG;
  const double sf = std::sin(phi), cf = std::cos(phi), st = std::sin(theta), ct = std::cos(theta);
  Vec6 g;
  g << -WB * st, WB * ct * sf, WB * ct * cf, -zG * W * ct * sf, -zG * W * st, 0.0;
  return g;
}

Vec12 SixDofModel::derivative(const Vec12& x, const Vec4& tau, const Current& current) const noexcept {
  Vec6 wrench = Vec6::Zero();  // no roll or pitch moment (adding 0 leaves the sums as they were)
  wrench[k6U] = tau[kSurge];
  wrench[k6V] = tau[kSway];
  wrench[k6W] = tau[kHeave];
  wrench[k6R] = tau[kYaw];
  return derivative_wrench(x, wrench, current);
}

Vec12 SixDofModel::derivative_wrench(const Vec12& x, const Vec6& tau, const Current& current) const noexcept {
  const Vec6 nu = x.head<6>();
  const double phi = x[k6Phi], theta = x[k6Theta], psi = x[k6Psi];
  const Mat3 R = rotation_body_to_earth(phi, theta, psi);
  // Body-frame view of the earth-fixed current and its rate as the body turns: nu_c' = nu_c x omega.
  Vec6 nu_c = Vec6::Zero();
  nu_c.head<3>().noalias() = R.transpose() * current;
  Vec6 nu_c_dot = Vec6::Zero();
  nu_c_dot.head<3>() = nu_c.head<3>().cross(nu.tail<3>());
  const Vec6 nu_r = nu - nu_c;
  Vec6 forces = rigid_body_coriolis(nu) + damping_forces(nu_r) + restoring_forces(phi, theta);
  if (vehicle().munk_moment) forces += added_mass_coriolis(nu_r);
  forces += tau;  // rows X Y Z K M N = u v w p q r
  forces.noalias() += M_A_ * nu_c_dot;
  Vec12 xdot;
  xdot.head<6>().noalias() = M_inv_ * forces;
  xdot.segment<3>(k6Xi).noalias() = R * nu.head<3>();                                  // eq. 1
  xdot.tail<3>().noalias() = euler_rate_matrix(phi, theta) * nu.tail<3>();             // eq. 2
  return xdot;
}

double SixDofModel::potential_energy(const Vec12& x) const noexcept {
  return -vehicle().net_buoyancy * x[k6Zeta] - weight() * vehicle().zG * std::cos(x[k6Phi]) * std::cos(x[k6Theta]);
}

Vec8 SixDofModel::to_4dof(const Vec12& x) noexcept {
  Vec8 y;
  y << x[k6U], x[k6V], x[k6W], x[k6R], x[k6Xi], x[k6Eta], x[k6Zeta], x[k6Psi];
  return y;
}

Vec12 SixDofModel::from_4dof(const Vec8& x) noexcept {
  Vec12 y = Vec12::Zero();
  y[k6U] = x[kU];
  y[k6V] = x[kV];
  y[k6W] = x[kW];
  y[k6R] = x[kR];
  y[k6Xi] = x[kXi];
  y[k6Eta] = x[kEta];
  y[k6Zeta] = x[kZeta];
  y[k6Psi] = x[kPsi];
  return y;
}

}  // namespace uuvmpc
