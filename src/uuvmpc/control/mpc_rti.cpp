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

/// cos and sin of a stage's heading psi from c0, s0 those of the step's psi0: the angle sum over
/// delta = psi - psi0, with its Taylor series (|delta| <= 0.2 rad: both series' remainders below
/// 1e-18), else the library's. Three of a step's four stages turn this way, so each step takes
/// one sine and cosine of the library.
inline void turned(double c0, double s0, double psi0, double psi, double& c, double& s) noexcept {
  const double delta = psi - psi0;
  if (!(std::abs(delta) <= 0.2)) {
    c = std::cos(psi);
    s = std::sin(psi);
    return;
  }
  // Horner in q = delta^2 with the coefficients 1/n! (products only).
  const double q = delta * delta;
  const double sd =
      delta * (1.0 + q * (-1.0 / 6.0 + q * (1.0 / 120.0 + q * (-1.0 / 5040.0 + q * (1.0 / 362880.0 + q * (-1.0 / 39916800.0))))));
  const double cd =
      1.0 + q * (-0.5 + q * (1.0 / 24.0 + q * (-1.0 / 720.0 + q * (1.0 / 40320.0 + q * (-1.0 / 3628800.0 + q * (1.0 / 479001600.0))))));
  c = c0 * cd - s0 * sd;
  s = s0 * cd + c0 * sd;
}

}  // namespace

RtiPrediction::RtiPrediction(const VehicleModel& model, double Ts, const RtiSettings& s, int np, int nc, int nu, bool lag)
    : Ts_(Ts), np_(np), nc_(nc), nu_(nu), substeps_(s.substeps), lag_(lag) {
  s.validate();
  tau_ = model.vehicle().thrusters.time_constant;
  if (!(tau_ > 0.0)) lag_ = false;
  // dT+/dT over the sample, as step_map() composes it from its substeps.
  const double h = Ts / substeps_;
  e_half_ = lag_ ? std::exp(-0.5 * h / tau_) : 0.0;
  e_full_ = lag_ ? std::exp(-h / tau_) : 0.0;
  e_ = 1.0;
  for (int i = 0; i < substeps_; ++i) e_ *= e_full_;
  const auto n = static_cast<std::size_t>(np);
  pool_.assign(2 * n, SampleLinearisation{});
  at_.resize(n);
  for (int t = 0; t < np; ++t) at_[static_cast<std::size_t>(t)] = t;
  next_at_ = at_;
  in_use_.assign(2 * n, 0);
  Y_ = Eigen::VectorXd::Zero(kDof * np);
  dU_lin_ = Eigen::VectorXd::Zero(nu * nc);
  X_ = Eigen::Matrix<double, 8, Eigen::Dynamic>::Zero(8, nu * nc);
  work_ = X_;
  BuG_ = Eigen::Matrix<double, 8, Eigen::Dynamic>::Zero(8, nu);
  TG_ = BuG_;
  // 1 - e^n: the share of a move n samples on that the lag has delivered.
  lag_reach_.assign(n + 1, 0.0);
  double en = 1.0;
  for (std::size_t i = 0; i <= n; ++i) {
    lag_reach_[i] = 1.0 - en;
    en *= e_;
  }
  v_ = Eigen::VectorXd::Zero(nu);
}

