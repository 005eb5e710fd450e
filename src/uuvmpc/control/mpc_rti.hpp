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
// the RK4 stage times (the later stages' sine and cosine of the heading turned from the first's
// by the angle sum: the same to rounding). The outputs y_t = [xi eta zeta psi](z_t),
// t = 1 .. Np, enter the cost
//   J = (Rs - Y)^T Qbar (Rs - Y) + dU^T Rbar dU (+ the soft output limits' slack terms).
//
// Sensitivities: the exact derivative of that discrete map (the RK4 stages' variational
// equations, with the analytic Jacobian VehicleModel::force_jacobian), per sample
//   dz_{t+1} = A_t dz_t + Bu_t du_t + Bd_t dd,
// condensed to Phi = dY/dU (4Np x nu Nc, dense lower block triangle, not Toeplitz). A sample's
// sensitivities are kept while its states stay within MpcSettings::relinearise_tolerance of
// those they were taken between (linearise()).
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

  /// Np, Nc samples, nu decision variables per sample; `lag` with the vehicle's time constant
  /// (else the thrust is delivered at once). Allocates every buffer.
  RtiPrediction(const VehicleModel& model, double Ts, const RtiSettings& s, int np, int nc, int nu, bool lag);

  /// Rolls the moves dU (nu Nc) out from z0 = [x; T; d] with the previous input v_prev, takes
  /// the sensitivities along it, writes Phi = dY/dU into p (MpcPrediction::set_general) and the
  /// outputs Y(dU) (outputs()). False when the roll-out is not finite. No allocation.
  ///
  /// `tolerance` > 0 (MpcSettings::relinearise_tolerance) keeps a sample's sensitivities from
  /// the last linearisation, those of the same sample or of the next (the previous plan one
  /// sample on, as the real-time iteration shifts it), when both ends of the sample are within
  /// it of the states they were taken between (the same vehicle):
  ///   Ts max_ij |M^-1 (J(nu) - J(nu_lin))_ij| <= tol,  Ts (|du| + |dv|) <= tol,
  ///   Ts |dpsi| (1 + |u| + |v| + m (|d1| + |d2|)) <= tol,  and  Ts m (|dd1| + |dd2|) <= tol
  /// (J = VehicleModel::force_jacobian, m the largest entry of M^-1: the changes of the entries
  /// of the one-step transition a kept sensitivity misses). The outputs are always the nonlinear
  /// roll-out's. When every sample keeps its own, Phi (and so the QP's Hessian) is left as it is
  /// (kept_phi()). With 0 every sample is linearised anew.
  bool linearise(const VehicleModel& model, const Vec16& z0, const Eigen::VectorXd& v_prev,
                 const Eigen::VectorXd& dU, const InputMatrix& G, MpcPrediction& p, double tolerance = 0.0) noexcept;
  /// How many samples the last linearise() took new sensitivities for.
  [[nodiscard]] int renewed_samples() const noexcept { return renewed_; }
  /// Whether the last linearise() kept every sample's at its own index, and so Phi.
  [[nodiscard]] bool kept_phi() const noexcept { return phi_kept_; }
  /// Nothing to keep: the next linearisation takes every sample anew (reset, restore).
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
  // The derivative of one sample in the directions the map depends on, transposed (one column
  // per state of x, the directions down it): nu (4), T (4), u (4), psi, the slow force's north
  // and east d1, d2, and one direction that is always zero, so that a column is a whole number
  // of SIMD packets (and each group of four starts on one). The rest is structure: xi, eta,
  // zeta enter nothing (their columns of d z+/d z are those of I), T+ = e T + (1 - e) u with
  // the same e every sample (e_), and heave and yaw d3, d4 act as T and u together (a force
  // that is there from the start of the step).
  static constexpr int kDirections = 16;
  static constexpr int kDirNu = 0, kDirT = 4, kDirU = 8, kDirPsi = 12, kDirD = 13;
  // The columns: the states in the order [u v w r psi | xi eta zeta], the five an RK4 stage
  // reads first (the positions enter nothing), so that a stage's input is the leading block.
  static constexpr int kColPsi = 4, kColXi = 5, kColEta = 6, kColZeta = 7;
  static constexpr int kStateOfCol[8] = {kU, kV, kW, kR, kPsi, kXi, kEta, kZeta};
  using Tangent = Eigen::Matrix<double, kDirections, 8>;
  /// One sample of the map (advance()), and with kWithTangent its derivative in the directions
  /// above into *dx; mj0, when given, is M^-1 J at z (the first stage's, as linearise() has it).
  template <bool kWithTangent>
  void step_map(const VehicleModel& model, Vec12& z, const Vec4& u, const Vec4& d, Tangent* dx,
                const Mat4* mj0 = nullptr) const noexcept;
  /// Whether the state z (M^-1 J at it: mj) is within tolerance of lin (at it: mj_lin).
  [[nodiscard]] bool near(const Vec12& z, const Mat4& mj, const Vec12& lin, const Mat4& mj_lin, const Vec4& d,
                          const Vec4& d_lin, double m, double tolerance) const noexcept;
  /// Phi from the samples' tangents, dz_{t+1}/dU = A_t dz_t/dU + Bu_t G on the moves that reach
  /// v_t (j <= min(t, Nc - 1)).
  void condense(const InputMatrix& G, Eigen::MatrixXd& Phi) noexcept;

  double Ts_;
  int np_, nc_, nu_;
  int substeps_;
  bool lag_;
  double tau_ = 0.0;
  double e_ = 0.0;  ///< dT+/dT of one sample
  double e_half_ = 0.0, e_full_ = 0.0;  ///< the lag's e over half an RK4 step and a whole one
  // A sample's linearisation: its tangent, the states it was taken between, M^-1 J at them and
  // the slow force. The samples' are slots of a pool twice the horizon (at_[t]: sample t's), so
  // that a new linearisation can keep a sample's at its own index or one on (the plan shifted
  // by a sample) while it takes the others anew, without copying any.
  struct SampleLinearisation {
    Tangent tangent = Tangent::Zero();
    Vec12 start = Vec12::Zero(), end = Vec12::Zero();
    Mat4 mj_start = Mat4::Zero(), mj_end = Mat4::Zero();
    Vec4 d = Vec4::Zero();
    Eigen::Matrix<double, 8, 13> blocks = Eigen::Matrix<double, 8, 13>::Zero();  ///< transition_blocks()
  };
  /// Gathers l.blocks from l.tangent.
  static void transition_blocks(SampleLinearisation& l) noexcept;
  std::vector<SampleLinearisation> pool_;
  std::vector<int> at_, next_at_;
  std::vector<char> in_use_;
  const VehicleModel* lin_vehicle_ = nullptr;
  int renewed_ = 0;
  bool phi_kept_ = false;
  Eigen::VectorXd Y_;       ///< 4Np
  Eigen::VectorXd dU_lin_;  ///< nu Nc
  // dx_t/dU (8 x nu Nc, its rows in condense()'s order), running.
  Eigen::Matrix<double, 8, Eigen::Dynamic> X_, work_;
  Eigen::Matrix<double, 8, Eigen::Dynamic> BuG_, TG_;  ///< Bu_t G, A_T,t G (condense())
  std::vector<double> lag_reach_;                      ///< 1 - e^n, n = 0 .. Np
  Eigen::VectorXd v_;   ///< nu: the input of a sample
};

}  // namespace uuvmpc
