// Thruster-level actuation in the scenarios ([actuation], [[disturbance.thruster_fault]]): the
// paper's manoeuvres on Jiao-long's seven thrusters with the controller's wrench allocated, read
// back from trajectory.csv's f_<name> / c_<name> columns by an independent parse, beside the
// wrench-box runs; a hover that loses a stern thruster; the keys refused by name; and the
// wrench-box default left as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/csv_columns.hpp"
#include "support/temp_files.hpp"
#include "support/test_names.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/sim/plant.hpp"
#include "uuvmpc/study/controller_factory.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

using test::read_csv_columns;  // trajectory.csv by header name, parsed by the tests, not the library

std::string write_trajectory(const ExperimentResult& r) {
  const auto dir = std::filesystem::path(test::write_temp("x", "")).parent_path();
  const std::string path = (dir / "trajectory.csv").string();
  io::write_trajectory_csv(path, io::trajectory_samples(r.loop), true, r.loop.actuation.names);
  return path;
}

Scenario load(const std::string& scenario, const std::vector<std::string>& set = {}) {
  return io::load_scenario(test::source_path(scenario), io::parse_overrides(set));
}

/// Every thruster of the vehicle within [-max_reverse, max_forward], commanded and delivered, in
/// the file's columns; returns the largest |thrust| / limit over all of them.
double check_thruster_columns(const std::string& csv, const Vehicle& v, std::size_t rows) {
  const auto cols = read_csv_columns(csv);
  double use = 0.0;
  for (const Thruster& t : v.thruster_layout.thrusters) {
    for (const char* prefix : {"f_", "c_"}) {
      const auto it = cols.find(prefix + t.name);
      EXPECT_NE(it, cols.end()) << prefix << t.name;
      if (it == cols.end()) continue;
      EXPECT_EQ(it->second.size(), rows);
      for (double f : it->second) {
        // 9 significant digits in the file: a relative 1e-8 of the limit.
        EXPECT_LE(f, t.max_forward * (1.0 + 1e-8)) << prefix << t.name;
        EXPECT_GE(f, -t.max_reverse * (1.0 + 1e-8)) << prefix << t.name;
        use = std::max(use, f >= 0 ? f / t.max_forward : -f / t.max_reverse);
      }
    }
  }
  return use;
}

// The fault scenario's hover point (2 m, 1 m, 1 m, 10 deg) is held over the final 20 s within
// 5 cm and 1 deg, and every output settles before `settling_max_s` with overshoot below
// `overshoot_max_pct`.
void expect_holds_hover_point(const ExperimentResult& r, const Scenario& sc, double settling_max_s,
                              double overshoot_max_pct) {
  const Vec4 target(2.0, 1.0, 1.0, 10.0 * std::numbers::pi / 180.0);
  for (const LoggedSample& s : r.loop.samples) {
    if (s.t < sc.duration - 20.0) continue;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.x[4 + i], target[i], 0.05) << "t = " << s.t;
    EXPECT_NEAR(s.x[7], target[3], 1.0 * std::numbers::pi / 180.0) << "t = " << s.t;
  }
  for (const OutputMetrics& o : r.outputs) {
    SCOPED_TRACE(kOutputNames[o.output]);
    ASSERT_TRUE(o.m.settling_time_s.has_value());
    EXPECT_LT(*o.m.settling_time_s, settling_max_s);
    EXPECT_LT(o.m.overshoot_pct, overshoot_max_pct);
  }
}

struct AllocatedCase {
  std::string name;
  std::string scenario;
  std::string mode;             ///< "allocated" or "thruster-mpc"
  double overshoot_margin_pct;  ///< allocated overshoot <= box overshoot + this, every output
  double settling_margin_s;     ///< allocated settling time <= box settling time + this
};

class AllocatedManoeuvres : public ::testing::TestWithParam<AllocatedCase> {};