template <bool kWithTangent>
void RtiPrediction::step_map(const VehicleModel& model, Vec12& z, const Vec4& u, const Vec4& d, Tangent* dx,
                             const Mat4* mj0) const noexcept {
  // The tangents are kept transposed, one column per state (the directions down it), so that
  // the kinematics' row operations are whole columns. A stage reads the leading five columns
  // (velocities and heading): StageTangent.
  using StageTangent = Eigen::Matrix<double, kDirections, 5>;
  const Mat4& Minv = model.mass_matrix_inverse();
  const Mat4 MinvT = Minv.transpose();
  const Vec4 g = model.restoring_forces();
  const double h = Ts_ / substeps_;
  // The lag over a part delta of a step: T(delta) = u + (T - u) e(delta), exact for a held u.
  const double e_half = e_half_, e_full = e_full_;
  const double e_start = lag_ ? 1.0 : 0.0;  // without the lag T = u from the start
  constexpr bool tangents = kWithTangent;
  Vec8 x = z.head<8>();
  Vec4 T = z.tail<4>();
  // The tangent's workspace, set up only when it is taken (K, sum, Xs are written whole before
  // they are read). The delivered thrust's tangent after the steps so far is dT = a dT_0 + b du
  // (T+ = e T + (1 - e) u per step), so its force M^-1 dT is a M^-1 on the T directions and
  // b M^-1 on the command's: two numbers, no product.
  // X is the tangent itself (*dx), so that nothing is copied out.
  Tangent X_local, K, sum;
  Tangent& X = tangents ? *dx : X_local;
  StageTangent Xs;
  double a = 1.0, b = 0.0;
  if constexpr (tangents) {
    X.setZero();
    X.middleRows<4>(kDirNu).leftCols<4>().setIdentity();
    X(kDirPsi, kColPsi) = 1.0;
  }
  for (int step = 0; step < substeps_; ++step) {
    // One RK4 stage: k = f(xs, T(e) + d_b(psi)) and (with dx) its tangent dk from the stage's
    // tangent Xi (its leading five columns). With F the force, dk_nu = M^-1 (J dnu + dF),
    //   dF = dT(e) + d_b'(psi) dpsi + R^T dd,  dT(e) = e dT + (1 - e) du,
    // that is dk_nu^T = Xi W + (the force's terms), W = [(M^-1 J)^T; (M^-1 d_b'(psi))^T] (5 x 4).
    // (The stage's tangent is the leading five columns of X or Xs, contiguous: xi_data.)
    // (c, s: the cosine and sine of the stage's heading xs[kPsi].)
    const auto stage = [&](const Vec8& xs, double c, double s, double e, const double* xi_data, Vec8& k, Tangent& dk,
                           bool from_seed, const Mat4* mj) {
      const Vec4 Tt = u + (T - u) * e;
      const Vec4 db = body_force(d, c, s);
      // f of model/dynamics.hpp without current (eqs. 3-4), the heading's sine and cosine taken
      // once for the force and the kinematics.
      const Vec4 nu = xs.head<4>();
      const Vec4 forces = model.rigid_body_coriolis(nu) + model.hydrodynamic_forces(nu) + g + Tt + db;
      k.head<4>().noalias() = Minv.lazyProduct(forces);
      k[kXi] = c * nu[0] - s * nu[1];
      k[kEta] = s * nu[0] + c * nu[1];
      k[kZeta] = nu[2];
      k[kPsi] = nu[3];
      if constexpr (tangents) {
        const Eigen::Map<const StageTangent, Eigen::Aligned16> Xi(xi_data);
        const Mat4 MJ = mj != nullptr ? *mj : Mat4(Minv.lazyProduct(model.force_jacobian(nu)));
        const Vec4 m_psi = db[1] * Minv.col(0) - db[0] * Minv.col(1);  // M^-1 d_b'(psi)
        const Vec4 m_d1 = c * Minv.col(0) - s * Minv.col(1), m_d2 = s * Minv.col(0) + c * Minv.col(1);  // M^-1 R^T
        if (from_seed) {
          // The first stage from the seed (Xi = [I on nu, psi], dT = I on T): the same sums
          // with their zero terms left out.
          dk.setZero();
          dk.block<4, 4>(kDirNu, 0) = MJ.transpose();
          dk.block<1, 4>(kDirPsi, 0) = m_psi.transpose();
          dk.block<4, 4>(kDirT, 0) = e * MinvT;
          dk.block<4, 4>(kDirU, 0) = (1.0 - e) * MinvT;
          dk.block<1, 4>(kDirD, 0) = m_d1.transpose();
          dk.block<1, 4>(kDirD + 1, 0) = m_d2.transpose();
          dk(kDirNu, kColXi) = c;
          dk(kDirNu + 1, kColXi) = -s;
          dk(kDirPsi, kColXi) = -k[kEta];
          dk(kDirNu, kColEta) = s;
          dk(kDirNu + 1, kColEta) = c;
          dk(kDirPsi, kColEta) = k[kXi];
          dk(kDirNu + 2, kColZeta) = 1.0;
          dk(kDirNu + 3, kColPsi) = 1.0;
          return;
        }
        // Xi W column by column: five whole-column multiply-adds each.
        for (int j = 0; j < 4; ++j) {
          dk.col(j) = Xi.col(0) * MJ(j, 0) + Xi.col(1) * MJ(j, 1) + Xi.col(2) * MJ(j, 2) + Xi.col(3) * MJ(j, 3) +
                      Xi.col(kColPsi) * m_psi[j];
        }
        auto top = dk.leftCols<4>();
        top.middleRows<4>(kDirT) += e * (a * MinvT);
        if (b != 0.0) top.middleRows<4>(kDirU) += e * (b * MinvT);
        top.middleRows<4>(kDirU) += (1.0 - e) * MinvT;
        top.row(kDirD) += m_d1.transpose();
        top.row(kDirD + 1) += m_d2.transpose();
        // Kinematics (eq. 3): [xi' eta'] = R(psi) [u v], zeta' = w, psi' = r.
        dk.col(kColXi) = c * Xi.col(0) - s * Xi.col(1) - k[kEta] * Xi.col(kColPsi);
        dk.col(kColEta) = s * Xi.col(0) + c * Xi.col(1) + k[kXi] * Xi.col(kColPsi);
        dk.col(kColZeta) = Xi.col(2);
        dk.col(kColPsi) = Xi.col(3);
      }
    };
    Vec8 k1, k2, k3, k4, xs;
    const double psi = x[kPsi], c0 = std::cos(psi), s0 = std::sin(psi);
    double c, s;
    stage(x, c0, s0, e_start, X.data(), k1, sum, step == 0, step == 0 ? mj0 : nullptr);  // dk1 into sum
    if constexpr (tangents) Xs = X.leftCols<5>() + 0.5 * h * sum.leftCols<5>();
    xs = x + 0.5 * h * k1;
    turned(c0, s0, psi, xs[kPsi], c, s);
    stage(xs, c, s, e_half, Xs.data(), k2, K, false, nullptr);
    if constexpr (tangents) {
      sum += 2.0 * K;
      Xs = X.leftCols<5>() + 0.5 * h * K.leftCols<5>();
    }
    xs = x + 0.5 * h * k2;
    turned(c0, s0, psi, xs[kPsi], c, s);
    stage(xs, c, s, e_half, Xs.data(), k3, K, false, nullptr);
    if constexpr (tangents) {
      sum += 2.0 * K;
      Xs = X.leftCols<5>() + h * K.leftCols<5>();
    }
    xs = x + h * k3;
    turned(c0, s0, psi, xs[kPsi], c, s);
    stage(xs, c, s, e_full, Xs.data(), k4, K, false, nullptr);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    T = u + (T - u) * e_full;
    if constexpr (tangents) {
      sum += K;
      X += (h / 6.0) * sum;
      a *= e_full;
      b = b * e_full + (1.0 - e_full);
    }
  }
  z.head<8>() = x;
  z.tail<4>() = T;
}

