#pragma once
// The plant: the nonlinear vehicle model (model/dynamics.hpp) integrated by fixed-step RK4, with
// real thruster behaviour and disturbances.
//
// - The commanded generalised thrust is held between controller samples (zero-order hold).
// - Each DOF is saturated to the vehicle's [min, max] and passes through a first-order lag
//   tau_T * T' = sat(T_cmd) - T (time constant from the vehicle file; 0 = ideal). The lag state is
//   integrated with the vehicle state, so what is logged is what the thrusters deliver.
// - An optional thruster fault scales the delivered thrust of one DOF from a given time.
// - An earth-frame ocean current (constant, stepping at a given time, or a piecewise-linear
//   series, plus an optional Gauss-Markov random part) enters through the relative velocity.
// - The sensors (sim/sensor_simulator.hpp): each declared one with its noise, rate, latency,
//   outliers and dropouts; the outputs [xi eta zeta psi] no declared sensor serves with the seeded
//   Gaussian noise of disturbance.noise_std at every sample (the paper's measurement). The true
//   noise of every sensor is multiplied by scale.sensor_noise, while the estimators are told the
//   declared one.
// - The vehicle is the 4-DOF model (default) or the 6-DOF truth model of model/six_dof.hpp
//   (settings.model = k6Dof: roll and pitch with restoring moments, the full Coriolis terms and
//   kinematics). Either way the plant takes the 4-DOF thrust [X Y Z N] and state() is the 4-DOF
//   view [u v w r xi eta zeta psi]; roll_pitch() gives [p q phi theta] (zero for the 4-DOF plant).
// - Thruster-level actuation (settings.thruster_level, set by a scenario's [actuation] mode other
//   than "wrench-box"): the plant vehicle's [[thruster]] layout is stepped by a ThrusterPlant
//   (sim/thruster_plant.hpp: per-thruster limits, dead band, curve, lag and health) from the
//   per-thruster command of advance_thrusters(); the rigid body gets its wrench B f (the 4-DOF
//   model the rows X Y Z N, the 6-DOF model all six, roll and pitch moments included), held over
//   each RK4 step at the thrusters' mean over it (ThrusterPlant::mean_wrench). The per-DOF box and
//   lag above are then not applied (nothing is limited or lagged twice); thruster_lag = false
//   makes every thruster ideal. Faults act by thruster name (Disturbances::thruster_faults).
// - The free surface at zeta = 0 (settings.free_surface, default on; sim/free_surface.hpp): a
//   hull partly above it loses the buoyancy of its emerged part, so a buoyant vehicle floats.
//   The controllers' model does not know the surface. A run that stays submerged is bit for bit
//   the same with it on or off.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/model/measurement.hpp"
#include "uuvmpc/model/six_dof.hpp"
#include "uuvmpc/model/sensors.hpp"
#include "uuvmpc/sim/free_surface.hpp"
#include "uuvmpc/sim/sensor_fault.hpp"
#include "uuvmpc/sim/sensor_simulator.hpp"
#include "uuvmpc/sim/thruster_plant.hpp"

namespace uuvmpc {

/// Earth-frame current: `before` until step_time, then `after`; or, when `series` is given, the
/// piecewise-linear interpolation of its (time, value) points (held before the first and after
/// the last).
struct CurrentProfile {
  /// Largest current accepted, m/s per axis (ocean currents stay below about 3 m/s).
  static constexpr double kMaxCurrent = 20.0;
  struct Point {
    double time = 0.0;
    Current value = Current::Zero();