// The MPC's wrench allocated to the seven thrusters every sample: no thruster beyond its limits
// (commanded and delivered, from trajectory.csv), every allocation exact or saturated (none
// failed), and every evaluated output settles, with overshoot and settling time within the stated
// margins of the wrench-box run of the same scenario.
TEST_P(AllocatedManoeuvres, StayWithinEveryThrustersLimitsAndTrackLikeTheBoxModel) {
  const AllocatedCase& c = GetParam();
  const Scenario box_sc = load(c.scenario);
  const Scenario sc = load(c.scenario, {"actuation.mode=\"" + c.mode + "\""});
  const bool thruster_mpc = c.mode == "thruster-mpc";
  ASSERT_EQ(sc.actuation.mode, thruster_mpc ? ActuationMode::kThrusterMpc : ActuationMode::kAllocated);
  const ExperimentResult box = run_experiment(box_sc, "mpc");
  const ExperimentResult r = run_experiment(sc, "mpc");
  ASSERT_EQ(r.loop.actuation.size(), 7u);
  const std::string csv = write_trajectory(r);
  const double use = check_thruster_columns(csv, sc.vehicle, r.loop.samples.size());
  EXPECT_GT(use, 0.05);  // the thrusters did work
  EXPECT_EQ(r.actuation.violations(), 0u);
  EXPECT_EQ(r.actuation.allocation_failed, 0);
  if (thruster_mpc) {
    // The MPC decides the thrusters itself: nothing is allocated.
    EXPECT_EQ(r.actuation.allocation_exact + r.actuation.allocation_saturated, 0);
  } else {
    EXPECT_GT(r.actuation.allocation_exact + r.actuation.allocation_saturated, 0);
  }
  ASSERT_EQ(r.outputs.size(), box.outputs.size());
  for (std::size_t i = 0; i < r.outputs.size(); ++i) {
    const StepMetrics& a = r.outputs[i].m;
    const StepMetrics& b = box.outputs[i].m;
    SCOPED_TRACE(kOutputNames[r.outputs[i].output]);
    ASSERT_TRUE(a.settling_time_s.has_value());
    ASSERT_TRUE(b.settling_time_s.has_value());
    EXPECT_LE(a.overshoot_pct, b.overshoot_pct + c.overshoot_margin_pct);
    EXPECT_LE(*a.settling_time_s, *b.settling_time_s + c.settling_margin_s);
    EXPECT_LT(std::abs(a.steady_state_error_pct), 2.0);
  }
  // metrics.json says what the thrusters did.
  const nlohmann::json j = io::experiment_to_json(r);
  EXPECT_EQ(j["actuation"]["mode"], c.mode);
  EXPECT_EQ(j["actuation"]["thrusters"].size(), 7u);
  for (const auto& [name, t] : j["actuation"]["thrusters"].items()) {
    EXPECT_LE(t["max_abs_commanded"].get<double>(), t["upper"].get<double>() * (1 + 1e-12)) << name;
    EXPECT_LE(t["max_abs_delivered"].get<double>(), t["upper"].get<double>() * (1 + 1e-12)) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(Jiaolong, AllocatedManoeuvres,
                         // Measured: depth and heading are exact allocations (single-axis wrenches
                         // inside the attainable set) and match the box run; hover saturates (surge
                         // with yaw) and settles xi 1.8 s later with the same overshoot;
                         // hover-current, where the 5 mm noise lowers the weights on eta and zeta
                         // (noise_budget), overshoots eta by 11.4 % (box 7.0 %; estimator
                         // model_error 0.1): the surge-yaw diamond of the stern thrusters against a current on
                         // the beam. thruster-mpc (Nc = 3) tracks like the box run within the
                         // margins given.
                         ::testing::Values(AllocatedCase{"depth", "scenarios/depth.toml", "allocated", 0.5, 1.0},
                                           AllocatedCase{"heading", "scenarios/heading.toml", "allocated", 0.5, 1.0},
                                           AllocatedCase{"hover", "scenarios/hover.toml", "allocated", 0.5, 3.0},
                                           AllocatedCase{"hover_current", "scenarios/hover-current.toml", "allocated", 5.0, 10.0},
                                           AllocatedCase{"depth_thruster_mpc", "scenarios/depth.toml", "thruster-mpc", 0.5, 2.0},
                                           AllocatedCase{"heading_thruster_mpc", "scenarios/heading.toml", "thruster-mpc", 0.5, 1.0},
                                           AllocatedCase{"hover_thruster_mpc", "scenarios/hover.toml", "thruster-mpc", 3.0, 3.0},
                                           AllocatedCase{"hover_current_thruster_mpc", "scenarios/hover-current.toml", "thruster-mpc", 3.0, 4.0}),
                         test::NameMemberParamName{});

// hover-thruster-fault.toml: stern_stbd_upper lost at 5 s at full surge (efficiency 0), detected
// 1 s later. From 5 s it delivers nothing; from the detection on the allocator commands it
// nothing; the other thrusters stay within their limits; the vehicle overshoots (measured: xi
// 19 %, eta 27 %; bound 35 %) and still settles at the hover point: the final 20 s within 5 cm
// and 1 deg, every output settled by 60 s (measured 46 s).
TEST(ThrusterFault, HoverLosesASternThrusterAndStillReachesItsTarget) {
  const Scenario sc = load("scenarios/hover-thruster-fault.toml");
  ASSERT_EQ(sc.plant.disturbance.thruster_faults.size(), 1u);
  EXPECT_DOUBLE_EQ(sc.plant.disturbance.thruster_faults[0].detect_after, 1.0);  // [actuation] detect_after
  const ExperimentResult r = run_experiment(sc, "mpc");
  ASSERT_EQ(r.actuation.faults.size(), 1u);
  EXPECT_EQ(r.actuation.faults[0].name, "stern_stbd_upper");
  ASSERT_TRUE(r.actuation.faults[0].detected_at.has_value());
  EXPECT_NEAR(*r.actuation.faults[0].detected_at, 6.0, 1e-9);
  const std::string csv = write_trajectory(r);
  check_thruster_columns(csv, sc.vehicle, r.loop.samples.size());
  const auto cols = read_csv_columns(csv);
  const auto& t = cols.at("t");
  const auto& f = cols.at("f_stern_stbd_upper");
  const auto& cmd = cols.at("c_stern_stbd_upper");
  double before = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < 5.0) before = std::max(before, std::abs(f[k]));
    if (t[k] >= 5.0) {
      EXPECT_EQ(f[k], 0.0) << "t = " << t[k];
    }
    if (t[k] >= 6.0) {
      EXPECT_EQ(cmd[k], 0.0) << "t = " << t[k];
    }
  }
  EXPECT_GT(before, 500.0);  // it was pushing before the fault
  // The hover point is reached and held: the final 20 s within 5 cm and 1 deg.
  expect_holds_hover_point(r, sc, 60.0, 35.0);
  const nlohmann::json j = io::experiment_to_json(r);
  EXPECT_EQ(j["actuation"]["faults"][0]["thruster"], "stern_stbd_upper");
  EXPECT_DOUBLE_EQ(j["actuation"]["faults"][0]["detected_at_s"].get<double>(), 6.0);
  // After the fault the commands sit at the reduced limits while the surge and sway overshoot
  // grows, but the MPC's plan brings them back: the saturation priority (on by default) must not
  // take that braking transient for a reference it cannot hold. With it off the run is the same,
  // sample for sample (an earlier detector without the plan test fired here: xi settled in 70.8 s).
  ASSERT_TRUE(sc.mpc.saturation_priority.enabled);
  const ExperimentResult off = run_experiment(load("scenarios/hover-thruster-fault.toml",
                                                   {"mpc.saturation_priority.enabled=false"}),
                                              "mpc");
  EXPECT_EQ(write_trajectory(off), csv);
}