void RtiPrediction::advance(const VehicleModel& model, Vec12& z, const Vec4& u, const Vec4& d,
                            Sensitivity* S) const noexcept {
  if (S == nullptr) {
    step_map<false>(model, z, u, d, nullptr);
    return;
  }
  Tangent X;
  step_map<true>(model, z, u, d, &X);
  // d z+/d [z, u, d] from the directions and the structure (the Tangent's comment).
  S->setZero();
  const auto put = [&](int column, auto direction) {
    for (int c = 0; c < 8; ++c) (*S)(kStateOfCol[c], column) = direction[c];
  };
  for (int j = 0; j < 4; ++j) {
    put(j, X.row(kDirNu + j));
    put(8 + j, X.row(kDirT + j));
    put(12 + j, X.row(kDirU + j));
    (*S)(8 + j, 8 + j) = e_;
    (*S)(8 + j, 12 + j) = 1.0 - e_;
  }
  for (int i = kXi; i <= kZeta; ++i) (*S)(i, i) = 1.0;
  put(kPsi, X.row(kDirPsi));
  put(16, X.row(kDirD));
  put(17, X.row(kDirD + 1));
  put(18, X.row(kDirT + 2) + X.row(kDirU + 2));
  put(19, X.row(kDirT + 3) + X.row(kDirU + 3));
}

bool RtiPrediction::near(const Vec12& z, const Mat4& mj, const Vec12& lin, const Mat4& mj_lin, const Vec4& d,
                         const Vec4& d_lin, double m, double tolerance) const noexcept {
  // The bounds of linearise()'s comment; NaN anywhere keeps nothing.
  const double Ts = Ts_;
  const double scale = 1.0 + std::abs(z[0]) + std::abs(z[1]) + m * (std::abs(d[0]) + std::abs(d[1]));
  return Ts * m * (std::abs(d[0] - d_lin[0]) + std::abs(d[1] - d_lin[1])) <= tolerance &&
         Ts * (std::abs(z[0] - lin[0]) + std::abs(z[1] - lin[1])) <= tolerance &&
         Ts * std::abs(z[kPsi] - lin[kPsi]) * scale <= tolerance && Ts * (mj - mj_lin).cwiseAbs().maxCoeff() <= tolerance;
}

