#pragma once
// Steps 4-5 of the MPC (control/mpc.hpp): the QP of one sample from the prediction
// (control/mpc_prediction.hpp).
//
// Cost (eq. 13, with a diagonal output weight Q, identity in the paper):
//    J = (Rs - Y)^T Qbar (Rs - Y) + dU^T Rbar dU,  Rs = [1 ... 1]^T (x) r   (eq. 12)
// or, with a preview of the reference, Rs = [r(k+1); r(k+2); ...; r(k+Np)]; i.e. the QP
//    min 1/2 dU^T E dU + dU^T f,  E = 2 (Phi^T Qbar Phi + Rbar),  f = -2 Phi^T Qbar (Rs - F x_a),
// whose unconstrained optimum is eq. 14, dU = (Phi^T Qbar Phi + Rbar)^-1 Phi^T Qbar (Rs - F x_a).
// Constraints (eq. 15) over the control horizon, M dU <= gamma, on the decision variables:
//    M = [-C2; C2; -I; I],  gamma = [-Umin + C1 u(k-1); Umax - C1 u(k-1); -dUmin; dUmax]
// (C1 stacks identities, C2 is block lower-triangular of identities). Soft output limits
// (OutputLimits) add one slack per bound: the unknowns become [dU; eps], with the rows
//    Phi_z dU - eps_hi <= zeta_max - (F x_a)_z,  -Phi_z dU - eps_lo <= -zeta_min + (F x_a)_z
// for each predicted sample, eps >= 0, and the exact penalty rho eps + w eps^2 in the cost.
#include <array>

#include <Eigen/Core>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/mpc_prediction.hpp"
#include "uuvmpc/control/mpc_settings.hpp"

namespace uuvmpc {

class MpcQp {
 public:
  /// Sizes and weights from the resolved settings `s` (Np, Q, the reference trajectory and
  /// preview times set), for nu decision variables per sample. Rv starts as zero, the limits as
  /// +-infinity. Allocates every buffer.
  MpcQp(const VehicleModel& model, double Ts, const MpcSettings& s, int nu);

  // Set-up; no allocation (the sizes are fixed at construction).
  void set_input_weight(const Eigen::MatrixXd& Rv) noexcept;
  void set_limits(const Eigen::VectorXd& v_min, const Eigen::VectorXd& v_max, const Eigen::VectorXd& dv_max) noexcept;
  /// Replaces the output weights Q (every Qbar block, configured: no priority weighting).
  void set_output_weight(const Vec4& Q) noexcept;
  /// Every Qbar block = q; `weighted`: q is not the configured Q (SaturationPriority).
  void set_horizon_output_weight(const Vec4& q, bool weighted) noexcept;
  /// E is stale (a new prediction). The next build() makes it again.
  void invalidate_hessian() noexcept { hessian_current_ = false; }
  /// MpcSettings::preview_time in samples per output (1 .. Np).
  void set_preview_samples(const std::array<int, kDof>& samples) noexcept { preview_samples_ = samples; }

  // The reference Rs of this sample (eq. 12 or the preview), then the reference trajectory.
  /// Eq. 12: Np copies of r.
  void hold_reference(const Vec4& r) noexcept;
  /// r(k+1..k+Np) from the preview: held from the first jump at or beyond each output's preview
  /// time (MpcSettings::preview_time); the heading continues from r's (aimed the short way round
  /// at `reference`) by the previewed changes, each the short way round.
  void preview_reference(const Vec4& reference, const Vec4& r, const ReferencePreview& preview) noexcept;
  /// The reference trajectory (MpcSettings::reference_time): the present error e = r(k) - y(k)
  /// decays, w(k+i) = r(k+i) - a^i e. No change without one (shaped() false).
  void shape_reference(const Vec4& e) noexcept;
  /// Rs as given (4 Np).
  void set_reference(const Eigen::Ref<const Eigen::VectorXd>& Rs) noexcept { rs_ = Rs; }
  [[nodiscard]] bool shaped() const noexcept { return reference_pole_.maxCoeff() > 0.0; }

  /// E (eq. 13) of the prediction's Phi, Qbar and Rv, unless it is current. No allocation.
  void update_hessian(const MpcPrediction& p) noexcept;
  /// Eqs. 12-15 for the augmented state xa, the reference set above and the previous decision
  /// variables v_prev. No allocation.
  void build(const MpcPrediction& p, const Eigen::Ref<const Eigen::VectorXd>& xa,
             const Eigen::Ref<const Eigen::VectorXd>& v_prev) noexcept;
  /// The same with the predicted outputs at no move given directly (4Np; F x_a above): the
  /// nonlinear MPC's free response (control/mpc_rti.hpp), with p's Phi general or Toeplitz.
  void build_from_free_response(const MpcPrediction& p, const Eigen::Ref<const Eigen::VectorXd>& free,
                                const Eigen::Ref<const Eigen::VectorXd>& v_prev) noexcept;

