#include "uuvmpc/control/mpc_rti.hpp"

#include <algorithm>
#include <cmath>

namespace uuvmpc {

namespace {

/// The earth-frame slow force d in body axes at heading psi (R(psi)^T on north and east, eq. 3),
/// and its derivative in psi.
Vec4 body_force(const Vec4& d, double c, double s) noexcept {
  return Vec4(c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2], d[3]);
}

}  // namespace

RtiPrediction::RtiPrediction(const VehicleModel& model, double Ts, const RtiSettings& s, int np, int nc, int nu, bool lag)
    : Ts_(Ts), np_(np), nc_(nc), nu_(nu), substeps_(s.substeps), lag_(lag) {
  s.validate();
  tau_ = model.vehicle().thrusters.time_constant;
  if (!(tau_ > 0.0)) lag_ = false;
  A_.assign(static_cast<std::size_t>(np), Mat12::Identity());
  Bd_.assign(static_cast<std::size_t>(np), Mat12x4::Zero());
  lin_z_.assign(static_cast<std::size_t>(np), Vec12::Zero());
  Y_ = Eigen::VectorXd::Zero(kDof * np);
  trial_y_ = Y_;
  dU_lin_ = Eigen::VectorXd::Zero(nu * nc);
  X_ = Eigen::MatrixXd::Zero(12, nu * nc);
  work_ = Eigen::MatrixXd::Zero(12, nu * nc);
  BuG_ = Eigen::MatrixXd::Zero(12, nu);
  v_ = Eigen::VectorXd::Zero(nu);
}

void RtiPrediction::advance(const VehicleModel& model, Vec12& z, const Vec4& u, const Vec4& d,
                            Sensitivity* S) const noexcept {
  // The tangents are kept transposed, one column per state (20 parameters [z, u, d] down it), so
  // that the kinematics' row operations are contiguous columns.
  using Tangent = Eigen::Matrix<double, 20, 8>;
  using ThrustTangent = Eigen::Matrix<double, 20, 4>;
  const Mat4& Minv = model.mass_matrix_inverse();
  const Vec4 g = model.restoring_forces();
  const double h = Ts_ / substeps_;
  // The lag over a part delta of a step: T(delta) = u + (T - u) e(delta), exact for a held u.
  const double e_half = lag_ ? std::exp(-0.5 * h / tau_) : 0.0;
  const double e_full = lag_ ? std::exp(-h / tau_) : 0.0;
  const double e_start = lag_ ? 1.0 : 0.0;  // without the lag T = u from the start
  const bool tangents = S != nullptr;
  Vec8 x = z.head<8>();
  Vec4 T = z.tail<4>();
  Tangent X = Tangent::Zero(), K = Tangent::Zero(), sum = Tangent::Zero(), Xs = Tangent::Zero();
  ThrustTangent PT = ThrustTangent::Zero(), MPT = ThrustTangent::Zero();  // dT, (M^-1 dT)^T
  if (tangents) {
    X.topRows<8>().setIdentity();
    PT.middleRows<4>(8).setIdentity();
  }
  for (int step = 0; step < substeps_; ++step) {
    if (tangents) MPT.noalias() = PT.lazyProduct(Minv.transpose());
    // One RK4 stage: k = f(xs, T(e) + d_b(psi)) and (with S) its tangent dk from the stage's
    // tangent Xi. With F the force, dk_nu = M^-1 (J dnu + dF),
    //   dF = dT(e) + d_b'(psi) dpsi + R^T dd,  dT(e) = e dT + (1 - e) du
    // (M^-1 dT is the same at every stage of the step: MPT).
    const auto stage = [&](const Vec8& xs, double e, const Tangent& Xi, Vec8& k, Tangent& dk) {
      const Vec4 Tt = u + (T - u) * e;
      const double c = std::cos(xs[kPsi]), s = std::sin(xs[kPsi]);
      const Vec4 db = body_force(d, c, s);
      // f of model/dynamics.hpp without current (eqs. 3-4), the heading's sine and cosine taken
      // once for the force and the kinematics.
      const Vec4 nu = xs.head<4>();
      const Vec4 forces = model.rigid_body_coriolis(nu) + model.hydrodynamic_forces(nu) + g + Tt + db;
      k.head<4>().noalias() = Minv * forces;
      k[kXi] = c * nu[0] - s * nu[1];
      k[kEta] = s * nu[0] + c * nu[1];
      k[kZeta] = nu[2];
      k[kPsi] = nu[3];
      if (!tangents) return;
      const Mat4 MJt = model.force_jacobian(nu).transpose().lazyProduct(Minv.transpose());  // (M^-1 J)^T
      const Vec4 m_psi = db[1] * Minv.col(0) - db[0] * Minv.col(1);  // M^-1 d_b'(psi)
      auto top = dk.leftCols<4>();
      top.noalias() = Xi.leftCols<4>().lazyProduct(MJt);
      top.noalias() += Xi.col(kPsi) * m_psi.transpose();
      top += e * MPT;
      top.middleRows<4>(12) += (1.0 - e) * Minv.transpose();
      top.row(16) += (c * Minv.col(0) - s * Minv.col(1)).transpose();
      top.row(17) += (s * Minv.col(0) + c * Minv.col(1)).transpose();
      top.row(18) += Minv.col(2).transpose();
      top.row(19) += Minv.col(3).transpose();
      // Kinematics (eq. 3): [xi' eta'] = R(psi) [u v], zeta' = w, psi' = r.
      dk.col(kXi) = c * Xi.col(0) - s * Xi.col(1) - k[kEta] * Xi.col(kPsi);
      dk.col(kEta) = s * Xi.col(0) + c * Xi.col(1) + k[kXi] * Xi.col(kPsi);
      dk.col(kZeta) = Xi.col(2);
      dk.col(kPsi) = Xi.col(3);
    };
    Vec8 k1, k2, k3, k4;
    stage(x, e_start, X, k1, K);
    if (tangents) {
      sum = K;
      Xs = X + 0.5 * h * K;
    }
    stage(x + 0.5 * h * k1, e_half, Xs, k2, K);
    if (tangents) {
      sum += 2.0 * K;
      Xs = X + 0.5 * h * K;
    }
    stage(x + 0.5 * h * k2, e_half, Xs, k3, K);
    if (tangents) {
      sum += 2.0 * K;
      Xs = X + h * K;
    }
    stage(x + h * k3, e_full, Xs, k4, K);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    T = u + (T - u) * e_full;
    if (tangents) {
      sum += K;
      X += (h / 6.0) * sum;
      PT *= e_full;
      PT.middleRows<4>(12).diagonal().array() += 1.0 - e_full;
    }
  }
  z.head<8>() = x;
  z.tail<4>() = T;
  if (tangents) {
    S->topRows<8>() = X.transpose();
    S->bottomRows<4>() = PT.transpose();
  }
}