bool RtiPrediction::linearise(const VehicleModel& model, const Vec16& z0, const Eigen::VectorXd& v_prev,
                              const Eigen::VectorXd& dU, const InputMatrix& G, MpcPrediction& p,
                              double tolerance) noexcept {
  const int nu = nu_;
  const Mat4& Minv = model.mass_matrix_inverse();
  const double m = Minv.cwiseAbs().maxCoeff();
  const bool may_keep = tolerance > 0.0 && lin_vehicle_ == &model;
  const auto minv_jacobian = [&](const Vec12& z) { return Mat4(Minv.lazyProduct(model.force_jacobian(z.head<4>()))); };
  // The pool's slots no sample holds now take the samples linearised anew.
  std::fill(in_use_.begin(), in_use_.end(), 0);
  for (int slot : at_) in_use_[static_cast<std::size_t>(slot)] = 1;
  std::size_t free_slot = 0;
  dU_lin_ = dU.head(nu * nc_);
  Vec12 z = z0.head<12>();
  const Vec4 d = z0.tail<4>();
  Mat4 mj = minv_jacobian(z);
  v_ = v_prev;
  renewed_ = 0;
  bool own = true;  // every sample keeps its own linearisation
  for (int t = 0; t < np_; ++t) {
    if (t < nc_) v_ += dU_lin_.segment(nu * t, nu);
    const Vec4 u = G.lazyProduct(v_);
    const auto k = static_cast<std::size_t>(t);
    const Vec12 start = z;
    const Mat4 mj_start = mj;
    // A kept linearisation serves while both ends of the sample are near those it was taken
    // between; the roll-out is the nonlinear one either way (bit for bit the same state).
    // The candidates: this sample's own, then the next one's (the plan a sample on). Each one's
    // end is checked only when its start is near (the sample advanced once for both).
    const int candidates[2] = {at_[k], at_[std::min(k + 1, static_cast<std::size_t>(np_ - 1))]};
    int chosen = -1;
    bool advanced = false;
    for (int c = 0; c < 2 && may_keep && chosen < 0; ++c) {
      const SampleLinearisation& l = pool_[static_cast<std::size_t>(candidates[c])];
      if (!near(start, mj_start, l.start, l.mj_start, d, l.d, m, tolerance)) continue;
      if (!advanced) {
        step_map<false>(model, z, u, d, nullptr);
        mj = minv_jacobian(z);
        advanced = true;
      }
      if (near(z, mj, l.end, l.mj_end, d, l.d, m, tolerance)) chosen = candidates[c];
    }
    if (chosen < 0 && advanced) z = start;
    if (chosen < 0) {
      while (in_use_[free_slot]) ++free_slot;  // (at most Np of the 2 Np slots are in use)
      chosen = static_cast<int>(free_slot++);
      SampleLinearisation& l = pool_[static_cast<std::size_t>(chosen)];
      step_map<true>(model, z, u, d, &l.tangent, &mj_start);
      transition_blocks(l);
      mj = minv_jacobian(z);
      l.start = start;
      l.end = z;
      l.mj_start = mj_start;
      l.mj_end = mj;
      l.d = d;
      ++renewed_;
    }
    own = own && chosen == at_[k];
    next_at_[k] = chosen;
    Y_.segment<kDof>(kDof * t) = z.segment<kDof>(kXi);
  }
  at_.swap(next_at_);
  phi_kept_ = own;
  if (!phi_kept_) condense(G, p.set_general());
  const bool finite = Y_.allFinite() && (phi_kept_ || X_.allFinite());
  lin_vehicle_ = finite ? &model : nullptr;
  return finite;
}

void RtiPrediction::transition_blocks(SampleLinearisation& l) noexcept {
  // The part of l.tangent condense() multiplies by, gathered once per linearisation: row i is
  // x+_{[u v w r psi xi eta zeta]_i} (the tangent's columns), columns d/d [u v w r psi | T (4) |
  // u (4)].
  l.blocks.leftCols<4>() = l.tangent.middleRows<4>(kDirNu).transpose();
  l.blocks.col(4) = l.tangent.row(kDirPsi).transpose();
  l.blocks.middleCols<4>(5) = l.tangent.middleRows<4>(kDirT).transpose();
  l.blocks.rightCols<4>() = l.tangent.middleRows<4>(kDirU).transpose();
}

