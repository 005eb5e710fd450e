#pragma once
// Constrained discrete-time MPC of the paper (eqs. 6-15, Liuping Wang's formulation), on the
// time-variant model of eq. 5, optionally with the thrusters' first-order lag in the model.
//
// Each sample k, with measurement y(k) = [xi eta zeta psi] and reference r:
//  1. Re-linearise: the quasi-LPV A(x^), B at the estimator's prediction x^(k|k-1) (eq. 5; or once, at
//     reset, with Linearisation::kFixed) and discretise by exact ZOH over Ts -> Am, Bm.
//     With actuator_model = "lag" and a vehicle time constant tau > 0, the model state is
//     z = [x; T] (n = 12), T the delivered thrust, T' = (u - T)/tau, and the input is the
//     COMMANDED thrust u (model/discretise.hpp, ActuatedModel); otherwise z = x (n = 8), the
//     paper's model, in which the command acts at once.
//  2. Augmented incremental model (eqs. 6-7), x_a(k) = [z^(k) - z^(k-1); y(k)] (n + 4 states):
//        Aa = [Am 0; Cm Am I],  Ba = [Bm; Cm Bm],  Ca = [0 I],  Cm picks [xi eta zeta psi] of z.
//     The integrator on y gives offset-free tracking of constant references; constant terms of the
//     model (net buoyancy) and constant disturbances (current) cancel in the increments.
//  3. Prediction (eqs. 8-10): Y = F x_a + Phi dU over Np samples, dU over Nc samples:
//        F = [Ca Aa; Ca Aa^2; ...; Ca Aa^Np],  Phi(i, j) = Ca Aa^(i-j) Ba  (i >= j, block lower-triangular).
//  4. Cost (eq. 13, with a diagonal output weight Q, identity in the paper):
//        J = (Rs - Y)^T Qbar (Rs - Y) + dU^T Rbar dU,  Rs = [1 ... 1]^T (x) r   (eq. 12)
//     or, with a preview of the reference (settings preview, the reference known ahead),
//        Rs = [r(k+1); r(k+2); ...; r(k+Np)]  (the row of y(k+i) gets the reference at k+i)
//     i.e. the QP  min 1/2 dU^T E dU + dU^T f,  E = 2 (Phi^T Qbar Phi + Rbar), f = -2 Phi^T Qbar (Rs - F x_a).
//     Unconstrained optimum (eq. 14): dU = (Phi^T Qbar Phi + Rbar)^-1 Phi^T Qbar (Rs - F x_a).
//  5. Constraints (eq. 15) over the control horizon, M dU <= gamma, on the commanded thrust:
//        M = [-C2; C2; -I; I],  gamma = [-Umin + C1 u(k-1); Umax - C1 u(k-1); -dUmin; dUmax]
//     (C1 stacks identities, C2 is block lower-triangular of identities).
//  5b. Soft output limits (settings output_limits, off by default): the QP's unknowns become
//     [dU; eps] with one slack per bound, rows  Phi_z dU - eps_hi <= zeta_max - (F x_a)_z  and
//     -Phi_z dU - eps_lo <= -zeta_min + (F x_a)_z  for each predicted sample, eps >= 0, and
//     the exact penalty  rho eps + w eps^2  in the cost (OutputLimits).
//  6. Receding horizon: u(k) = u(k-1) + dU[0:4]; the estimator (the paper's eq. 11 observer
//     made a multi-rate Kalman filter on z, the thruster lag and a slow force per DOF, fed by
//     the declared sensors: control/estimator.hpp, docs/estimation.md) corrected z^(k|k) with
//     this sample's readings after steps 1-2 and before the QP, and now predicts z^(k+1|k).
//
// The QP goes to Hildreth's procedure (the paper's) or the exact dual active-set solver. Hildreth
// stops at a sweep cap; the default never applies an unconverged answer silently: it falls back to
// the exact solver and says so in the step status (kQpFallback).
#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <string>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/estimator.hpp"
#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"

namespace uuvmpc {

enum class QpSolverChoice { kHildreth, kActiveSet };
enum class Linearisation { kTimeVariant, kFixed };
/// What the QP solver of a sample starts from (both solvers answer the same QP; only the work
/// differs): kPrevious, the last sample's multipliers as they were (the previous optimal working
/// set, the hot start of parametric active-set methods); kShifted, the same moved one move
/// forward in each row group (the move j + 1 planned last sample is move j now); kNone, cold.
enum class WarmStart { kPrevious, kShifted, kNone };
/// The thrusters in the prediction model: their first-order lag (when the vehicle's time
/// constant is > 0), or delivered at once (the paper's model).
enum class ActuatorModel { kLag, kNone };
/// What the augmented state's output y(k) is (MpcSettings::output).
enum class MpcOutput { kEstimate, kMeasurement };
/// What to do when Hildreth stops at its sweep cap.
enum class UnconvergedPolicy {
  kFallbackExact,  ///< re-solve with the active-set solver (status kQpFallback)
  kApply,          ///< apply Hildreth's answer, clipped to the constraints (status kQpNotConverged)
  kHold,           ///< hold the last command (status kQpNotConverged)
};

/// Soft limits on the predicted depth (a scenario's [mpc.output_limits]); off by default. Each
/// active bound is imposed on every predicted sample y(k+1..k+Np) with one slack eps >= 0
/// (shared over the horizon) and the exact penalty  penalty * eps + slack_weight * eps^2  in
/// the cost: the QP stays feasible whatever the state, and with penalty above the bound's
/// Lagrange multiplier the slack is zero whenever the hard bound could be met (exact penalty,
/// Nocedal & Wright, Numerical Optimization, sec. 17.2).
struct OutputLimits {
  static constexpr double kOff = 1e4;  ///< m: a bound this far away is off
  double zeta_max = kOff;       ///< m, deepest allowed depth
  double zeta_min = -kOff;      ///< m, shallowest allowed depth (e.g. 0.5 below the surface)
  double seabed_depth = kOff;   ///< m, depth of the seabed; with min_altitude: zeta <= seabed_depth - min_altitude
  double min_altitude = 0.0;    ///< m above the seabed
  double penalty = 1e5;         ///< linear (exact) penalty per m of slack
  double slack_weight = 1e3;    ///< quadratic weight per m^2 of slack (keeps the QP strictly convex)

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.number("zeta_max", s.zeta_max, Range::closed(-kOff, kOff), "m");
    v.number("zeta_min", s.zeta_min, Range::closed(-kOff, kOff), "m");
    v.number("seabed_depth", s.seabed_depth, Range::closed(-kOff, kOff), "m");
    v.number("min_altitude", s.min_altitude, Range::closed(0.0, kOff), "m");
    v.number("penalty", s.penalty, Range::left_open(0.0, 1e12), "per m");
    v.number("slack_weight", s.slack_weight, Range::left_open(0.0, 1e12), "per m^2");
  }
  void validate() const { validate_fields(*this); }
  /// The upper depth bound in force (min of zeta_max and seabed_depth - min_altitude).
  [[nodiscard]] double upper() const noexcept { return std::min(zeta_max, seabed_depth - min_altitude); }
  [[nodiscard]] bool has_upper() const noexcept { return upper() < kOff; }
  [[nodiscard]] bool has_lower() const noexcept { return zeta_min > -kOff; }
  [[nodiscard]] int count() const noexcept { return int(has_upper()) + int(has_lower()); }
};

