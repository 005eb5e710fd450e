#pragma once
// Vehicle-dependent defaults of the PID and LQR baselines (docs/baselines.md, "Default tuning
// from the vehicle"). The former defaults were numbers tuned for vehicles/jiaolong.toml at
// Ts = 0.5 s; the rules below compute them from the vehicle file and the sample time, and give
// exactly those numbers for Jiao-long at Ts = 0.5 s (tests/control/default_tuning_test.cpp).
//
// PID bandwidth (the triple pole -omega of pid_pole_placement), per output DOF [xi eta zeta psi]:
//
//   omega_i = min(omega_thrust_i, omega_delay)
//
//   omega_thrust  the largest omega for which the ideal response to a nominal step D (1 m; 20 deg)
//                 needs at most kThrustFraction of the thrust limit. The ideal closed loop (I-PD
//                 with the prefilter Tr = 3/omega) is omega^3/(s + omega)^3, whose step response
//                 has peak acceleration ka omega^2 D and peak velocity kv omega D with
//                 ka = (sqrt2 - 1) e^(sqrt2 - 2) = 0.2306 (at omega t = 2 - sqrt2) and
//                 kv = 2 e^-2 = 0.2707 (at omega t = 2). The force m a + d v + dq v|v| is bounded
//                 by the sum of the peaks, so omega_thrust is the positive root of
//                   (ka m D + dq kv^2 D^2) omega^2 + d kv D omega = kThrustFraction u_max
//                 with m the effective mass (rigid body + added mass, mass_matrix() diagonal),
//                 d the linear and dq the quadratic damping, u_max = min(max, -min).
//                 xi and eta share the smaller of the surge and sway values: the PID acts in the
//                 earth frame and rotates its horizontal force into the body (eq. 3), so at some
//                 heading either earth axis is driven by either body axis.
//   omega_delay   = kDelayPhase / (Ts/2 + tau + delay_i): the zero-order hold (about half a sample
//                 of delay), the thruster lag tau (a delay tau at low frequency) and the age of
//                 the output's measurement delay_i (latency + half the period of its declared
//                 sensor, SensorSuite::output_delay; 0 for the shorthand) together may lag
//                 the loop by at most kDelayPhase rad at omega; the PID is a continuous design
//                 discretised by Euler/backward differences, valid while omega Ts is small.
//
// Both constants are CALIBRATED on Jiao-long (the only vehicle whose defaults were tuned by
// simulation): kThrustFraction so that its sway gives omega = 0.2 rad/s, kDelayPhase so that its
// heave and yaw give 0.25 rad/s at Ts = 0.5 s, tau = 0.3 s. For Jiao-long the thrust rule binds in
// xi and eta (sway is its weakest DOF: 870 N on 56.5 t) and the delay rule in zeta and psi.
//
// The PID's other time constants follow omega and Ts:
//   reference_filter_time Tr = Ti = Kp/Ki = 3/omega   (cancels the set-point zero, pid.hpp)
//   derivative_filter_time Tf = kDerivativeFilterSamples Ts = 2 Ts
//   tracking_time Tt: unchanged (5 s); see docs/baselines.md.
//
// LQR: R = lqr_bryson_input_weight(v) = 1/u_max^2 per DOF (Bryson's rule), u_max = min(max, -min).
#include <numbers>

#include "uuvmpc/control/pid.hpp"
#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/model/vehicle.hpp"

