#pragma once
// The estimator of every model-based controller (MPC, LQR, thruster-level MPC): a multi-rate
// Kalman filter on the controller's own discrete model, fusing each sensor reading when it
// arrives, at the time it describes (docs/estimation.md has the equations, numbered E1-E9).
//
// State (16): z = [x (8); T (4); d (4)]
//   x = [u v w r xi eta zeta psi]  the vehicle (eq. 5's state)
//   T                              the delivered thrust (the thrusters' first-order lag), when the
//                                  controller's model has it (ActuatedModel::lag); else zero
//   d = [d_xi d_eta d_zeta d_psi]  an unknown slow force: north and east (earth frame, N), heave
//                                  (N) and yaw (N m); it takes up a current's drag, a buoyancy or
//                                  thrust error, and makes the estimate offset-free (E2)
// Model, per sample (Ts) with the controller's discretisation at its operating point (E1):
//   z(k+1) = A z(k) + B u(k) + c + w(k),   A = [Ad  Bf Rd(psi); 0 I],  B = [Bd; 0],  c = [dd; 0]
// (Ad, Bd, dd, Bf of model/discretise.hpp's ActuatedModel; Rd(psi) turns the earth-frame force
// into the body frame at the estimated heading). The process noise w (E3) follows from a
// documented model uncertainty, each a fraction of the DOF's thrust limit F_i:
//   - an unmodelled white force:  Q_f = Bf diag(sigma_f^2) Bf^T, sigma_f = force_fraction F_i
//     (as a 1 s average; held over a sample of Ts it is sigma_f / sqrt(Ts / 1 s));
//   - the slow force d: a random walk whose change over disturbance_time has 1 sigma
//     disturbance_fraction F_i;
//   - the lag states T (with the lag): a random walk of thrust_fraction F_i per sqrt(s).
// Measurements (E4-E6): every reading is a linear function of the state at the time it describes.
// A reading from between samples j and j+1 (s = t_j + a Ts, 0 <= a < 1) is taken on the state
// interpolated along the model, z(s) ~ (1 - a) z_j + a (A_j z_j + B_j u_j + c_j), so
//   y = S ((1 - a) I + a A_j) z_j + a S (B_j u_j + c_j) + v,   cov v = diag(sigma^2)
// with S picking the measured states and sigma the declared noise (model/sensors.hpp; never below
// a floor, kNoiseFloor). Each reading is fused by the Kalman update, one scalar component at a
// time (the noise of a reading's axes is independent), the heading's innovation wrapped.
// Delays (E7): the filter keeps the last samples (prior, posterior, model, input and the readings
// fused there) in a ring buffer sized at construction from the sensors' largest latency. A reading
// that describes sample j < k is added to slot j and the filter re-runs from j to k: the estimate
// at k is then the one that would have been had the reading arrived in time (for this linear
// model, exactly).
// Gating (E8): before it is fused, a reading's normalised innovation e^T S^-1 e (S = H P H^T + R)
// is compared with the chi-square quantile of its dimension at the probability of +-gate_sigma
// on one axis; beyond it the reading is rejected and counted. After reacquire_after rejections in
// a row of one sensor, the next reading is fused whatever its innovation (a filter that has lost
// the vehicle must not refuse every fix that would bring it back).
// Real time: correct() and predict() allocate nothing and never throw.
#include <array>
#include <cstdint>
#include <numbers>
#include <vector>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/measurement.hpp"
#include "uuvmpc/model/sensors.hpp"
#include "uuvmpc/model/vehicle.hpp"

namespace uuvmpc {

inline constexpr int kEstimatorStates = 16;
using Vec16 = Eigen::Matrix<double, 16, 1>;
using Mat16 = Eigen::Matrix<double, 16, 16>;
using Mat16x4 = Eigen::Matrix<double, 16, 4>;
/// First index of each block of the estimator's state.
inline constexpr int kThrustStates = 8;
inline constexpr int kDisturbanceStates = 12;

struct EstimatorSettings {
  /// Unmodelled force, white (1 sigma, averaged over 1 s), as a fraction of each DOF's thrust
  /// limit; force_std overrides it (N, N m; 0: this rule).
  double force_fraction = 0.01;
  Vec4 force_std = Vec4::Zero();
  /// The model's relative error in the effect of the thrust it applies (mass, added mass,
  /// damping and thruster curve together): an unmodelled force of 1 sigma model_error |u_i|
  /// on top of the one above, white as it, u the larger of the command and the delivered thrust.
  /// 0.1: at 0.3 a light vehicle's velocity estimate follows the position noise while it thrusts
  /// hard (a 30 kg ROV diving on 100 N: heave speed off by up to 0.1 m/s against a 1 cm/s DVL,
  /// 23 % overshoot); 0.1 still covers robust-jiaolong's +-20 % hydrodynamic mismatch.
  double model_error = 0.1;
  /// The slow force d: 1 sigma of its change over disturbance_time, as a fraction of each DOF's
  /// thrust limit. 0 turns d off (the filter then has no disturbance model).
  double disturbance_fraction = 0.02;
  double disturbance_time = 100.0;  ///< s
  /// 1 sigma of d when the filter starts (the current and trim are unknown then), as a fraction of
  /// each DOF's thrust limit.
  double initial_disturbance_fraction = 0.0;
  /// The thrust-lag states' random walk, fraction of the thrust limit per sqrt(s).
  double thrust_fraction = 0.02;
  /// Readings beyond this many standard deviations (as a chi-square of the reading's dimension
  /// with the same tail probability) are rejected.
  double gate_sigma = 5.0;
  /// A sensor's next reading is fused anyway after this many rejections in a row (0: never).
  int reacquire_after = 5;
  /// The declared noise of each sensor, as the estimator should assume it (0: the declared
  /// value of the sensor, model/sensors.hpp). m, rad (deg in files), m/s, rad/s.
  double position_std = 0.0;
  double depth_std = 0.0;
  double heading_std = 0.0;
  Vec3 dvl_std = Vec3::Zero();
  double gyro_std = 0.0;