/// Priorities when a DOF saturates ([mpc.saturation_priority]; issue 8): depth and heading
/// before a position the thrust cannot hold. A DOF whose command u = G v has sat at a thrust limit
/// for a sustained time is "saturated"; its output weight in Qbar is then lowered (smoothly, by
/// `weight_factor` over `ramp_time`) so that the QP no longer trades the DOFs it can hold (yaw)
/// for an error it cannot remove; it is restored (the same ramp) once the DOF has left the limit.
/// Detection, per DOF i and sample k: h_i(k) = 1 when three things hold together:
///   - u_i(k) is at a limit: every decision variable pushing DOF i that way is at its bound in
///     that direction, within `tolerance` of its range;
///   - the DOF's tracking error (body frame: X Y from xi eta at the heading) grows,
///     |e_i(k)| > |e_i(k-1)|;
///   - the QP's own plan does not bring it back: its predicted error at the end of the horizon,
///     e_i(k+Np|k) (the last block of Rs - F x_a - Phi dU, eqs. 10-12, X Y at the heading), is no
///     closer to zero along the present one, e_i(k+Np|k) e_i(k) >= e_i(k)^2.
/// The third tells a reference the thrust cannot hold (a beam current: the plan drifts on) from
/// a braking overshoot at reduced limits (after a thruster fault the plan returns, often past
/// zero), which meets the first two as well. Then
///   level_i(k) = level_i(k-1) + Ts / (time_constant + Ts) (h_i(k) - level_i(k-1))
/// saturated from level >= enter until level <= leave (hysteresis). Weights per body DOF
/// w = (w_X, w_Y, w_Z, w_N) in [weight_factor, 1]; the horizontal ones act on the earth-frame
/// outputs through the heading psi: Qbar's diagonal of R(psi) diag(w_X, w_Y) R(psi)^T, i.e.
///   Q_xi * (c^2 w_X + s^2 w_Y),  Q_eta * (s^2 w_X + c^2 w_Y),  Q_zeta * w_Z,  Q_psi * w_N.
/// While every w = 1 (nothing saturated) Qbar is the configured one, bit for bit.
///
/// Lexicographic stage (`lexicographic`, on by default): lowering a weight only makes a trade
/// cheaper, it does not forbid it, and the QP goes on turning the vehicle to gain position it
/// cannot hold (Jiao-long, a 0.3 m/s beam current from the start: 8.8 % heading overshoot with
/// the weights alone). So DOF i is "given up" from the first sample at which h_i(k) = 1, or at
/// which the plan shows it coming (the plan's input after its Nc moves at the limit, in the sense
/// above, and its error at k + Np no smaller than the present one), until both have been false
/// for `time_constant` and the level has fallen to `leave`; while any DOF is given up the step
/// solves two QPs more (Kerrigan & Maciejowski,
/// "Designing model predictive controllers with prioritised constraints and objectives", IEEE
/// CACSD 2002; the allocator's lexicographic stages, control/thrust_allocation.hpp):
///   stage 1: the QP with the outputs of the given-up DOFs weighted 0 (X or Y: xi and eta, which
///     the heading mixes; Z: zeta; N: psi) under the same constraints: the best plan for the
///     outputs that can still be held, dU1, with predicted outputs Phi dU1;
///   stage 2: the full QP (these weights) with the held outputs kept on stage 1's prediction,
///     |Phi_o (dU - dU1)| <= band_o on every predicted sample (2 Np rows per held output o), so
///     that the given-up outputs are served only by what leaves the held ones as good as they can
///     be. dU1 is feasible for stage 2, so stage 2 is too. A single-QP answer that already meets
///     the band is kept as it is (it is then stage 2's optimum as well).
/// Both stages are solved by the exact active-set solver and verified like the first QP; if one
/// fails, the first QP's verified answer is applied and StepInfo::priority_failed says so.
struct SaturationPriority {
  bool enabled = true;
  bool lexicographic = true;    ///< the two further stages above (needs enabled)
  double band_m = 0.001;        ///< m: how far a held position / depth may leave stage 1's prediction
  double band_deg = 0.002;      ///< deg: the same for the heading
  double weight_factor = 0.01;  ///< output weight of a saturated DOF, fraction of its Q
  double time_constant = 2.0;   ///< s, of the at-limit level filter
  double enter = 0.9;           ///< level at which a DOF counts as saturated (2.3 time constants at the limit)
  double leave = 0.1;           ///< level at or below which it no longer does
  double ramp_time = 4.0;       ///< s, from 1 to weight_factor (geometric) and back
  double tolerance = 0.01;      ///< "at a limit": within this fraction of the DOF's range

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.boolean("enabled", s.enabled);
    v.boolean("lexicographic", s.lexicographic);
    v.number("band_m", s.band_m, Range::left_open(0.0, 1e3), "m");
    v.number("band_deg", s.band_deg, Range::left_open(0.0, 180.0), "deg");
    v.number("weight_factor", s.weight_factor, Range::left_open(0.0, 1.0));
    v.number("time_constant", s.time_constant, Range::left_open(0.0, 1e4), "s");
    v.number("enter", s.enter, Range{0.0, 1.0, true, true});
    v.number("leave", s.leave, Range::closed(0.0, 1.0));
    v.number("ramp_time", s.ramp_time, Range::closed(0.0, 1e4), "s");
    v.number("tolerance", s.tolerance, Range::closed(0.0, 0.5));
  }
  void validate() const;
};

