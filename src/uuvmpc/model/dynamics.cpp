#include "uuvmpc/model/dynamics.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string_view>

#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {

double primed_scale(const Vehicle& v, int length_power) {
  return 0.5 * v.rho * std::pow(v.length, length_power);
}

Vehicle scaled_vehicle(const Vehicle& vehicle, const VehicleScale& scale) {
  scale.validate();
  Vehicle v = vehicle;
  v.mass *= scale.mass;
  v.Iz *= scale.mass;
  v.Ix *= scale.mass;
  v.Iy *= scale.mass;
  v.net_buoyancy += scale.net_buoyancy;
  v.thrusters.time_constant *= scale.thruster_lag;
  for (Thruster& t : v.thruster_layout.thrusters) t.time_constant *= scale.thruster_lag;
  HydroCoefficients& h = v.hydro;
  for (const HydroCoefficientInfo& c : kHydroCoefficients) {
    const bool added_mass = std::string_view(c.key).ends_with("dot");  // Xudot, Yrdot, ...
    h.*c.member *= added_mass ? scale.added_mass : scale.damping;
  }
  return v;
}

void Vehicle::validate() const {
  auto in = [](const char* table, auto&& check) {
    try {
      check();
    } catch (const SettingError& e) {
      throw e.prefixed(table);
    }
  };
  in("body", [&] {
    SettingsValidator v;
    body_fields(*this, v);
  });
  for (const HydroCoefficientInfo& c : kHydroCoefficients) {
    in(coefficient_table(c), [&] { SettingsValidator().number(c.key, hydro.*c.member, coefficient_range(c)); });
  }
  in("thrusters", [&] { thrusters.validate(); });
  thruster_layout.validate();  // keys "thruster[i].<key>", as in the file
}

VehicleModel::VehicleModel(Vehicle vehicle) : vehicle_(std::move(vehicle)) {
  vehicle_.validate();
  const HydroCoefficients& h = vehicle_.hydro;
  M_A_ << -h.Xudot, 0, 0, 0,
          0, -h.Yvdot, 0, -h.Yrdot,
          0, 0, -h.Zwdot, 0,
          0, -h.Nvdot, 0, -h.Nrdot;
  Mat4 M_RB = Mat4::Zero();
  M_RB.diagonal() << vehicle_.mass, vehicle_.mass, vehicle_.mass, vehicle_.Iz;
  M_ = M_RB + M_A_;
  if ((M_ - M_.transpose()).cwiseAbs().maxCoeff() > 1e-12 * M_.cwiseAbs().maxCoeff()) {
    throw std::invalid_argument("mass matrix is not symmetric: Yrdot must equal Nvdot");
  }
  Eigen::LLT<Mat4> llt(M_);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument("mass matrix (rigid body + added mass) is not positive definite");
  }
  M_inv_ = llt.solve(Mat4::Identity());
}

Vec4 VehicleModel::rigid_body_coriolis(const Vec4& nu) const noexcept {
  const double m = vehicle_.mass;
  return Vec4(m * nu[kV] * nu[kR], -m * nu[kU] * nu[kR], 0.0, 0.0);
}

Vec4 VehicleModel::hydrodynamic_forces(const Vec4& nu_r) const noexcept {
  // Evaluated through the same factorisation the LPV form uses, so the nonlinear terms are
  // written in one place only and the LPV identity holds by construction.
  return hydrodynamic_factorisation(nu_r) * nu_r;
}

Vec4 VehicleModel::damping_forces(const Vec4& nu_r) const noexcept {
  return hydrodynamic_factorisation(nu_r, false) * nu_r;
}

Vec4 VehicleModel::restoring_forces() const noexcept {
  return Vec4(0.0, 0.0, vehicle_.net_buoyancy, 0.0);
}

Mat4 VehicleModel::damping_factorisation(const Vec4& nu) const noexcept {
  Mat4 D = hydrodynamic_factorisation(nu);
  // f_RB = [m v r, -m u r, 0, 0], both in the r column.
  D(kSurge, kR) += vehicle_.mass * nu[kV];
  D(kSway, kR) -= vehicle_.mass * nu[kU];
  return D;
}