    /// A point of a scenario's [[disturbance.current]] series (its times increase: the scenario checks).
    template <class Self, class V>
    static void fields(Self& s, V& v) {
      v.required_number("time", s.time, Range::closed(0.0, 1e6), "s");
      v.required_vector("value", s.value, Range::closed(-kMaxCurrent, kMaxCurrent), "m/s, earth frame");
    }
  };
  Current before = Current::Zero();
  Current after = Current::Zero();
  double step_time = std::numeric_limits<double>::infinity();
  std::vector<Point> series;  ///< sorted by time
  [[nodiscard]] Current at(double t) const noexcept {
    if (series.empty()) return t < step_time ? before : after;
    if (t <= series.front().time) return series.front().value;
    for (std::size_t i = 1; i < series.size(); ++i) {
      if (t < series[i].time) {
        const Point& a = series[i - 1];
        const Point& b = series[i];
        return a.value + ((t - a.time) / (b.time - a.time)) * (b.value - a.value);
      }
    }
    return series.back().value;
  }
};

/// A slowly varying random current added to the profile: per earth axis a first-order
/// Gauss-Markov process  b' = -b / T + w  (white w), stationary standard deviation `stddev`,
/// sampled exactly at the plant's steps: b(k+1) = e^(-h/T) b(k) + std sqrt(1 - e^(-2h/T)) n(k),
/// n ~ N(0, 1) from its own seeded generator (the same path for every controller), b(0) = 0,
/// held over each RK4 step (Fossen 2011, ocean-current models).
struct GaussMarkovCurrent {
  Vec3 stddev = Vec3::Zero();   ///< m/s per earth axis (0: off); key "std"
  double time_constant = 120.0; ///< s
  std::uint64_t seed = 2;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.vector("std", s.stddev, Range::non_negative(), "m/s");
    v.number("time_constant", s.time_constant, Range::left_open(0.0, 1e6), "s");
    v.integer("seed", s.seed, 0, 2147483647);
  }
  void validate() const { validate_fields(*this); }
  [[nodiscard]] bool active() const noexcept { return stddev.maxCoeff() > 0.0; }
};

/// Loss of thrust in one DOF: from `time` on, that DOF delivers `efficiency` x its thrust.
struct ThrusterFault {
  int dof = -1;             ///< 0..3, or -1 for none
  double time = 0.0;        ///< s
  double efficiency = 1.0;  ///< in [0, 1]

  static constexpr std::array<ChoiceName<int>, 5> kDofNames{
      {{"none", -1}, {"surge", 0}, {"sway", 1}, {"heave", 2}, {"yaw", 3}}};
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.choice("dof", s.dof, kDofNames);
    v.required_number("time", s.time, Range::non_negative(), "s");
    v.required_number("efficiency", s.efficiency, Range::closed(0.0, 1.0));
  }
  void validate() const { validate_fields(*this); }
};

/// What the world does to the vehicle and its sensors (a scenario's [disturbance] table).
struct Disturbances {
  CurrentProfile current;
  GaussMarkovCurrent random_current;  ///< [disturbance.random_current]
  ThrusterFault fault;
  Vec4 noise_std = Vec4::Zero();    ///< measurement noise on [xi eta zeta psi], m and rad
  std::uint64_t seed = 1;           ///< noise seed (runs are reproducible)
  std::vector<SensorFault> sensor_faults;  ///< scripted, applied by the closed loop after the noise
  /// [[disturbance.thruster_fault]]: by thruster name (thruster-level actuation only).
  std::vector<ThrusterFaultEvent> thruster_faults;

  static constexpr double kMaxCurrent = CurrentProfile::kMaxCurrent;

  /// The current and the fault lists are keys of the scenario's [disturbance] table
  /// (Scenario::fields; the current's step time may be "never" = infinity).
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.pose("noise_std", s.noise_std, Range::non_negative(), "m, m, m, rad (deg in files)");
    v.integer("seed", s.seed, 0, 2147483647);
    v.table("fault", s.fault);
    v.table("random_current", s.random_current);
  }
  void validate() const;
};

/// Which vehicle model the plant integrates.
enum class PlantModel { k4Dof, k6Dof };
inline constexpr std::array<ChoiceName<PlantModel>, 2> kPlantModelNames{
    {{"4dof", PlantModel::k4Dof}, {"6dof", PlantModel::k6Dof}}};