struct MpcSettings {
  /// Prediction horizon, samples; 0 (the default): from the vehicle's braking time
  /// (mpc_default_horizon, control/default_tuning.hpp), at least Nc.
  int Np = 0;
  int Nc = 5;             ///< control horizon, samples (1 <= Nc <= Np)
  /// Output weights on [xi eta zeta psi] (m^-2, rad^-2). Absent (the default): 1 / D^2 with D the
  /// nominal step (1 m, 20 deg; mpc_default_output_weight), lowered per output by the noise
  /// budget below. The paper prints Q = I with its own Rbar.
  std::optional<Vec4> Q;
  /// Rbar per input [Tx Ty Tz Mz] ((N)^-2, (N m)^-2). Absent (the default): Bryson's rule on the
  /// moves, rho / u_max^2 (mpc_default_input_weight).
  std::optional<Vec4> R;
  /// With Q absent: the largest standard deviation of each thrust, as a fraction of its limit
  /// u_max, that the declared sensor noise may cause in the linear closed loop at rest
  /// (control/linear_loop.hpp); each output's weight is lowered until it holds. 0: Q as the rule
  /// gives it, whatever the noise.
  double noise_budget = 0.05;
  /// Thrust limits as fractions of the vehicle's [min, max] (1 = the full range).
  double thrust_margin = 1.0;
  /// Thrust-rate limit per DOF, N/s (N*m/s): dU limits are rate * Ts. <= 0 means: the vehicle's
  /// range max - min covered in `rate_full_range_s`.
  Vec4 rate_limit = Vec4::Zero();
  double rate_full_range_s = 4.0;
  QpSolverChoice solver = QpSolverChoice::kHildreth;
  qp::HildrethSettings hildreth = {};
  qp::ActiveSetSettings active_set = {};
  UnconvergedPolicy on_unconverged = UnconvergedPolicy::kFallbackExact;
  /// The QP's warm start. "previous" (default): on the hover transient the active set changes by
  /// 1-8 constraints a sample from it, against 6-16 from the shifted one (docs/mpc.md).
  WarmStart warm_start = WarmStart::kPrevious;
  Linearisation linearisation = Linearisation::kTimeVariant;
  /// With linearisation = "time-variant": re-linearise (step 1) only when the operating point has
  /// moved. The model, F, Phi, the Hessian E and the QP solvers' factorisations are kept while
  /// the quasi-LPV matrix at the estimate differs from the one they were built from by at most
  ///   Ts max_ij |A(x^)_ij - A(x_lin)_ij| <= relinearise_tolerance
  /// (dimensionless: the change of the one-step transition Ad ~ I + Ts A it would make; B and the
  /// lag do not depend on the state). 0: every sample, the paper's controller bit for bit. The
  /// default 1e-4 bounds the kept model's drift over the 40-sample horizon to ~4e-3 of the state,
  /// far inside the plant mismatch the controller is tested against; on the shipped scenarios it
  /// moves no trajectory by more than 0.12 mm and no step metric at all (docs/mpc.md).
  double relinearise_tolerance = 1e-4;
  ActuatorModel actuator_model = ActuatorModel::kLag;
  /// The estimator (control/estimator.hpp). Not a key of [mpc]: a scenario's [estimator] table and
  /// its sensors, the same for every model-based controller (study/controller_factory.hpp).
  EstimatorSettings estimator = {};
  /// Use the reference over the whole prediction horizon when it is known ahead (the closed
  /// loop passes r(k+1..k+Np), Controller::step with a preview): Rs of eq. 12 then stacks
  /// r(k+1), ..., r(k+Np) instead of Np copies of r(k). False: r(k) held over the horizon.
  bool preview = true;
  /// Time constants of the reference trajectory per output [xi eta zeta psi] (s; 0: none, the
  /// paper's Rs of eq. 12 itself). Rs is replaced by a path on which the present error decays
  /// exponentially (Maciejowski, Predictive Control with Constraints, sec. 1.2):
  ///   w(k+i) = r(k+i) - a^i (r(k) - y(k)),  a = exp(-Ts / T_ref),
  /// r(k+i) the reference held or previewed (a reference that moves, or a previewed step, is
  /// kept; only the error of the present is shaped). The QP then asks for an approach it can
  /// follow instead of the whole step at once, which an optimal plan meets with overshoot where
  /// a DOF is lightly damped. Absent (the default): mpc_default_reference_time
  /// (control/default_tuning.hpp), from the vehicle.
  std::optional<Vec4> reference_time;
  /// With preview: how far ahead (s, per output) the plan is shown a jump of the reference, a
  /// change faster than the vehicle can follow (a second difference beyond the DOF's largest
  /// acceleration u_max / m times Ts^2); from a jump beyond it on the reference before the jump
  /// is held. A reference the vehicle can follow (a ramp, a path) is shown over the whole
  /// horizon. The plan's Nc moves come in its first samples (eq. 10), so a jump it sees far
  /// beyond them can only be met by pushing early, and it pushes the wrong way first (Jiao-long:
  /// 27 cm on a 5 -> 2 m step back, 5.4 deg on a 30 -> 0 deg turn). Absent
  /// (the default): fitted when the controller is built (IncrementalMpc::fit_preview_time), the
  /// longest lead at which a previewed unit step moves the output of the linear nominal loop the
  /// wrong way by at most kPreviewWrongWay of the step.
  std::optional<Vec4> preview_time;
  /// How long ahead (s per output) a step of the reference is shown: preview_time, the whole
  /// horizon Np Ts while it is not set, 0 without preview (Controller::step_anticipation).
  [[nodiscard]] Vec4 step_lead(double Ts) const noexcept {
    return preview ? preview_time.value_or(Vec4::Constant(Np * Ts)) : Vec4::Zero();
  }
  OutputLimits output_limits = {};
  /// The output y(k) of the augmented state x_a = [dz; y] (eq. 6): kEstimate (default), the
  /// estimator's C z^(k|k), which has fused this sample's readings and is offset-free through its
  /// disturbance states; kMeasurement, the latest measured value itself (the paper, Wang).
  MpcOutput output = MpcOutput::kEstimate;
  /// With output = "measurement" only: 0 = the measurement itself; > 0 a complementary filter
  /// with this time constant (s),
  ///   y_used = y^ + b,   b(k) = b(k-1) + Ts / (tau + Ts) (y(k) - y^ - b(k-1)),
  /// y^ the estimator's prediction of the outputs: the model-based estimate above 1/tau, the
  /// measurement below it (b is the low-passed innovation, so in steady state y_used = y and the
  /// tracking stays offset-free).
  double output_filter_time = 0.0;
  SaturationPriority saturation_priority = {};

