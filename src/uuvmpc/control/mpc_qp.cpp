#include "uuvmpc/control/mpc_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {

MpcQp::MpcQp(const VehicleModel& model, double Ts, const MpcSettings& s, int nu)
    : np_(s.Np), nc_(s.Nc), nu_(nu), nb_(s.output_limits.count()), limits_(s.output_limits), Q_(*s.Q) {
  const int np = np_, nc = nc_, n = nu * nc;
  const int nv = n + nb_, m = 4 * n + nb_ * (np + 1);  // QP unknowns [dU; eps] and rows
  // The largest acceleration of each DOF (xi, eta: the weaker horizontal one, the earth frame
  // turns with the heading).
  const Vec4 u_max = model.vehicle().thrusters.smaller();
  const Mat4& Mm = model.mass_matrix();
  for (int i = 0; i < kDof; ++i) {
    const double T = (*s.reference_time)[i];
    reference_pole_[i] = T > 0.0 ? std::exp(-Ts / T) : 0.0;
    preview_samples_[i] = np;
    const double a_max = i < 2 ? std::min(u_max[0] / Mm(0, 0), u_max[1] / Mm(1, 1)) : u_max[i] / Mm(i, i);
    preview_jump_[i] = a_max * Ts * Ts;
    if (s.preview_time) preview_samples_[i] = std::clamp(static_cast<int>(std::lround((*s.preview_time)[i] / Ts)), 1, np);
  }
  Rv_ = Eigen::MatrixXd::Zero(nu, nu);
  const double inf = std::numeric_limits<double>::infinity();
  v_min_ = Eigen::VectorXd::Constant(nu, -inf);
  v_max_ = Eigen::VectorXd::Constant(nu, inf);
  dv_max_ = Eigen::VectorXd::Constant(nu, inf);
  QM_ = Eigen::MatrixXd::Zero(kDof * np, nu);
  QPhi_ = Eigen::MatrixXd::Zero(kDof * np, n);
  sqrt_qbar_ = Eigen::VectorXd::Zero(kDof * np);
  sqrt_qbar_of_ = Eigen::VectorXd::Constant(kDof * np, -1.0);  // (no weight is negative: computed at first use)
  Wg_ = Eigen::MatrixXd::Zero(n, n);
  W_ = Eigen::MatrixXd::Zero(nu, nu);
  E_ = Eigen::MatrixXd::Zero(nv, nv);
  f_ = Eigen::VectorXd::Zero(nv);
  gamma_ = Eigen::VectorXd::Zero(m);
  err_ = Eigen::VectorXd::Zero(kDof * np);
  qerr_ = Eigen::VectorXd::Zero(kDof * np);
  rs_ = Eigen::VectorXd::Zero(kDof * np);
  Qbar_ = Q_.replicate(np, 1);
  Qbar_used_ = Qbar_;
  Rv_used_ = Rv_;
  // Eq. 15: M = [-C2; C2; -I; I], C2 block lower-triangular of identities. Constant.
  M_ = Eigen::MatrixXd::Zero(m, nv);
  for (int i = 0; i < nc; ++i) {
    for (int j = 0; j <= i; ++j) {
      M_.block(nu * i, nu * j, nu, nu) = -Eigen::MatrixXd::Identity(nu, nu);
      M_.block(n + nu * i, nu * j, nu, nu) = Eigen::MatrixXd::Identity(nu, nu);
    }
  }
  M_.block(2 * n, 0, n, n) = -Eigen::MatrixXd::Identity(n, n);
  M_.block(3 * n, 0, n, n) = Eigen::MatrixXd::Identity(n, n);
  // Soft output rows: -eps <= 0 (constant); the Phi rows are filled by build(). The slack
  // columns of the output rows are -1 (constant).
  for (int b = 0; b < nb_; ++b) {
    M_.block(4 * n + b * np, n + b, np, 1).setConstant(-1.0);
    M_(4 * n + nb_ * np + b, n + b) = -1.0;
  }
}

void MpcQp::set_input_weight(const Eigen::MatrixXd& Rv) noexcept {
  Rv_ = Rv;
  hessian_current_ = false;
}

void MpcQp::set_limits(const Eigen::VectorXd& v_min, const Eigen::VectorXd& v_max,
                       const Eigen::VectorXd& dv_max) noexcept {
  v_min_ = v_min;
  v_max_ = v_max;
  dv_max_ = dv_max;
}

void MpcQp::set_output_weight(const Vec4& Q) noexcept {
  Q_ = Q;
  Qbar_ = Q.replicate(np_, 1);
  qbar_weighted_ = false;
  hessian_current_ = false;
}

