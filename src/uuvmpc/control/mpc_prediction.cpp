#include "uuvmpc/control/mpc_prediction.hpp"

#include <type_traits>

namespace uuvmpc {

namespace {

/// True when Am (the z block of Ad, states ordered nu, eta[, T]) has the block pattern of the
/// vehicle models:  Am = [Avv 0 AvT; Aev I AeT; 0 0 diag(a)]  (the T rows and block only for
/// NZ = 12). The body velocities do not depend on the position or the heading (eq. 5's A has no
/// eta columns in its nu rows), eta integrates the velocities (eta block exactly I), and each
/// thrust state lags on its own. The matrix exponential keeps these zeros and ones exactly at
/// every state tried; a model that couples the blocks takes the general product instead.
template <int NZ>
bool has_vehicle_pattern(const Eigen::Matrix<double, NZ, NZ>& Am) noexcept {
  if (!Am.template block<4, 4>(0, 4).isZero(0.0)) return false;
  if (Am.template block<4, 4>(4, 4) != Eigen::Matrix4d::Identity()) return false;
  if constexpr (NZ == 12) {
    if (!Am.template block<4, 8>(8, 0).isZero(0.0)) return false;
    const Eigen::Matrix4d T = Am.template block<4, 4>(8, 8);
    if (T != Eigen::Matrix4d(T.diagonal().asDiagonal())) return false;
  }
  return true;
}

/// One step of P_{k+1} = P_k Am on the vehicle pattern (has_vehicle_pattern): P's eta block
/// stays I (P_1 = Cm Am has it, and I Aee = I), so only
///   Pv <- Pv Avv + Aev,   PT <- Pv AvT + AeT + PT diag(a),
/// 2 x 64 multiply-adds and 16 scalings instead of the 4 x 12 x 12 of the general product. The
/// terms are summed in the general product's order (the dropped ones are exact zeros), so the
/// result is the same.
template <int NZ>
void advance_on_pattern(Eigen::Matrix<double, 4, NZ>& P, const Eigen::Matrix<double, NZ, NZ>& Am) noexcept {
  Eigen::Matrix<double, 4, NZ> next;
  for (int c = 0; c < 4; ++c) {
    Eigen::Vector4d acc = P.col(0) * Am(0, c);
    for (int k = 1; k < 4; ++k) acc += P.col(k) * Am(k, c);
    next.col(c) = acc + Am.template block<4, 1>(4, c);
  }
  next.template middleCols<4>(4) = P.template middleCols<4>(4);  // I
  if constexpr (NZ == 12) {
    for (int c = 8; c < 12; ++c) {
      Eigen::Vector4d acc = P.col(0) * Am(0, c);
      for (int k = 1; k < 4; ++k) acc += P.col(k) * Am(k, c);
      acc += Am.template block<4, 1>(4, c);
      next.col(c) = acc + P.col(c) * Am(c, c);
    }
  }
  P = next;
}

/// Eqs. 8-10 by structure, for an n-state model z (NZ = n, fixed so that the 4 x n products
/// below are unrolled). With Aa = [Am 0; Cm Am I], Ba = [Bm; Cm Bm], Ca = [0 I]:
///   Aa^i = [Am^i 0; Cm (Am + ... + Am^i) I],  so  Ca Aa^i = [S_i  I],  S_i = sum_{k=1..i} Cm Am^k,
///   Markov parameter M_i = Ca Aa^i Ba G = (Cm + S_i) Bm G.
/// One 4 x n by n x n product per sample (P_k = Cm Am^k by P_{k+1} = P_k Am, on Am's block
/// pattern where it has it) instead of the (n + 4)-square powers of Aa. F's block row i is
/// Ca Aa^{i+1} = [S_{i+1}  I] (the I blocks are written once, at construction); the Markov
/// parameters [M_0; ...; M_{Np-1}] are the first block column of Phi, Phi(i, j) = M_{i-j}.
/// NU: the number of decision inputs when fixed (4, the wrench MPC), else Eigen::Dynamic; the
/// 4-row blocks written per sample are fixed-size, so Eigen copies them unrolled (with its
/// assertions on, the dynamic-size copies cost as much as the products).
template <int NZ, int NU>
void predict_by_structure(const ActuatedModel& md, const Eigen::MatrixXd& BmG_dynamic, int np, int nu,
                          Eigen::MatrixXd& F, Eigen::MatrixXd& Phi) noexcept {
  using Row = Eigen::Matrix<double, 4, NZ>;
  using Input = std::conditional_t<NU == Eigen::Dynamic, const Eigen::MatrixXd&, const Eigen::Matrix<double, NZ, NU>>;
  const Input BmG = BmG_dynamic;
  const Eigen::Matrix<double, NZ, NZ> Am = md.Ad.template topLeftCorner<NZ, NZ>();
  const bool pattern = has_vehicle_pattern<NZ>(Am);
  Row P = Am.template middleRows<4>(4);  // Cm Am (Cm picks z(4..7))
  Row S = P;                             // S_1
  const auto CmBmG = BmG.template middleRows<4>(4);
  Phi.template block<4, NU>(0, 0, 4, nu) = CmBmG;  // M_0 = Cm Bm G
  F.template block<4, NZ>(0, 0) = S;
  for (int i = 1; i < np; ++i) {
    auto markov = Phi.template block<4, NU>(4 * i, 0, 4, nu);
    markov.noalias() = S.lazyProduct(BmG);
    markov += CmBmG;  // (Cm + S_i) Bm G
    if (pattern) {
      advance_on_pattern<NZ>(P, Am);
    } else {
      P = P.lazyProduct(Am).eval();  // coefficient-wise: Eigen would send a 4 x 12 x 12 product to its GEMM
    }
    S += P;  // S_{i+1}
    F.template block<4, NZ>(4 * i, 0) = S;
  }
}

}  // namespace

MpcPrediction::MpcPrediction(int np, int nc, int nz, int nu)
    : np_(np),
      nc_(nc),
      nz_(nz),
      nu_(nu),
      G_(InputMatrix::Zero(kDof, nu)),
      F_(Eigen::MatrixXd::Zero(kDof * np, nz + kDof)),
      Phi_(Eigen::MatrixXd::Zero(kDof * np, nu * nc)),
      BmG_(Eigen::MatrixXd::Zero(nz, nu)) {
  if (nu == kDof) G_.setIdentity();
  g_row_max_ = G_.cwiseAbs().rowwise().maxCoeff();
  identity_input_ = nu == kDof;
  for (int i = 0; i < np; ++i) F_.block(kDof * i, nz, kDof, kDof).setIdentity();  // F = [S_{i+1}  I]: the I are constant
}

void MpcPrediction::set_input_matrix(const InputMatrix& G) noexcept {
  G_ = G;
  g_row_max_ = G_.cwiseAbs().rowwise().maxCoeff();  // changes only with the thrusters' health
  identity_input_ = false;
}

void MpcPrediction::build(const ActuatedModel& md) noexcept {
  const int nz = nz_, nu = nu_;
  toeplitz_ = true;
  // The decision variables enter through G: Bm G (G = I for the wrench MPC: Bm itself).
  if (identity_input_) {
    BmG_ = md.Bd.topLeftCorner(nz, kDof);
  } else {
    BmG_.noalias() = md.Bd.topRows(nz).lazyProduct(G_);
  }
  if (nz == 12) {
    if (nu == kDof) {
      predict_by_structure<12, kDof>(md, BmG_, np_, nu, F_, Phi_);
    } else {
      predict_by_structure<12, Eigen::Dynamic>(md, BmG_, np_, nu, F_, Phi_);
    }
  } else if (nu == kDof) {
    predict_by_structure<8, kDof>(md, BmG_, np_, nu, F_, Phi_);
  } else {
    predict_by_structure<8, Eigen::Dynamic>(md, BmG_, np_, nu, F_, Phi_);
  }
  // Phi(i, j) = M_{i-j}: block column j is block column 0 moved down j blocks (zeros above).
  for (int j = 1; j < nc_; ++j) {
    Phi_.block(kDof * j, nu * j, kDof * (np_ - j), nu) = Phi_.block(0, 0, kDof * (np_ - j), nu);
  }
}

}  // namespace uuvmpc