  static constexpr std::array<ChoiceName<MpcOutput>, 2> kOutputNames{
      {{"estimate", MpcOutput::kEstimate}, {"measurement", MpcOutput::kMeasurement}}};
  static constexpr std::array<ChoiceName<QpSolverChoice>, 2> kSolverNames{
      {{"hildreth", QpSolverChoice::kHildreth}, {"active-set", QpSolverChoice::kActiveSet}}};
  static constexpr std::array<ChoiceName<UnconvergedPolicy>, 3> kUnconvergedNames{
      {{"fallback", UnconvergedPolicy::kFallbackExact},
       {"apply", UnconvergedPolicy::kApply},
       {"hold", UnconvergedPolicy::kHold}}};
  static constexpr std::array<ChoiceName<WarmStart>, 3> kWarmStartNames{
      {{"previous", WarmStart::kPrevious}, {"shifted", WarmStart::kShifted}, {"none", WarmStart::kNone}}};
  static constexpr std::array<ChoiceName<Linearisation>, 2> kLinearisationNames{
      {{"time-variant", Linearisation::kTimeVariant}, {"fixed", Linearisation::kFixed}}};
  static constexpr std::array<ChoiceName<ActuatorModel>, 2> kActuatorModelNames{
      {{"lag", ActuatorModel::kLag}, {"none", ActuatorModel::kNone}}};
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.integer("Np", s.Np, 0, 400, "samples (0: from the braking time)");
    v.integer("Nc", s.Nc, 1, 50, "samples");
    v.optional_vector("Q", s.Q, Range::non_negative(), "m^-2, rad^-2");
    v.optional_vector("R", s.R, Range::positive(), "N^-2, (N*m)^-2");
    v.number("noise_budget", s.noise_budget, Range::closed(0.0, 1.0), "of u_max");
    v.number("thrust_margin", s.thrust_margin, Range::left_open(0.0, 1.0));
    v.vector("rate_limit", s.rate_limit, Range::non_negative(), "N/s, N*m/s");
    v.number("rate_full_range_s", s.rate_full_range_s, Range::positive(), "s");
    v.choice("solver", s.solver, kSolverNames);
    v.table("hildreth", s.hildreth);
    v.table("active_set", s.active_set);
    v.choice("on_unconverged", s.on_unconverged, kUnconvergedNames);
    v.choice("warm_start", s.warm_start, kWarmStartNames);
    v.choice("linearisation", s.linearisation, kLinearisationNames);
    v.number("relinearise_tolerance", s.relinearise_tolerance, Range::closed(0.0, 1.0));
    v.choice("actuator_model", s.actuator_model, kActuatorModelNames);
    v.choice("output", s.output, kOutputNames);
    v.boolean("preview", s.preview);
    v.optional_vector("reference_time", s.reference_time, Range::closed(0.0, 1e4), "s");
    v.optional_vector("preview_time", s.preview_time, Range::closed(0.0, 1e5), "s");
    v.table("output_limits", s.output_limits);
    v.number("output_filter_time", s.output_filter_time, Range::closed(0.0, 1e4), "s");
    v.table("saturation_priority", s.saturation_priority);
  }
  /// Throws SettingError naming the field (e.g. "Nc", "estimator.force_fraction").
  void validate() const;
  /// A copy with Np, Q and R set: as given, or by the vehicle's rules (control/default_tuning.hpp;
  /// Q before the noise budget, which needs the controller's loop: IncrementalMpc).
  [[nodiscard]] MpcSettings resolved(const VehicleModel& model, double Ts) const;
};

/// WarmStart::kShifted: the multipliers of the four row groups [-C2; C2; -I; I] (nu Nc rows each,
/// the first 4 nu Nc rows of lambda) moved one move forward, the last move's zero; other rows
/// (soft output limits) are left as they are.
void shift_multipliers(Eigen::Ref<Eigen::VectorXd> lambda, int nu, int nc) noexcept;

