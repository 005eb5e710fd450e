#pragma once
// Step-response metrics of a sampled signal (overshoot, rise, settling, steady-state error, IAE),
// the quantities of the paper's result tables. Exact definitions: docs/metrics.md.
//
// The samples (t, y) are read as a piecewise-linear signal: every crossing time is interpolated
// linearly between the two samples around it, and every integral is the exact integral of that
// piecewise-linear signal (trapezoidal rule). Time may be non-uniform but must strictly increase.
// All durations are measured from the step time t0; samples before t0 are ignored.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace uuvmpc {

/// Parameters of the step metrics. validate() throws std::invalid_argument naming the bad field.
struct StepMetricsSettings {
  double settling_band = 0.02;   ///< half-width of the settling band, fraction of |step|, in (0, 1)
  /// Half-width of the settling band in the units of y (finite, > 0); overrides settling_band
  /// when set (a band a noisy response can meet, whatever the step's size).
  std::optional<double> absolute_band;
  double rise_low = 0.1;         ///< rise starts at this fraction of the step, in [0, rise_high)
  double rise_high = 0.9;        ///< rise ends at this fraction of the step, in (rise_low, 1]
  double final_window_fraction = 0.1;  ///< steady-state window, fraction of (t_end - t0), (0, 1]
  /// Steady-state window length in s; overrides final_window_fraction when set (> 0, and not
  /// longer than t_end - t0, which compute_step_metrics checks).
  std::optional<double> final_window_s;

  void validate() const;
  /// The settling band's half-width for a step of `step` (units of y): absolute_band, else
  /// settling_band * |step|.
  [[nodiscard]] double band_for(double step) const noexcept;
};

/// Metrics of one step response. Percentages are of |step| = |y_ref - y0|; times are s after t0.
struct StepMetrics {
  double step = 0.0;           ///< y_ref - y0 (signed)
  /// Largest excursion beyond y_ref in the direction of the step, % of |step|; 0 when the
  /// response never passes y_ref.
  double overshoot_pct = 0.0;
  /// Time of the sample with that largest excursion; nullopt when overshoot_pct == 0.
  std::optional<double> peak_time_s;
  /// From the first crossing of rise_low to the first later crossing of rise_high of the step;
  /// nullopt when the response never reaches rise_high (or rise_low).
  std::optional<double> rise_time_s;
  /// Half-width of the settling band these metrics used, units of y (StepMetricsSettings::band_for).
  double band = 0.0;
  /// Entry into the +-band band around y_ref after which the response stays inside to
  /// the end; nullopt when it is outside the band anywhere in the final window (never settled,
  /// or not shown to stay settled because the run is too short).
  std::optional<double> settling_time_s;
  /// |time-average of (y_ref - y) over the final window|, % of |step|.
  double steady_state_error_pct = 0.0;
  /// max |y_ref - y| over the final window, % of |step|.
  double final_max_error_pct = 0.0;
  double final_window_start_s = 0.0;  ///< absolute time at which the final window starts
  double iae = 0.0;                   ///< integral of |y_ref - y| dt from t0 to t_end (units of y times s)
};

/// Metrics of the response (t, y) to a step from y0 to y_ref applied at time t0.
/// Throws std::invalid_argument (message naming the culprit) for: bad settings, t and y of
/// different lengths, fewer than 2 samples, non-finite values, t not strictly increasing,
/// t0 outside [t.front(), t.back()), y_ref == y0, or a final window longer than the run.
[[nodiscard]] StepMetrics compute_step_metrics(std::span<const double> t, std::span<const double> y,
                                               double t0, double y0, double y_ref,
                                               const StepMetricsSettings& settings = {});

/// One human-readable line per metric ("overshoot: ..."), with the settings' values filled in,
/// to print beside a table of results. `band`, when not empty, says what the settling band is
/// (e.g. "+-0.03 m (metrics.band)", for callers that know the units or use several bands);
/// otherwise the settings' band is described ("+-2 % of |step|", or absolute_band's value).
[[nodiscard]] std::vector<std::string> step_metric_definitions(const StepMetricsSettings& settings = {},
                                                               std::string_view band = {});

}  // namespace uuvmpc
