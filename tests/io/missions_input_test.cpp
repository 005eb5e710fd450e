// Mission inputs: --set assignments, via-points and trajectory files, waypoint paths and their
// LOS guidance, currents over time (piecewise linear, Gauss-Markov).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "support/temp_files.hpp"
#include "support/scenario_error.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/sim/plant.hpp"
#include "uuvmpc/study/guidance.hpp"

namespace uuvmpc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string scenario_text(const std::string& reference, const std::string& extra = "") {
  return "name = \"t\"\nvehicle = \"" + test::source_path("vehicles/jiaolong.toml") +
         "\"\nduration = 100.0\nsample_time = 0.5\n" + extra + "\n[reference]\n" + reference;
}

// ---- --set key=value ----------------------------------------------------------------------

TEST(SetOption, ValuesAreTomlValuesAndBareWordsAreStrings) {
  const toml::table o = io::parse_overrides({"mpc.Np=60", "duration = 30.5", "plant.saturate=false",
                                             "mpc.Q=[1, 2, 3, 4]", "mpc.solver=active-set", "name=\"x y\""});
  EXPECT_EQ(o["mpc.Np"].value<int64_t>(), 60);
  EXPECT_EQ(o["duration"].value<double>(), 30.5);
  EXPECT_EQ(o["plant.saturate"].value<bool>(), false);
  ASSERT_TRUE(o["mpc.Q"].is_array());
  EXPECT_EQ(o["mpc.Q"].as_array()->size(), 4u);
  EXPECT_EQ(o["mpc.solver"].value<std::string>(), "active-set");
  EXPECT_EQ(o["name"].value<std::string>(), "x y");
  const Scenario sc = io::load_scenario(test::source_path("scenarios/depth.toml"), o);
  EXPECT_EQ(sc.mpc.Np, 60);
  EXPECT_EQ(sc.mpc.solver, QpSolverChoice::kActiveSet);
  EXPECT_DOUBLE_EQ(sc.mpc.Q.value()[3], 4.0);
  EXPECT_FALSE(sc.plant.saturate);
}