// The 6-DOF plant takes the whole wrench B f (the stern thrusters' pitch moments and the vertical
// pair's roll moments act): the allocated hover still reaches its target, roll and pitch stay
// small, and no thruster leaves its limits.
TEST(ThrusterLevel, SixDofPlantReachesTheHoverPoint) {
  const Scenario sc = load("scenarios/hover.toml", {"actuation.mode=allocated", "plant.model=\"6dof\""});
  const ExperimentResult r = run_experiment(sc, "mpc");
  EXPECT_EQ(r.actuation.violations(), 0u);
  const LoggedSample& last = r.loop.samples.back();
  EXPECT_NEAR(last.x[4], 2.0, 0.05);
  EXPECT_NEAR(last.x[5], 1.0, 0.05);
  EXPECT_NEAR(last.x[6], 1.0, 0.05);
  EXPECT_NEAR(last.x[7], 10.0 * std::numbers::pi / 180.0, 1.0 * std::numbers::pi / 180.0);
  double roll_pitch = 0.0;
  for (const LoggedSample& s : r.loop.samples) roll_pitch = std::max({roll_pitch, std::abs(s.roll_pitch[2]), std::abs(s.roll_pitch[3])});
  EXPECT_LT(roll_pitch, 5.0 * std::numbers::pi / 180.0);
}

