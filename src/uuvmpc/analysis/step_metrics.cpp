#include "uuvmpc/analysis/step_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "uuvmpc/analysis/checks.hpp"

namespace uuvmpc {
namespace {

/// A piecewise-linear signal sampled at strictly increasing times.
struct Series {
  std::vector<double> t;
  std::vector<double> y;
};

/// The part of (t, y) from time ts on (ts <= t.back(); ts before t.front() keeps everything);
/// when ts falls between two samples, the first point is the linear interpolation at ts.
Series clip_from(std::span<const double> t, std::span<const double> y, double ts) {
  const auto i = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), ts) - t.begin());
  Series s;
  s.t.reserve(t.size() - i + 1);
  s.y.reserve(t.size() - i + 1);
  if (i > 0 && t[i] != ts) {  // t[i-1] < ts < t[i]
    const double f = (ts - t[i - 1]) / (t[i] - t[i - 1]);
    s.t.push_back(ts);
    s.y.push_back(y[i - 1] + f * (y[i] - y[i - 1]));
  }
  s.t.insert(s.t.end(), t.begin() + static_cast<std::ptrdiff_t>(i), t.end());
  s.y.insert(s.y.end(), y.begin() + static_cast<std::ptrdiff_t>(i), y.end());
  return s;
}

/// Time at which the linear segment from (ta, va) to (tb, vb) reaches level (va != vb).
double cross(double ta, double va, double tb, double vb, double level) {
  return ta + (level - va) / (vb - va) * (tb - ta);
}

/// First time at or after index `from` at which progress p reaches `level` (p[k] >= level),
/// interpolated; the index of the first sample at or above it is stored in `at`.
std::optional<double> first_crossing(const std::vector<double>& t, const std::vector<double>& p,
                                     double level, std::size_t from, std::size_t& at) {
  for (std::size_t k = from; k < p.size(); ++k) {
    if (p[k] >= level) {
      at = k;
      if (k == from) return t[k];
      return cross(t[k - 1], p[k - 1], t[k], p[k], level);
    }
  }
  return std::nullopt;
}

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

void StepMetricsSettings::validate() const {
  if (!(settling_band > 0.0 && settling_band < 1.0)) {
    detail::invalid("settling_band must be in (0, 1), got " + num(settling_band));
  }
  if (!(rise_low >= 0.0 && rise_low < 1.0)) detail::invalid("rise_low must be in [0, 1), got " + num(rise_low));
  if (!(rise_high > rise_low && rise_high <= 1.0)) {
    detail::invalid("rise_high must be in (rise_low, 1], got " + num(rise_high));
  }
  if (!(final_window_fraction > 0.0 && final_window_fraction <= 1.0)) {
    detail::invalid("final_window_fraction must be in (0, 1], got " + num(final_window_fraction));
  }
  if (final_window_s && !(std::isfinite(*final_window_s) && *final_window_s > 0.0)) {
    detail::invalid("final_window_s must be finite and > 0, got " + num(*final_window_s));
  }
  if (absolute_band && !(std::isfinite(*absolute_band) && *absolute_band > 0.0)) {
    detail::invalid("absolute_band must be finite and > 0, got " + num(*absolute_band));
  }
}

double StepMetricsSettings::band_for(double step) const noexcept {
  return absolute_band ? *absolute_band : settling_band * std::abs(step);
}

