// The figures' time axis (io/plots.hpp): what the gnuplot scripts set for a window.
#include <gtest/gtest.h>

#include "uuvmpc/io/plots.hpp"

namespace {

using uuvmpc::io::Curve;
using uuvmpc::io::TimeAxis;

TEST(PlotWindow, TheScriptsXRangeIsTheWindow) {
  const std::vector<Curve> curves{{"lqr", "/tmp/x/lqr/trajectory.csv"}, {"mpc", "/tmp/x/mpc/trajectory.csv"}};
  uuvmpc::ThrusterLimits limits;
  const std::string windowed = uuvmpc::io::outputs_plot_script("o.png", "t", curves, {1, 3}, TimeAxis(50.0, 120.5));
  EXPECT_NE(windowed.find("set xrange [50:120.5]\n"), std::string::npos) << windowed;
  const std::string thrust = uuvmpc::io::thrusts_plot_script("t.png", "t", curves, limits, TimeAxis(50.0, 120.5));
  EXPECT_NE(thrust.find("set xrange [50:120.5]\n"), std::string::npos) << thrust;
  // A plain end, as before windows: from 0.
  EXPECT_NE(uuvmpc::io::outputs_plot_script("o.png", "t", curves, {1}, 84.0).find("set xrange [0:84]\n"),
            std::string::npos);
  // No axis: the data's own range.
  EXPECT_EQ(uuvmpc::io::outputs_plot_script("o.png", "t", curves, {1}).find("xrange"), std::string::npos);
  EXPECT_NE(uuvmpc::io::outputs_plot_script("o.png", "t", curves, {1}, TimeAxis(30.0, 0.0)).find("set xrange [30:*]\n"),
            std::string::npos);
}

}  // namespace
