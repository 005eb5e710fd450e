// The shipped missions (scenarios/mission-*.toml), each run with every controller: every leg is
// scored, limits are respected, and each mission's purpose is met (bounds below were measured
// with margin; docs/results.md's mission tables give the measured values).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <tuple>

#include "support/test_names.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

using MissionCase = std::tuple<std::string, std::string>;  // mission file, controller

class Missions : public ::testing::TestWithParam<MissionCase> {};

TEST_P(Missions, EveryLegIsScoredAndTheMissionIsFlownWithinLimits) {
  const auto& [file, controller] = GetParam();
  const Scenario sc = io::load_scenario(test::source_path(file));
  const ExperimentResult r = run_experiment(sc, controller);
  EXPECT_EQ(r.total_violations(), 0u);
  EXPECT_EQ(r.loop.unusable_steps(), 0);
  EXPECT_GT(r.total_effort(), 0.0);  // (Tz may be 0 at constant depth: the vehicle is neutral)
  const bool mpc = controller == "mpc";
  // Every mission ends where its reference ends (measured: within 6 cm and 0.03 deg).
  const Vec4 final_error = (r.loop.samples.back().reference - r.loop.samples.back().x.tail<4>()).cwiseAbs();
  EXPECT_LT(final_error.head<3>().maxCoeff(), 0.1);
  EXPECT_LT(final_error[3], 0.5 * std::numbers::pi / 180.0);
  if (sc.name == "mission-dive-transect") {
    ASSERT_EQ(r.legs.size(), sc.reference.points.size() + 1);  // six segments and the final hold
    for (const LegMetrics& l : r.legs) EXPECT_EQ(l.kind, &l == &r.legs.back() ? "hold" : "segment");
    // The baselines' reference prefilters lag a moving reference (measured: up to 7.7 m behind
    // at 0.5 m/s, 2.4 m in the dive); the previewing MPC follows it (0.75 m, 0.17 m).
    EXPECT_LT(r.max_error[0], mpc ? 1.0 : 9.0);
    EXPECT_LT(r.max_error[2], mpc ? 0.25 : 3.0);
    if (mpc) {
      EXPECT_LT(r.rms_error.head<3>().maxCoeff(), 0.3);
      EXPECT_LT(r.legs[1].max_error[2], 0.1);  // depth held on the transect
      EXPECT_LT(r.legs[5].max_error[2], 0.1);  // and on the return
    }
  } else if (sc.name == "mission-lawnmower") {
    ASSERT_EQ(r.legs.size(), sc.reference.waypoints.size());
    for (const LegMetrics& l : r.legs) {
      EXPECT_TRUE(l.arrived) << "waypoint " << l.index;
      ASSERT_TRUE(l.cross_track_rms.has_value());
      EXPECT_LT(*l.cross_track_rms, 0.4) << "leg " << l.index;  // measured <= 0.28 m
    }
    ASSERT_TRUE(r.cross_track_max.has_value());
    EXPECT_LT(*r.cross_track_rms, 0.25);  // measured 0.155-0.187 m
    EXPECT_LT(*r.cross_track_max, 1.5);   // measured <= 1.0 m
    EXPECT_LT(r.max_error[2], 0.05);      // depth held at 3 m
  } else {
    ASSERT_EQ(sc.name, "mission-station-keeping");
    ASSERT_EQ(r.legs.size(), 1u);  // the hold
    EXPECT_EQ(r.legs[0].kind, "hold");
    // Measured: within 7 cm, 2 cm in depth, 0.2 deg.
    EXPECT_LT(r.max_error.head<2>().maxCoeff(), 0.15);
    EXPECT_LT(r.max_error[2], 0.05);
    EXPECT_LT(r.max_error[3], 0.5 * std::numbers::pi / 180.0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    ShippedMissions, Missions,
    ::testing::Combine(::testing::Values("scenarios/mission-dive-transect.toml", "scenarios/mission-lawnmower.toml",
                                         "scenarios/mission-station-keeping.toml"),
                       ::testing::ValuesIn(kControllerNames)),
    [](const ::testing::TestParamInfo<MissionCase>& p) {
      return test::file_test_name(std::get<0>(p.param)) + "_" + test::test_name(std::get<1>(p.param));
    });

TEST(Missions, WithPreviewTheMpcTracksTheDiveTransectBetterThanPid) {
  const Scenario sc = io::load_scenario(test::source_path("scenarios/mission-dive-transect.toml"));
  const ExperimentResult mpc = run_experiment(sc, "mpc"), pid = run_experiment(sc, "pid");
  for (int o = 0; o < 4; ++o) EXPECT_LT(mpc.rms_error[o], pid.rms_error[o]) << kOutputNames[o];
}

// Legs are scored up to when the controller may start to anticipate the next step: the
// dive 0 -> 5 m with the step back to 2 m at 90 s. Scored to the next step, the MPC's
// leg 0 read 5.5 % overshoot, not settled, 2.6 % steady-state error (before the preview fix);
// scored to 90 s less its preview_time it is a clean step, and the anticipation is reported apart.
// The PID is not shown the step: its leg runs to 90 s.
TEST(Legs, AStepLegEndsWhereTheNextIsAnticipated) {
  const std::string path = test::write_temp("dive-back.toml", "name = \"dive-back\"\nvehicle = \"" +
      test::source_path("vehicles/jiaolong.toml") + "\"\nduration = 180.0\nsample_time = 0.5\n"
      "[initial]\nposition = [0.0, 0.0, 0.0, 0.0]\n[plant]\nfree_surface = false\n"  // as scenarios/depth.toml
      "[reference]\ninitial = [0.0, 0.0, 0.0, 0.0]\n[[reference.step]]\ntime = 0.0\nvalue = [0.0, 0.0, 5.0, 0.0]\n"
      "[[reference.step]]\ntime = 90.0\nvalue = [0.0, 0.0, 2.0, 0.0]\n[metrics]\noutputs = [\"zeta\"]\n");
  const Scenario sc = io::load_scenario(path);
  const ExperimentResult mpc = run_experiment(sc, "mpc");
  ASSERT_EQ(mpc.legs.size(), 2u);
  const LegMetrics& leg = mpc.legs[0];
  ASSERT_TRUE(leg.anticipation_start.has_value());
  EXPECT_NEAR(*leg.anticipation_start, 90.0 - mpc.step_anticipation[2], 1e-9);
  EXPECT_GT(mpc.step_anticipation[2], 0.0);
  EXPECT_EQ(leg.end, 90.0);
  EXPECT_GT(leg.anticipation_excursion[2], 0.05);  // it does start up before 90 s ...
  ASSERT_EQ(leg.steps.size(), 1u);                  // ... and the leg itself is a clean step
  EXPECT_LT(leg.steps[0].m.overshoot_pct, 0.5);
  EXPECT_TRUE(leg.steps[0].m.settling_time_s.has_value());
  EXPECT_LT(leg.steps[0].m.steady_state_error_pct, 0.5);
  EXPECT_FALSE(mpc.legs[1].anticipation_start.has_value());  // the last leg runs to the end
  const ExperimentResult pid = run_experiment(sc, "pid");
  ASSERT_EQ(pid.legs.size(), 2u);
  EXPECT_FALSE(pid.legs[0].anticipation_start.has_value());
  EXPECT_EQ(pid.step_anticipation, Vec4::Zero());
}

}  // namespace
}  // namespace uuvmpc