// Ideal thrusters (thruster_lag = false) held at f: the thruster-level plant moves exactly as the
// wrench-box plant given B f (per-DOF lag off): the rigid body sees the same wrench.
TEST(ThrusterLevel, IdealThrustersMoveThePlantAsTheirWrenchDoes) {
  const Scenario sc = load("scenarios/hover.toml");
  PlantSettings ps = sc.plant;
  ps.thruster_lag = false;
  PlantSettings pt = ps;
  pt.thruster_level = true;
  Plant box(VehicleModel(sc.vehicle), ps, sc.initial_state);
  Plant thr(VehicleModel(sc.vehicle), pt, sc.initial_state);
  ASSERT_NE(thr.thruster_plant(), nullptr);
  Eigen::VectorXd f(7);
  f << 500.0, -300.0, 200.0, 100.0, 400.0, -250.0, 600.0;
  const Eigen::MatrixXd B = sc.vehicle.thruster_layout.matrix();
  const Eigen::VectorXd w = B * f;
  const Vec4 w4(w[kWrenchX], w[kWrenchY], w[kWrenchZ], w[kWrenchN]);
  for (int k = 0; k < 20; ++k) {
    box.advance(w4, 0.5);
    thr.advance_thrusters(f, 0.5);
  }
  EXPECT_NEAR(thr.time(), box.time(), 1e-12);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(thr.state()[i], box.state()[i], 1e-9 * (1.0 + std::abs(box.state()[i]))) << i;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(thr.delivered_thrust()[i], w4[i], 1e-9 * (1.0 + std::abs(w4[i]))) << i;
}

std::string hover_with(const std::string& extra) {
  std::string text = test::read_file(test::source_path("scenarios/hover.toml"));
  const std::string v = "vehicle = \"../vehicles/jiaolong.toml\"";
  text.replace(text.find(v), v.size(), "vehicle = \"" + test::source_path("vehicles/jiaolong.toml") + "\"");
  return text + extra;
}