void MpcQp::set_horizon_output_weight(const Vec4& q, bool weighted) noexcept {
  for (int i = 0; i < np_; ++i) Qbar_.segment<kDof>(kDof * i) = q;
  qbar_weighted_ = weighted;
}

void MpcQp::hold_reference(const Vec4& r) noexcept {
  for (int i = 0; i < np_; ++i) rs_.segment<kDof>(kDof * i) = r;  // eq. 12
}

void MpcQp::preview_reference(const Vec4& reference, const Vec4& r, const ReferencePreview& preview) noexcept {
  // Per output, the first jump at or beyond its preview_time: the reference from there on is
  // held at its value before the jump (MpcSettings::preview_time).
  std::array<int, kDof> hold{};
  for (int d = 0; d < kDof; ++d) {
    hold[d] = np_;
    for (int i = std::max(preview_samples_[d], 1); i < np_; ++i) {
      const double before = i >= 2 ? preview(d, i - 2) : reference[d];
      double d1 = preview(d, i) - preview(d, i - 1), d0 = preview(d, i - 1) - before;
      if (d == 3) {
        d1 = wrap_angle(d1);
        d0 = wrap_angle(d0);
      }
      if (std::abs(d1 - d0) > preview_jump_[d]) {
        hold[d] = i;
        break;
      }
    }
  }
  // r(k+i) from the preview; the heading continues from r's by the previewed changes, each the
  // short way round, so a turn through +-pi stays continuous over the horizon.
  Vec4 prev_value = reference, prev_r = r;
  for (int i = 0; i < np_; ++i) {
    Vec4 p;  // r(k+1+i), held from a jump beyond each output's preview_time
    for (int d = 0; d < kDof; ++d) p[d] = preview(d, std::min(i, hold[d] - 1));
    Vec4 ri = p;
    ri[3] = prev_r[3] + wrap_angle(p[3] - prev_value[3]);
    rs_.segment<kDof>(kDof * i) = ri;
    prev_value = p;
    prev_r = ri;
  }
}

void MpcQp::shape_reference(const Vec4& e0) noexcept {
  // w(k+i) = r(k+i) - a^i (r(k) - y(k)); a previewed or moving reference is kept as it is.
  Vec4 e = e0;
  for (int i = 0; i < np_; ++i) {
    e = reference_pole_.cwiseProduct(e);
    rs_.segment<kDof>(kDof * i) -= e;
  }
}

void MpcQp::update_hessian(const MpcPrediction& p) noexcept {
  // qp::same_entries, not Eigen's == (which with assertions on costs more than the check is
  // worth): prepare() and the step each ask.
  if (hessian_current_ && qp::same_entries(Qbar_, Qbar_used_) && qp::same_entries(Rv_, Rv_used_)) return;
  const int nu = nu_;
  const int np = np_, nc = nc_;
  if (!p.toeplitz()) {
    // A general Phi (the nonlinear MPC's): E/2 = Phi^T Qbar Phi + Rbar = S^T S + Rbar with
    // S = Qbar^1/2 Phi, one triangle by a symmetric rank update (half the products of Phi^T Qbar
    // Phi; a product this size needs no heap: Eigen's stack blocks), mirrored: symmetric bit
    // for bit.
    const int n = nu * nc;
    if (!qp::same_entries(Qbar_, sqrt_qbar_of_)) {
      sqrt_qbar_ = Qbar_.cwiseSqrt();
      sqrt_qbar_of_ = Qbar_;
    }
    for (int j = 0; j < n; ++j) QPhi_.col(j) = sqrt_qbar_.cwiseProduct(p.Phi().col(j));  // (whole columns: SIMD)
    Wg_.setZero();
    Wg_.selfadjointView<Eigen::Lower>().rankUpdate(QPhi_.transpose());
    auto E = E_.topLeftCorner(n, n);
    E.triangularView<Eigen::Lower>() = 2.0 * Wg_;
    E.triangularView<Eigen::StrictlyUpper>() = 2.0 * Wg_.transpose();
    for (int j = 0; j < nc; ++j) E_.block(nu * j, nu * j, nu, nu) += Rv_ + Rv_.transpose();
    Qbar_used_ = Qbar_;
    Rv_used_ = Rv_;
    hessian_current_ = true;
    return;
  }
  // Block Toeplitz Phi(i, j) = M_{i-j}: for k >= j, with d = k - j,
  //   E(j, k)/2 = sum_{i=k..Np-1} M_{i-j}^T Q M_{i-k} + [j = k] Rv = W_d(Np-1-k) + [d = 0] Rv,
  //   W_d(L) = sum_{l=0..L} M_{l+d}^T Q M_l,
  // so each diagonal d of blocks is one running sum: W_d(Np - Nc) for the last block column,
  // then one 4-row term more per block up the diagonal (Nc Np small products in all, instead
  // of the 4Np x nv x nv product Phi^T Qbar Phi). E is symmetric bit for bit by construction.
  const auto Mv = p.Phi().leftCols(nu);
  QM_.noalias() = Qbar_.asDiagonal() * Mv;
  for (int d = 0; d < nc; ++d) {
    const int len = kDof * (np - nc + 1);
    W_.noalias() = Mv.middleRows(kDof * d, len).transpose().lazyProduct(QM_.topRows(len));
    for (int k = nc - 1;; --k) {
      const int j = k - d;
      auto block = E_.block(nu * j, nu * k, nu, nu);
      if (d == 0) {
        block = W_ + W_.transpose();  // 2 W, symmetric bit for bit (a + b = b + a)
        block += Rv_ + Rv_.transpose();
      } else {
        block = 2.0 * W_;
        E_.block(nu * k, nu * j, nu, nu) = block.transpose();
      }
      if (k == d) break;
      const int l = np - k;  // the next block up the diagonal sums l = 0..Np-k
      W_.noalias() += Mv.middleRows(kDof * (l + d), kDof).transpose().lazyProduct(QM_.middleRows(kDof * l, kDof));
    }
  }
  Qbar_used_ = Qbar_;
  Rv_used_ = Rv_;
  hessian_current_ = true;
}

