#pragma once
// The nonlinear MPC's prediction (MpcSettings::formulation = "rti"): the vehicle's nonlinear model
// (eqs. 3-4, model/dynamics.hpp) with the thrusters' lag, linearised along a plan instead of at
// one state (the paper's eq. 5 held over the horizon, control/mpc_prediction.hpp).
//
// The optimal control problem of a sample is the paper's (eqs. 12-15, control/mpc_qp.hpp) with
// the nonlinear prediction: decision variables the moves dU_0 .. dU_{Nc-1} (nu each), inputs
//   v_t = v(k-1) + dU_0 + ... + dU_min(t, Nc-1)   (held after the control horizon),  u_t = G v_t,
// and the model state z = [x; T] (T the delivered thrust) from z_0 = z^(k|k) with the
// estimator's slow force d (earth-frame north and east, heave, yaw; control/estimator.hpp) held:
//   x' = f(x, T + d_b(psi)),  T' = (u - T) / tau,   d_b = [c d1 + s d2, -s d1 + c d2, d3, d4]
// (f of model/dynamics.hpp without current; without the lag T = u at once). One sample is
// `substeps` classical RK4 steps on x, with T(t) = u + (T_0 - u) exp(-t / tau) taken exactly at
// the RK4 stage times. The outputs y_t = [xi eta zeta psi](z_t), t = 1 .. Np, enter the cost
//   J = (Rs - Y)^T Qbar (Rs - Y) + dU^T Rbar dU (+ the soft output limits' slack terms).
//
// Sensitivities: the exact derivative of that discrete map (the RK4 stages' variational
// equations, with the analytic Jacobian VehicleModel::force_jacobian), per sample
//   dz_{t+1} = A_t dz_t + Bu_t du_t + Bd_t dd,
// condensed to Phi = dY/dU (4Np x nu Nc, dense lower block triangle, not Toeplitz).
//
// Real-time iteration (Diehl, Bock and Schloeder, "A real-time iteration scheme for nonlinear
// optimization in optimal feedback control", SIAM J. Control Optim. 43(5), 2005): the previous
// sample's moves shifted by one (the last move 0) are the linearisation point dUbar; prepare()
// rolls them out from the estimator's prediction z^(k|k-1) and builds Phi and the Gauss-Newton
// Hessian E = 2 (Phi^T Qbar Phi + Rbar); the feedback (step) corrects the estimate and embeds it
// to first order, Y(dU) = Ybar + Phi (dU - dUbar) + Gamma (z^(k|k) - z^(k|k-1)), Gamma = dY/dz_0,
// and solves the one QP. The QP is the LPV MPC's in form, with F x_a replaced by the free
// response Ybar - Phi dUbar + Gamma dz_0 (control/mpc_qp.hpp); the same constraints, solvers,
// fallback and saturation priority.
#include <vector>

#include <Eigen/Core>

#include "uuvmpc/control/estimator.hpp"
#include "uuvmpc/control/mpc_prediction.hpp"
#include "uuvmpc/control/mpc_settings.hpp"
#include "uuvmpc/model/dynamics.hpp"

namespace uuvmpc {

class RtiPrediction {
 public:
  using InputMatrix = MpcPrediction::InputMatrix;
  using Mat12x4 = Eigen::Matrix<double, 12, 4>;

  /// Np, Nc samples, nu decision variables per sample; `lag` with the vehicle's time constant
  /// (else the thrust is delivered at once). Allocates every buffer.
  RtiPrediction(const VehicleModel& model, double Ts, const RtiSettings& s, int np, int nc, int nu, bool lag);

