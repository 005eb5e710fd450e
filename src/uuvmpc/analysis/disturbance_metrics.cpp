#include "uuvmpc/analysis/disturbance_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "uuvmpc/analysis/checks.hpp"

namespace uuvmpc {

RecoveryMetrics compute_recovery_metrics(std::span<const double> t, std::span<const double> e, double t0, double t1,
                                         double band, double hold_s) {
  detail::require_series(t, e, "t", "e");
  if (!(std::isfinite(t0) && std::isfinite(t1) && t1 > t0)) {
    detail::invalid("the window [t0, t1] must be finite with t1 > t0, got [" + std::to_string(t0) + ", " +
                    std::to_string(t1) + "]");
  }
  if (!(std::isfinite(band) && band > 0.0)) detail::invalid("band must be finite and > 0, got " + std::to_string(band));
  if (!(std::isfinite(hold_s) && hold_s >= 0.0)) {
    detail::invalid("hold_s must be finite and >= 0, got " + std::to_string(hold_s));
  }
  constexpr double kTol = 1e-9;  // a sample at the onset belongs to the window
  const auto first = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t0 - kTol) - t.begin());
  const auto end = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t1 + kTol) - t.begin());
  if (end < first + 2) detail::invalid("fewer than 2 samples in the window [t0, t1]");
  RecoveryMetrics m;
  m.band = band;
  m.error_at_onset = e[first];
  m.window_s = t[end - 1] - t0;
  m.hold_s = std::min(hold_s, m.window_s);
  std::size_t peak = first;
  std::size_t last_out = end;  // none
  for (std::size_t k = first; k < end; ++k) {
    if (std::abs(e[k]) > std::abs(e[peak])) peak = k;
    if (std::abs(e[k]) > band) last_out = k;
  }
  m.peak_error = e[peak];
  m.peak_time_s = t[peak] - t0;
  m.left_band = last_out != end;
  if (!m.left_band) {
    m.recovery_time_s = 0.0;
  } else if (last_out + 1 < end) {
    // e is linear between the last sample outside and the next one inside: the entry is where it
    // reaches the band's edge on the side it comes from.
    const std::size_t k = last_out;
    const double level = e[k] > 0.0 ? band : -band;
    const double entry = t[k] + (level - e[k]) / (e[k + 1] - e[k]) * (t[k + 1] - t[k]);
    if (entry <= t[end - 1] - m.hold_s + kTol) m.recovery_time_s = entry - t0;
  }
  return m;
}

}  // namespace uuvmpc
