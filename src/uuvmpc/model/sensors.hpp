#pragma once
// A vehicle's navigation sensors as declared: what each measures, how often, how late and how
// noisily (a vehicle file's [sensors] table, overridden key by key by a scenario's). The plant
// (sim/plant.hpp) produces their readings from the true state; the estimator
// (control/estimator.hpp) fuses them with the declared noise. Both read this declaration, so it
// lives here, below both.
//
//   sensor    measures           typical (docs/estimation.md)
//   position  xi, eta            USBL / LBL fixes: 0.05-1 m, 0.2-1 Hz, 0.5-2 s old, outliers
//   depth     zeta               pressure sensor: 0.5-3 cm, 5-20 Hz
//   heading   psi                compass / AHRS: 0.1-1 deg, 10 Hz
//   dvl       u v w (body)       Doppler velocity log, bottom track: 0.3-1 cm/s, 1-8 Hz, drops out
//   gyro      r                  yaw-rate gyro: 0.01-0.1 deg/s
//
// A sensor not declared is absent, except that the paper's outputs xi, eta, zeta, psi are always
// measured: a scenario's disturbance.noise_std (the shorthand) serves every output whose sensor
// is not declared, at every sample with no delay (sim/plant.hpp).
#include <array>
#include <cstdint>
#include <numbers>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

/// What a reading measures.
enum class SensorKind : std::uint8_t { kPosition, kDepth, kHeading, kDvl, kGyro };
/// The number of SensorKind values (the last one is kGyro).
inline constexpr int kSensorKinds = static_cast<int>(SensorKind::kGyro) + 1;
inline constexpr std::array<const char*, kSensorKinds> kSensorNames = {"position", "depth", "heading", "dvl", "gyro"};
/// Components of each kind's reading (position: xi eta; dvl: u v w; the others one).
constexpr int sensor_components(SensorKind k) noexcept {
  return k == SensorKind::kPosition ? 2 : k == SensorKind::kDvl ? 3 : 1;
}
/// The vehicle state (StateIndex) that component `component` of a kind-k reading measures.
constexpr int measured_state(SensorKind k, int component) noexcept {
  switch (k) {
    case SensorKind::kPosition: return kXi + component;
    case SensorKind::kDepth: return kZeta;
    case SensorKind::kHeading: return kPsi;
    case SensorKind::kDvl: return kU + component;
    case SensorKind::kGyro: return kR;
  }
  return 0;
}

/// When a sensor reports, what it misses and how late its readings are. Shared by every kind.
struct SensorTiming {
  /// Readings per second, Hz; 0: one at every controller sample (the sample time is the
  /// controller's). Bounded so that a sample holds at most Measurement::kMaxReadings readings.
  double rate = 0.0;
  /// Every `every`-th controller sample (with rate 0): the DVL's and gyro's older key.
  int every = 1;
  /// s: a reading describes the vehicle this long before it arrives.
  double latency = 0.0;
  /// Chance that a reading is an outlier (its error gets an extra N(0, outlier_std^2) per axis).
  double outlier_probability = 0.0;
  /// Chance that a reading is lost (a DVL out of bottom lock, an acoustic fix not received).
  double dropout_probability = 0.0;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.number("rate", s.rate, Range::closed(0.0, 1000.0), "Hz");
    v.integer("every", s.every, 1, 1000000, "samples");
    v.number("latency", s.latency, Range::closed(0.0, 60.0), "s");
    v.number("outlier_probability", s.outlier_probability, Range::closed(0.0, 1.0));
    v.number("dropout_probability", s.dropout_probability, Range::closed(0.0, 1.0));
  }
};

/// A sensor with one noise figure for each of its N axes (1 sigma, SI; radians for the heading,
/// degrees in files).
template <int N>
struct NavigationSensor {
  using Noise = Eigen::Matrix<double, N, 1>;
  /// Declared: a [sensors.<name>] table was given (enabled = false in it turns a vehicle's
  /// sensor off again).
  bool enabled = false;
  Noise noise_std = Noise::Zero();
  Noise outlier_std = Noise::Zero();  ///< the extra error of an outlier, 1 sigma per axis
  SensorTiming timing;
};

struct PositionSensor : NavigationSensor<1> {
  PositionSensor() { outlier_std.setConstant(5.0); }
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.present(s.enabled);
    v.boolean("enabled", s.enabled);
    v.number("noise_std", s.noise_std[0], Range::closed(0.0, 1e3), "m, per axis");
    v.number("outlier_std", s.outlier_std[0], Range::closed(0.0, 1e4), "m, per axis");
    SensorTiming::fields(s.timing, v);
  }
  void validate() const { validate_fields(*this); }
};