  /// The sensors the filter is told of (not a key of [estimator]: a scenario's [sensors] with
  /// the disturbance.noise_std shorthand, sensors.hpp's with_shorthand; default: the paper's
  /// outputs at every sample).
  SensorSuite sensors = with_shorthand(SensorSuite{}, Vec4::Zero());

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.number("force_fraction", s.force_fraction, Range::left_open(0.0, 10.0));
    v.vector("force_std", s.force_std, Range::non_negative(), "N, N*m");
    v.number("model_error", s.model_error, Range::closed(0.0, 10.0));
    v.number("disturbance_fraction", s.disturbance_fraction, Range::closed(0.0, 10.0));
    v.number("disturbance_time", s.disturbance_time, Range::left_open(0.0, 1e6), "s");
    v.number("initial_disturbance_fraction", s.initial_disturbance_fraction, Range::closed(0.0, 10.0));
    v.number("thrust_fraction", s.thrust_fraction, Range::left_open(0.0, 10.0), "per sqrt(s)");
    v.number("gate_sigma", s.gate_sigma, Range::left_open(0.0, 1e3));
    v.integer("reacquire_after", s.reacquire_after, 0, 1000000);
    v.number("position_std", s.position_std, Range::closed(0.0, 1e3), "m");
    v.number("depth_std", s.depth_std, Range::closed(0.0, 100.0), "m");
    v.angle("heading_std", s.heading_std, Range::closed(0.0, std::numbers::pi), "rad (deg in files)");
    v.vector("dvl_std", s.dvl_std, Range::closed(0.0, 10.0), "m/s");
    v.number("gyro_std", s.gyro_std, Range::closed(0.0, 10.0), "rad/s");
  }
  void validate() const;

  /// Smallest noise the filter assumes per sensor kind (its resolution): 1 mm, 1 mm, 0.01 deg,
  /// 1 mm/s, 1e-4 rad/s. A sensor declared without noise is taken at this.
  static constexpr std::array<double, kSensorKinds> kNoiseFloor = {1e-3, 1e-3, 1.7453292519943295e-4, 1e-3, 1e-4};
  /// The noise (1 sigma) the filter assumes for axis i of kind k: the override, else the declared
  /// noise, never below kNoiseFloor.
  [[nodiscard]] double assumed_noise(SensorKind k, int i) const noexcept;
};

enum class EstimatorStatus {
  kOk,
  kNumericalError,  ///< non-finite model or result: the estimate and covariance are held
};

/// What the filter did with the readings of one kind so far.
struct SensorCounts {
  long fused = 0;
  long rejected = 0;   ///< by the gate
  long too_old = 0;    ///< older than the buffer (latency beyond the one declared)
  long invalid = 0;    ///< flagged invalid by the sensor, or not finite
  int rejected_in_a_row = 0;
};

class Estimator {
 public:
  /// One reading as the filter keeps it in its buffer.
  struct Record {
    SensorKind sensor = SensorKind::kPosition;
    std::int8_t decision = 0;  ///< 0 new, 1 fused, -1 rejected
    double alpha = 0.0;        ///< where in its sample it was taken (E5)
    Vec3 value = Vec3::Zero();
  };
  static constexpr int kMaxRecords = Measurement::kMaxReadings;
  /// One sample of the filter's past (E7).
  struct Slot {
    double t = 0.0;
    Vec16 prior = Vec16::Zero();
    Mat16 prior_P = Mat16::Zero();
    Vec16 post = Vec16::Zero();
    Mat16 post_P = Mat16::Zero();
    Mat16 A = Mat16::Identity();  ///< to the next sample (set by predict())
    Mat16x4 B = Mat16x4::Zero();
    Vec16 c = Vec16::Zero();
    Mat16 Q = Mat16::Zero();
    Vec4 u = Vec4::Zero();
    int records = 0;
    std::array<Record, kMaxRecords> record{};
  };
  /// The run state (state() / restore(); a restore allocates nothing for a buffer of the same size).
  struct State {
    std::vector<Slot> slots;
    long head = 0;  ///< count of samples so far; the present slot is head % size
    std::array<SensorCounts, kSensorKinds> counts{};
    bool corrected = false;
  };