StepMetrics compute_step_metrics(std::span<const double> t, std::span<const double> y, double t0,
                                 double y0, double y_ref, const StepMetricsSettings& settings) {
  settings.validate();
  detail::require_series(t, y, "t", "y");
  if (t.size() < 2) detail::invalid("need at least 2 samples, got " + std::to_string(t.size()));
  if (!std::isfinite(y0)) detail::invalid("y0 is not finite");
  if (!std::isfinite(y_ref)) detail::invalid("y_ref is not finite");
  if (!(std::isfinite(t0) && t0 >= t.front() && t0 < t.back())) {
    detail::invalid("t0 (" + num(t0) + ") must lie in [t.front(), t.back()) = [" + num(t.front()) + ", " +
                    num(t.back()) + ")");
  }
  const double step = y_ref - y0;
  if (step == 0.0) detail::invalid("step size y_ref - y0 is zero");

  StepMetrics m;
  m.step = step;
  const double mag = std::abs(step);
  const double t_end = t.back();
  const double run = t_end - t0;
  const double window = settings.final_window_s ? *settings.final_window_s : settings.final_window_fraction * run;
  if (window > run) {
    detail::invalid("final_window_s (" + num(window) + " s) is longer than the run after t0 (" + num(run) + " s)");
  }
  m.final_window_start_s = std::max(t0, t_end - window);

  const Series s = clip_from(t, y, t0);
  const std::size_t n = s.t.size();

  // Progress through the step (0 at y0, 1 at y_ref), whatever the step's sign; and error.
  std::vector<double> p(n);
  std::vector<double> e(n);
  for (std::size_t k = 0; k < n; ++k) {
    p[k] = (s.y[k] - y0) / step;
    e[k] = y_ref - s.y[k];
  }

  // Overshoot: largest p - 1 (first sample of the maximum).
  const auto peak = std::max_element(p.begin(), p.end());
  if (*peak > 1.0) {
    m.overshoot_pct = 100.0 * (*peak - 1.0);
    m.peak_time_s = s.t[static_cast<std::size_t>(peak - p.begin())] - t0;
  }

  // Rise: first crossing of rise_low, then the first crossing of rise_high from there.
  std::size_t at_low = 0;
  std::size_t at_high = 0;
  if (const auto t_low = first_crossing(s.t, p, settings.rise_low, 0, at_low)) {
    if (const auto t_high = first_crossing(s.t, p, settings.rise_high, at_low, at_high)) {
      m.rise_time_s = *t_high - *t_low;
    }
  }

  // Settling: after the last sample outside the band, the interpolated entry into the band;
  // it must come no later than the start of the final window.
  const double band = settings.band_for(step);
  m.band = band;
  std::optional<std::size_t> last_out;
  for (std::size_t k = n; k-- > 0;) {
    if (std::abs(e[k]) > band) {
      last_out = k;
      break;
    }
  }
  if (!last_out) {
    m.settling_time_s = 0.0;
  } else if (*last_out + 1 < n) {
    const std::size_t k = *last_out;
    const double edge = e[k] > 0.0 ? band : -band;
    const double t_in = cross(s.t[k], e[k], s.t[k + 1], e[k + 1], edge);
    if (t_in <= m.final_window_start_s) m.settling_time_s = t_in - t0;
  }

  // Final window: time-average and max of the error.
  const Series w = clip_from(s.t, e, m.final_window_start_s);
  double integral = 0.0;
  double max_err = 0.0;
  for (std::size_t k = 0; k < w.t.size(); ++k) {
    max_err = std::max(max_err, std::abs(w.y[k]));
    if (k > 0) integral += 0.5 * (w.t[k] - w.t[k - 1]) * (w.y[k] + w.y[k - 1]);
  }
  const double span = w.t.back() - w.t.front();
  const double mean = span > 0.0 ? integral / span : w.y.back();
  m.steady_state_error_pct = 100.0 * std::abs(mean) / mag;
  m.final_max_error_pct = 100.0 * max_err / mag;

  m.iae = detail::integral_abs(s.t, e);
  return m;
}

std::vector<std::string> step_metric_definitions(const StepMetricsSettings& settings, std::string_view band_text) {
  settings.validate();
  std::string band(band_text);
  if (band.empty()) {
    band = settings.absolute_band ? "+-" + num(*settings.absolute_band)
                                  : "+-" + num(100.0 * settings.settling_band) + " % of |step|";
  }
  const std::string lo = num(100.0 * settings.rise_low);
  const std::string hi = num(100.0 * settings.rise_high);
  const std::string win = settings.final_window_s ? "the last " + num(*settings.final_window_s) + " s"
                                                  : "the last " + num(100.0 * settings.final_window_fraction) +
                                                        " % of the run after the step";
  return {
      "overshoot: largest excursion beyond the reference in the direction of the step, % of |step| "
      "(0 if the response never passes the reference)",
      "peak time: time after the step of the sample with that largest excursion",
      "rise time: from the first crossing of " + lo + " % of the step to the first later crossing of " + hi +
          " % (linear interpolation between samples)",
      "settling time: time after the step from which the response stays within " + band +
          " around the reference to the end of the run (entry interpolated; "
          "'not settled' if it leaves the band during " + win + ")",
      "steady-state error: |time-average of (reference - output)| over " + win + ", % of |step|",
      "final max error: largest |reference - output| over " + win + ", % of |step|",
      "IAE: integral of |reference - output| dt from the step to the end of the run (trapezoidal)",
  };
}

}  // namespace uuvmpc