struct DepthSensor : NavigationSensor<1> {
  DepthSensor() { outlier_std.setConstant(1.0); }
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.present(s.enabled);
    v.boolean("enabled", s.enabled);
    v.number("noise_std", s.noise_std[0], Range::closed(0.0, 100.0), "m");
    v.number("outlier_std", s.outlier_std[0], Range::closed(0.0, 1e4), "m");
    SensorTiming::fields(s.timing, v);
  }
  void validate() const { validate_fields(*this); }
};

struct HeadingSensor : NavigationSensor<1> {
  HeadingSensor() { outlier_std.setConstant(10.0 * std::numbers::pi / 180.0); }
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.present(s.enabled);
    v.boolean("enabled", s.enabled);
    v.angle("noise_std", s.noise_std[0], Range::closed(0.0, std::numbers::pi), "rad (deg in files)");
    v.angle("outlier_std", s.outlier_std[0], Range::closed(0.0, std::numbers::pi), "rad (deg in files)");
    SensorTiming::fields(s.timing, v);
  }
  void validate() const { validate_fields(*this); }
};

/// Doppler velocity log: body velocities [u v w] over ground (bottom track).
struct DvlSensor : NavigationSensor<3> {
  DvlSensor() { outlier_std.setConstant(0.5); }
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.present(s.enabled);
    v.boolean("enabled", s.enabled);
    v.vector("noise_std", s.noise_std, Range::closed(0.0, 10.0), "m/s");
    v.vector("outlier_std", s.outlier_std, Range::closed(0.0, 100.0), "m/s");
    SensorTiming::fields(s.timing, v);
  }
  void validate() const { validate_fields(*this); }
};

/// Yaw-rate gyro: r (rad/s in files too, as before).
struct GyroSensor : NavigationSensor<1> {
  GyroSensor() { outlier_std.setConstant(0.1); }
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.present(s.enabled);
    v.boolean("enabled", s.enabled);
    v.number("noise_std", s.noise_std[0], Range::closed(0.0, 10.0), "rad/s");
    v.number("outlier_std", s.outlier_std[0], Range::closed(0.0, 100.0), "rad/s");
    SensorTiming::fields(s.timing, v);
  }
  void validate() const { validate_fields(*this); }
};

/// The declared sensor suite (a [sensors] table). Default: none declared, i.e. the paper's
/// positions and heading at every sample (the disturbance.noise_std shorthand).
struct SensorSuite {
  PositionSensor position;
  DepthSensor depth;
  HeadingSensor heading;
  DvlSensor dvl;
  GyroSensor gyro;
  /// Seed of the declared sensors' noise (each sensor draws from its own generator, so adding
  /// one leaves the others' noise unchanged; the shorthand keeps disturbance.seed).
  std::uint64_t seed = 3;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.integer("seed", s.seed, 0, 2147483647);
    v.table("position", s.position);
    v.table("depth", s.depth);
    v.table("heading", s.heading);
    v.table("dvl", s.dvl);
    v.table("gyro", s.gyro);
  }
  void validate() const { validate_fields(*this); }

  /// The timing of kind k (the shorthand's outputs: every sample, no delay).
  [[nodiscard]] const SensorTiming& timing(SensorKind k) const noexcept;
  [[nodiscard]] bool declared(SensorKind k) const noexcept;
  /// Noise (1 sigma) of axis i of kind k.
  [[nodiscard]] double noise(SensorKind k, int i) const noexcept;
  /// Per output [xi eta zeta psi], s: how old the declared sensor's reading of it is on average
  /// when a controller uses it, latency + half its period (1/rate, or every Ts). 0 for an output
  /// without a declared sensor (the shorthand measures at every sample with no delay).
  [[nodiscard]] Vec4 output_delay(double Ts) const noexcept;
  /// The largest latency of any declared sensor, s.
  [[nodiscard]] double max_latency() const noexcept;
  /// Readings of kind k in one controller sample of length Ts, at most (rate-based: the sample
  /// times that fall in a half-open interval of length Ts, plus one for timing jitter).
  [[nodiscard]] int max_readings_per_sample(SensorKind k, double Ts) const noexcept;
  /// The same summed over the declared sensors and the shorthand's outputs.
  [[nodiscard]] int max_readings_per_sample(double Ts) const noexcept;
  /// Whether any sensor is declared.
  [[nodiscard]] bool any_declared() const noexcept {
    return position.enabled || depth.enabled || heading.enabled || dvl.enabled || gyro.enabled;
  }
};

/// The suite a controller's estimator is told about: `declared` with every output that no
/// declared sensor serves (xi eta by position, zeta by depth, psi by heading) measured at every
/// sample without delay, with the shorthand's noise `noise_std` [xi eta zeta psi] (m, rad; xi
/// and eta: the larger of the two). What the plant produces for the same settings.
SensorSuite with_shorthand(const SensorSuite& declared, const Vec4& noise_std);

}  // namespace uuvmpc
