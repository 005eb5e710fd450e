#pragma once
// Steps 2-3 of the MPC (control/mpc.hpp): the augmented incremental model and the prediction
// over the horizon, condensed to the decision moves.
//
// Augmented incremental model (eqs. 6-7), x_a(k) = [z(k) - z(k-1); y(k)] (n + 4 states):
//    Aa = [Am 0; Cm Am I],  Ba = [Bm; Cm Bm],  Ca = [0 I],  Cm picks [xi eta zeta psi] of z.
// Prediction (eqs. 8-10) over Np samples with moves over Nc samples, Y = F x_a + Phi dU:
//    F = [Ca Aa; Ca Aa^2; ...; Ca Aa^Np],  Phi(i, j) = Ca Aa^(i-j) Ba G  (i >= j, block lower-triangular),
// with the decision variables v entering the thrust through u = G v (G = I for the wrench MPC).
#include <Eigen/Core>

#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

class MpcPrediction {
 public:
  using InputMatrix = Eigen::Matrix<double, kDof, Eigen::Dynamic>;

  /// Np and Nc samples, nz model states (8, or 12 with the thrusters' lag), nu decision
  /// variables per sample. G starts as the identity (nu = 4) or zero. Allocates every buffer.
  MpcPrediction(int np, int nc, int nz, int nu);

  /// u = G v (4 x nu). Effective from the next build(). No allocation.
  void set_input_matrix(const InputMatrix& G) noexcept;
  /// F and Phi (eqs. 8-10) of the discrete model md, of which the first nz states are used.
  /// No allocation.
  void build(const ActuatedModel& md) noexcept;

  /// Phi to be written by a prediction that is not the LPV one (control/mpc_rti.hpp): a dense
  /// lower block triangle, not Toeplitz (F is not used then). Effective until the next build().
  Eigen::MatrixXd& set_general() noexcept {
    toeplitz_ = false;
    return Phi_;
  }
  /// Phi is block Toeplitz (built by build()): MpcQp takes E and f by that structure.
  [[nodiscard]] bool toeplitz() const noexcept { return toeplitz_; }

  [[nodiscard]] int horizon() const noexcept { return np_; }
  [[nodiscard]] int control_horizon() const noexcept { return nc_; }
  [[nodiscard]] int model_states() const noexcept { return nz_; }
  [[nodiscard]] int inputs() const noexcept { return nu_; }
  [[nodiscard]] const InputMatrix& input_matrix() const noexcept { return G_; }
  /// G = I (nu = 4): Ba G = Ba, and the wrench is v itself.
  [[nodiscard]] bool identity_input() const noexcept { return identity_input_; }
  /// max_j |G(i, j)| per DOF.
  [[nodiscard]] const Vec4& input_row_max() const noexcept { return g_row_max_; }
  /// F of eq. 10, 4Np x (n + 4).
  [[nodiscard]] const Eigen::MatrixXd& F() const noexcept { return F_; }
  /// Phi of eq. 10, 4Np x nu Nc, block Toeplitz: its first block column holds the Markov
  /// parameters M_0..M_{Np-1}, block (i, j) is M_{i-j}.
  [[nodiscard]] const Eigen::MatrixXd& Phi() const noexcept { return Phi_; }
  /// Bm G, n x nu: the decision variables' effect on the model state over one sample.
  [[nodiscard]] const Eigen::MatrixXd& input_effect() const noexcept { return BmG_; }

 private:
  int np_, nc_, nz_, nu_;
  InputMatrix G_;
  Vec4 g_row_max_ = Vec4::Ones();
  bool identity_input_ = false;
  bool toeplitz_ = true;
  Eigen::MatrixXd F_;    ///< 4Np x (n + 4)
  Eigen::MatrixXd Phi_;  ///< 4Np x nu Nc
  Eigen::MatrixXd BmG_;  ///< n x nu
};

}  // namespace uuvmpc
