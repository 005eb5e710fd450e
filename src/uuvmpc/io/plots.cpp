#include "uuvmpc/io/plots.hpp"

#include <cstdlib>
#include <iterator>
#include <utility>
#include <filesystem>

#include <fmt/format.h>

#include "uuvmpc/io/output_files.hpp"

namespace uuvmpc::io {
namespace {

// Columns of trajectory.csv (1-based for gnuplot): t=1, xi..psi = 6..9, Tx..Mz = 10..13, ref_* = 14..17.
constexpr int kOutputColumn = 6, kThrustColumn = 10, kReferenceColumn = 14;
constexpr const char* kOutputLabels[4] = {"xi (m)", "eta (m)", "zeta, depth (m)", "psi (deg)"};
constexpr const char* kThrustLabels[4] = {"Tx (N)", "Ty (N)", "Tz (N)", "Mz (N m)"};

std::string quoted(const std::string& s) { return gnuplot_quoted(s); }

/// The reference drawn is the first run's (a guidance reference depends on the run).
std::string reference_label(const std::vector<Curve>& curves) {
  return curves.size() > 1 ? "reference (" + curves.front().label + ")" : std::string("reference");
}

std::string column(int col, int output) {
  return output == 3 ? fmt::format("(${}*180/pi)", col) : fmt::format("{}", col);
}

std::string header(const std::string& png, int panels, const std::string& title, TimeAxis axis) {
  std::string xrange;
  if (axis.end > 0.0) xrange = fmt::format("set xrange [{:g}:{:g}]\n", axis.begin, axis.end);
  else if (axis.begin > 0.0) xrange = fmt::format("set xrange [{:g}:*]\n", axis.begin);
  // The legend goes outside, right of the axes (gnuplot shrinks the plot to make room), so it
  // never hides a curve.
  return fmt::format(
      "set terminal pngcairo size 1100,{} font ',10'\nset output {}\nset datafile separator ','\n"
      "set key outside right top vertical Left reverse\nset grid\n{}set multiplot layout {},1 title {}\n",
      260 * panels + 60, quoted(png), xrange, panels, quoted(title));
}

}  // namespace

std::string gnuplot_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

bool run_gnuplot(const std::string& png, const std::string& script) {
  const std::string path = png + ".gp";
  write_text_file(path, script);
  const int rc = std::system(fmt::format("gnuplot {} >/dev/null 2>&1", quoted(path)).c_str());
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return rc == 0 && std::filesystem::exists(png);
}

std::string controller_colour(const std::string& label, std::size_t index) {
  // The label is the controller's name, or starts with it ("mpc (14 of 16 settled)").
  static constexpr std::pair<const char*, const char*> kFixed[] = {
      {"fuzzy-pid", "#ff7f0e"}, {"mpc", "#1f77b4"}, {"lqr", "#2ca02c"}, {"pid", "#d62728"}, {"nmpc", "#9467bd"}};
  for (const auto& [name, colour] : kFixed) {
    const std::string n(name);
    if (label.rfind(n, 0) == 0 && (label.size() == n.size() || label[n.size()] == ' ')) return colour;
  }
  static constexpr const char* kPalette[] = {"#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};
  return kPalette[index % std::size(kPalette)];
}

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

bool plot_outputs(const std::string& png, const std::string& title, const std::vector<Curve>& curves,
                  const std::vector<int>& outputs, TimeAxis axis) {
  return run_gnuplot(png, outputs_plot_script(png, title, curves, outputs, axis));
}

std::string outputs_plot_script(const std::string& png, const std::string& title, const std::vector<Curve>& curves,
                                const std::vector<int>& outputs, TimeAxis axis) {
  std::string s = header(png, static_cast<int>(outputs.size()), title, axis);
  for (std::size_t p = 0; p < outputs.size(); ++p) {
    const int o = outputs[p];
    s += fmt::format("set ylabel {}\n", quoted(kOutputLabels[o]));
    s += p + 1 == outputs.size() ? "set xlabel 'time (s)'\n" : "unset xlabel\n";
    s += "plot ";
    for (std::size_t c = 0; c < curves.size(); ++c) {
      s += fmt::format("{} every ::1 using 1:{} with lines lw 2 lc rgb '{}' title {}, ", quoted(curves[c].csv),
                       column(kOutputColumn + o, o), controller_colour(curves[c].label, c), quoted(curves[c].label));
    }
    s += fmt::format("{} every ::1 using 1:{} with lines dt 2 lc rgb 'black' title {}\n", quoted(curves.front().csv),
                     column(kReferenceColumn + o, o), quoted(reference_label(curves)));
  }
  s += "unset multiplot\n";
  return s;
}

bool plot_thrusts(const std::string& png, const std::string& title, const std::vector<Curve>& curves,
                  const ThrusterLimits& limits, TimeAxis axis) {
  return run_gnuplot(png, thrusts_plot_script(png, title, curves, limits, axis));
}

std::string thrusts_plot_script(const std::string& png, const std::string& title, const std::vector<Curve>& curves,
                                const ThrusterLimits& limits, TimeAxis axis) {
  std::string s = header(png, 4, title, axis);
  for (int i = 0; i < 4; ++i) {
    s += fmt::format("set ylabel {}\n", quoted(kThrustLabels[i]));
    s += i == 3 ? "set xlabel 'time (s)'\n" : "unset xlabel\n";
    s += fmt::format("set yrange [{}:{}]\nplot ", 1.15 * limits.min[i], 1.15 * limits.max[i]);
    for (std::size_t k = 0; k < curves.size(); ++k) {
      s += fmt::format("{} every ::1 using 1:{} with lines lw 2 lc rgb '{}' title {}, ", quoted(curves[k].csv),
                       kThrustColumn + i, controller_colour(curves[k].label, k), quoted(curves[k].label));
    }
    // Limits in grey: red is the PID's colour.
    s += fmt::format("{:g} with lines dt 3 lc rgb '#555555' title 'limits', {:g} with lines dt 3 lc rgb '#555555' notitle\n",
                     limits.max[i], limits.min[i]);
  }
  s += "unset multiplot\n";
  return s;
}

bool plot_plan_view(const std::string& png, const std::string& title, const std::vector<Curve>& curves) {
  std::string s = fmt::format(
      "set terminal pngcairo size 1000,800 font ',10'\nset output {}\nset datafile separator ','\n"
      "set key outside right top vertical Left reverse\nset grid\nset size ratio -1\nset title {}\n"
      "set xlabel 'eta, east (m)'\nset ylabel 'xi, north (m)'\nplot ",
      quoted(png), quoted(title));
  for (std::size_t k = 0; k < curves.size(); ++k) {
    s += fmt::format("{} every ::1 using {}:{} with lines lw 2 lc rgb '{}' title {}, ", quoted(curves[k].csv),
                     kOutputColumn + 1, kOutputColumn, controller_colour(curves[k].label, k), quoted(curves[k].label));
  }
  s += fmt::format("{} every ::1 using {}:{} with lines dt 2 lc rgb 'black' title {}, ", quoted(curves.front().csv),
                   kReferenceColumn + 1, kReferenceColumn, quoted(reference_label(curves)));
  s += fmt::format("{} every ::1::1 using {}:{} with points pt 7 ps 1.5 lc rgb 'black' title 'start'\n",
                   quoted(curves.front().csv), kOutputColumn + 1, kOutputColumn);
  return run_gnuplot(png, s);
}

}  // namespace uuvmpc::io
