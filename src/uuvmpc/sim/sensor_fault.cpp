#include "uuvmpc/sim/sensor_fault.hpp"

#include <cmath>
#include <limits>

namespace uuvmpc {

void SensorFault::validate() const {
  validate_fields(*this);
  if (kind == SensorFaultKind::kJump && value == 0.0) {
    SettingsValidator().fail("value", "must be a non-zero offset for kind = \"jump\" (m; deg for psi)");
  }
}

std::uint8_t SensorFaultInjector::apply(Measurement& m) noexcept {
  if (!have_good_) {
    last_good_ = m.y;
    have_good_ = true;
  }
  std::uint8_t mask = 0;
  const Vec4 clean = m.y;
  for (int i = 0; i < 4; ++i) {
    bool faulted = false;
    for (const SensorFault& f : faults_) {
      if (!f.active(m.t) || !f.affects(i)) continue;
      faulted = true;
      switch (f.kind) {
        case SensorFaultKind::kNan: m.y[i] = std::numeric_limits<double>::quiet_NaN(); break;
        case SensorFaultKind::kDropout:
          m.y[i] = std::numeric_limits<double>::quiet_NaN();
          m.valid[i] = false;
          break;
        case SensorFaultKind::kFrozen:
          m.y[i] = last_good_[i];
          m.valid[i] = false;
          break;
        case SensorFaultKind::kJump:
          m.y[i] += f.offset()[i];
          m.valid[i] = false;
          break;
      }
    }
    if (faulted) {
      mask = static_cast<std::uint8_t>(mask | (1u << i));
    } else {
      last_good_[i] = clean[i];
    }
  }
  if (mask == 0) return mask;
  // The readings of the faulted outputs (what an estimator fuses) get the same fault.
  for (int j = 0; j < m.reading_count; ++j) {
    SensorReading& r = m.readings[static_cast<std::size_t>(j)];
    int first = 0, count = 1;
    switch (r.sensor) {
      case SensorKind::kPosition: first = 0; count = 2; break;
      case SensorKind::kDepth: first = 2; break;
      case SensorKind::kHeading: first = 3; break;
      default: continue;  // velocities: no scripted faults
    }
    for (int c = 0; c < count; ++c) {
      const int i = first + c;
      if (((mask >> i) & 1U) == 0) continue;
      for (const SensorFault& f : faults_) {
        if (!f.active(m.t) || !f.affects(i)) continue;
        switch (f.kind) {
          case SensorFaultKind::kNan: r.value[c] = std::numeric_limits<double>::quiet_NaN(); break;
          case SensorFaultKind::kDropout:
            r.value[c] = std::numeric_limits<double>::quiet_NaN();
            r.valid = false;
            break;
          case SensorFaultKind::kFrozen:
            r.value[c] = last_good_[i];
            r.valid = false;
            break;
          case SensorFaultKind::kJump:
            r.value[c] += f.offset()[i];
            r.valid = false;
            break;
        }
      }
    }
  }
  return mask;
}

}  // namespace uuvmpc
