#pragma once
// SaturationPriority (control/mpc_settings.hpp) in the MPC's step: which DOFs have saturated,
// their output weights in Qbar, and the lexicographic stages that solve the QP of a sample
// (control/mpc_qp.hpp) for the outputs that can still be held first (Kerrigan & Maciejowski,
// "Designing model predictive controllers with prioritised constraints and objectives", IEEE
// CACSD 2002).
#include <array>

#include <Eigen/Core>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/mpc_prediction.hpp"
#include "uuvmpc/control/mpc_qp.hpp"
#include "uuvmpc/control/mpc_settings.hpp"
#include "uuvmpc/qp/active_set.hpp"

namespace uuvmpc {

class MpcSupervisor {
 public:
  /// Per body DOF (X Y Z N): what changes from sample to sample.
  struct State {
    Vec4 level = Vec4::Zero();         ///< at-limit level
    Vec4 weight = Vec4::Ones();        ///< w, 1 = the configured Q
    std::array<bool, kDof> saturated = {};
    Vec4 error = Vec4::Zero();         ///< the last sample's tracking error
    std::array<bool, kDof> given_up = {};   ///< lexicographic: given up for the next step
    std::array<int, kDof> given_up_hold = {};  ///< samples it stays given up at least (time_constant)
    Vec4 plan_error = Vec4::Zero();    ///< the applied plan's error at k + Np
    bool plan_valid = false;           ///< plan_error is from a plan applied at the last sample
  };

  /// For the QPs of `qp` (its sizes; with constant constraints stage 1's row data is prepared
  /// now) with sample time Ts and nu decision variables per sample. Allocates every buffer.
  MpcSupervisor(const MpcSettings& s, double Ts, const MpcQp& qp, int nu);

  /// Nothing saturated, every weight 1. No allocation.
  void reset() noexcept { run_ = {}; }
  /// Qbar of qp from the weights w at heading psi: the diagonal of R(psi) diag(w_X, w_Y) R(psi)^T
  /// on xi and eta, w_Z and w_N on zeta and psi (the configured Q, bit for bit, while every w = 1).
  void weigh(double psi, MpcQp& qp) const noexcept;
  /// This sample's tracking errors per body DOF, R(psi)^T (eq. 3's rotation) on the earth-frame
  /// ones, psi the heading of the output y.
  void measure(const Vec4& reference, const Vec4& y) noexcept;
  [[nodiscard]] bool any_given_up() const noexcept {
    return run_.given_up[0] || run_.given_up[1] || run_.given_up[2] || run_.given_up[3];
  }
  /// The lexicographic stages 1 and 2 on this sample's QP, whose verified answer is dU. True
  /// when stage 2's answer (stage_moves()) is to be applied instead; info.priority_failed when a
  /// stage could not be verified. No allocation.
  bool solve_stages(const MpcPrediction& p, const MpcQp& qp, const Eigen::VectorXd& dU, StepInfo& info) noexcept;
  [[nodiscard]] const Eigen::VectorXd& stage_moves() const noexcept { return stage2_.result().x; }
  /// After the command: the plan's error at the end of the horizon (moved: dU was applied), and
  /// the levels, states and weights after the decision variables v (wrench u = G v). No
  /// allocation.
  void update(const MpcPrediction& p, const MpcQp& qp, const Eigen::VectorXd& dU, bool moved,
              const Eigen::VectorXd& v, const Vec4& u) noexcept;

  [[nodiscard]] const std::array<bool, kDof>& saturated() const noexcept { return run_.saturated; }
  [[nodiscard]] const Vec4& weights() const noexcept { return run_.weight; }
  [[nodiscard]] const Vec4& levels() const noexcept { return run_.level; }
  [[nodiscard]] const std::array<bool, kDof>& given_up() const noexcept { return run_.given_up; }
  [[nodiscard]] const State& state() const noexcept { return run_; }
  void restore(const State& s) noexcept { run_ = s; }

 private:
  SaturationPriority p_;
  int np_, nc_, nu_;
  double Ts_;
  double gain_ = 0.0;   ///< Ts / (time_constant + Ts)
  double ratio_ = 0.0;  ///< weight_factor^(Ts / ramp_time), 0 for no ramp
  State run_;
  // Work of one step.
  Vec4 e_prev_ = Vec4::Zero();      ///< the previous sample's error (measure())
  Mat4 to_body_ = Mat4::Identity();  ///< R(psi)^T at this sample's heading
  Eigen::VectorXd v_end_;           ///< nu: the plan's input after its Nc moves
  // The lexicographic stages' QPs (stage 2 has 2 Np band rows per output, zero rows for the
  // outputs not held).
  qp::ActiveSetSolver stage1_;
  qp::ActiveSetSolver stage2_;
  Eigen::MatrixXd E1_;      ///< stage 1's Hessian
  Eigen::VectorXd f1_;      ///< stage 1's linear term
  Eigen::MatrixXd M2_;      ///< stage 2's rows: M, then the band rows
  Eigen::VectorXd gamma2_;
  Eigen::VectorXd q1_;      ///< stage 1's Qbar (given-up outputs 0)
  Eigen::MatrixXd qphi_;    ///< 4Np x nv: diag(q1) Phi
  Eigen::MatrixXd W1_;      ///< nv x nv
  Eigen::VectorXd qerr1_;   ///< 4Np: q1 (Rs - F x_a), then Phi dU
  Eigen::VectorXd y1_;      ///< 4Np: stage 1's predicted Phi dU1 (and the first QP's, for the check)
};

}  // namespace uuvmpc