TEST(SetOption, BadAssignmentsNameTheirKey) {
  auto error = [](const std::string& a) {
    try {
      (void)io::parse_overrides({a});
    } catch (const io::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("mpc.Np"), "--set 'mpc.Np': expected key=value (e.g. mpc.Np=60)");
  EXPECT_EQ(error("=3"), "--set '=3': the key is empty");
  EXPECT_EQ(error("mpc.Np="), "--set 'mpc.Np': the value is empty");
  EXPECT_NE(error("mpc.Q=[1, 2").find("--set 'mpc.Q': '[1, 2' is not a TOML value"), std::string::npos) << error("mpc.Q=[1, 2");
  // Keys and types are the strict reader's business.
  const std::string file = test::source_path("scenarios/depth.toml");
  EXPECT_EQ(test::scenario_error(file, io::parse_overrides({"mpc.Npp=3"})), file + ": unknown key 'mpc.Npp' (did you mean 'Np'?)");
  EXPECT_EQ(test::scenario_error(file, io::parse_overrides({"mpc.Np=abc"})), file + ": key 'mpc.Np': must be an integer in [0, 400]");
}

// ---- via-points ---------------------------------------------------------------------------

TEST(ViaPoints, LinearAndMinimumJerkThroughEveryPointMissingValuesHeld) {
  const std::string path = test::write_temp("points.toml", scenario_text(R"(
initial = [0.0, 0.0, 0.0, 0.0]
[[reference.point]]
time = 20.0
zeta = 4.0
interpolation = "minimum-jerk"
[[reference.point]]
time = 60.0
xi = 20.0
psi_deg = 90.0
)"));
  const Scenario sc = io::load_scenario(path);
  const ReferenceSchedule& r = sc.reference;
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_TRUE(r.known_ahead());
  // Minimum jerk 0 -> 4 over [0, 20]: s(1/4) = 10/64 - 15/256 + 6/1024, s(1/2) = 1/2.
  EXPECT_NEAR(r.at(5.0)[2], 4.0 * (10.0 / 64 - 15.0 / 256 + 6.0 / 1024), 1e-12);
  EXPECT_NEAR(r.at(10.0)[2], 2.0, 1e-12);
  EXPECT_NEAR(r.at(20.0)[2], 4.0, 1e-12);
  EXPECT_NEAR(r.at(5.0)[0], 0.0, 1e-12);  // xi not moving before its point's segment
  // Linear (the default) 0 -> 20 m over [20, 60]; zeta, not given at t = 60, stays 4.
  EXPECT_NEAR(r.at(30.0)[0], 5.0, 1e-12);
  EXPECT_NEAR(r.at(30.0)[2], 4.0, 1e-12);
  EXPECT_NEAR(r.at(40.0)[3], 45.0 * kDeg, 1e-12);
  EXPECT_NEAR(r.at(99.0)[0], 20.0, 1e-12);  // held after the last point
  // Every output that moves is evaluated.
  EXPECT_EQ(sc.evaluated_outputs, (std::vector<int>{0, 2, 3}));
}

TEST(ViaPoints, OneKindOfReferenceAndIncreasingTimes) {
  const std::string both = test::write_temp("both.toml", scenario_text(R"(
[[reference.step]]
time = 0.0
value = [0.0, 0.0, 1.0, 0.0]
[[reference.point]]
time = 10.0
zeta = 2.0
)"));
  EXPECT_NE(test::scenario_error(both).find("give one kind of reference"), std::string::npos) << test::scenario_error(both);
  const std::string order = test::write_temp("order.toml", scenario_text(R"(
[[reference.point]]
time = 10.0
zeta = 2.0
[[reference.point]]
time = 10.0
zeta = 3.0
)"));
  EXPECT_EQ(test::scenario_error(order), order + ": key 'reference.point[1].time': points must be in increasing time order");
  const std::string empty = test::write_temp("empty.toml", scenario_text("[[reference.point]]\ntime = 10.0\n"));
  EXPECT_NE(test::scenario_error(empty).find("a point needs at least one of xi, eta, zeta, psi_deg"), std::string::npos);
}

// ---- trajectory files ---------------------------------------------------------------------

TEST(TrajectoryFile, RowsAreInterpolatedLinearlyRelativeToTheScenario) {
  test::write_temp("track.csv", "t,xi,eta,zeta,psi_deg\n0,0,0,0,0\n10,5,0,1,0\n30,5,10,1,90\n");
  const std::string path = test::write_temp("traj.toml", scenario_text("trajectory = \"track.csv\"\n"));
  const ReferenceSchedule r = io::load_scenario(path).reference;
  ASSERT_EQ(r.points.size(), 3u);
  EXPECT_NEAR(r.at(5.0)[0], 2.5, 1e-12);
  EXPECT_NEAR(r.at(5.0)[2], 0.5, 1e-12);
  EXPECT_NEAR(r.at(20.0)[1], 5.0, 1e-12);
  EXPECT_NEAR(r.at(20.0)[3], 45.0 * kDeg, 1e-12);
  EXPECT_NEAR(r.at(50.0)[1], 10.0, 1e-12);
}

TEST(TrajectoryFile, ErrorsNameFileLineAndColumn) {
  const std::string csv = test::write_temp("bad.csv", "t,xi,eta,zeta,psi_deg\n0,0,0,0,0\n10,5,x,1,0\n");
  const std::string path = test::write_temp("traj.toml", scenario_text("trajectory = \"bad.csv\"\n"));
  EXPECT_EQ(test::scenario_error(path), path + ": key 'reference.trajectory': " + csv +
                                  ":3:3: column 'eta': 'x' is not a finite number");
  test::write_temp("order.csv", "0,0,0,0,0\n10,5,0,1,0\n10,6,0,1,0\n");
  const std::string p2 = test::write_temp("traj2.toml", scenario_text("trajectory = \"order.csv\"\n"));
  EXPECT_NE(test::scenario_error(p2).find("order.csv:3:1: column 't': times must be >= 0 and increase"), std::string::npos)
      << test::scenario_error(p2);
  test::write_temp("cols.csv", "0,0,0,0\n");
  const std::string p3 = test::write_temp("traj3.toml", scenario_text("trajectory = \"cols.csv\"\n"));
  EXPECT_NE(test::scenario_error(p3).find("cols.csv:1: expected 5 columns"), std::string::npos) << test::scenario_error(p3);
  const std::string p4 = test::write_temp("traj4.toml", scenario_text("trajectory = \"missing.csv\"\n"));
  EXPECT_NE(test::scenario_error(p4).find("missing.csv: no such file"), std::string::npos) << test::scenario_error(p4);
}

// ---- waypoints and LOS guidance -----------------------------------------------------------

ReferenceSchedule square_path(double lookahead) {
  ReferenceSchedule r;
  r.initial = Vec4::Zero();
  r.guidance.lookahead = lookahead;
  r.guidance.acceptance_radius = 1.0;
  r.waypoints.push_back({Vec3(20.0, 0.0, 2.0), 1.0, 0.0});
  r.waypoints.push_back({Vec3(20.0, 20.0, 2.0), 1.0, 5.0});
  return r;
}

TEST(LosGuidance, HeadingIsPathAnglePlusAtanOfCrossTrackOverLookahead) {
  const ReferenceSchedule r = square_path(5.0);
  LosGuidance g(r);
  // 2 m to the left of the first leg (eta = -2, path along +xi): e = -2, psi_d = atan(2/5).
  EXPECT_NEAR(g.cross_track_error(0, 3.0, -2.0), -2.0, 1e-12);
  const Vec4 ref = g.update(0.0, Vec4(3.0, -2.0, 0.0, 0.0));
  EXPECT_NEAR(ref[3], std::atan(2.0 / 5.0), 1e-12);
  // The reference point is on the path; it advances at the leg speed but not beyond s + Delta.
  EXPECT_NEAR(ref[1], 0.0, 1e-12);
  const Vec4 later = g.update(100.0, Vec4(3.0, -2.0, 0.0, 0.0));
  const double s = (Vec3(3.0, -2.0, 0.0)).dot(Vec3(20.0, 0.0, 2.0)) / Vec3(20.0, 0.0, 2.0).norm();
  EXPECT_NEAR(g.along_track_reference(), s + 5.0, 1e-12);
  EXPECT_NEAR(later[2], 2.0 * (s + 5.0) / Vec3(20.0, 0.0, 2.0).norm(), 1e-12);  // depth along the leg
  EXPECT_EQ(g.leg(), 0);
}

TEST(LosGuidance, LegsSwitchOnArrivalAfterTheHold) {
  const ReferenceSchedule r = square_path(5.0);
  LosGuidance g(r);
  double t = 0.0;
  // A vehicle that is exactly where the reference is: arrives at waypoint 1 after 20.1 m at 1 m/s.
  Vec4 y = Vec4::Zero();
  while (g.leg() == 0 && t < 100.0) {
    y = g.update(t, y);
    t += 0.5;
  }
  EXPECT_EQ(g.leg(), 1);
  EXPECT_NEAR(t, 21.0, 1.01);
  // Second leg along +eta: heading 90 deg.
  const Vec4 r2 = g.update(t, Vec4(20.0, 0.5, 2.0, 0.0));
  EXPECT_NEAR(r2[3], std::numbers::pi / 2, 0.2);
  double arrived = -1.0;
  y = r2;
  while (g.leg() == 1 && t < 200.0) {
    t += 0.5;
    y = g.update(t, y);
    if (arrived < 0.0 && (y.head<3>() - Vec3(20.0, 20.0, 2.0)).norm() < 1.0 &&
        g.along_track_reference() >= 20.0 - 1e-9) {
      arrived = t;
    }
  }
  EXPECT_EQ(g.leg(), 2);
  EXPECT_NEAR(t - arrived, 5.0, 0.51);  // the hold
}

TEST(Waypoints, AreReadWithTheGuidanceSettings) {
  const std::string path = test::write_temp("wp.toml", scenario_text(R"(
[reference.guidance]
lookahead = 6.0
speed = 0.4
[[reference.waypoint]]
xi = 10.0
eta = 0.0
zeta = 1.0
[[reference.waypoint]]
xi = 10.0
eta = 10.0
zeta = 1.0
speed = 0.2
hold = 3.0
)"));
  const Scenario sc = io::load_scenario(path);
  ASSERT_EQ(sc.reference.waypoints.size(), 2u);
  EXPECT_FALSE(sc.reference.known_ahead());
  EXPECT_DOUBLE_EQ(sc.reference.guidance.lookahead, 6.0);
  EXPECT_DOUBLE_EQ(sc.reference.waypoints[0].speed, 0.4);
  EXPECT_DOUBLE_EQ(sc.reference.waypoints[1].speed, 0.2);
  EXPECT_DOUBLE_EQ(sc.reference.waypoints[1].hold, 3.0);
  const std::string bad = test::write_temp("wp_bad.toml", scenario_text(R"(
[reference.guidance]
lookahead = 0.0
[[reference.waypoint]]
xi = 10.0
eta = 0.0
zeta = 1.0
)"));
  EXPECT_EQ(test::scenario_error(bad), bad + ": key 'reference.guidance.lookahead': must be in (0, 10000] (got 0)");
}

// A missing coordinate is reported as missing, in plain words, whichever it is; a misspelt one
// is still named as a typo.
TEST(Waypoints, AMissingCoordinateIsReportedAsMissing) {
  const std::pair<const char*, const char*> cases[] = {
      {"eta = 1.0\nzeta = 1.0", "key 'reference.waypoint[0].xi': is required (a finite number)"},
      {"xi = 5.0\nzeta = 1.0", "key 'reference.waypoint[0].eta': is required (a finite number)"},
      {"xi = 5.0\neta = 1.0", "key 'reference.waypoint[0].zeta': is required (a finite number)"},
      {"xi = 5.0\neta = 1.0\nzta = 1.0", "unknown key 'reference.waypoint[0].zta' (did you mean 'zeta'?)"},
  };
  for (const auto& [keys, message] : cases) {
    const std::string path = test::write_temp("wp_missing.toml", scenario_text(std::string("[[reference.waypoint]]\n") + keys + "\n"));
    EXPECT_EQ(test::scenario_error(path), path + ": " + message) << keys;
  }
}

// Every reader of a scenario table declares its keys before reading: a missing key is missing,
// a bad element of an array of names is named with what it held, "allowed here" lists them all.
TEST(ScenarioMessages, EachNamesTheKeyAndWhatIsAllowed) {
  const std::string step = "[[reference.step]]\ntime = 0.0\nvalue = [0.0, 0.0, 1.0, 0.0]\n";
  const std::pair<std::string, const char*> cases[] = {
      {step + "[metrics]\nfinal_windo = 10.0\n", "unknown key 'metrics.final_windo' (did you mean 'final_window'?)"},
      {step + "[metrics]\nzzz = 1\n", "unknown key 'metrics.zzz' (allowed here: band, final_window, outputs)"},
      {step + "[metrics]\noutputs = [\"zeta\", \"depth\"]\n",
       "key 'metrics.outputs[1]': must be one of xi, eta, zeta, psi (got \"depth\")"},
      {step + "[metrics]\noutputs = [\"zeta\", 3]\n",
       "key 'metrics.outputs[1]': must be one of xi, eta, zeta, psi (a quoted string)"},
      {"[[reference.step]]\nvalue = [0.0, 0.0, 1.0, 0.0]\n", "key 'reference.step[0].time': is required (a number in [0, 100])"},
      {"[[reference.step]]\ntime = 0.0\n",
       "key 'reference.step[0].value': is required (an array of 4 numbers, each a finite number)"},
      // A current over time: each value in the constant current's range (it was taken and the
      // run blamed plant.dt for the stiff damping it caused).
      {step + "[disturbance]\n[[disturbance.current]]\ntime = 0.0\nvalue = [30.0, 0.0, 0.0]\n",
       "key 'disturbance.current[0].value[0]': must be in [-20, 20] (got 30)"},
      {step + "[disturbance]\n[[disturbance.current]]\nvalue = [0.1, 0.0, 0.0]\n",
       "key 'disturbance.current[0].time': is required (a number in [0, 1e+06])"},
      {step + "[disturbance]\ncurrent_after = [0.1, 0.0, 0.0]\n",
       "key 'disturbance.current_step_time': is required with current_after (a number >= 0, s)"},
  };
  for (const auto& [text, message] : cases) {
    const std::string path = test::write_temp("messages.toml", scenario_text(text));
    EXPECT_EQ(test::scenario_error(path), path + ": " + message) << text;
  }
}

// ---- currents over time -------------------------------------------------------------------

TEST(CurrentSeries, IsPiecewiseLinearAndTheSingleCurrentStaysValid) {
  const std::string path = test::write_temp("cur.toml", scenario_text("", R"(
[disturbance]
[[disturbance.current]]
time = 10.0
value = [0.1, 0.0, 0.0]
[[disturbance.current]]
time = 30.0
value = [0.0, 0.2, 0.0]
)"));
  const CurrentProfile c = io::load_scenario(path).plant.disturbance.current;
  EXPECT_NEAR(c.at(0.0)[0], 0.1, 1e-15);
  EXPECT_NEAR(c.at(20.0)[0], 0.05, 1e-15);
  EXPECT_NEAR(c.at(20.0)[1], 0.1, 1e-15);
  EXPECT_NEAR(c.at(50.0)[1], 0.2, 1e-15);
  const std::string one = test::write_temp("one.toml", scenario_text("", "[disturbance]\ncurrent = [0.1, 0.2, 0.0]\n"));
  EXPECT_NEAR(io::load_scenario(one).plant.disturbance.current.at(50.0)[1], 0.2, 1e-15);
  const std::string bad = test::write_temp("bad.toml", scenario_text("", R"(
[disturbance]
current_step_time = 5.0
[[disturbance.current]]
time = 10.0
value = [0.1, 0.0, 0.0]
)"));
  EXPECT_NE(test::scenario_error(bad).find("excludes current_after and current_step_time"), std::string::npos) << test::scenario_error(bad);
}

TEST(GaussMarkovCurrent, HasTheStationaryStdAndCorrelationTimeAndIsSeeded) {
  PlantSettings ps;
  ps.dt = 0.5;
  ps.disturbance.random_current.stddev = Vec3(0.1, 0.05, 0.0);
  ps.disturbance.random_current.time_constant = 10.0;
  ps.disturbance.random_current.seed = 5;
  const VehicleModel model(io::load_vehicle(test::source_path("vehicles/jiaolong.toml")));
  Plant a(model, ps, Vec8::Zero()), b(model, ps, Vec8::Zero());
  const int n = 200000;  // 10^4 correlation times
  std::vector<double> x(n), y(n);
  for (int k = 0; k < n; ++k) {
    a.step(Vec4::Zero(), 0.5);
    b.step(Vec4::Zero(), 0.5);
    ASSERT_EQ(a.current(), b.current());  // the same path for the same seed
    x[k] = a.current()[0];
    y[k] = a.current()[1];
    ASSERT_EQ(a.current()[2], 0.0);
  }
  auto stdev = [](const std::vector<double>& v) {
    const double m = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    double s = 0.0;
    for (double e : v) s += (e - m) * (e - m);
    return std::sqrt(s / v.size());
  };
  // 10^4 independent stretches: the std within about 2 % (5 % allowed).
  EXPECT_NEAR(stdev(x), 0.1, 0.005);
  EXPECT_NEAR(stdev(y), 0.05, 0.0025);
  // Lag-one-time-constant autocorrelation e^-1 (20 samples of 0.5 s).
  double c0 = 0.0, c20 = 0.0;
  for (int k = 0; k + 20 < n; ++k) {
    c0 += x[k] * x[k];
    c20 += x[k] * x[k + 20];
  }
  EXPECT_NEAR(c20 / c0, std::exp(-1.0), 0.03);
}

}  // namespace
}  // namespace uuvmpc
