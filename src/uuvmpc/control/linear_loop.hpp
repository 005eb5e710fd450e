#pragma once
// The closed loop of a model-based controller and its estimator, linearised at an operating point
// (the vehicle at rest, holding its position and heading), constraints inactive: what
// `uuvmpc review` reports and what the MPC's noise-aware default tuning uses (docs/estimation.md,
// "The linear loop", equations L1-L6).
//
// L1. The plant is the controller's own model there, z = [x; T] (with the vehicle's thruster lag):
//       z(k+1) = Ap z(k) + Bp u(k),
//     measured by every declared sensor component as if at every sample, with the variance of the
//     information it gives per sample: sigma^2 / n, n its readings per sample (rate Ts, or
//     1 / every). A sensor's readings fall in two groups: those that describe the sample itself
//     and arrive in time ("now": no latency, taken at a sample instant) and the others ("late":
//     between samples, or after a latency), which the estimator fuses into the sample before
//     and re-runs from (E7). The late group is taken as a reading of z(k-1) that arrives at k.
//     v is that noise.
// L2. The estimator at its steady state for that sensor set (its Riccati recursion, late then now
//     updates, iterated to convergence), gains K_l and K_n:
//       z^_b = z^+(k-1) + K_l (y_late - H_l z^+(k-1)),    z^- = A z^_b + B u(k-1),
//       z^+(k) = z^- + K_n (y_now - H_n z^-).
// L3. The controller's law:
//     MPC  (unconstrained, eq. 14): x_a = [z^+(k) - z^_b; y], y = C z^+ (output "estimate") or the
//          measured outputs, dv = -Kx x_a with Kx the first move of (Phi^T Qbar Phi + Rbar)^-1
//          Phi^T Qbar F, u = u_prev + G dv (G the decision variables' wrench: I, or the thruster
//          layout's B);
//     LQR  u = -Kx x^+ - Kq q,  q(k+1) = q + Ts C x^+  (the residual's integral, lqr.hpp).
// L4. Together, s(k+1) = Acl s(k) + Gv v(k) with s = [z; z(k-1); z^+(k-1); u_prev] (MPC) or
//     [z; z(k-1); z^+(k-1); q; u_prev] (LQR); the poles are Acl's eigenvalues.
// L5. The steady covariance  S = Acl S Acl^T + Gv V Gv^T  (Smith's doubling), hence the thrust's
//     (commanded, and delivered through the lag) and the outputs' standard deviations that the
//     sensor noise alone causes.
// L6. Margins, one loop at a time at the plant input: with an input w_i added to thrust i
//     (plant only), T_ii(e^{j theta}) from w_i to u_i with the other loops closed, the loop gain
//     L_i = -T_ii / (1 + T_ii); gain margin 1/|L_i| where its phase crosses -180 deg, phase margin
//     180 deg + angle L_i where |L_i| = 1, delay margin = phase margin / crossover frequency.
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "uuvmpc/control/estimator.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/dynamics.hpp"

namespace uuvmpc {

class IncrementalMpc;
class LqrController;

/// Every declared sensor component as the linear loop measures it (L1): the readings that
/// describe the sample itself (now) and those that come between samples or late (late).
struct EquivalentSensors {
  struct Group {
    Eigen::MatrixXd H;   ///< m x 16: the state each component measures
    Eigen::VectorXd var; ///< m: sigma^2 / readings per sample of the group
    std::vector<std::string> names;  ///< "position.xi", "depth", ..., for reports
  };
  Group now, late;
  /// The names of both groups, late ones marked "(late)".
  [[nodiscard]] std::vector<std::string> names() const;
};
EquivalentSensors equivalent_sensors(const EstimatorSettings& settings, double Ts);

/// The estimator's steady state (L2) for a model with `thrust` applied.
struct SteadyFilter {
  Mat16 A = Mat16::Identity();
  Mat16x4 B = Mat16x4::Zero();
  Eigen::MatrixXd K_late;  ///< 16 x m_late
  Eigen::MatrixXd K_now;   ///< 16 x m_now
  Mat16 P = Mat16::Zero();  ///< the prior covariance
  bool converged = false;
};
SteadyFilter steady_filter(const Estimator& estimator, const ActuatedModel& model, double psi, const Vec4& thrust,
                           const EquivalentSensors& sensors);

/// The linear closed loop (L4): s(k+1) = A s + G v, commanded thrust u = U s + Du v, delivered
/// thrust T s, true outputs Y s, and the input Bw (one column per thrust) at which the margins are
/// taken.
struct LinearLoop {
  Eigen::MatrixXd A, G, U, Du, T, Y, Bw;
  Eigen::VectorXd noise_var;
  std::vector<std::string> noise_names;
  /// The MPC's QP Hessian Phi^T Qbar Phi + Rbar: its 2-norm condition number (NaN for the LQR).
  double hessian_condition = std::numeric_limits<double>::quiet_NaN();
};

/// Loop-at-a-time margins of one thrust channel (L6); infinities when no crossing exists.
struct LoopMargins {
  double gain_margin_db = std::numeric_limits<double>::infinity();
  double phase_margin_deg = std::numeric_limits<double>::infinity();
  double crossover_rad_s = 0.0;  ///< where |L| = 1 (0: none)
  double delay_margin_s = std::numeric_limits<double>::infinity();
};

struct LoopAnalysis {
  std::vector<std::complex<double>> poles;
  double max_pole_magnitude = 0.0;
  bool stable = false;
  Vec4 thrust_std = Vec4::Zero();  ///< delivered (after the thrusters' lag), N, N m (infinite when unstable)
  Vec4 command_std = Vec4::Zero(); ///< commanded, N, N m
  Vec4 output_std = Vec4::Zero();  ///< m, rad
  std::array<LoopMargins, 4> margins{};
};

/// Poles, noise and margins of a loop (L4-L6); `margins` false skips L6 (cheaper).
LoopAnalysis analyse_loop(const LinearLoop& loop, double Ts, bool margins = true);

/// The MPC's loop (L3, MPC) at the operating point x: `prediction` is the MPC's model there (its
/// F and Phi: IncrementalMpc::prediction_at; its estimator predicts with it too), `plant` the
/// vehicle's model with the lag there, Q the output weights.
LinearLoop mpc_loop(const IncrementalMpc& mpc, const ActuatedModel& prediction, const ActuatedModel& plant,
                    const Vec8& x, const Vec4& Q);
/// The LQR's loop (L3, LQR) at state x0.
LinearLoop lqr_loop(const LqrController& lqr, const Vec8& x0);

/// The plant of L1 at x0: the vehicle's model with its thruster lag (when its time constant > 0).
ActuatedModel loop_plant(const VehicleModel& model, const Vec8& x0, double Ts);

}  // namespace uuvmpc