struct PlantSettings {
  double dt = 0.01;                 ///< RK4 step, s (> 0)
  bool saturate = true;             ///< apply the vehicle's per-DOF thrust limits
  bool thruster_lag = true;         ///< apply the first-order thruster lag
  /// 4-DOF (the controllers' model form) or the 6-DOF truth model (needs body.Ix, body.Iy).
  PlantModel model = PlantModel::k4Dof;
  /// Multipliers on the plant vehicle's coefficients (model/vehicle.hpp, VehicleScale), applied
  /// by the Plant to the model it is given: the controllers keep theirs.
  VehicleScale scale;
  /// The free surface at zeta = 0 (sim/free_surface.hpp): off only for scenarios whose zeta = 0 is
  /// a reference depth in open water, not the sea surface (the paper's).
  bool free_surface = true;
  Disturbances disturbance;         ///< current, fault, sensor noise (checked by validate() too)
  /// Drive the rigid body through the vehicle's [[thruster]] layout (advance_thrusters()). Not a
  /// key of [plant]: derived from a scenario's [actuation] mode where its plant is built
  /// (scenario_plant, study/experiment.hpp).
  bool thruster_level = false;
  /// The navigation sensors (a vehicle's and a scenario's [sensors]; checked by validate() too);
  /// the outputs none of them serves are measured by disturbance.noise_std (sim/sensor_simulator.hpp).
  SensorSuite sensors;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.number("dt", s.dt, Range::left_open(0.0, 1.0), "s");
    v.boolean("saturate", s.saturate);
    v.boolean("thruster_lag", s.thruster_lag);
    v.choice("model", s.model, kPlantModelNames);
    v.boolean("free_surface", s.free_surface);
    v.table("scale", s.scale);
  }
  /// Throws SettingError ("dt", "disturbance.noise_std[1]", ...).
  void validate() const;
};

/// Most RK4 sub-steps the plant takes within one step dt when the vehicle's damping is stiff.
inline constexpr int kMaxPlantSubsteps = 1000;
/// RK4 is stable on a real decay -lambda for h lambda <= 2.785 (Butcher 2016, sec. 23); the plant
/// keeps h lambda <= 2.5.
inline constexpr double kRk4StableStep = 2.5;

/// Refuses (SettingError, key "dt") a plant step the explicit RK4 cannot integrate stably:
/// - with the thruster lag on, dt must be <= 2.5 tau_T (the lag is not sub-stepped);
/// - with the free surface on, dt omega_s <= 2.5 for the heave oscillation of a partly emerged
///   hull, omega_s = sqrt(B / (h (m - Zwdot))) (sim/free_surface.hpp; RK4 is stable on the
///   imaginary axis up to 2.83; a hull of realistic height is far from this limit);
/// - the linear damping's fastest decay rate lambda_0 = ||M^-1 D(0)||_inf (an upper bound of
///   the spectral radius) must allow dt / kMaxPlantSubsteps <= 2.5 / lambda_0: the plant sub-steps
///   stiff damping (Plant::step) but not without bound.
/// Thruster-level actuation integrates each thruster's lag exactly (sim/thruster_plant.hpp): no
/// lag limit then.
void check_integrable(const Vehicle& vehicle, const PlantSettings& settings);

/// Upper bound of the decay rate of the velocity dynamics at body velocity nu_r (1/s): the
/// infinity norm of M^-1 J, with J the damping's Jacobian bounded by 2 D(nu_r) (the quadratic
/// terms' derivative is twice their factor; the linear terms' once, so this is conservative).
/// Infinite or NaN for extreme coefficients.
[[nodiscard]] double damping_stiffness(const VehicleModel& model, const Vec4& nu_r) noexcept;

class Plant {
 public:
  /// Shares the model (the plant keeps it alive); with a settings.scale other than the identity the
  /// plant integrates its own scaled copy instead (model() is that one). Throws SettingError /
  /// std::invalid_argument on invalid settings, a scaled mass matrix that is not positive definite
  /// or a non-finite initial state. With settings.thruster_level: SettingError "actuation.mode"
  /// for a vehicle without a [[thruster]] layout, "disturbance.thruster_fault[i].name" for a name
  /// not in it, "disturbance.fault" for a per-DOF fault (use thruster faults); the thrusters start
  /// at 0 (thrust0 must be zero). Without it, thruster faults are refused.
  Plant(std::shared_ptr<const VehicleModel> model, const PlantSettings& settings, const Vec8& x0,
        const Vec4& thrust0 = Vec4::Zero());
  /// Owns a copy of the model.
  Plant(VehicleModel model, const PlantSettings& settings, const Vec8& x0, const Vec4& thrust0 = Vec4::Zero())
      : Plant(std::make_shared<const VehicleModel>(std::move(model)), settings, x0, thrust0) {}