Mat4 VehicleModel::hydrodynamic_factorisation(const Vec4& nu, bool with_munk) const noexcept {
  const HydroCoefficients& h = vehicle_.hydro;
  const double u = nu[kU], v = nu[kV], w = nu[kW], r = nu[kR];
  const double s = std::sqrt(v * v + w * w);
  // Each term "coefficient * a * b" is placed in the column of one of its velocities; terms in
  // |w| (which has no smooth factor w) go to the u column. Exact for every nu.
  Mat4 D = Mat4::Zero();
  // Surge:  Xrr r^2 + Xvr v r + Xuu u|u| + Xvv v^2 + Xww w^2 + Xu u
  D(kSurge, kU) = h.Xuu * std::abs(u) + h.Xu;
  D(kSurge, kV) = h.Xvv * v;
  D(kSurge, kW) = h.Xww * w;
  D(kSurge, kR) = h.Xrr * r + h.Xvr * v;
  // Sway:  Yur u r + Yrr r|r| + Yuv u v + Yvv v s + Yvw v w + Yv v
  D(kSway, kV) = h.Yuv * u + h.Yvv * s + h.Yvw * w + h.Yv;
  D(kSway, kR) = h.Yur * u + h.Yrr * std::abs(r);
  // Heave:  Zrr r^2 + Zvr v r + Zuw u w + Zuaw u|w| + Zww w s + Zvv v^2 + Zw w
  D(kHeave, kU) = h.Zuaw * std::abs(w);
  D(kHeave, kV) = h.Zvv * v;
  D(kHeave, kW) = h.Zuw * u + h.Zww * s + h.Zw;
  D(kHeave, kR) = h.Zrr * r + h.Zvr * v;
  // Yaw:  Nrr r|r| + Nur u r + Nuv u v + Nvv v s + Nvw v w + Nr r
  D(kYaw, kV) = h.Nuv * u + h.Nvv * s + h.Nvw * w;
  D(kYaw, kR) = h.Nrr * std::abs(r) + h.Nur * u + h.Nr;
  if (with_munk && vehicle_.munk_moment) {
    // -C_A(nu) nu:  X -(Yvdot v + Yrdot r) r ;  Y Xudot u r ;  N (Yvdot - Xudot) u v + Yrdot u r
    D(kSurge, kR) += -(h.Yvdot * v + h.Yrdot * r);
    D(kSway, kR) += h.Xudot * u;
    D(kYaw, kV) += (h.Yvdot - h.Xudot) * u;
    D(kYaw, kR) += h.Yrdot * u;
  }
  return D;
}

Vec4 VehicleModel::body_current(const Current& current, double psi) noexcept {
  const double c = std::cos(psi), s = std::sin(psi);
  // R1(psi)^T applied to the horizontal current; vertical current passes (phi = theta = 0).
  return Vec4(c * current[0] + s * current[1], -s * current[0] + c * current[1], current[2], 0.0);
}

Vec8 VehicleModel::derivative(const Vec8& x, const Vec4& tau, const Current& current) const noexcept {
  const Vec4 nu = x.head<4>();
  const double psi = x[kPsi];
  const Vec4 nu_c = body_current(current, psi);
  const Vec4 nu_r = nu - nu_c;
  // A constant earth-frame current rotates in the body frame as the vehicle yaws:
  // d/dt [u_c v_c] = r [v_c, -u_c]; the added mass resists that acceleration too.
  const Vec4 nu_c_dot(nu[kR] * nu_c[1], -nu[kR] * nu_c[0], 0.0, 0.0);
  const Vec4 forces = rigid_body_coriolis(nu) + hydrodynamic_forces(nu_r) + restoring_forces() + tau +
                      M_A_ * nu_c_dot;
  Vec8 xdot;
  xdot.head<4>().noalias() = M_inv_ * forces;
  xdot.tail<4>().noalias() = rotation_4dof(psi) * nu;  // eq. 3: positions move with ground velocity
  return xdot;
}

