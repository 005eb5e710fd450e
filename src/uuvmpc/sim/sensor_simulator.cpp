#include "uuvmpc/sim/sensor_simulator.hpp"

#include <algorithm>
#include <cmath>

namespace uuvmpc {

namespace {
/// Readings the queue holds at most (a 10 Hz sensor 60 s late needs 600).
constexpr std::size_t kQueueCapacity = 4096;
/// Times closer than this are the same instant (the plant's clock is a sum of steps).
constexpr double kTimeTolerance = 1e-9;
}  // namespace

SensorSimulator::SensorSimulator(const SensorSuite& suite, const Vec4& shorthand_std, std::uint64_t shorthand_seed,
                                 double noise_scale, const Vec8& x0)
    : suite_(suite), shorthand_std_(shorthand_std), noise_scale_(noise_scale), shorthand_rng_(shorthand_seed),
      queue_(kQueueCapacity), held_y_(x0.tail<4>()) {
  for (int k = 0; k < kSensorKinds; ++k) {
    std::seed_seq seq{static_cast<std::uint32_t>(suite.seed), static_cast<std::uint32_t>(suite.seed >> 32),
                      static_cast<std::uint32_t>(k + 1)};
    channels_[static_cast<std::size_t>(k)].rng.seed(seq);
  }
}

void SensorSimulator::take(SensorKind k, double t, const Vec8& x) noexcept {
  Channel& c = channels_[static_cast<std::size_t>(k)];
  const SensorTiming& timing = suite_.timing(k);
  // Dropout first, from the sensor's own generator, so that the noise sequence of the readings
  // that arrive does not depend on it.
  const bool lost = timing.dropout_probability > 0.0 && c.uniform(c.rng) < timing.dropout_probability;
  const bool outlier = timing.outlier_probability > 0.0 && c.uniform(c.rng) < timing.outlier_probability;
  SensorReading r;
  r.sensor = k;
  r.time = t;
  const int n = sensor_components(k);
  for (int i = 0; i < n; ++i) {
    double truth = 0.0;
    double sd = 0.0, out = 0.0;
    switch (k) {
      case SensorKind::kPosition:
        truth = x[kXi + i];
        sd = suite_.position.noise_std[0];
        out = suite_.position.outlier_std[0];
        break;
      case SensorKind::kDepth:
        truth = x[kZeta];
        sd = suite_.depth.noise_std[0];
        out = suite_.depth.outlier_std[0];
        break;
      case SensorKind::kHeading:
        truth = x[kPsi];
        sd = suite_.heading.noise_std[0];
        out = suite_.heading.outlier_std[0];
        break;
      case SensorKind::kDvl:
        truth = x[kU + i];
        sd = suite_.dvl.noise_std[i];
        out = suite_.dvl.outlier_std[i];
        break;
      case SensorKind::kGyro:
        truth = x[kR];
        sd = suite_.gyro.noise_std[0];
        out = suite_.gyro.outlier_std[0];
        break;
    }
    double v = truth;
    if (sd > 0.0) v += noise_scale_ * sd * c.normal(c.rng);
    if (outlier && out > 0.0) v += out * c.normal(c.rng);
    r.value[i] = v;
  }
  if (lost) return;
  if (queued_ >= queue_.size()) {
    ++overflow_;
    return;
  }
  // Insert in arrival order (stable: equal arrivals keep the order they were taken in).
  const double arrival = t + timing.latency;
  std::size_t at = queued_;
  while (at > 0 && queue_[at - 1].arrival > arrival) {
    queue_[at] = queue_[at - 1];
    --at;
  }
  queue_[at] = {arrival, r};
  ++queued_;
}

void SensorSimulator::sample(double t, const Vec8& x) noexcept {
  for (int k = 0; k < kSensorKinds; ++k) {
    const auto kind = static_cast<SensorKind>(k);
    if (!suite_.declared(kind)) continue;
    const SensorTiming& timing = suite_.timing(kind);
    if (timing.rate <= 0.0) continue;
    Channel& c = channels_[static_cast<std::size_t>(k)];
    // At most one reading per plant step: a sensor faster than the plant's step reports at it.
    if (c.next_time <= t + kTimeTolerance) {
      take(kind, t, x);
      const double period = 1.0 / timing.rate;
      while (c.next_time <= t + kTimeTolerance) c.next_time += period;
    }
  }
}

Measurement SensorSimulator::deliver(double t, const Vec8& x) noexcept {
  Measurement m;
  m.t = t;
  m.has_readings = true;
  m.updated = 0;
  // The shorthand: the paper's measurement, drawn exactly as before the sensors existed.
  const bool shorthand[4] = {!suite_.position.enabled, !suite_.position.enabled, !suite_.depth.enabled,
                             !suite_.heading.enabled};
  Vec4 y = x.tail<4>();
  for (int i = 0; i < 4; ++i) {
    if (!shorthand[i]) continue;
    if (shorthand_std_[i] > 0.0) y[i] += noise_scale_ * shorthand_std_[i] * shorthand_normal_(shorthand_rng_);
    held_y_[i] = y[i];
    m.updated = static_cast<std::uint8_t>(m.updated | (1U << i));
  }
  const auto add_now = [&](SensorKind kind, const Vec3& value) {
    SensorReading r;
    r.sensor = kind;
    r.time = t;
    r.value = value;
    if (!m.add(r)) ++overflow_;
  };
  if (shorthand[0]) add_now(SensorKind::kPosition, Vec3(y[0], y[1], 0.0));
  if (shorthand[2]) add_now(SensorKind::kDepth, Vec3(y[2], 0.0, 0.0));
  if (shorthand[3]) add_now(SensorKind::kHeading, Vec3(y[3], 0.0, 0.0));
  // Declared sensors that report at controller samples.
  for (int k = 0; k < kSensorKinds; ++k) {
    const auto kind = static_cast<SensorKind>(k);
    if (!suite_.declared(kind)) continue;
    const SensorTiming& timing = suite_.timing(kind);
    if (timing.rate <= 0.0 && samples_ % timing.every == 0) take(kind, t, x);
  }
  sample(t, x);  // rate-based readings due now (the first at t = 0)
  ++samples_;
  // Everything that has arrived.
  std::size_t delivered = 0;
  while (delivered < queued_ && queue_[delivered].arrival <= t + kTimeTolerance) {
    const SensorReading& r = queue_[delivered].reading;
    if (!m.add(r)) ++overflow_;
    switch (r.sensor) {
      case SensorKind::kPosition:
        held_y_[0] = r.value[0];
        held_y_[1] = r.value[1];
        m.updated = static_cast<std::uint8_t>(m.updated | 0x03U);
        break;
      case SensorKind::kDepth:
        held_y_[2] = r.value[0];
        m.updated = static_cast<std::uint8_t>(m.updated | 0x04U);
        break;
      case SensorKind::kHeading:
        held_y_[3] = r.value[0];
        m.updated = static_cast<std::uint8_t>(m.updated | 0x08U);
        break;
      case SensorKind::kDvl:
        held_nu_.head<3>() = r.value;
        m.measured_velocities = static_cast<std::uint8_t>(m.measured_velocities | 0x07U);
        break;
      case SensorKind::kGyro:
        held_nu_[3] = r.value[0];
        m.measured_velocities = static_cast<std::uint8_t>(m.measured_velocities | 0x08U);
        break;
    }
    ++delivered;
  }
  if (delivered > 0) {
    std::copy(queue_.begin() + static_cast<std::ptrdiff_t>(delivered),
              queue_.begin() + static_cast<std::ptrdiff_t>(queued_), queue_.begin());
    queued_ -= delivered;
  }
  m.y = held_y_;
  m.nu = held_nu_;
  return m;
}

}  // namespace uuvmpc