  /// Rolls the moves dU (nu Nc) out from z0 = [x; T; d] with the previous input v_prev, and
  /// writes Phi = dY/dU into p (MpcPrediction::set_general) and the outputs Y(dU) (outputs()).
  /// False when the roll-out is not finite. No allocation.
  bool linearise(const VehicleModel& model, const Vec16& z0, const Eigen::VectorXd& v_prev,
                 const Eigen::VectorXd& dU, const InputMatrix& G, MpcPrediction& p) noexcept;
  /// MpcSettings::relinearise_tolerance for the nonlinear MPC: rolls dU out from z0 (no
  /// sensitivities) and, when the plan's Jacobians are within `tolerance` of those of the last
  /// linearise() along it, per sample t
  ///   Ts max_ij |M^-1 (J(nu_t) - J(nu_t,lin))_ij| <= tol,  Ts (|du_t| + |dv_t|) <= tol,
  ///   Ts |dpsi_t| (1 + |u_t| + |v_t| + m (|d1| + |d2|)) <= tol,  Ts m (|dd1| + |dd2|) <= tol
  /// (J = VehicleModel::force_jacobian, m the largest entry of M^-1: the changes of the entries
  /// of the one-step transition the kept sensitivities would miss), keeps Phi, Gamma and the
  /// QP's Hessian, takes the new outputs and moves, and returns true. False (nothing changed)
  /// otherwise, and without a linearisation of this vehicle to keep. No allocation.
  bool keep(const VehicleModel& model, const Vec16& z0, const Eigen::VectorXd& v_prev, const Eigen::VectorXd& dU,
            const InputMatrix& G, double tolerance) noexcept;
  /// Nothing to keep: the next preparation linearises (reset, restore).
  void forget() noexcept { lin_vehicle_ = nullptr; }
  /// The linearised outputs with the moves at zero and the start moved by dz0 (16: x, T, d):
  /// free = Y(dUbar) - Phi dUbar + Gamma dz0, 4Np. No allocation.
  void free_response(const MpcPrediction& p, const Vec16& dz0, Eigen::VectorXd& free) const noexcept;
  /// The nonlinear outputs Y(dU) alone (no sensitivities; bit for bit those of linearise()).
  /// False when not finite. No allocation.
  bool roll_out(const VehicleModel& model, const Vec16& z0, const Eigen::VectorXd& v_prev, const Eigen::VectorXd& dU,
                const InputMatrix& G, Eigen::VectorXd& Y) noexcept;

  /// Y of the last linearise(), 4Np ([xi eta zeta psi] at k+1 .. k+Np).
  [[nodiscard]] const Eigen::VectorXd& outputs() const noexcept { return Y_; }
  /// The moves it was linearised at.
  [[nodiscard]] const Eigen::VectorXd& moves() const noexcept { return dU_lin_; }
  [[nodiscard]] int substeps() const noexcept { return substeps_; }

  /// One sample of the discrete map from z = [x; T] with command u and slow force d, and (when S
  /// is given) its derivative S = d z+/d [z, u, d] (12 x 20). Public for tests and for the
  /// cross-checks. No allocation.
  using Sensitivity = Eigen::Matrix<double, 12, 20>;
  void advance(const VehicleModel& model, Vec12& z, const Vec4& u, const Vec4& d, Sensitivity* S) const noexcept;

 private:
  double Ts_;
  int np_, nc_, nu_;
  int substeps_;
  bool lag_;
  double tau_ = 0.0;
  // Per sample t: A_t = dz_{t+1}/dz_t (12 x 12), Bd_t = dz_{t+1}/dd (12 x 4).
  std::vector<Mat12> A_;
  std::vector<Mat12x4> Bd_;
  // The plan the sensitivities were taken along: the state at the start of each sample, the
  // slow force, the vehicle (keep()); a trial roll-out's outputs.
  std::vector<Vec12> lin_z_;
  Vec4 lin_d_ = Vec4::Zero();
  const VehicleModel* lin_vehicle_ = nullptr;
  Eigen::VectorXd trial_y_;  ///< 4Np
  Eigen::VectorXd Y_;       ///< 4Np
  Eigen::VectorXd dU_lin_;  ///< nu Nc
  Eigen::MatrixXd X_;       ///< 12 x nu Nc: dz_t/dU, running
  Eigen::MatrixXd BuG_;     ///< 12 x nu: Bu_t G
  Eigen::MatrixXd work_;    ///< 12 x nu Nc
  Eigen::VectorXd v_;       ///< nu: the input of a sample
};

}  // namespace uuvmpc
