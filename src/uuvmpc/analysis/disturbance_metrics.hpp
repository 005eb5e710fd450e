#pragma once
// Disturbance-rejection metrics of a sampled error signal: how far an output is pushed off its
// reference after an event (a current change, a fault) and when it is back in its band for good.
// Exact definitions: docs/metrics.md ("Disturbance rejection").
//
// The error e = r - y is read as a piecewise-linear signal, as compute_step_metrics reads y: the
// band entry is interpolated between the two samples around it; the peak is a sample's.
#include <optional>
#include <span>

namespace uuvmpc {

struct RecoveryMetrics {
  double error_at_onset = 0.0;  ///< e at the first sample at or after the onset (signed)
  double peak_error = 0.0;      ///< e at the sample of the largest |e| in the window (signed)
  double peak_time_s = 0.0;     ///< time of that sample after the onset, s
  double band = 0.0;            ///< the band's half-width used (units of e)
  bool left_band = false;       ///< some sample of the window has |e| > band
  /// When |e| enters the band after its last sample outside it, s after the onset (0 when no
  /// sample is outside); nullopt (not recovered) when the last sample is outside the band or the
  /// entry comes after the start of the hold (the response must be seen in the band for `hold_s`
  /// before the window ends).
  std::optional<double> recovery_time_s;
  double window_s = 0.0;  ///< the window's length, s (its last sample's time less the onset)
  double hold_s = 0.0;    ///< the hold used, s
};

/// The metrics of the error `e` at times `t` over the window [t0, t1] (samples with t0 <= t <= t1
/// only; at least 2 of them). `band` > 0 is the half-width of the band; `hold_s` >= 0 how long the
/// error must be seen in it before the window ends to count as recovered (clipped to the window).
/// Throws std::invalid_argument (naming the culprit) for mismatched lengths, non-finite values,
/// time not increasing, fewer than 2 samples in the window or a bad band / hold.
[[nodiscard]] RecoveryMetrics compute_recovery_metrics(std::span<const double> t, std::span<const double> e,
                                                       double t0, double t1, double band, double hold_s);

}  // namespace uuvmpc
