// Scenarios on the truth plant: the 4-DOF controllers on the 6-DOF plant (scenarios/robust-6dof.toml,
// the 4-DOF reduction to 1e-9 in closed loop), and saturation made visible
// (scenarios/hover-beam-current.toml: the sway thrust cannot hold the point against the current).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include "support/test_names.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"

namespace uuvmpc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Scenario load(const std::string& rel, const toml::table& overrides = {}) {
  return io::load_scenario(test::source_path(rel), overrides);
}

class EachController : public ::testing::TestWithParam<const char*> {};

// With zG = 0 nothing excites roll or pitch: each controller on the 6-DOF plant gives the run it
// gives on the 4-DOF plant, to 1e-9 in every state at every sample.
TEST_P(EachController, SixDofPlantReproducesTheFourDofRunWithoutRollOrPitchExcitation) {
  toml::table o;
  o.insert("duration", 60.0);
  Scenario sc = load("scenarios/hover.toml", o);
  sc.vehicle.zG = 0.0;
  const ExperimentResult four = run_experiment(sc, GetParam());
  sc.plant.model = PlantModel::k6Dof;
  const ExperimentResult six = run_experiment(sc, GetParam());
  ASSERT_EQ(four.loop.samples.size(), six.loop.samples.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < four.loop.samples.size(); ++k) {
    worst = std::max(worst, (four.loop.samples[k].x - six.loop.samples[k].x).cwiseAbs().maxCoeff());
    ASSERT_LE(six.loop.samples[k].roll_pitch.cwiseAbs().maxCoeff(), 1e-14);  // round-off of the 6x6 inverse
  }
  EXPECT_LE(worst, 1e-9);
  EXPECT_EQ(six.plant.model, "6dof");
  std::printf("%s: max |x_6dof - x_4dof| = %.3g\n", GetParam(), worst);
}

// scenarios/robust-6dof.toml: the hover of Table 3 on the 6-DOF plant (zG = 0.15 m): the surge and
// heave thrust, applied at the centre of buoyancy, pitch the vehicle; every controller still
// settles every axis with little overshoot. Limits measured (see docs/results.md, "Beyond the
// paper").
TEST_P(EachController, HoverOnTheSixDofPlantSettles) {
  const Scenario sc = load("scenarios/robust-6dof.toml");
  ASSERT_EQ(sc.plant.model, PlantModel::k6Dof);
  const ExperimentResult r = run_experiment(sc, GetParam());
  ASSERT_EQ(r.outputs.size(), 4u);
  for (const OutputMetrics& o : r.outputs) {
    EXPECT_LE(o.m.overshoot_pct, 5.0) << GetParam() << " " << kOutputNames[o.output];
    ASSERT_TRUE(o.m.settling_time_s.has_value()) << GetParam() << " " << kOutputNames[o.output];
    EXPECT_LE(*o.m.settling_time_s, 60.0) << GetParam() << " " << kOutputNames[o.output];
    EXPECT_LE(std::abs(o.m.steady_state_error_pct), 0.5) << GetParam() << " " << kOutputNames[o.output];
  }
  EXPECT_EQ(r.total_violations(), 0u);
  double phi = 0.0, theta = 0.0;
  for (const LoggedSample& s : r.loop.samples) {
    phi = std::max(phi, std::abs(s.roll_pitch[2]));
    theta = std::max(theta, std::abs(s.roll_pitch[3]));
  }
  EXPECT_GT(theta, 0.01 * kDeg) << "the 6-DOF plant pitches under surge thrust";
  EXPECT_LT(theta, 10.0 * kDeg);
  EXPECT_LT(phi, 10.0 * kDeg);
  std::printf("%s on robust-6dof:", GetParam());
  for (const OutputMetrics& o : r.outputs) {
    std::printf(" %s %.2f%% %.1fs;", kOutputNames[o.output], o.m.overshoot_pct, *o.m.settling_time_s);
  }
  std::printf(" max |phi| %.3f deg, |theta| %.3f deg\n", phi / kDeg, theta / kDeg);
}

// scenarios/hover-beam-current.toml: 0.3 m/s across the vehicle needs about 1.24 kN of sway thrust
// against 870 N. The sway DOF is reported saturated (metrics and warnings); the others are not.
TEST_P(EachController, BeamCurrentSaturatesSwayAndSaysSo) {
  const Scenario sc = load("scenarios/hover-beam-current.toml");
  const ExperimentResult r = run_experiment(sc, GetParam());
  EXPECT_TRUE(r.dof[kSway].saturated) << GetParam();
  EXPECT_GE(r.dof[kSway].final_window_at_limit, 0.9) << GetParam();
  for (int i : {kSurge, kHeave, kYaw}) EXPECT_FALSE(r.dof[i].saturated) << GetParam() << " " << kThrustNames[i];
  const nlohmann::json j = io::experiment_to_json(r);
  EXPECT_EQ(j["thrust"]["Ty"]["saturated"], true);
  EXPECT_GT(j["thrust"]["Ty"]["time_at_limit_s"].get<double>(), 60.0);
  for (const char* k : {"Tx", "Tz", "Mz"}) EXPECT_EQ(j["thrust"][k]["saturated"], false) << k;
  const auto warnings = io::experiment_warnings(r);
  const auto sway = std::count_if(warnings.begin(), warnings.end(), [](const std::string& w) {
    return w.find("sway thrust Ty at its limit") != std::string::npos &&
           w.find("a sustained demand the thrust limits cannot meet") != std::string::npos;
  });
  EXPECT_EQ(sway, 1) << GetParam();
  for (const std::string& w : warnings) {
    EXPECT_EQ(w.find("surge thrust"), std::string::npos) << w;
    EXPECT_EQ(w.find("yaw thrust"), std::string::npos) << w;
  }
  std::printf("%s beam current: time at limit Tx %.1f Ty %.1f Tz %.1f Mz %.1f s; Ty %.0f %% of the final %g s\n",
              GetParam(), r.dof[0].time_at_limit_s, r.dof[1].time_at_limit_s, r.dof[2].time_at_limit_s,
              r.dof[3].time_at_limit_s, 100.0 * r.dof[1].final_window_at_limit, r.final_window_s);
}