// A thruster fault must name a thruster of the plant's layout: `uuvmpc run` exits 2 naming the
// key and the allowed names.
TEST(ThrusterFault, UnknownNameIsRefusedByTheCommandLine) {
  const std::string path = test::write_temp(
      "bad.toml", hover_with("[actuation]\nmode = \"allocated\"\n[[disturbance.thruster_fault]]\nname = \"stern_middle\"\n"
                             "time = 10.0\nefficiency = 0.0\n"));
  const auto out_dir = std::filesystem::path(path).parent_path() / "out";
  const test::CliRun run = test::run("run " + path + " --no-plots --out " + out_dir.string());
  EXPECT_EQ(run.status, 2) << run.out;
  EXPECT_NE(run.out.find("disturbance.thruster_fault[0].name"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("stern_stbd_upper"), std::string::npos) << run.out;  // an allowed name
  EXPECT_NE(run.out.find("stern_middle"), std::string::npos) << run.out;
}

TEST(ThrusterFault, KeysAreCheckedByName) {
  auto refused = [](const std::string& extra, const std::string& key) {
    const std::string path = test::write_temp("s.toml", hover_with(extra));
    try {
      (void)io::load_scenario(path);
      ADD_FAILURE() << "accepted: " << extra;
    } catch (const io::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  const std::string alloc = "[actuation]\nmode = \"allocated\"\n";
  refused(alloc + "[[disturbance.thruster_fault]]\nname = \"bow_lateral\"\ntime = 10.0\nefficiency = 1.5\n",
          "disturbance.thruster_fault[0].efficiency");
  refused(alloc + "[[disturbance.thruster_fault]]\nname = \"bow_lateral\"\ntime = 10.0\nefficiency = 0.5\ndetect_after = -1\n",
          "disturbance.thruster_fault[0].detect_after");
  refused(alloc + "[[disturbance.thruster_fault]]\ntime = 10.0\nefficiency = 0.5\n", "disturbance.thruster_fault[0].name");
  refused("[[disturbance.thruster_fault]]\nname = \"bow_lateral\"\ntime = 10.0\nefficiency = 0.5\n",
          "disturbance.thruster_fault[0].name");  // wrench-box: no thrusters to fail
  refused("[actuation]\nmode = \"thrusters\"\n", "actuation.mode");
  refused("[actuation]\ndetect_after = -0.5\n", "actuation.detect_after");
  refused("[actuation]\nmode = \"allocated\"\npriority = [1, 1, 1, 1, 1, 0]\n", "actuation.priority");
  refused("[actuation]\nmodee = \"allocated\"\n", "modee");
}

// A vehicle without [[thruster]] entries cannot be run thruster-level: refused naming actuation.mode.
TEST(ThrusterLevel, VehicleWithoutALayoutIsRefused) {
  std::string vehicle = test::read_file(test::source_path("vehicles/jiaolong.toml"));
  vehicle = vehicle.substr(0, vehicle.find("[[thruster]]"));
  const std::string vpath = test::write_temp("box-only.toml", vehicle);
  std::string text = hover_with("[actuation]\nmode = \"allocated\"\n");
  const std::string original = test::source_path("vehicles/jiaolong.toml");
  text.replace(text.find(original), original.size(), vpath);
  const std::string path = test::write_temp("s.toml", text);
  try {
    (void)io::load_scenario(path);
    ADD_FAILURE() << "accepted a vehicle without thrusters";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("actuation.mode"), std::string::npos) << e.what();
  }
}

// mode thruster-mpc on the fault scenario: the MPC is told of the lost thruster after the
// detection delay (set_thruster_health), commands it nothing from then on, keeps every thruster
// within its limits, and reaches the hover point (the final 20 s within 5 cm and 1 deg). Knowing
// which thrusters it has left, it does not overshoot as the allocated wrench MPC does (measured:
// xi, eta 0 %, psi 3.0 %, settled by 19.5 s; allocated: 19 % and 27 %, 46 s).
TEST(ThrusterFault, ThrusterMpcReconfiguresAndReachesTheHoverPoint) {
  const Scenario sc = load("scenarios/hover-thruster-fault.toml", {"actuation.mode=\"thruster-mpc\""});
  const ExperimentResult r = run_experiment(sc, "mpc");
  EXPECT_EQ(r.actuation.violations(), 0u);
  const std::string csv = write_trajectory(r);
  check_thruster_columns(csv, sc.vehicle, r.loop.samples.size());
  const auto cols = read_csv_columns(csv);
  const auto& t = cols.at("t");
  const auto& cmd = cols.at("c_stern_stbd_upper");
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] >= 6.0) {
      EXPECT_EQ(cmd[k], 0.0) << "t = " << t[k];
    }
  }
  expect_holds_hover_point(r, sc, 30.0, 5.0);
}