void VehicleModel::lpv(const Vec8& x, LpvModel& out) const noexcept {
  const Vec4 nu = x.head<4>();
  out.A.setZero();
  out.A.topLeftCorner<4, 4>().noalias() = M_inv_ * damping_factorisation(nu);
  out.A.bottomLeftCorner<4, 4>() = rotation_4dof(x[kPsi]);
  out.B.setZero();
  out.B.topRows<4>() = M_inv_;
  out.d.setZero();
  out.d.head<4>().noalias() = M_inv_ * restoring_forces();
}

Mat4 VehicleModel::force_jacobian(const Vec4& nu) const noexcept {
  const HydroCoefficients& h = vehicle_.hydro;
  const double m = vehicle_.mass;
  const double u = nu[kU], v = nu[kV], w = nu[kW], r = nu[kR];
  const double s = std::sqrt(v * v + w * w);
  // d s/dv = v/s, d s/dw = w/s; the products v s and w s have gradient 0 at s = 0.
  const double sv = s > 0.0 ? v / s : 0.0, sw = s > 0.0 ? w / s : 0.0;
  const double au = std::abs(u), ar = std::abs(r), aw = std::abs(w);
  const double sgn_w = w > 0.0 ? 1.0 : (w < 0.0 ? -1.0 : 0.0);
  Mat4 J = Mat4::Zero();
  // Surge: Xrr r^2 + Xvr v r + Xuu u|u| + Xvv v^2 + Xww w^2 + Xu u + m v r
  J(kSurge, kU) = 2.0 * h.Xuu * au + h.Xu;
  J(kSurge, kV) = h.Xvr * r + 2.0 * h.Xvv * v + m * r;
  J(kSurge, kW) = 2.0 * h.Xww * w;
  J(kSurge, kR) = 2.0 * h.Xrr * r + h.Xvr * v + m * v;
  // Sway: Yur u r + Yrr r|r| + Yuv u v + Yvv v s + Yvw v w + Yv v - m u r
  J(kSway, kU) = h.Yur * r + h.Yuv * v - m * r;
  J(kSway, kV) = h.Yuv * u + h.Yvv * (s + v * sv) + h.Yvw * w + h.Yv;
  J(kSway, kW) = h.Yvv * v * sw + h.Yvw * v;
  J(kSway, kR) = h.Yur * u + 2.0 * h.Yrr * ar - m * u;
  // Heave: Zrr r^2 + Zvr v r + Zuw u w + Zuaw u|w| + Zww w s + Zvv v^2 + Zw w
  J(kHeave, kU) = h.Zuw * w + h.Zuaw * aw;
  J(kHeave, kV) = h.Zvr * r + h.Zww * w * sv + 2.0 * h.Zvv * v;
  J(kHeave, kW) = h.Zuw * u + h.Zuaw * u * sgn_w + h.Zww * (s + w * sw) + h.Zw;
  J(kHeave, kR) = 2.0 * h.Zrr * r + h.Zvr * v;
  // Yaw: Nrr r|r| + Nur u r + Nuv u v + Nvv v s + Nvw v w + Nr r
  J(kYaw, kU) = h.Nur * r + h.Nuv * v;
  J(kYaw, kV) = h.Nuv * u + h.Nvv * (s + v * sv) + h.Nvw * w;
  J(kYaw, kW) = h.Nvv * v * sw + h.Nvw * v;
  J(kYaw, kR) = 2.0 * h.Nrr * ar + h.Nur * u + h.Nr;
  if (vehicle_.munk_moment) {
    // X -(Yvdot v + Yrdot r) r ;  Y Xudot u r ;  N (Yvdot - Xudot) u v + Yrdot u r
    J(kSurge, kV) += -h.Yvdot * r;
    J(kSurge, kR) += -h.Yvdot * v - 2.0 * h.Yrdot * r;
    J(kSway, kU) += h.Xudot * r;
    J(kSway, kR) += h.Xudot * u;
    J(kYaw, kU) += (h.Yvdot - h.Xudot) * v + h.Yrdot * r;
    J(kYaw, kV) += (h.Yvdot - h.Xudot) * u;
    J(kYaw, kR) += h.Yrdot * u;
  }
  return J;
}

double VehicleModel::kinetic_energy(const Vec4& nu) const noexcept {
  return 0.5 * nu.dot(M_ * nu);
}

}  // namespace uuvmpc