namespace uuvmpc {

/// Constants of the default-tuning rules (see the top of this file).
struct DefaultTuning {
  /// Nominal steps the thrust rule is designed for: 1 m (paper Table 1) and 20 deg (Table 2).
  static constexpr double kNominalTranslationStep = 1.0;                    ///< m
  static constexpr double kNominalHeadingStep = 20.0 * std::numbers::pi / 180.0;  ///< rad
  /// Fraction of the thrust limit the ideal nominal step may use (bound on the sum of the peaks
  /// of m a, d v and dq v|v|). Calibrated: Jiao-long's sway (56 500 kg, 1030 N s/m,
  /// 10 300 kg/m, 870 N) gives omega = 0.2 rad/s. The real peak is higher (the filtered
  /// derivative lags; measured 1.6x on Jiao-long), which the remaining 30 % absorbs.
  static constexpr double kThrustFraction = 0.6977606259198372;
  /// Largest phase lag (rad) of ZOH + thruster lag + measurement age at omega:
  /// omega (Ts/2 + tau + delay_i) <= this.
  /// Calibrated: Jiao-long heave and yaw, 0.25 rad/s x (0.25 s + 0.3 s) = 0.1375 rad (7.9 deg).
  static constexpr double kDelayPhase = 0.1375;
  /// Derivative filter Tf = this x Ts (Jiao-long: 1 s at Ts = 0.5 s).
  static constexpr double kDerivativeFilterSamples = 2.0;
};

/// The two limits of the PID bandwidth rule, per output DOF [xi eta zeta psi] (rad/s).
struct PidBandwidthLimits {
  Vec4 thrust = Vec4::Zero();  ///< omega_thrust (xi and eta already share the smaller value)
  Vec4 delay = Vec4::Zero();   ///< omega_delay = kDelayPhase / (Ts/2 + tau + delay_i) per DOF
  Vec4 omega = Vec4::Zero();   ///< min(thrust, delay): what pid_default_bandwidth returns
};

/// Both limits of the rule (for reports and tests). Throws std::invalid_argument for Ts <= 0.
/// measurement_delay (s, per output): how old each output's measurement is (PidSettings).
PidBandwidthLimits pid_bandwidth_limits(const VehicleModel& model, double Ts, const Vec4& measurement_delay = Vec4::Zero());

/// Pole-placement bandwidth omega per DOF [xi eta zeta psi] (rad/s) from the vehicle and Ts:
/// min(omega_thrust, omega_delay), see the top of this file. Jiao-long, Ts = 0.5 s:
/// (0.2, 0.2, 0.25, 0.25). Throws std::invalid_argument for Ts <= 0 (not finite).
Vec4 pid_default_bandwidth(const VehicleModel& model, double Ts, const Vec4& measurement_delay = Vec4::Zero());

/// pid_pole_placement(model, pid_default_bandwidth(model, Ts)). Jiao-long, Ts = 0.5 s: the former
/// hand-typed defaults Kp = (3456, 6780, 10593.75, 29718.75), Ki = (230.4, 452, 882.8125,
/// 2476.5625), Kd = (17069, 32870, 41475, 110025).
PidGains pid_default_gains(const VehicleModel& model, double Ts, const Vec4& measurement_delay = Vec4::Zero());

/// Tr = Ti = Kp/Ki = 3/omega per DOF (s), omega = pid_default_bandwidth(model, Ts).
/// Jiao-long, Ts = 0.5 s: (15, 15, 12, 12).
Vec4 pid_default_reference_filter_time(const VehicleModel& model, double Ts, const Vec4& measurement_delay = Vec4::Zero());

/// Tf = 2 Ts per DOF (s). Jiao-long, Ts = 0.5 s: (1, 1, 1, 1).
Vec4 pid_default_derivative_filter_time(double Ts);

/// PidSettings{}.completed(model, Ts): gains, reference_filter_time and derivative_filter_time
/// from the rules above (tracking_time keeps its default).
PidSettings pid_default_settings(const VehicleModel& model, double Ts);

/// Bryson's rule on the thrust: 1/u_max^2 per DOF [Tx Ty Tz Mz], u_max = min(max, -min) (the
/// smaller of the two limits, so the weight holds in both directions). The LQR's default
/// input weight.
Vec4 lqr_bryson_input_weight(const Vehicle& v);

// MPC defaults from the vehicle (docs/estimation.md, section 4):
//   Q_i = 1 / D_i^2          D the nominal step of the rules above (1 m; 20 deg): an error of one
//                            nominal step costs 1 per predicted sample; the heading at least
//                            (L/2)^2, the displacement of the vehicle's ends per radian (L its
//                            length): a long vehicle's heading error moves its bow and stern;
//   R_i = rho a_i / (a_min u_max,i^2)
//                            Bryson's rule on the moves (a move of the whole thrust u_max costs rho =
//                            kMpcMoveWeight), scaled by how quickly the DOF can make its nominal step,
//                            a_i = u_max,i / (m_i D_i) with m_i the effective mass (inertia), against
//                            the slowest DOF's a_min: every DOF then steps on a similar time scale,
//                            and an agile DOF does not use up thrust a coupled one needs (rho
//                            calibrated once on Jiao-long: the paper's Tables 1-3 met with margin);
//   Np  = ceil(kHorizonBrakingTimes t_brake / Ts), in [10, 400], t_brake the longest braking time
//        of the four DOFs (braking_times) with the thrust ramp the MPC's rate limit allows and the
//        thrusters' lag: the plan sees the vehicle stop from any speed it can reach, with room to
//        spare. (Without the ramp a 30 kg ROV's 0.3 s braking time gave Np = 10, far shorter than
//        the seconds its thrust takes to reverse, and 50 % overshoot.)
// With the sensors' noise the MPC then lowers Q per DOF until the thrust noise the declared
// sensor noise causes is within MpcSettings::noise_budget (control/linear_loop.hpp).
struct MpcDefaultTuning {
  static constexpr double kMpcMoveWeight = 0.3;
  /// The reference trajectory's time constant as a fraction of the DOF's braking time (with the
  /// thrust ramp). Without one, the default weights' optimal plan for a step overshoots where a
  /// DOF is lightly damped at rest (the cheap-control Butterworth pattern of a chain of
  /// integrators, 8 % for three): the 30 kg ROV's yaw by 7.2 % (4.8 % turning alone, 7.9 % with
  /// Nc = 20), its dive by 5.3 %. Measured on vehicles/small-rov.toml (braking times 2.4-2.8 s):
  /// 0.45 s gives yaw 0.9 %, dive 2.4 %; 0.6 s 0.3 %, 1.4 %; 0.8 s 0.3 %, 1.4 % with slower
  /// settling; 0.2 x braking time is 0.48-0.56 s there. On Jiao-long (3 s) it slows the paper's
  /// steps by about 2 s, so the paper's scenarios keep Rs of eq. 12 (reference_time = 0).
  static constexpr double kReferenceTimeFraction = 0.2;
  /// Calibrated: Jiao-long's tuned 40 samples at Ts = 0.5 s are 1.38 times its longest braking
  /// time with the default 4 s thrust ramp and 0.3 s lag (sway, 14.4 s; 12.0 s on an instant
  /// reversal); longer horizons slow its steps (docs/mpc.md).
  static constexpr double kHorizonBrakingTimes = 1.38;
  static constexpr int kMinHorizon = 10;
  static constexpr int kMaxHorizon = 400;
};

/// Q of the rule above per output [xi eta zeta psi] (m^-2, rad^-2).
Vec4 mpc_default_output_weight(const Vehicle& v);
/// R of the rule above per DOF [Tx Ty Tz Mz] ((N)^-2, (N m)^-2).
Vec4 mpc_default_input_weight(const VehicleModel& model);
/// Per DOF [surge sway heave yaw], s: the time to stop under the full reverse thrust u_max from
/// the steady speed that u_max holds against the damping (the 1-DOF model m v' = T - d v -
/// dq v|v|, m the effective mass).
///   thrust_rate = 0 (per DOF): T jumps to -u_max at once; integrated exactly (the closed form
///                 for d, dq >= 0).
///   thrust_rate > 0 (N/s, N m/s): the command ramps from +u_max to -u_max at that rate, as the
///                 MPC's rate limit lets it, and the delivered thrust follows through the
///                 thrusters' first-order lag (time_constant); integrated by RK4 in 2000 steps of
///                 the instantaneous braking time plus ramp plus lag. A vehicle whose thrusters
///                 reverse slowly against its mass needs the longer horizon (a 30 kg ROV with a
///                 4 s ramp: 0.3 s instantaneous, about 2.8 s ramped).
Vec4 braking_times(const VehicleModel& model, const Vec4& thrust_rate = Vec4::Zero());
/// The MPC's reference trajectory time constants (MpcSettings::reference_time), s per output:
/// kReferenceTimeFraction of each DOF's braking_times(model, thrust_rate).
[[nodiscard]] Vec4 mpc_default_reference_time(const VehicleModel& model, const Vec4& thrust_rate);
/// The thrust rate (N/s, N m/s) per DOF the MPC allows: rate_limit where > 0, else the thrust
/// range max - min in rate_full_range_s.
Vec4 mpc_thrust_rate(const ThrusterLimits& limits, const Vec4& rate_limit, double rate_full_range_s);
/// Np of the rule above, t_brake the longest braking_times(model, thrust_rate). Throws
/// std::invalid_argument for Ts <= 0.
int mpc_default_horizon(const VehicleModel& model, double Ts, const Vec4& thrust_rate = Vec4::Zero());

}  // namespace uuvmpc