  /// Sizes the buffer for the settings' sensors at sample time Ts (allocates); `limits` scales the
  /// process noise. Throws SettingError for bad settings.
  Estimator(const EstimatorSettings& settings, const ThrusterLimits& limits, double Ts);

  /// z^ = [x0; T0 (with the lag, else 0); 0], the covariance the filter's own steady state at
  /// `model` with every sensor reporting each sample; the buffer emptied, the counts zeroed. Not
  /// real-time. Throws std::invalid_argument for a non-finite state.
  void reset(const Vec8& x0, const Vec4& T0, const ActuatedModel& model);
  /// The readings of sample k (m.t), fused at the times they describe; afterwards estimate() is
  /// z^(k|k). A measurement without readings stands for its valid, finite outputs and measured
  /// velocities at m.t. No allocation.
  EstimatorStatus correct(const Measurement& m) noexcept;
  /// To the next sample with the command u(k) held over it and the model of this sample;
  /// afterwards estimate() is z^(k+1|k). No allocation.
  EstimatorStatus predict(const ActuatedModel& model, const Vec4& u) noexcept;

  /// The latest estimate: z^(k|k) after correct(), z^(k+1|k) after predict().
  [[nodiscard]] const Vec16& estimate() const noexcept { return state_.corrected ? slot().post : slot().prior; }
  [[nodiscard]] Vec8 vehicle_state() const noexcept { return estimate().head<8>(); }
  [[nodiscard]] Vec4 thrust() const noexcept { return estimate().segment<4>(kThrustStates); }
  /// d: north, east, heave force (N) and yaw moment (N m).
  [[nodiscard]] Vec4 disturbance() const noexcept { return estimate().tail<4>(); }
  [[nodiscard]] const Mat16& covariance() const noexcept { return state_.corrected ? slot().post_P : slot().prior_P; }
  /// The corrected estimate of the sample before (after any re-run for a delayed reading), or
  /// the present one when there is none yet.
  [[nodiscard]] const Vec16& previous_estimate() const noexcept;
  [[nodiscard]] const SensorCounts& counts(SensorKind k) const noexcept {
    return state_.counts[static_cast<std::size_t>(k)];
  }
  [[nodiscard]] const EstimatorSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] double sample_time() const noexcept { return Ts_; }
  /// Samples the buffer keeps (the present one included).
  [[nodiscard]] int buffer_samples() const noexcept { return static_cast<int>(state_.slots.size()); }
  /// Whether the state has the lag (the model given to reset()).
  [[nodiscard]] bool models_lag() const noexcept { return lag_; }
  /// The chi-square gate of a reading of `dim` components (1-3).
  [[nodiscard]] double gate(int dim) const noexcept { return gate_[static_cast<std::size_t>(dim - 1)]; }

  [[nodiscard]] const State& state() const noexcept { return state_; }
  /// False (and nothing changed) for a state of another buffer size.
  bool restore(const State& s) noexcept;

  /// The filter's matrices for a model (E1, E3) at heading psi with `thrust` applied (tests, review).
  void transition(const ActuatedModel& model, double psi, const Vec4& thrust, Mat16& A, Mat16x4& B, Vec16& c,
                  Mat16& Q) const noexcept;

 private:
  [[nodiscard]] Slot& slot() noexcept { return state_.slots[index(state_.head)]; }
  [[nodiscard]] const Slot& slot() const noexcept { return state_.slots[index(state_.head)]; }
  [[nodiscard]] std::size_t index(long sample) const noexcept {
    return static_cast<std::size_t>(sample % static_cast<long>(state_.slots.size()));
  }
  /// Fuses a slot's records into its prior (old decisions kept, new ones gated): post, post_P.
  /// False when the result is not finite.
  bool fuse(Slot& s) noexcept;
  /// z, P of the next sample from slot s's posterior and transition (E1, E3).
  static void propagate(const Slot& s, Vec16& z, Mat16& P) noexcept;
  /// One component's update (E6).
  void update_scalar(Vec16& z, Mat16& P, const Eigen::Matrix<double, 1, 16>& h, double innovation,
                     double variance) const noexcept;

  EstimatorSettings settings_;
  double Ts_;
  Vec4 limit_ = Vec4::Ones();  ///< F_i = max(max_i, -min_i)
  bool lag_ = false;
  std::array<double, 3> gate_{};
  State state_;
};

}  // namespace uuvmpc