bool RtiPrediction::linearise(const VehicleModel& model, const Vec16& z0, const Eigen::VectorXd& v_prev,
                              const Eigen::VectorXd& dU, const InputMatrix& G, MpcPrediction& p) noexcept {
  const int nu = nu_;
  dU_lin_ = dU.head(nu * nc_);
  Eigen::MatrixXd& Phi = p.set_general();
  Vec12 z = z0.head<12>();
  const Vec4 d = z0.tail<4>();
  v_ = v_prev;
  X_.setZero();
  Sensitivity S;
  for (int t = 0; t < np_; ++t) {
    if (t < nc_) v_ += dU_lin_.segment(nu * t, nu);
    const Vec4 u = G.lazyProduct(v_);
    const auto k = static_cast<std::size_t>(t);
    lin_z_[k] = z;
    advance(model, z, u, d, &S);
    A_[k] = S.leftCols<12>();
    Bd_[k] = S.rightCols<4>();
    // dz_{t+1}/dU = A_t dz_t/dU + Bu_t G on the moves that reach v_t (j <= min(t, Nc - 1)).
    // A_t by its structure: f depends on neither xi, eta nor zeta (their columns are those of
    // I exactly), and the lag T+ = e T + (1 - e) u on no x (its block is e I).
    const Mat12& A = A_[k];
    work_.topRows(8).noalias() = A.topLeftCorner<8, 4>().lazyProduct(X_.topRows(4));
    work_.topRows(8).noalias() += A.block<8, 1>(0, kPsi) * X_.row(kPsi);
    work_.topRows(8).noalias() += A.topRightCorner<8, 4>().lazyProduct(X_.bottomRows(4));
    work_.middleRows(kXi, 3) += X_.middleRows(kXi, 3);
    work_.bottomRows(4) = A(8, 8) * X_.bottomRows(4);
    BuG_.noalias() = S.middleCols<4>(12).lazyProduct(G);
    for (int j = 0; j <= std::min(t, nc_ - 1); ++j) work_.middleCols(nu * j, nu) += BuG_;
    X_.swap(work_);
    Phi.middleRows(kDof * t, kDof) = X_.middleRows(kXi, kDof);
    Y_.segment<kDof>(kDof * t) = z.segment<kDof>(kXi);
  }
  lin_d_ = d;
  const bool finite = Y_.allFinite() && X_.allFinite();
  lin_vehicle_ = finite ? &model : nullptr;
  return finite;
}