/// Steps 1-6 above for a general input: the QP's decision variables v (nu of them per sample)
/// enter the model's thrust input through a 4 x nu input matrix G, u = G v (N, N*m). The
/// prediction then uses Ba G in place of Ba (Phi(i, j) = Ca Aa^(i-j) Ba G), the input weight is
/// an nu x nu matrix Rv (Rbar = I_Nc (x) Rv), and the constraints of eq. 15 are on v:
///   v_min <= v <= v_max,  |dv| <= dv_max  (per decision variable, over the control horizon).
/// The estimator still sees the wrench u = G v it is told was commanded. MpcController is this
/// with v = u, G = I, Rv = diag(R); ThrusterMpcController (control/thruster_mpc.hpp) has v = f,
/// the thruster forces, and G = B_alloc. Owned by those controllers; the vehicle model is passed
/// to each call (the controller owns it).
class IncrementalMpc {
 public:
  using InputMatrix = Eigen::Matrix<double, 4, Eigen::Dynamic>;
  struct State {
    Estimator::State estimator;
    Eigen::VectorXd v_prev;
    ActuatedModel fixed_model;
    ActuatedModel model;      ///< the model in use (time-variant: of the last re-linearisation)
    Mat8 linearised_A = Mat8::Zero();  ///< A(x_lin) it was built from
    bool linearised = false;  ///< model and linearised_A are set (time-variant)
    Eigen::VectorXd lambda_prev;
    Eigen::VectorXd dU;
    Vec4 output_bias = Vec4::Zero();  ///< b of MpcSettings::output_filter_time
    Vec4 saturation_level = Vec4::Zero();    ///< SaturationPriority's level per DOF
    Vec4 priority_weight = Vec4::Ones();     ///< SaturationPriority's w per DOF
    std::array<bool, 4> saturated = {};      ///< SaturationPriority's state per DOF
    Vec4 priority_error = Vec4::Zero();      ///< SaturationPriority: the last error per body DOF
    std::array<bool, 4> given_up = {};       ///< SaturationPriority's lexicographic stage per DOF
    std::array<int, 4> given_up_hold = {};   ///< samples it stays given up at least
    bool relinearised_pending = false;       ///< prepare() re-linearised for the next step
    bool last_qp_unconstrained = false;      ///< the last QP solved had no active constraint
  };

  /// Validates the settings (SettingError) and allocates every buffer. G starts as the identity
  /// (nu = 4) or zero; Rv as zero; the limits as +-infinity: the owner sets them.
  IncrementalMpc(const VehicleModel& model, double Ts, const MpcSettings& settings, int nu);

  // Set-up; no allocation (the sizes are fixed at construction).
  void set_input_matrix(const InputMatrix& G) noexcept;
  void set_input_weight(const Eigen::MatrixXd& Rv) noexcept {
    Rv_ = Rv;
    hessian_current_ = false;
  }
  /// Replaces the output weights Q (every Qbar block; SaturationPriority scales from these).
  void set_output_weight(const Vec4& Q) noexcept;
  /// MpcSettings::noise_budget: lowers each output's weight until the thrust noise that the
  /// declared sensor noise causes in the linear loop at `x0` (control/linear_loop.hpp) is at most
  /// budget x u_max per DOF (`u_max` the wrench limits; at most 16 rounds). Returns the predicted
  /// thrust noise. Not real-time (allocates).
  Vec4 fit_output_weight_to_noise(const VehicleModel& model, const Vec8& x0, double budget, const Vec4& u_max);
  /// MpcSettings::preview_time when it is not given: per output, the longest preview (in samples,
  /// 1 .. Np) at which a unit step previewed from Np samples ahead moves the output of the
  /// unconstrained linear loop at `x0` (the nominal model, the receding first move, the reference
  /// trajectory) the wrong way by at most kPreviewWrongWay before the step. Sets it (s) and
  /// returns it. Not real-time (allocates).
  Vec4 fit_preview_time(const VehicleModel& model, const Vec8& x0);
  static constexpr double kPreviewWrongWay = 1e-3;
  /// fit_output_weight_to_noise lowers no weight below this fraction of its start, and keeps the
  /// loop's slowest pole inside this radius.
  static constexpr double kNoiseFitFloor = 1e-3;
  static constexpr double kNoiseFitMaxPole = 0.999;
  void set_limits(const Eigen::VectorXd& v_min, const Eigen::VectorXd& v_max, const Eigen::VectorXd& dv_max) noexcept;

  /// z^ = [x0; G v0] with v0 clipped to the limits; returns the wrench G v0. Not real-time.
  Vec4 reset(const VehicleModel& model, const Vec8& x0, const Eigen::VectorXd& v0);
  /// One sample (steps 1-6); the StepResult's command is the wrench G v(k), input() is v(k).
  [[nodiscard]] StepResult step(const VehicleModel& model, const Measurement& m, const Vec4& reference,
                                const ReferencePreview* preview) noexcept;
  /// Between samples (Controller::prepare): what the next step() would do before it reads its
  /// measurement, at the estimate x^(k) the last step left: re-linearise (or keep) and
  /// discretise, F and Phi, E and the QP solver's factor of it. The next step() finds it done
  /// (for this estimate and model; reset() and restore() drop it) and answers bit for bit as it
  /// would have without. No allocation.
  void prepare(const VehicleModel& model) noexcept;
  [[nodiscard]] State state() const;
  /// False (and no change) for a state of other sizes; allocates nothing otherwise.
  bool restore(const State& s) noexcept;
  /// Sets v_prev(i) (e.g. 0 for a lost thruster) and the wrench that follows. No allocation.
  void set_previous_input(Eigen::Index i, double value) noexcept;