// The default is the wrench box, exactly as before: an explicit mode = "wrench-box" gives the
// same samples bit for bit, trajectory.csv has no thruster columns, and metrics.json says so.
TEST(WrenchBox, IsTheDefaultAndUnchanged) {
  const Scenario def = load("scenarios/hover-current.toml");
  const Scenario expl = load("scenarios/hover-current.toml", {"actuation.mode=wrench-box"});
  EXPECT_EQ(def.actuation.mode, ActuationMode::kWrenchBox);
  EXPECT_FALSE(def.plant.thruster_level);
  const ExperimentResult a = run_experiment(def, "mpc");
  const ExperimentResult b = run_experiment(expl, "mpc");
  ASSERT_EQ(a.loop.samples.size(), b.loop.samples.size());
  for (std::size_t k = 0; k < a.loop.samples.size(); ++k) {
    ASSERT_EQ(a.loop.samples[k].x, b.loop.samples[k].x) << k;
    ASSERT_EQ(a.loop.samples[k].command, b.loop.samples[k].command) << k;
  }
  EXPECT_FALSE(a.loop.actuation.active());
  const std::string csv = write_trajectory(a);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, io::trajectory_csv_header(true));
  EXPECT_EQ(header.find(",f_"), std::string::npos);
  EXPECT_EQ(io::experiment_to_json(a)["actuation"], nlohmann::json({{"mode", "wrench-box"}}));
}

// The thruster MPC's control horizon is [actuation]'s thruster_mpc_Nc: a refusal names that key,
// the one the user wrote (not mpc.Nc, which the thruster MPC does not take); the same value as
// [mpc] Nc is refused under that key.
TEST(ThrusterLevel, AThrusterMpcHorizonPastNpIsNamedByItsOwnKey) {
  const auto key_of = [](const Scenario& sc) -> std::string {
    try {
      (void)make_controller(ControllerKind::kMpc, sc, std::make_shared<const VehicleModel>(sc.vehicle));
    } catch (const SettingError& e) {
      EXPECT_NE(e.problem().find("must be <= Np = 10 (got 11)"), std::string::npos) << e.what();
      return e.key();
    }
    return "";
  };
  try {  // refused as the file is read (Scenario::validate: Nc <= Np for every MPC)
    (void)load("scenarios/depth.toml", {"actuation.mode=\"thruster-mpc\"", "mpc.Np=10", "actuation.thruster_mpc_Nc=11"});
    ADD_FAILURE() << "actuation.thruster_mpc_Nc > mpc.Np was accepted";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.key(), "actuation.thruster_mpc_Nc");
    EXPECT_EQ(e.problem(), "must be <= Np = 10 (got 11)");
  }
  // ... and by the controller factory, for a scenario changed in code.
  Scenario tmpc = load("scenarios/depth.toml", {"actuation.mode=\"thruster-mpc\"", "mpc.Np=10"});
  tmpc.actuation.thruster_mpc_Nc = 11;
  EXPECT_EQ(key_of(tmpc), "actuation.thruster_mpc_Nc");
  try {  // the wrench MPC's Nc is [mpc]'s, refused as the file is read
    (void)load("scenarios/depth.toml", {"mpc.Np=10", "mpc.Nc=11"});
    ADD_FAILURE() << "mpc.Nc > mpc.Np was accepted";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.key(), "mpc.Nc");
    EXPECT_EQ(e.problem(), "must be <= Np = 10 (got 11)");
  }
  // Its default is the thruster MPC's own.
  EXPECT_EQ(load("scenarios/depth.toml").actuation.thruster_mpc_Nc, ThrusterMpcSettings().Nc);
}

}  // namespace
}  // namespace uuvmpc
