// `uuvmpc run` with a plant of its own ([plant] vehicle, [plant.scale]): metrics.json records the
// plant that was used; a bad scale is exit status 2 with one line naming the key. `uuvmpc simulate`
// with and without the free surface.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/csv_columns.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"

namespace {

using uuvmpc::test::CliRun;
using uuvmpc::test::run;

std::filesystem::path fresh_dir() { return uuvmpc::test::fresh_dir("uuvmpc-cli-test", "files"); }

std::string write_scenario(const std::filesystem::path& dir, const std::string& plant_table) {
  const std::string path = (dir / "s.toml").string();
  std::ofstream(path) << "name = \"s\"\nvehicle = \"" << uuvmpc::test::source_path("vehicles/jiaolong.toml")
                      << "\"\nduration = 10.0\n[reference]\n[[reference.step]]\ntime = 0.0\n"
                         "value = [0.0, 0.0, 1.0, 0.0]\n"
                      << plant_table;
  return path;
}

TEST(PlantCli, MetricsJsonRecordsThePlant) {
  const auto dir = fresh_dir();
  const std::string rexrov = uuvmpc::test::source_path("vehicles/rexrov.toml");
  const std::string sc = write_scenario(dir, "[plant]\nvehicle = \"" + rexrov +
                                                 "\"\n[plant.scale]\nadded_mass = 0.5\ndamping = 1.3\n"
                                                 "mass = 0.9\nthruster_lag = 2.0\nnet_buoyancy = 50.0\n");
  const CliRun r = run("run " + sc + " --controller pid --no-plots --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(dir / "out" / "metrics.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.contains("plant")) << j.dump(2);
  const auto& p = j["plant"];
  EXPECT_EQ(p["vehicle_file"], rexrov);
  EXPECT_EQ(p["own_vehicle"], true);
  EXPECT_EQ(p["model"], "4dof");
  EXPECT_EQ(p["free_surface"], true);  // the default: this scenario starts at the sea surface
  EXPECT_EQ(p["hull_height"], 1.60);   // the plant's vehicle's body.height (RexROV's)
  EXPECT_EQ(p["scale"]["added_mass"], 0.5);
  EXPECT_EQ(p["scale"]["damping"], 1.3);
  EXPECT_EQ(p["scale"]["mass"], 0.9);
  EXPECT_EQ(p["scale"]["thruster_lag"], 2.0);
  EXPECT_EQ(p["scale"]["net_buoyancy"], 50.0);
  EXPECT_NE(p["vehicle"].get<std::string>().find("RexROV"), std::string::npos) << p["vehicle"];
}

TEST(PlantCli, DefaultPlantIsTheScenariosVehicleUnscaled) {
  const auto dir = fresh_dir();
  const std::string sc = write_scenario(dir, "");
  const CliRun r = run("run " + sc + " --controller lqr --no-plots --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(dir / "out" / "metrics.json");
  const auto p = nlohmann::json::parse(in)["plant"];
  EXPECT_EQ(p["vehicle_file"], uuvmpc::test::source_path("vehicles/jiaolong.toml"));
  EXPECT_EQ(p["own_vehicle"], false);
  for (const char* k : {"added_mass", "damping", "mass", "thruster_lag"}) EXPECT_EQ(p["scale"][k], 1.0) << k;
  EXPECT_EQ(p["scale"]["net_buoyancy"], 0.0);
}

TEST(PlantCli, BadScaleIsExitTwoNamingTheKey) {
  const auto dir = fresh_dir();
  for (const auto& [table, expected] :
       {std::pair<std::string, std::string>{"[plant.scale]\nthruster_lag = 0.0\n",
                                            "key 'plant.scale.thruster_lag': must be in [0.1, 10] (got 0)"},
        {"[plant.scale]\nmass = 20.0\n", "key 'plant.scale.mass': must be in [0.1, 10] (got 20)"},
        {"[plant.scale]\nadded_mas = 1.0\n", "unknown key 'plant.scale.added_mas' (did you mean 'added_mass'?)"},
        {"[plant.scale]\nnet_buoyancy = nan\n", "key 'plant.scale.net_buoyancy': must be a finite number"}}) {
    const std::string sc = write_scenario(dir, table);
    const std::string out = (dir / "out").string();
    const CliRun r = run("run " + sc + " --no-plots --out " + out);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(out)) << table;
  }
}

// A reference the thrusters cannot hold: `uuvmpc run` says so on the terminal and in metrics.json.
TEST(PlantCli, SaturationIsAWarningOnTheTerminalAndInMetricsJson) {
  const auto dir = fresh_dir();
  const CliRun r = run("run " + uuvmpc::test::source_path("scenarios/hover-beam-current.toml") +
                       " --controller lqr --no-plots --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("WARNING: sway thrust Ty at its limit for"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("a sustained demand the thrust limits cannot meet"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("WARNING: surge"), std::string::npos) << r.out;
  std::ifstream in(dir / "out" / "metrics.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["thrust"]["Ty"]["saturated"], true);
  EXPECT_EQ(j["thrust"]["Tx"]["saturated"], false);
  ASSERT_FALSE(j["warnings"].empty());
  EXPECT_NE(j["warnings"][0].get<std::string>().find("sway thrust Ty"), std::string::npos) << j["warnings"];
  // A healthy run has no such warning.
  const CliRun ok = run("run " + uuvmpc::test::source_path("scenarios/depth.toml") + " --controller pid --no-plots --out " +
                        (dir / "depth").string());
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_EQ(ok.out.find("WARNING"), std::string::npos) << ok.out;
}

// The beam-current steps of one output read from trajectory.csv with this test's own code:
// overshoot past the final reference (% of the step from the initial value) and the largest
// |reference - output| after the current sets in (t >= 60 s).
struct CsvStepStats {
  double overshoot_pct = 0, max_error_after_current = 0, final_error = 0;
};

CsvStepStats csv_step_stats(const std::filesystem::path& csv_path, const std::string& output) {
  const auto columns = uuvmpc::test::read_csv_columns(csv_path.string());
  const bool present = columns.count("t") == 1 && columns.count(output) == 1 && columns.count("ref_" + output) == 1;
  EXPECT_TRUE(present) << output;
  if (!present) return {};
  const std::vector<double>& t = columns.at("t");
  const std::vector<double>& y = columns.at(output);
  const std::vector<double>& r = columns.at("ref_" + output);
  CsvStepStats st;
  if (y.empty()) return st;
  const double step = r.back() - y.front();
  for (std::size_t k = 0; k < y.size(); ++k) {
    st.overshoot_pct = std::max(st.overshoot_pct, 100.0 * (y[k] - r.back()) / step);
    if (t[k] >= 60.0) st.max_error_after_current = std::max(st.max_error_after_current, std::abs(r[k] - y[k]));
  }
  st.final_error = std::abs(r.back() - y.back());
  return st;
}

// The MPC keeps its priorities when sway saturates in the beam current
// ([mpc.saturation_priority], on by default): heading and depth are held, sway drifts and is
// reported saturated, and the QP stays well-conditioned (few fallbacks). Without the priority
// (enabled = false, the former controller) the heading is lost. Bounds: measured (docs/mpc.md)
// psi 1.2 % / 0.0021 rad, zeta 0.00 %, 4 fallbacks; without: psi 12.0 %, 219 fallbacks.
TEST(PlantCli, BeamCurrentMpcKeepsHeadingAndDepthWhileSwaySaturates) {
  const auto dir = fresh_dir();
  const std::string scenario = uuvmpc::test::source_path("scenarios/hover-beam-current.toml");
  const CliRun r = run("run " + scenario + " --no-plots --out " + (dir / "on").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("WARNING: sway thrust Ty at its limit for"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("a sustained demand the thrust limits cannot meet"), std::string::npos) << r.out;
  constexpr double kDeg = std::numbers::pi / 180.0;
  const CsvStepStats psi = csv_step_stats(dir / "on" / "trajectory.csv", "psi");
  const CsvStepStats zeta = csv_step_stats(dir / "on" / "trajectory.csv", "zeta");
  const CsvStepStats eta = csv_step_stats(dir / "on" / "trajectory.csv", "eta");
  EXPECT_LE(psi.overshoot_pct, 2.0);                        // of the 10 deg step
  EXPECT_LE(psi.max_error_after_current, 0.25 * kDeg);       // heading error once the current is on
  EXPECT_LE(psi.final_error, 0.1 * kDeg);
  EXPECT_LE(zeta.overshoot_pct, 0.5);
  EXPECT_LE(zeta.max_error_after_current, 0.005);            // m, of a 1 m step
  EXPECT_GT(eta.final_error, 3.0);                           // m: sway drifts, as it must
  std::ifstream in(dir / "on" / "metrics.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["thrust"]["Ty"]["saturated"], true);
  for (const char* k : {"Tx", "Tz", "Mz"}) EXPECT_EQ(j["thrust"][k]["saturated"], false) << k;
  const int fallbacks = j["step_status"]["qp_fallback"].get<int>();
  EXPECT_LE(fallbacks, 20);
  EXPECT_EQ(j["step_status"]["ok"].get<int>() + fallbacks, 360);
  // Times per sample: mean, median and max, the median never above the max.
  for (const char* t : {"step_time_s", "feedback_time_s"}) {
    ASSERT_TRUE(j[t].contains("median")) << t;
    EXPECT_GT(j[t]["median"].get<double>(), 0.0) << t;
    EXPECT_LE(j[t]["median"].get<double>(), j[t]["max"].get<double>()) << t;
  }
  // Without the priority: with the hand tuning of before the vehicle-derived defaults (Q heavier on
  // the heading, R lighter on sway and heave) and the observer of before the estimator, the heading
  // went (12 % overshoot, 219 fallbacks: the measurement that motivated the priority). The vehicle's
  // defaults weigh sway and heave moves by how slowly those DOFs respond, and hold it even so.
  const CliRun off = run("run " + scenario + " --no-plots --set mpc.saturation_priority.enabled=false --out " +
                         (dir / "off").string());
  ASSERT_EQ(off.status, 0) << off.out;
  const CsvStepStats psi_off = csv_step_stats(dir / "off" / "trajectory.csv", "psi");
  EXPECT_LE(psi_off.overshoot_pct, 5.0);
  std::printf("beam current, MPC: psi overshoot %.2f %% (off: %.2f %%), max |e_psi| after 60 s %.3f deg, "
              "zeta %.2f %% / %.4f m, eta final error %.2f m, %d fallbacks\n",
              psi.overshoot_pct, psi_off.overshoot_pct, psi.max_error_after_current / kDeg, zeta.overshoot_pct,
              zeta.max_error_after_current, eta.final_error, fallbacks);
}

// A bad [mpc.saturation_priority] is exit status 2 naming the key.
TEST(PlantCli, BadSaturationPriorityNamesTheKey) {
  const auto dir = fresh_dir();
  const CliRun r = run("run " + uuvmpc::test::source_path("scenarios/hover-beam-current.toml") +
                       " --no-plots --set mpc.saturation_priority.leave=0.95 --out " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("mpc.saturation_priority.leave"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("must be < enter"), std::string::npos) << r.out;
}

// trajectory.csv always ends with p, q, phi, theta; the 6-DOF plant fills them.
TEST(PlantCli, TrajectoryHasRollAndPitchColumns) {
  const auto dir = fresh_dir();
  const CliRun r = run("run " + uuvmpc::test::source_path("scenarios/robust-6dof.toml") +
                       " --controller pid --no-plots --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream csv(dir / "out" / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "t,u,v,w,r,xi,eta,zeta,psi,Tx,Ty,Tz,Mz,ref_xi,ref_eta,ref_zeta,ref_psi,sensor_fault,p,q,phi,theta,est_err_u,est_err_v,est_err_w,est_err_r,est_err_xi,est_err_eta,est_err_zeta,est_err_psi");
  double max_theta = 0.0;
  for (double theta : uuvmpc::test::read_csv_columns((dir / "out" / "trajectory.csv").string()).at("theta")) {
    max_theta = std::max(max_theta, std::abs(theta));
  }
  EXPECT_GT(max_theta, 1e-5);
  std::ifstream in(dir / "out" / "metrics.json");
  EXPECT_EQ(nlohmann::json::parse(in)["plant"]["model"], "6dof");
}

}  // namespace

namespace {

// The small ROV, 3 N buoyant, no thrust from 2 m. With the free
// surface (the default) it comes to rest floating at zeta* = h (1/2 - f*), f* = 3 N / B; with
// --open-water it rises on into the air, as before.
TEST(PlantCli, SimulateFloatsABuoyantRovAtTheSurface) {
  const auto dir = fresh_dir();
  const double B = 30.0 * 9.80665 + 3.0, zeta_star = 0.40 * (0.5 - 3.0 / B);
  for (const bool open_water : {false, true}) {
    const std::string out = (dir / (open_water ? "open" : "surface")).string();
    const CliRun r = run("simulate --vehicle " + uuvmpc::test::source_path("vehicles/small-rov.toml") +
                         " --thrust 0,0,0,0 --state 0,0,0,0,0,0,2,0 --duration 120 --sample 1 --out " + out +
                         (open_water ? " --open-water" : ""));
    ASSERT_EQ(r.status, 0) << r.out;
    const auto cols = uuvmpc::test::read_csv_columns(out + "/trajectory.csv");
    const std::vector<double>& zeta = cols.at("zeta");
    ASSERT_EQ(zeta.size(), 121u);
    const double shallowest = *std::min_element(zeta.begin(), zeta.end());
    if (open_water) {
      EXPECT_LT(zeta[60], -2.0);  // into the air
    } else {
      EXPECT_NEAR(zeta.back(), zeta_star, 1e-4);  // floating, 4 mm of the 0.40 m hull out
      EXPECT_NEAR(cols.at("w").back(), 0.0, 1e-5);
      EXPECT_GT(shallowest, -0.20);               // never fully emerged (-h/2)
    }
  }
}

}  // namespace