  /// Advances by `duration` (a whole number of steps dt, the last one shortened if needed)
  /// holding `command`. No allocation.
  void advance(const Vec4& command, double duration) noexcept;
  /// One step of length h holding `command`: one RK4 step, or n equal RK4 sub-steps when the
  /// damping at the present state is stiff (n = ceil(h damping_stiffness / 2.5), at most
  /// kMaxPlantSubsteps). A step that would need more is not taken: the plant stops (failed()).
  void step(const Vec4& command, double h) noexcept;
  /// True once a step was refused as too stiff; failure_reason() says when and why. The state
  /// stays the last one integrated (finite).
  [[nodiscard]] bool failed() const noexcept { return failed_; }
  [[nodiscard]] const char* failure_reason() const noexcept { return failure_reason_.data(); }
  /// Most RK4 sub-steps taken in one step so far (1 unless the damping was stiff).
  [[nodiscard]] int max_substeps() const noexcept { return max_substeps_; }
  /// Thruster-level actuation: as advance(), holding the per-thruster `command` (N, one per
  /// thruster of the layout; a command of the wrong size or non-finite one holds the thrusters'
  /// state). No allocation. Only with settings().thruster_level (else nothing happens).
  void advance_thrusters(const Eigen::Ref<const Eigen::VectorXd>& command, double duration) noexcept;
  /// One step of length h of the thrusters and the rigid body (faults due by then applied first).
  void step_thrusters(const Eigen::Ref<const Eigen::VectorXd>& command, double h) noexcept;
  /// The thruster plant (nullptr without thruster-level actuation).
  [[nodiscard]] const ThrusterPlant* thruster_plant() const noexcept { return thrusters_.get(); }

  [[nodiscard]] double time() const noexcept { return t_; }
  /// [u v w r xi eta zeta psi] (for the 6-DOF plant: those components of its state).
  [[nodiscard]] const Vec8& state() const noexcept { return x_; }
  /// [p q phi theta] of the 6-DOF plant (rad/s, rad); zero for the 4-DOF plant.
  [[nodiscard]] Vec4 roll_pitch() const noexcept;
  /// The 6-DOF state [u v w p q r xi eta zeta phi theta psi] (roll and pitch zero for the 4-DOF plant).
  [[nodiscard]] Vec12 state6() const noexcept { return six_ ? x6_ : SixDofModel::from_4dof(x_); }
  /// Sets roll and pitch [p q phi theta] of the 6-DOF plant (e.g. an initial heel); throws
  /// std::invalid_argument for the 4-DOF plant, non-finite values or |theta| >= 80 deg.
  void set_roll_pitch(const Vec4& p_q_phi_theta);
  /// The free surface the plant integrates (enabled = settings().free_surface).
  [[nodiscard]] const FreeSurface& free_surface() const noexcept { return surface_; }
  /// Fraction of the hull above the surface now (0 when submerged or without the free surface).
  [[nodiscard]] double emerged_fraction() const noexcept { return surface_.emerged_fraction(x_[kZeta]); }
  /// Generalised thrust the thrusters deliver now (after saturation, lag and fault).
  [[nodiscard]] Vec4 delivered_thrust() const noexcept { return fault_scale(t_).cwiseProduct(thrust_); }
  /// Thrust limits actually applied to the command.
  [[nodiscard]] Vec4 saturate(const Vec4& command) const noexcept;
  /// The sensors' readings that have arrived by now, and the latest value of each output
  /// (SensorSimulator::deliver). Call it once per controller sample. No allocation.
  [[nodiscard]] Measurement measure() noexcept { return sensors_.deliver(t_, x_); }
  /// Readings the sensors dropped for want of room (0 for the rates a scenario allows).
  [[nodiscard]] long sensor_overflow() const noexcept { return sensors_.overflow(); }
  [[nodiscard]] const PlantSettings& settings() const noexcept { return settings_; }
  /// The earth-frame current acting now (profile plus random part), m/s.
  [[nodiscard]] Current current() const noexcept { return settings_.disturbance.current.at(t_) + random_current_; }
  /// The plant's own model (the given one with settings().scale applied).
  [[nodiscard]] const VehicleModel& model() const noexcept { return *model_; }
  [[nodiscard]] const std::shared_ptr<const VehicleModel>& shared_model() const noexcept { return model_; }
  /// The 6-DOF model (nullptr for the 4-DOF plant); built from model().vehicle().
  [[nodiscard]] const SixDofModel* six_dof_model() const noexcept { return six_.get(); }