void RtiPrediction::condense(const InputMatrix& G, Eigen::MatrixXd& Phi) noexcept {
  // dx_t/dU (8 x nu Nc, one column per move direction), its rows in the order
  //   [u v w r psi | xi eta zeta]:
  // the five rows a sample's step depends on come first. The delivered thrust needs no rows of
  // its own: with the lag T+ = e T + (1 - e) u, a move j reaches T_t as (1 - e^(t-j)) G (t >= j).
  // So a sample's step is, per move j that has reached v_t (j <= min(t, Nc - 1)),
  //   X+ = L_t X[0..4] + [xi eta zeta: X's own] + (1 - e^(t-j)) A_T,t G + Bu_t G,
  // L_t, A_T,t, Bu_t the sample's transition blocks (transition_blocks()). Columns of moves
  // that have not reached v_t yet are zero and skipped.
  constexpr int kRowPsi = 4;  // (xi eta zeta: the bottom three)
  X_.setZero();
  work_.setZero();
  const int n = nu_ * nc_;
  const bool identity = G.cols() == kDof && G == Mat4::Identity();
  for (int t = 0; t < np_; ++t) {
    const auto& blocks = pool_[static_cast<std::size_t>(at_[static_cast<std::size_t>(t)])].blocks;
    const int moves = std::min(t + 1, nc_);
    const int cols = nu_ * moves;
    const auto X = X_.leftCols(cols);
    auto W = work_.leftCols(cols);
    W.noalias() = blocks.leftCols<5>().lazyProduct(X.topRows<5>());
    W.bottomRows<3>() += X.bottomRows<3>();
    if (identity) {  // the wrench MPC's G = I: A_T,t G and Bu_t G are the blocks themselves
      for (int j = 0; j < moves; ++j) {
        W.middleCols<kDof>(kDof * j) +=
            blocks.rightCols<4>() + lag_reach_[static_cast<std::size_t>(t - j)] * blocks.middleCols<4>(5);
      }
    } else {
      TG_.noalias() = blocks.middleCols<4>(5).lazyProduct(G);
      BuG_.noalias() = blocks.rightCols<4>().lazyProduct(G);
      for (int j = 0; j < moves; ++j) {
        W.middleCols(nu_ * j, nu_) += BuG_ + lag_reach_[static_cast<std::size_t>(t - j)] * TG_;
      }
    }
    X_.swap(work_);
    Phi.block<3, Eigen::Dynamic>(kDof * t, 0, 3, n) = X_.bottomRows<3>();
    Phi.row(kDof * t + 3) = X_.row(kRowPsi);
  }
}

void RtiPrediction::free_response(const MpcPrediction& p, const Vec16& dz0, Eigen::VectorXd& free) const noexcept {
  free.noalias() = -p.Phi() * dU_lin_;
  free += Y_;
  // Gamma dz0: the start's change carried along the plan, dz_{t+1} = A_t dz_t + Bd_t dd, in the
  // Tangent's directions (heave and yaw d3, d4 as T and u together; the command does not move).
  Vec12 dz = dz0.head<12>();
  const Vec4 dd = dz0.tail<4>();
  for (int t = 0; t < np_; ++t) {
    Eigen::Matrix<double, kDirections, 1> w;
    w.segment<4>(kDirNu) = dz.head<4>();
    w[kDirPsi] = dz[kPsi];
    w.segment<4>(kDirT) = dz.tail<4>();
    w.segment<4>(kDirU).setZero();
    w.segment<2>(kDirD) = dd.head<2>();
    w.segment<2>(kDirT + 2) += dd.tail<2>();
    w.segment<2>(kDirU + 2) = dd.tail<2>();
    w[kDirections - 1] = 0.0;
    const Tangent& Tg = pool_[static_cast<std::size_t>(at_[static_cast<std::size_t>(t)])].tangent;
    const Vec8 moved = Tg.transpose() * w;  // in the tangent's column order
    Vec12 next;
    next.head<4>() = moved.head<4>();
    next[kPsi] = moved[kColPsi];
    next.segment<3>(kXi) = moved.segment<3>(kColXi) + dz.segment<3>(kXi);
    next.tail<4>() = e_ * dz.tail<4>();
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
    step_map<false>(model, z, u, d, nullptr);
    Y.segment<kDof>(kDof * t) = z.segment<kDof>(kXi);
  }
  return Y.allFinite();
}

}  // namespace uuvmpc