bool RtiPrediction::keep(const VehicleModel& model, const Vec16& z0, const Eigen::VectorXd& v_prev,
                         const Eigen::VectorXd& dU, const InputMatrix& G, double tolerance) noexcept {
  if (!(tolerance > 0.0) || lin_vehicle_ != &model) return false;
  const Vec4 d = z0.tail<4>();
  const double m = model.mass_matrix_inverse().cwiseAbs().maxCoeff();
  const double Ts = Ts_;
  if (!(Ts * m * (std::abs(d[0] - lin_d_[0]) + std::abs(d[1] - lin_d_[1])) <= tolerance)) return false;
  // The roll-out of dU, each sample's start checked before it is advanced (the first state out
  // of tolerance ends it).
  const Mat4& Minv = model.mass_matrix_inverse();
  Vec12 z = z0.head<12>();
  v_ = v_prev;
  for (int t = 0; t < np_; ++t) {
    const auto k = static_cast<std::size_t>(t);
    const Vec12& a = z;
    const Vec12& b = lin_z_[k];
    const Vec4 nu = a.head<4>(), nu_lin = b.head<4>();
    const double dpsi = std::abs(a[kPsi] - b[kPsi]);
    const double scale = 1.0 + std::abs(nu[0]) + std::abs(nu[1]) + m * (std::abs(d[0]) + std::abs(d[1]));
    if (!(Ts * (std::abs(nu[0] - nu_lin[0]) + std::abs(nu[1] - nu_lin[1])) <= tolerance) ||
        !(Ts * dpsi * scale <= tolerance)) {
      return false;
    }
    const Mat4 dJ = Minv.lazyProduct(Mat4(model.force_jacobian(nu) - model.force_jacobian(nu_lin)));
    if (!(Ts * dJ.cwiseAbs().maxCoeff() <= tolerance)) return false;
    if (t < nc_) v_ += dU.segment(nu_ * t, nu_);
    advance(model, z, G.lazyProduct(v_), d, nullptr);
    trial_y_.segment<kDof>(kDof * t) = z.segment<kDof>(kXi);
  }
  if (!trial_y_.allFinite()) return false;
  Y_ = trial_y_;
  dU_lin_ = dU.head(nu_ * nc_);
  return true;
}

void RtiPrediction::free_response(const MpcPrediction& p, const Vec16& dz0, Eigen::VectorXd& free) const noexcept {
  free.noalias() = -p.Phi() * dU_lin_;
  free += Y_;
  // Gamma dz0: the start's change carried along the plan, dz_{t+1} = A_t dz_t + Bd_t dd.
  Vec12 dz = dz0.head<12>();
  const Vec4 dd = dz0.tail<4>();
  for (int t = 0; t < np_; ++t) {
    // A_t by its structure, as in linearise().
    const Mat12& A = A_[static_cast<std::size_t>(t)];
    Vec12 next;
    next.head<8>().noalias() = A.topLeftCorner<8, 4>() * dz.head<4>();
    next.head<8>().noalias() += A.block<8, 1>(0, kPsi) * dz[kPsi];
    next.head<8>().noalias() += A.topRightCorner<8, 4>() * dz.tail<4>();
    next.segment<3>(kXi) += dz.segment<3>(kXi);
    next.tail<4>() = A(8, 8) * dz.tail<4>();
    next.noalias() += Bd_[static_cast<std::size_t>(t)] * dd;
    dz = next;
    free.segment<kDof>(kDof * t) += dz.segment<kDof>(kXi);
  }
}

bool RtiPrediction::roll_out(const VehicleModel& model, const Vec16& z0, const Eigen::VectorXd& v_prev,
                             const Eigen::VectorXd& dU, const InputMatrix& G, Eigen::VectorXd& Y) noexcept {
  const int nu = nu_;
  Vec12 z = z0.head<12>();
  const Vec4 d = z0.tail<4>();
  v_ = v_prev;
  for (int t = 0; t < np_; ++t) {
    if (t < nc_) v_ += dU.segment(nu * t, nu);
    const Vec4 u = G.lazyProduct(v_);
    advance(model, z, u, d, nullptr);
    Y.segment<kDof>(kDof * t) = z.segment<kDof>(kXi);
  }
  return Y.allFinite();
}

}  // namespace uuvmpc