void MpcQp::build(const MpcPrediction& p, const Eigen::Ref<const Eigen::VectorXd>& xa,
                  const Eigen::Ref<const Eigen::VectorXd>& v_prev) noexcept {
  // Eqs. 12-13: err = Rs - F x_a.
  err_.noalias() = -p.F() * xa;
  err_ += rs_;
  finish_build(p, v_prev);
}

void MpcQp::build_from_free_response(const MpcPrediction& p, const Eigen::Ref<const Eigen::VectorXd>& free,
                                     const Eigen::Ref<const Eigen::VectorXd>& v_prev) noexcept {
  err_ = rs_ - free;
  finish_build(p, v_prev);
}

void MpcQp::finish_build(const MpcPrediction& p, const Eigen::Ref<const Eigen::VectorXd>& v_prev) noexcept {
  const int nu = nu_, n = nu * nc_;
  const Eigen::MatrixXd& Phi = p.Phi();
  const Eigen::VectorXd& Rs = rs_;
  // E = 2 (Phi^T Qbar Phi + Rbar);  f = -2 Phi^T Qbar err.
  const int np = np_, nc = nc_;
  update_hessian(p);
  qerr_ = Qbar_.cwiseProduct(err_);
  if (p.toeplitz()) {
    // f_j = -2 sum_{i>=j} M_{i-j}^T Q err_i  (block row j of -2 Phi^T Qbar err).
    for (int j = 0; j < nc; ++j) {
      const int len = kDof * (np - j);
      f_.segment(nu * j, nu).noalias() = -2.0 * (Phi.leftCols(nu).topRows(len).transpose() * qerr_.segment(kDof * j, len));
    }
  } else {
    f_.head(n).noalias() = Phi.leftCols(n).transpose() * qerr_;
    f_.head(n) *= -2.0;
  }
  // Soft output limits: the depth rows of Phi and of F x_a (= Rs - err) for every predicted sample.
  const OutputLimits& ol = limits_;
  ol.for_each_bound([&](int b, int sign, double bound) {
    const int row0 = 4 * n + b * np;
    for (int i = 0; i < np; ++i) {
      const int r = kDof * i + 2;  // zeta
      // Row r of Phi: M_{i-j}'s row 2 in block column j <= i (zeros beyond: set at construction).
      for (int j = 0; j <= std::min(i, nc - 1); ++j) {
        M_.row(row0 + i).segment(nu * j, nu) = static_cast<double>(sign) * Phi.row(r).segment(nu * j, nu);
      }
      gamma_[row0 + i] = sign * (bound - (Rs[r] - err_[r]));
    }
    E_(n + b, n + b) = 2.0 * ol.slack_weight;
    f_[n + b] = ol.penalty;
    gamma_[4 * n + nb_ * np + b] = 0.0;
  });
  // Eq. 15: gamma = [-Umin + C1 u(k-1); Umax - C1 u(k-1); -dUmin; dUmax], dUmin = -dUmax.
  for (int j = 0; j < nc; ++j) {
    gamma_.segment(nu * j, nu) = v_prev - v_min_;
    gamma_.segment(n + nu * j, nu) = v_max_ - v_prev;
    gamma_.segment(2 * n + nu * j, nu) = dv_max_;
    gamma_.segment(3 * n + nu * j, nu) = dv_max_;
  }
}

}  // namespace uuvmpc
