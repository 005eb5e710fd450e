#pragma once
// The MPC's settings (a scenario's [mpc] table): horizons, weights, limits, the QP solver and its
// fallback, the soft output limits and the saturation priority; the choices as enums. The
// formulation they configure: control/mpc.hpp.
#include <algorithm>
#include <array>
#include <optional>

#include "uuvmpc/control/estimator.hpp"
#include "uuvmpc/core/settings.hpp"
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
/// How the MPC predicts over its horizon (MpcSettings::formulation): kLpv, the paper's quasi-LPV
/// model at the present estimate held over the horizon (eq. 5); kRti, the nonlinear model
/// linearised along the shifted previous plan (control/mpc_rti.hpp).
enum class MpcFormulation { kLpv, kRti };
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
  /// f(b, sign, bound) for each bound in force, b = 0 .. count() - 1 in the QP's slack order:
  /// the upper (sign +1: zeta <= bound), then the lower (sign -1: zeta >= bound).
  template <class F>
  void for_each_bound(F&& f) const {
    int b = 0;
    if (has_upper()) f(b++, 1, upper());
    if (has_lower()) f(b, -1, zeta_min);
  }
};

/// Priorities when a DOF saturates ([mpc.saturation_priority]): depth and heading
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

/// The nonlinear MPC's settings ([mpc.rti], with formulation = "rti"; control/mpc_rti.hpp).
struct RtiSettings {
  /// QPs per sample. 1: the real-time iteration (one Gauss-Newton step along the shifted plan,
  /// taken whole). More: sequential quadratic programming, each further step from the corrected
  /// estimate with a backtracking line search on the nonlinear cost, until `tolerance`.
  int max_iterations = 1;
  /// SQP stops when the step's largest move change is at most this fraction of that move's
  /// rate limit (dimensionless).
  double tolerance = 1e-8;
  /// RK4 steps per sample for the prediction and its sensitivities (the thrusters' lag is
  /// integrated exactly).
  int substeps = 1;
  /// Armijo constant of the line search: a step of length a is taken when the nonlinear cost
  /// falls by at least armijo * a * (the decrease the QP predicted).
  double armijo = 1e-4;
  /// The shortest step the line search tries (halving from 1); below it the iteration stops.
  double min_step = 1.0 / 64.0;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.integer("max_iterations", s.max_iterations, 1, 200, "QPs per sample");
    v.number("tolerance", s.tolerance, Range::left_open(0.0, 1.0), "of the rate limit");
    v.integer("substeps", s.substeps, 1, 100, "RK4 steps per sample");
    v.number("armijo", s.armijo, Range{0.0, 0.5, true, true});
    v.number("min_step", s.min_step, Range::left_open(0.0, 1.0));
  }
  void validate() const { validate_fields(*this); }
};

struct MpcSettings {
  /// Prediction horizon, samples; 0 (the default): from the vehicle's braking time
  /// (mpc_default_horizon, control/default_tuning.hpp), at least Nc.
  int Np = 0;
  int Nc = 5;             ///< control horizon, samples (1 <= Nc <= Np)
  /// The longest control horizon any MPC takes (the thruster-level MPC's too).
  static constexpr int kMaxNc = 50;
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
  /// The prediction model: the paper's quasi-LPV (default) or the nonlinear real-time iteration.
  MpcFormulation formulation = MpcFormulation::kLpv;
  RtiSettings rti = {};
  /// With formulation = "lpv": where the model is taken (the RTI linearises along its plan).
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

  static constexpr auto kOutputNames = std::to_array<ChoiceName<MpcOutput>>(
      {{"estimate", MpcOutput::kEstimate}, {"measurement", MpcOutput::kMeasurement}});
  static constexpr auto kSolverNames = std::to_array<ChoiceName<QpSolverChoice>>(
      {{"hildreth", QpSolverChoice::kHildreth}, {"active-set", QpSolverChoice::kActiveSet}});
  static constexpr auto kUnconvergedNames = std::to_array<ChoiceName<UnconvergedPolicy>>(
      {{"fallback", UnconvergedPolicy::kFallbackExact},
       {"apply", UnconvergedPolicy::kApply},
       {"hold", UnconvergedPolicy::kHold}});
  static constexpr auto kWarmStartNames = std::to_array<ChoiceName<WarmStart>>(
      {{"previous", WarmStart::kPrevious}, {"shifted", WarmStart::kShifted}, {"none", WarmStart::kNone}});
  static constexpr auto kFormulationNames = std::to_array<ChoiceName<MpcFormulation>>(
      {{"lpv", MpcFormulation::kLpv}, {"rti", MpcFormulation::kRti}});
  static constexpr auto kLinearisationNames = std::to_array<ChoiceName<Linearisation>>(
      {{"time-variant", Linearisation::kTimeVariant}, {"fixed", Linearisation::kFixed}});
  static constexpr auto kActuatorModelNames = std::to_array<ChoiceName<ActuatorModel>>(
      {{"lag", ActuatorModel::kLag}, {"none", ActuatorModel::kNone}});
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.integer("Np", s.Np, 0, 400, "samples (0: from the braking time)");
    v.integer("Nc", s.Nc, 1, kMaxNc, "samples");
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
    v.choice("formulation", s.formulation, kFormulationNames);
    v.table("rti", s.rti);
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

}  // namespace uuvmpc
