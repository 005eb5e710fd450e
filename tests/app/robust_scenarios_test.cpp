// scenarios/robust-*.toml (the hover of Table 3 on plants that differ from the
// controllers' model: corners of the mismatch set, the centre, thruster lag x 0.5 and x 2, and a
// 1.0 s time constant the model knows), each run by the binary with MPC, LQR and PID. The step
// metrics are computed here from trajectory.csv, independently of the analysis layer:
//   overshoot  = max(0, max_t (y - r) sign(r - y0)) / |r - y0|       (every step starts at 0)
//   settled    = |y - r| <= 2 % |r - y0| from some time on, before the final 20 s
//   pp         = (max - min of y over the final 20 s) / |r - y0|      (limit cycle)
// The MPC is held to fixed bounds (overshoot <= 5 %, <= 2 % with the lag known, settled,
// pp <= 0.5 %); LQR and PID to their measured behaviour with a margin (docs/results.md,
// "Robustness scenarios").
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/csv_columns.hpp"
#include "support/temp_files.hpp"
#include "support/test_names.hpp"
#include "support/test_paths.hpp"

namespace uuvmpc {
namespace {

struct RobustCase {
  std::string name;        ///< scenario robust-<name>.toml and controller
  std::string scenario;
  std::string controller;
  double max_overshoot_pct;
  bool settles;            ///< every output settles (else: at least one does not, a limit cycle)
  double max_pp_pct;       ///< bound on the final-window peak-to-peak of every output (settles)
};

struct Series {
  std::vector<double> t;
  std::array<std::vector<double>, 4> y;  // xi eta zeta psi
};

Series read_trajectory(const std::string& path) {
  const auto columns = test::read_csv_columns(path);
  Series s;
  s.t = columns.at("t");
  const std::array<const char*, 4> names{"xi", "eta", "zeta", "psi"};
  for (int i = 0; i < 4; ++i) s.y[i] = columns.at(names[i]);
  return s;
}

class RobustScenario : public ::testing::TestWithParam<RobustCase> {};

TEST_P(RobustScenario, StepMetricsFromTheTrajectory) {
  const RobustCase& c = GetParam();
  const std::string file = test::source_path("scenarios/robust-" + c.scenario + ".toml");
  const std::string out = (std::filesystem::path(test::write_temp("x", "")).parent_path() / "out").string();
  const test::CliRun r = test::run("run " + file + " --controller " + c.controller + " --no-plots --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const Series s = read_trajectory(out + "/trajectory.csv");
  ASSERT_GT(s.t.size(), 100u);
  const double t_end = s.t.back();
  const std::array<double, 4> ref{2.0, 1.0, 1.0, 10.0 * std::numbers::pi / 180.0};
  bool all_settled = true;
  for (int i = 0; i < 4; ++i) {
    double over = 0.0, last_out = 0.0, lo = 1e300, hi = -1e300;
    for (std::size_t k = 0; k < s.t.size(); ++k) {
      const double y = s.y[i][k];
      over = std::max(over, y - ref[i]);
      if (std::abs(y - ref[i]) > 0.02 * ref[i]) last_out = s.t[k];
      if (s.t[k] >= t_end - 20.0) {
        lo = std::min(lo, y);
        hi = std::max(hi, y);
      }
    }
    const double overshoot = 100.0 * over / ref[i], pp = 100.0 * (hi - lo) / ref[i];
    const bool settled = last_out < t_end - 20.0;
    std::printf("%s %s output %d: overshoot %.2f %%, last outside the band %.1f s, pp %.2f %%\n", c.scenario.c_str(),
                c.controller.c_str(), i, overshoot, last_out, pp);
    EXPECT_LE(overshoot, c.max_overshoot_pct) << i;
    if (c.settles) {
      EXPECT_TRUE(settled) << i;
      EXPECT_LE(pp, c.max_pp_pct) << i;
    }
    all_settled = all_settled && settled && pp <= c.max_pp_pct;
  }
  if (!c.settles) {
    EXPECT_FALSE(all_settled) << "measured: an output does not settle (limit cycle)";
  }
}

std::vector<RobustCase> cases() {
  // Measured (docs/results.md, "Robustness scenarios"): worst overshoot MPC 4.01 %, LQR 8.69 %,
  // PID 3.40 %; the PID's heave limit-cycles on the light, under-damped corner (pp 6.7 %).
  const std::vector<std::string> scenarios = {"centre",           "light-underdamped", "light-overdamped",
                                              "heavy-underdamped", "heavy-overdamped", "lag-x0.5",
                                              "lag-x2",           "lag-1s"};
  std::vector<RobustCase> out;
  for (const std::string& s : scenarios) {
    out.push_back({s + "_mpc", s, "mpc", s == "lag-1s" ? 2.0 : 5.0, true, 0.5});
    out.push_back({s + "_lqr", s, "lqr", 10.0, true, 0.5});
    out.push_back({s + "_pid", s, "pid", 5.0, s != "light-underdamped", 4.0});
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Hover, RobustScenario, ::testing::ValuesIn(cases()), test::NameMemberParamName{});

}  // namespace
}  // namespace uuvmpc

namespace uuvmpc {
namespace {

// scenarios/bluerov2-hover.toml with the MPC overshoots <= 2 % on every axis and
// settles (measured 0.00 / 0.03 / 0.27 / 0.00 %), computed from trajectory.csv.
TEST(BlueRov2Hover, MpcOvershootAtMostTwoPercentOnEveryAxis) {
  const std::string out = (std::filesystem::path(test::write_temp("x", "")).parent_path() / "out").string();
  const test::CliRun r = test::run("run " + test::source_path("scenarios/bluerov2-hover.toml") +
                                   " --controller mpc --no-plots --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const Series s = read_trajectory(out + "/trajectory.csv");
  const std::array<double, 4> ref{1.0, 1.0, 0.5, 45.0 * std::numbers::pi / 180.0};
  for (int i = 0; i < 4; ++i) {
    double over = 0.0, last_out = 0.0;
    for (std::size_t k = 0; k < s.t.size(); ++k) {
      over = std::max(over, s.y[i][k] - ref[i]);
      if (std::abs(s.y[i][k] - ref[i]) > 0.02 * ref[i]) last_out = s.t[k];
    }
    EXPECT_LE(100.0 * over / ref[i], 2.0) << i;
    EXPECT_LT(last_out, 10.0) << i;  // settled well within the 60 s run (measured about 5 s)
  }
}

}  // namespace
}  // namespace uuvmpc