  void build_prediction(const ActuatedModel& model) noexcept;
  void build_qp_preview(const Eigen::Ref<const Eigen::VectorXd>& xa, const Eigen::Ref<const Eigen::VectorXd>& Rs,
                        const Eigen::Ref<const Eigen::VectorXd>& v_prev) noexcept;
  /// Rs = Np copies of the reference (eq. 12).
  void build_qp(const Eigen::Ref<const Eigen::VectorXd>& xa, const Vec4& reference,
                const Eigen::Ref<const Eigen::VectorXd>& v_prev) noexcept;

  [[nodiscard]] const MpcSettings& settings() const noexcept { return s_; }
  [[nodiscard]] int inputs() const noexcept { return nu_; }
  [[nodiscard]] bool models_lag() const noexcept { return lag_; }
  [[nodiscard]] int model_states() const noexcept { return nz_; }
  [[nodiscard]] const Estimator& estimator() const noexcept { return estimator_; }
  /// The discrete model of the last prediction (the fixed model, or the last re-linearisation).
  [[nodiscard]] const ActuatedModel& prediction_model() const noexcept { return model_d_; }
  [[nodiscard]] const InputMatrix& input_matrix() const noexcept { return G_; }
  [[nodiscard]] const Eigen::MatrixXd& input_weight() const noexcept { return Rv_; }
  [[nodiscard]] const Eigen::VectorXd& input() const noexcept { return v_prev_; }
  [[nodiscard]] const Vec4& command() const noexcept { return u_prev_; }
  [[nodiscard]] const Eigen::VectorXd& v_min() const noexcept { return v_min_; }
  [[nodiscard]] const Eigen::VectorXd& v_max() const noexcept { return v_max_; }
  [[nodiscard]] const Eigen::VectorXd& dv_max() const noexcept { return dv_max_; }
  [[nodiscard]] const Eigen::MatrixXd& F() const noexcept { return F_; }
  /// Phi of eq. 10 (4Np x nv), block Toeplitz in the Markov parameters. The step uses only its
  /// first block column; the others are filled here, on the first request after a rebuild (so
  /// two threads must not call it on one controller at once, although it is const).
  [[nodiscard]] const Eigen::MatrixXd& Phi() const noexcept;
  [[nodiscard]] const Eigen::MatrixXd& qp_hessian() const noexcept { return E_; }
  [[nodiscard]] const Eigen::VectorXd& qp_linear() const noexcept { return f_; }
  [[nodiscard]] const Eigen::MatrixXd& qp_constraints() const noexcept { return M_; }
  [[nodiscard]] const Eigen::VectorXd& qp_bounds() const noexcept { return gamma_; }
  [[nodiscard]] const Eigen::VectorXd& augmented_state() const noexcept { return xa_; }
  [[nodiscard]] const Eigen::VectorXd& last_move_sequence() const noexcept { return dU_; }
  /// Rs - F x_a of the last QP (eqs. 10-12): the predicted error with no further move, 4Np.
  [[nodiscard]] const Eigen::VectorXd& prediction_error() const noexcept { return err_; }
  /// SaturationPriority: the DOFs (X Y Z N) taken as saturated after the last step, their
  /// weights w (1 = the configured Q) and at-limit levels.
  [[nodiscard]] const std::array<bool, 4>& saturated_dofs() const noexcept { return saturated_; }
  [[nodiscard]] const Vec4& priority_weights() const noexcept { return priority_weight_; }
  [[nodiscard]] const Vec4& saturation_levels() const noexcept { return saturation_level_; }
  /// SaturationPriority's lexicographic stage: the DOFs (X Y Z N) given up for the next step.
  [[nodiscard]] const std::array<bool, 4>& given_up_dofs() const noexcept { return given_up_; }
  /// The output weights of the last QP (Qbar's first block: Q with the priority factors).
  [[nodiscard]] Vec4 output_weights() const noexcept { return Qbar_.head<4>(); }

 private:
  StepStatus solve_qp(StepInfo& info) noexcept;
  /// One solve of the current QP (E, f, M, gamma) by `solver` (M as prepared when constant).
  qp::QpStatus solve_on(qp::QpSolver& solver) noexcept;
  /// The solver of MpcSettings::solver (Hildreth's fallback is the active set).
  qp::QpSolver& primary_solver() noexcept {
    return s_.solver == QpSolverChoice::kHildreth ? static_cast<qp::QpSolver&>(hildreth_)
                                                  : static_cast<qp::QpSolver&>(active_set_);
  }
  /// Step 1: model_d_ at the estimate zhat (re-linearised unless kept; the fixed model); false
  /// when it is not finite. Sets relinearised_pending_ when it re-linearised.
  bool linearise(const VehicleModel& model, const Vec12& zhat) noexcept;
  /// prepare() ran for this estimate and model since the last step, reset() or restore().
  [[nodiscard]] bool prepared_for(const VehicleModel& model, const Vec12& zhat) const noexcept;
  /// E (eq. 13) of Phi, Qbar and Rv, unless it is current.
  void update_hessian() noexcept;
  /// SaturationPriority: Qbar from the weights w at heading psi (the configured Q when w = 1).
  void apply_priority(double psi) noexcept;
  /// SaturationPriority: the levels, states and weights after the command v (u = G v).
  /// e_prev: the previous sample's error per body DOF (priority_error_ holds this sample's).
  void update_priority(const Eigen::VectorXd& v, const Vec4& u, const Vec4& e_prev) noexcept;
  /// SaturationPriority's lexicographic stages 1 and 2 on the QP of this sample, whose verified
  /// answer is in dU_; replaces it with stage 2's, or keeps it (info.priority_failed when a stage
  /// could not be verified). No allocation.
  void solve_priority_stages(StepInfo& info) noexcept;
  [[nodiscard]] bool verified_optimal(const qp::QpResult& r, bool check_complementarity) const noexcept {
    return verified_optimal(r, check_complementarity, gamma_);
  }
  [[nodiscard]] static bool verified_optimal(const qp::QpResult& r, bool check_complementarity,
                                             const Eigen::VectorXd& gamma) noexcept;