  [[nodiscard]] int soft_bounds() const noexcept { return nb_; }
  /// Without soft output limits M is the same at every sample.
  [[nodiscard]] bool constant_constraints() const noexcept { return nb_ == 0; }
  [[nodiscard]] const Eigen::MatrixXd& hessian() const noexcept { return E_; }
  [[nodiscard]] const Eigen::VectorXd& linear() const noexcept { return f_; }
  [[nodiscard]] const Eigen::MatrixXd& constraints() const noexcept { return M_; }
  [[nodiscard]] const Eigen::VectorXd& bounds() const noexcept { return gamma_; }
  [[nodiscard]] const Eigen::VectorXd& reference() const noexcept { return rs_; }
  /// Rs - F x_a of the last build (eqs. 10-12; Rs - the free response): the predicted error
  /// with no further move, 4Np.
  [[nodiscard]] const Eigen::VectorXd& prediction_error() const noexcept { return err_; }
  /// Qbar's diagonal (4Np) and its first block (Q with the priority factors).
  [[nodiscard]] const Eigen::VectorXd& horizon_output_weight() const noexcept { return Qbar_; }
  [[nodiscard]] Vec4 output_weights() const noexcept { return Qbar_.head<kDof>(); }
  /// Q as configured (SaturationPriority scales from it).
  [[nodiscard]] const Vec4& configured_output_weight() const noexcept { return Q_; }
  /// Qbar is not the configured one (a priority weight < 1 is applied).
  [[nodiscard]] bool output_weighted() const noexcept { return qbar_weighted_; }
  [[nodiscard]] const Eigen::MatrixXd& input_weight() const noexcept { return Rv_; }
  [[nodiscard]] const Eigen::VectorXd& v_min() const noexcept { return v_min_; }
  [[nodiscard]] const Eigen::VectorXd& v_max() const noexcept { return v_max_; }
  [[nodiscard]] const Eigen::VectorXd& dv_max() const noexcept { return dv_max_; }
  /// a = exp(-Ts / T_ref) per output (0: no reference trajectory).
  [[nodiscard]] const Vec4& reference_pole() const noexcept { return reference_pole_; }

 private:
  /// E, f, M's output rows and gamma once err_ is set.
  void finish_build(const MpcPrediction& p, const Eigen::Ref<const Eigen::VectorXd>& v_prev) noexcept;

  int np_, nc_, nu_;
  int nb_ = 0;  ///< soft output bounds in force (0, 1 or 2), one slack each
  OutputLimits limits_;
  Vec4 Q_;                 ///< the configured output weights
  Eigen::MatrixXd Rv_;     ///< nu x nu
  Eigen::VectorXd v_min_, v_max_, dv_max_;  ///< nu
  Vec4 reference_pole_ = Vec4::Zero();
  std::array<int, kDof> preview_samples_{};  ///< preview_time in samples per output (1 .. Np)
  Vec4 preview_jump_ = Vec4::Zero();  ///< a second difference of r beyond this is a jump: a_max Ts^2

  Eigen::VectorXd Qbar_;   ///< 4Np
  bool qbar_weighted_ = false;
  Eigen::MatrixXd QM_;     ///< 4Np x nu: Qbar [M_0; ...; M_{Np-1}]
  Eigen::MatrixXd W_;      ///< nu x nu work: a running block-Toeplitz sum of E
  Eigen::MatrixXd QPhi_;   ///< 4Np x nu Nc: Qbar^1/2 Phi (a general Phi)
  Eigen::MatrixXd Wg_;     ///< nu Nc x nu Nc: Phi^T Qbar Phi's lower triangle (a general Phi)
  Eigen::VectorXd sqrt_qbar_, sqrt_qbar_of_;  ///< 4Np: Qbar^1/2, and the Qbar it is of
  Eigen::MatrixXd E_;      ///< (nv + nb) x (nv + nb)
  Eigen::VectorXd f_;      ///< nv + nb
  Eigen::MatrixXd M_;      ///< (4nv + nb (Np + 1)) x (nv + nb): eq. 15, then the soft output rows
  Eigen::VectorXd gamma_;  ///< 4nv + nb (Np + 1)
  Eigen::VectorXd err_;    ///< Rs - F x_a, 4Np
  Eigen::VectorXd qerr_;   ///< Qbar (Rs - F x_a)
  Eigen::VectorXd rs_;     ///< Rs, 4Np
  // E stays that of the prediction while the weights it was built with (copies below) are
  // unchanged; invalidate_hessian() drops it.
  bool hessian_current_ = false;
  Eigen::VectorXd Qbar_used_;
  Eigen::MatrixXd Rv_used_;
};

}  // namespace uuvmpc
