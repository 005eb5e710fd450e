#include "uuvmpc/model/sensors.hpp"

#include <algorithm>
#include <cmath>

namespace uuvmpc {

namespace {
const SensorTiming kEverySample{};
}  // namespace

bool SensorSuite::declared(SensorKind k) const noexcept {
  switch (k) {
    case SensorKind::kPosition: return position.enabled;
    case SensorKind::kDepth: return depth.enabled;
    case SensorKind::kHeading: return heading.enabled;
    case SensorKind::kDvl: return dvl.enabled;
    case SensorKind::kGyro: return gyro.enabled;
  }
  return false;
}

const SensorTiming& SensorSuite::timing(SensorKind k) const noexcept {
  switch (k) {
    case SensorKind::kPosition: return position.enabled ? position.timing : kEverySample;
    case SensorKind::kDepth: return depth.enabled ? depth.timing : kEverySample;
    case SensorKind::kHeading: return heading.enabled ? heading.timing : kEverySample;
    case SensorKind::kDvl: return dvl.timing;
    case SensorKind::kGyro: return gyro.timing;
  }
  return kEverySample;
}

double SensorSuite::noise(SensorKind k, int i) const noexcept {
  switch (k) {
    case SensorKind::kPosition: return position.noise_std[0];
    case SensorKind::kDepth: return depth.noise_std[0];
    case SensorKind::kHeading: return heading.noise_std[0];
    case SensorKind::kDvl: return dvl.noise_std[std::clamp(i, 0, 2)];
    case SensorKind::kGyro: return gyro.noise_std[0];
  }
  return 0.0;
}

Vec4 SensorSuite::output_delay(double Ts) const noexcept {
  const auto delay = [&](SensorKind k) {
    if (!declared(k)) return 0.0;
    const SensorTiming& t = timing(k);
    const double period = t.rate > 0.0 ? 1.0 / t.rate : t.every * Ts;
    return t.latency + 0.5 * period;
  };
  const double p = delay(SensorKind::kPosition);
  return {p, p, delay(SensorKind::kDepth), delay(SensorKind::kHeading)};
}

double SensorSuite::max_latency() const noexcept {
  double l = 0.0;
  for (int k = 0; k < kSensorKinds; ++k) {
    const auto kind = static_cast<SensorKind>(k);
    if (declared(kind)) l = std::max(l, timing(kind).latency);
  }
  return l;
}

int SensorSuite::max_readings_per_sample(SensorKind k, double Ts) const noexcept {
  const bool output = k == SensorKind::kPosition || k == SensorKind::kDepth || k == SensorKind::kHeading;
  if (!declared(k) && !output) return 0;
  const SensorTiming& t = timing(k);
  if (t.rate <= 0.0) return 1;
  // Sample times n / rate in a half-open interval of length Ts: at most ceil(rate Ts); one more
  // for a reading that arrives late by its latency together with the next one.
  return static_cast<int>(std::ceil(t.rate * Ts - 1e-9)) + 1;
}

int SensorSuite::max_readings_per_sample(double Ts) const noexcept {
  int n = 0;
  for (int k = 0; k < kSensorKinds; ++k) n += max_readings_per_sample(static_cast<SensorKind>(k), Ts);
  return n;
}

SensorSuite with_shorthand(const SensorSuite& declared, const Vec4& noise_std) {
  SensorSuite s = declared;
  if (!s.position.enabled) {
    s.position = PositionSensor{};
    s.position.enabled = true;
    s.position.noise_std[0] = std::max(noise_std[0], noise_std[1]);
  }
  if (!s.depth.enabled) {
    s.depth = DepthSensor{};
    s.depth.enabled = true;
    s.depth.noise_std[0] = noise_std[2];
  }
  if (!s.heading.enabled) {
    s.heading = HeadingSensor{};
    s.heading.enabled = true;
    s.heading.noise_std[0] = noise_std[3];
  }
  return s;
}

}  // namespace uuvmpc