  MpcSettings s_;
  double Ts_;
  int nu_;
  bool lag_ = false;
  int nz_ = 8;
  Estimator estimator_;
  qp::HildrethSolver hildreth_;
  qp::ActiveSetSolver active_set_;

  InputMatrix G_;
  Vec4 g_row_max_ = Vec4::Ones();  ///< max_j |G(i, j)| per DOF (SaturationPriority's at-limit test)
  bool identity_input_ = false;  ///< G = I (nu = 4): Ba G = Ba, skipped
  Eigen::MatrixXd Rv_;     ///< nu x nu
  Eigen::VectorXd v_min_, v_max_, dv_max_;  ///< nu
  Eigen::VectorXd v_prev_; ///< nu
  Eigen::VectorXd v_;      ///< nu, work
  Vec4 u_prev_ = Vec4::Zero();  ///< G v_prev
  Vec4 output_bias_ = Vec4::Zero();  ///< b of MpcSettings::output_filter_time
  Vec4 saturation_level_ = Vec4::Zero();
  Vec4 priority_weight_ = Vec4::Ones();
  std::array<bool, 4> saturated_ = {};
  Vec4 priority_error_ = Vec4::Zero();
  std::array<bool, 4> given_up_ = {};  ///< SaturationPriority::lexicographic: DOFs given up
  std::array<int, 4> given_up_hold_ = {};  ///< samples each stays given up at least (time_constant)
  // The lexicographic stages' QPs (sized at construction; stage 2 has 2 Np band rows per output,
  // zero rows for the outputs not held).
  qp::ActiveSetSolver stage1_;
  qp::ActiveSetSolver stage2_;
  Eigen::MatrixXd E1_;      ///< stage 1's Hessian
  Eigen::VectorXd f1_;      ///< stage 1's linear term
  Eigen::MatrixXd M2_;      ///< stage 2's rows: M_, then the band rows
  Eigen::VectorXd gamma2_;
  Eigen::VectorXd q1_;      ///< stage 1's Qbar (given-up outputs 0)
  Eigen::MatrixXd qphi_;    ///< 4Np x nv work: diag(q1) Phi
  Eigen::MatrixXd W1_;      ///< nv x nv work
  Eigen::VectorXd y1_;      ///< 4Np: stage 1's predicted Phi dU1 (and the first QP's, for the check)
  Vec4 plan_error_ = Vec4::Zero();  ///< SaturationPriority: the QP plan's error at k + Np per body DOF
  bool plan_valid_ = false;         ///< plan_error_ is from a plan applied this sample
  double priority_gain_ = 0.0;      ///< SaturationPriority: Ts / (time_constant + Ts)
  double priority_ratio_ = 0.0;     ///< SaturationPriority: weight_factor^(Ts / ramp_time), 0 for no ramp
  bool qbar_weighted_ = false;  ///< Qbar differs from the configured Q (a weight < 1 applied)
  ActuatedModel model_d_;  ///< discrete model used for this sample's prediction
  ActuatedModel fixed_model_;
  // Linearisation::kTimeVariant: the quasi-LPV A model_d_ was discretised from, and the vehicle
  // model it came from (relinearise_tolerance). reset() and a numerical error drop them.
  Mat8 linearised_A_ = Mat8::Zero();
  const VehicleModel* linearised_vehicle_ = nullptr;
  bool linearised_ = false;

  // Prediction and QP buffers, sized once (nv = nu Nc).
  Eigen::MatrixXd F_;      ///< 4Np x (n + 4)
  /// 4Np x nv; its first block column is the Markov parameters M_0..M_{Np-1}, the others are
  /// filled by Phi() on request (phi_filled_).
  mutable Eigen::MatrixXd Phi_;
  mutable bool phi_filled_ = false;
  Eigen::MatrixXd QM_;     ///< 4Np x nu: Qbar [M_0; ...; M_{Np-1}]
  Eigen::MatrixXd W_;      ///< nu x nu work: a running block-Toeplitz sum of E
  Eigen::MatrixXd E_;      ///< (nv + nb) x (nv + nb)
  Eigen::VectorXd f_;      ///< nv + nb
  Eigen::MatrixXd M_;      ///< (4nv + nb (Np + 1)) x (nv + nb): eq. 15, then the soft output rows
  Eigen::VectorXd gamma_;  ///< 4nv + nb (Np + 1)
  int nb_ = 0;             ///< soft output bounds in force (0, 1 or 2), one slack each
  Eigen::VectorXd Qbar_;   ///< 4Np
  Eigen::VectorXd err_;    ///< Rs - F x_a, 4Np
  Eigen::VectorXd qerr_;   ///< Qbar (Rs - F x_a)
  Eigen::VectorXd rs_;     ///< Rs, 4Np (eq. 12, or the previewed reference)
  Vec4 reference_pole_ = Vec4::Zero();  ///< a = exp(-Ts / T_ref) per output (0: no reference trajectory)
  std::array<int, 4> preview_samples_{};  ///< preview_time in samples per output (1 .. Np)
  Vec4 preview_jump_ = Vec4::Zero();  ///< a second difference of r beyond this is a jump: a_max Ts^2
  Eigen::VectorXd xa_;     ///< n + 4
  Eigen::VectorXd dU_;     ///< nv + nb
  Eigen::VectorXd lambda_prev_;  ///< for the warm start
  Eigen::MatrixXd BmG_;    ///< n x nu: Bm G
  // F, Phi and E stay those of model_d_ (the fixed model, or a kept linearisation) while the
  // weights they were built with (copies below) are unchanged; a re-linearisation, reset(),
  // restore(), set_input_matrix() and set_input_weight() drop them.
  bool prediction_current_ = false;  ///< F and Phi are model_d_'s
  bool hessian_current_ = false;     ///< E was built from this Phi with Qbar_used_, Rv_used_
  // prepare(): done for the estimate prepared_zhat_ of the vehicle prepared_vehicle_; a
  // re-linearisation by prepare() is reported by the step that uses it.
  bool prepared_ = false;
  Vec12 prepared_zhat_ = Vec12::Zero();
  const VehicleModel* prepared_vehicle_ = nullptr;
  bool relinearised_pending_ = false;
  bool last_qp_unconstrained_ = false;  ///< the last QP solved had no active constraint (prepare())
  Eigen::VectorXd Qbar_used_;
  Eigen::MatrixXd Rv_used_;
};

