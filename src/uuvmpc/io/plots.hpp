#pragma once
// Figures (PNG) drawn by gnuplot from the trajectory CSV files. gnuplot is optional at run time:
// without it the figures are skipped with a note, never a failure.
#include <cstddef>
#include <string>
#include <vector>

#include "uuvmpc/model/vehicle.hpp"

namespace uuvmpc::io {

/// True if a `gnuplot` executable is on the PATH.
bool gnuplot_available();

/// Runs a gnuplot script that draws `png` (the script is written beside it and removed after);
/// true if gnuplot succeeded and the file exists.
bool run_gnuplot(const std::string& png, const std::string& script);
/// A string as a gnuplot single-quoted literal.
std::string gnuplot_quoted(const std::string& s);

/// The colour of a controller in every figure (gnuplot '#rrggbb'): the built-in controllers keep
/// theirs across panels and figures (mpc blue, lqr green, pid red, fuzzy-pid orange, nmpc
/// purple); any other label gets one from a fixed palette by `index`.
std::string controller_colour(const std::string& label, std::size_t index);

struct Curve {
  std::string label;
  std::string csv;  ///< trajectory.csv with reference columns
};

/// The time axis of a figure: from `begin` to `end` (s); end <= 0: from begin to the data's end.
/// A plain number is the end (the axis starts at 0).
struct TimeAxis {
  double begin = 0.0, end = 0.0;
  TimeAxis() = default;
  TimeAxis(double end_s) : end(end_s) {}  // NOLINT(google-explicit-constructor): t_end as before
  TimeAxis(double begin_s, double end_s) : begin(begin_s), end(end_s) {}
};

/// Outputs against references (one panel per output in `outputs`, indices into xi eta zeta psi)
/// for one or more runs; psi in degrees. The time axis is `axis` (gnuplot scales each panel's
/// values to the samples inside it). Legends sit outside the plotting area, right of it, never
/// over a curve. Returns false if gnuplot failed.
bool plot_outputs(const std::string& png, const std::string& title, const std::vector<Curve>& curves,
                  const std::vector<int>& outputs, TimeAxis axis = {});
/// The gnuplot script plot_outputs runs.
std::string outputs_plot_script(const std::string& png, const std::string& title, const std::vector<Curve>& curves,
                                const std::vector<int>& outputs, TimeAxis axis = {});

/// Delivered thrusts against the vehicle's limits, one panel per DOF (axis as above).
bool plot_thrusts(const std::string& png, const std::string& title, const std::vector<Curve>& curves,
                  const ThrusterLimits& limits, TimeAxis axis = {});
/// The gnuplot script plot_thrusts runs.
std::string thrusts_plot_script(const std::string& png, const std::string& title, const std::vector<Curve>& curves,
                                const ThrusterLimits& limits, TimeAxis axis = {});

/// Plan view: eta (east) across, xi (north) up, equal scales, each run's track and the
/// reference's (dashed), start marked.
bool plot_plan_view(const std::string& png, const std::string& title, const std::vector<Curve>& curves);

}  // namespace uuvmpc::io