 private:
  using Vec16 = Eigen::Matrix<double, 16, 1>;
  /// 4-DOF: [x (8); thrust (4)]; 6-DOF: [x6 (12); thrust (4)].
  [[nodiscard]] Vec12 rhs(double t, const Vec12& s, const Vec4& target) const noexcept;
  [[nodiscard]] Vec16 rhs6(double t, const Vec16& s, const Vec4& target) const noexcept;
  [[nodiscard]] Vec4 thrust_rate(const Vec4& thrust, const Vec4& target) const noexcept;
  [[nodiscard]] Vec4 fault_scale(double t) const noexcept;
  /// tau with the buoyancy lost above the surface added to heave (the 4-DOF model: phi = theta
  /// = 0, body z = earth vertical); tau itself while submerged (nothing added: bit for bit).
  [[nodiscard]] Vec4 with_surface(const Vec8& x, Vec4 tau) const noexcept;
  /// The 6-DOF derivative with the wrench `tau` (X Y Z K M N) plus the lost buoyancy F_s, an
  /// earth-vertical force through the CB: in the body frame F_s R^T e_z =
  /// F_s [-sin theta, cos theta sin phi, cos theta cos phi], no moment.
  [[nodiscard]] Vec12 derivative6(const Vec12& x, const Vec6& tau, const Current& c) const noexcept;
  /// The same with the 4-DOF thrust [X Y Z N] (no roll or pitch moment).
  [[nodiscard]] Vec12 derivative6(const Vec12& x, const Vec4& tau, const Current& c) const noexcept;
  /// Calls step_fn(h) for the whole steps dt in `duration`, then once for the rest (if any), and
  /// sets the clock to its end (no drift over long runs). Shared by advance() and
  /// advance_thrusters().
  template <class StepFn>
  void advance_in_steps(double duration, StepFn&& step_fn) noexcept {
    const double dt = settings_.dt;
    // Whole steps, with a tolerance so that e.g. 0.1 / 0.01 gives exactly 10 steps.
    const auto n = static_cast<long>(std::floor(duration / dt + 1e-9));
    const double t_end = t_ + duration;
    for (long i = 0; i < n; ++i) {
      step_fn(dt);
      sensors_.sample(t_, x_);
    }
    const double rest = t_end - t_;
    if (rest > 1e-12 * std::max(1.0, std::abs(t_end))) step_fn(rest);
    t_ = t_end;
    sensors_.sample(t_, x_);
  }
  /// One RK4 step of length h towards the (saturated) thrust target.
  void rk4_substep(const Vec4& target, double h) noexcept;
  /// RK4 sub-steps for a step of length h at the present state (>= 1), or 0 when more than
  /// kMaxPlantSubsteps would be needed (then failed() is set and the reason recorded).
  [[nodiscard]] int substeps(double h) noexcept;
  void update_random_current(double h) noexcept;
  /// Sets the efficiency of the thrusters whose fault time has come (thruster-level only).
  void apply_thruster_faults() noexcept;

  struct PendingThrusterFault {
    double time = 0.0;
    Eigen::Index thruster = 0;
    double efficiency = 1.0;
  };

  std::shared_ptr<const VehicleModel> model_;
  PlantSettings settings_;
  double t_ = 0.0;
  std::shared_ptr<const SixDofModel> six_;  ///< the 6-DOF model, or nullptr
  FreeSurface surface_;
  Vec8 x_;
  Vec12 x6_ = Vec12::Zero();  ///< the 6-DOF state (6-DOF plant only)
  Vec4 thrust_;  ///< lag state (thrust before the fault scaling)
  SensorSimulator sensors_;
  Current random_current_ = Current::Zero();  ///< Gauss-Markov part, held over a step
  std::mt19937_64 current_rng_;
  std::normal_distribution<double> current_normal_{0.0, 1.0};
  int max_substeps_ = 1;
  bool failed_ = false;
  std::array<char, 320> failure_reason_{};  ///< set once, without allocation (step() is noexcept)
  std::unique_ptr<ThrusterPlant> thrusters_;        ///< thruster-level actuation, or nullptr
  std::vector<PendingThrusterFault> thruster_faults_;  ///< by time
  std::size_t next_thruster_fault_ = 0;
};

}  // namespace uuvmpc