INSTANTIATE_TEST_SUITE_P(Controllers, EachController, ::testing::Values("mpc", "lqr", "pid"),
                         test::StringParamName());

TEST(TruthPlantScenario, NoSaturationOnThePapersHover) {
  const ExperimentResult r = run_experiment(load("scenarios/hover.toml"), "mpc");
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(r.dof[i].saturated) << kThrustNames[i];
  // It does use full thrust while moving (some DOF at its limit for a while), but no DOF stays there.
  double at_limit = 0.0;
  for (int i = 0; i < 4; ++i) at_limit = std::max(at_limit, r.dof[i].time_at_limit_s);
  EXPECT_GT(at_limit, 0.0);
  EXPECT_TRUE(io::experiment_warnings(r).empty());
}

// Priorities that hold (control/mpc.hpp SaturationPriority, lexicographic stages): when the sway
// thrust cannot hold the point against a beam current, the MPC keeps heading and depth within 2 %
// overshoot. On the paper's hover with the 0.3 m/s current from the start, the weights alone
// left 8.8 % on the heading (the QP turned the vehicle to gain position it could not hold).
constexpr int kOutZeta = 2, kOutPsi = 3;  // in [xi eta zeta psi]

double overshoot(const ExperimentResult& r, int output) {
  for (const OutputMetrics& o : r.outputs) {
    if (o.output == output) return o.m.overshoot_pct;
  }
  ADD_FAILURE() << "output " << output << " not evaluated";
  return 1e9;
}

TEST(TruthPlantScenario, HeadingAndDepthHoldWhileSwaySaturates) {
  toml::table from_start;
  from_start.insert("disturbance.current", toml::array{-0.0520945, 0.2954423, 0.0});
  toml::table weights_only = from_start;
  weights_only.insert("mpc.saturation_priority.lexicographic", false);
  struct Case {
    const char* name;
    Scenario sc;
  };
  const Case cases[] = {{"hover-beam-current", load("scenarios/hover-beam-current.toml")},
                        {"hover + beam current from 0 s", load("scenarios/hover.toml", from_start)}};
  for (const Case& c : cases) {
    const ExperimentResult r = run_experiment(c.sc, "mpc");
    EXPECT_TRUE(r.dof[kSway].saturated) << c.name;
    EXPECT_GT(r.loop.priority_held_samples, 0) << c.name;
    EXPECT_EQ(r.loop.priority_failures, 0) << c.name;
    EXPECT_LE(overshoot(r, kOutZeta), 2.0) << c.name;
    EXPECT_LE(overshoot(r, kOutPsi), 2.0) << c.name;
    std::printf("%s: overshoot zeta %.2f %%, psi %.2f %%; held first in %d samples\n", c.name, overshoot(r, kOutZeta),
                overshoot(r, kOutPsi), r.loop.priority_held_samples);
  }
  // Without the lexicographic stages (the weights alone) the heading is not held: the test can fail.
  const ExperimentResult w = run_experiment(load("scenarios/hover.toml", weights_only), "mpc");
  EXPECT_EQ(w.loop.priority_held_samples, 0);
  EXPECT_GT(overshoot(w, kOutPsi), 5.0);
  // Where nothing saturates (the paper's hover), the stages never act: the same run, bit for bit.
  toml::table no_stages;
  no_stages.insert("mpc.saturation_priority.lexicographic", false);
  const ExperimentResult a = run_experiment(load("scenarios/hover.toml"), "mpc");
  const ExperimentResult b = run_experiment(load("scenarios/hover.toml", no_stages), "mpc");
  EXPECT_EQ(a.loop.priority_held_samples, 0);
  ASSERT_EQ(a.loop.samples.size(), b.loop.samples.size());
  for (std::size_t k = 0; k < a.loop.samples.size(); ++k) {
    ASSERT_EQ(a.loop.samples[k].command, b.loop.samples[k].command) << k;
  }
}

TEST(TruthPlantScenario, SixDofNeedsTheInertiasInThePlantsVehicleFile) {
  toml::table o;
  o.insert("plant.model", "6dof");
  const std::string file = test::source_path("scenarios/bluerov2-hover.toml");
  try {
    (void)io::load_scenario(file, o);
    FAIL() << "no error";
  } catch (const io::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(file + ": key 'plant.model': \"6dof\" needs key 'body.Ix'"), std::string::npos) << m;
  }
  toml::table bad;
  bad.insert("plant.model", "7dof");
  try {
    (void)io::load_scenario(file, bad);
    FAIL() << "no error";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'plant.model': must be one of 4dof, 6dof (got \"7dof\")"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace uuvmpc