class MpcController final : public Controller {
 public:
  /// Allocates every buffer for the horizons; throws SettingError on bad settings.
  MpcController(std::shared_ptr<const VehicleModel> model, double Ts, const MpcSettings& settings = {});
  /// Owns a copy of the model.
  MpcController(VehicleModel model, double Ts, const MpcSettings& settings = {})
      : MpcController(std::make_shared<const VehicleModel>(std::move(model)), Ts, settings) {}

  [[nodiscard]] std::string_view name() const noexcept override { return "mpc"; }
  void warm_up(const Measurement& m, const Vec4& reference, const ReferencePreview* preview) const override {
    warm_up_copy(*this, m, reference, preview);
  }
  void prepare() noexcept override { core_.prepare(model()); }
  /// The estimator's outputs: an invalid channel is predicted through.
  [[nodiscard]] Vec4 output_estimate() const noexcept override { return core_.estimator().estimate().segment<4>(kXi); }
  /// Np when settings().preview, else 0.
  [[nodiscard]] int preview_samples() const noexcept override { return core_.settings().preview ? core_.settings().Np : 0; }
  [[nodiscard]] Vec4 step_anticipation() const noexcept override { return core_.settings().step_lead(sample_time()); }

  /// What changes from sample to sample: save with state(), go back with restore() (e.g. to
  /// replay a window of samples in a benchmark). restore() allocates nothing for a state of
  /// this controller's sizes and returns false (changing nothing) for one of other sizes.
  using State = IncrementalMpc::State;
  [[nodiscard]] State state() const { return core_.state(); }
  bool restore(const State& s) noexcept;

  // Inspection (tests, benchmarks, QP recording).
  [[nodiscard]] const MpcSettings& settings() const noexcept { return core_.settings(); }
  [[nodiscard]] Vec8 estimate() const noexcept { return core_.estimator().vehicle_state(); }
  [[nodiscard]] const Estimator& estimator() const noexcept { return core_.estimator(); }
  [[nodiscard]] const Estimator* state_estimator() const noexcept override { return &core_.estimator(); }
  /// The formulation itself (analysis: control/linear_loop.hpp).
  [[nodiscard]] const IncrementalMpc& core() const noexcept { return core_; }
  /// True when the prediction and the estimator carry the thrusters' lag (actuator_model "lag"
  /// and a time constant > 0).
  [[nodiscard]] bool models_lag() const noexcept { return core_.models_lag(); }
  /// n: 12 with the lag (z = [x; T]), else 8; the augmented state has n + 4.
  [[nodiscard]] int model_states() const noexcept { return core_.model_states(); }
  [[nodiscard]] const Eigen::MatrixXd& F() const noexcept { return core_.F(); }
  [[nodiscard]] const Eigen::MatrixXd& Phi() const noexcept { return core_.Phi(); }
  [[nodiscard]] const Eigen::MatrixXd& qp_hessian() const noexcept { return core_.qp_hessian(); }
  [[nodiscard]] const Eigen::VectorXd& qp_linear() const noexcept { return core_.qp_linear(); }
  [[nodiscard]] const Eigen::MatrixXd& qp_constraints() const noexcept { return core_.qp_constraints(); }
  [[nodiscard]] const Eigen::VectorXd& qp_bounds() const noexcept { return core_.qp_bounds(); }
  [[nodiscard]] const Eigen::VectorXd& augmented_state() const noexcept { return core_.augmented_state(); }
  [[nodiscard]] const Eigen::VectorXd& last_move_sequence() const noexcept { return core_.last_move_sequence(); }
  [[nodiscard]] Vec4 du_max() const noexcept { return core_.dv_max(); }
  [[nodiscard]] Vec4 u_min() const noexcept { return core_.v_min(); }
  [[nodiscard]] Vec4 u_max() const noexcept { return core_.v_max(); }

  /// Steps 1-5 for a given model, augmented state and reference (public so that tests can check
  /// the prediction and eq. 14 directly). No allocation. The first n states of the model are used.
  void build_prediction(const ActuatedModel& model) noexcept { core_.build_prediction(model); }
  /// The same for a model without lag (embedded by actuated_without_lag).
  void build_prediction(const DiscreteModel& model) noexcept { build_prediction(actuated_without_lag(model)); }
  void build_qp(const Eigen::Ref<const Eigen::VectorXd>& xa, const Vec4& reference, const Vec4& u_prev) noexcept {
    core_.build_qp(xa, reference, u_prev);
  }
  /// The same with the reference over the horizon: Rs = [r(k+1); ...; r(k+Np)] (4 Np).
  void build_qp_preview(const Eigen::Ref<const Eigen::VectorXd>& xa, const Eigen::Ref<const Eigen::VectorXd>& Rs,
                        const Vec4& u_prev) noexcept {
    core_.build_qp_preview(xa, Rs, u_prev);
  }

 private:
  Vec4 on_reset(const Vec8& x0, const Vec4& u0) override;
  [[nodiscard]] StepResult compute(const Measurement& m, const Vec4& reference) noexcept override {
    return core_.step(model(), m, reference, nullptr);
  }
  [[nodiscard]] StepResult compute_with_preview(const Measurement& m, const Vec4& reference,
                                                const ReferencePreview& preview) noexcept override {
    return core_.step(model(), m, reference, core_.settings().preview ? &preview : nullptr);
  }

  IncrementalMpc core_;
};

}  // namespace uuvmpc
