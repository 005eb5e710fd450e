// `uuvmpc compare`, `--set` and `--vehicle` on run/compare/paper, `paper --scenarios DIR` by name,
// relative paths of a copied scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"

namespace {

namespace fs = std::filesystem;
using uuvmpc::test::run;
using uuvmpc::test::source_path;

fs::path fresh_dir(const std::string& name) { return uuvmpc::test::fresh_dir("uuvmpc-compare-test", name); }
std::string slurp(const fs::path& p) { return uuvmpc::test::read_file(p.string()); }

TEST(CompareCommand, EveryControllerOnOneScenarioOneTableAndOverlayFigures) {
  const fs::path dir = fresh_dir("out");
  const auto r = run("compare " + source_path("scenarios/mission-lawnmower.toml") +
                     " --controllers mpc,pid,lqr --set duration=200 --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* c : {"mpc", "pid", "lqr"}) {
    EXPECT_TRUE(fs::exists(dir / c / "trajectory.csv")) << c;
    const auto j = nlohmann::json::parse(slurp(dir / c / "metrics.json"));
    EXPECT_EQ(j["controller"], c);
    EXPECT_FALSE(j["legs"].empty());
    EXPECT_EQ(j["legs"][0]["kind"], "waypoint");
    EXPECT_TRUE(j["legs"][0]["arrived"].get<bool>()) << c;
    EXPECT_LT(j["tracking"]["cross_track_rms_m"].get<double>(), 1.0) << c;
  }
  EXPECT_FALSE(fs::exists(dir / "fuzzy-pid"));
  const std::string md = slurp(dir / "comparison.md");
  EXPECT_NE(md.find("| mpc |"), std::string::npos);
  EXPECT_NE(md.find("| lqr |"), std::string::npos);
  EXPECT_NE(md.find("cross-track"), std::string::npos);
  EXPECT_NE(r.out.find("| pid |"), std::string::npos) << r.out;
  // A horizontal mission: outputs, thrust and the plan view.
  EXPECT_GT(fs::file_size(dir / "outputs.png"), 1000u);
  EXPECT_GT(fs::file_size(dir / "thrust.png"), 1000u);
  EXPECT_GT(fs::file_size(dir / "plan.png"), 1000u);
}

TEST(CompareCommand, BadControllerOrSetExitsWith2NamingIt) {
  const std::string sc = source_path("scenarios/depth.toml");
  const auto bad = run("compare " + sc + " --controllers mpc,pdi --no-plots --out " + fresh_dir("a").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("unknown controller 'pdi'"), std::string::npos) << bad.out;
  const auto key = run("compare " + sc + " --set mpc.Npp=3 --no-plots --out " + fresh_dir("b").string());
  EXPECT_EQ(key.status, 2);
  EXPECT_NE(key.out.find("unknown key 'mpc.Npp' (did you mean 'Np'?)"), std::string::npos) << key.out;
}

TEST(SetOption, OverridesTheScenarioOnRunAndBadValuesExitWith2) {
  const fs::path dir = fresh_dir("run");
  const auto r = run("run " + source_path("scenarios/depth.toml") + " --set duration=30 --set mpc.Np=20 --no-plots --out " +
                     dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  // 30 s at 0.5 s: 61 rows and the header.
  const std::string csv = slurp(dir / "trajectory.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 62);
  const auto bad = run("run " + source_path("scenarios/depth.toml") + " --set mpc.Np=401 --no-plots --out " + dir.string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("key 'mpc.Np': must be an integer in [0, 400] (got 401)"), std::string::npos) << bad.out;
  const auto syntax = run("run " + source_path("scenarios/depth.toml") + " --set 'mpc.Q=[1,2' --no-plots --out " + dir.string());
  EXPECT_EQ(syntax.status, 2);
  EXPECT_NE(syntax.out.find("--set 'mpc.Q'"), std::string::npos) << syntax.out;
}

// Settling bands on the command line: hover with 0.2 m position fixes. `run` prints "never" in
// +-2 % of the step and settling times in metrics.band, and says which band it used; `compare`
// scores with the same band; a bad value exits 2 naming the key.
TEST(SettlingBand, RunAndCompareUseTheScenariosBandAndSayWhichItIs) {
  const std::string noisy = source_path("scenarios/hover.toml") +
                            " --set 'disturbance.noise_std=[0.2, 0.2, 0.015, 0.5]' --set duration=200 --no-plots";
  const std::string band = " --set 'metrics.band={xi = 0.5, eta = 0.5, zeta = 0.05, psi_deg = 2}'";
  const fs::path relative = fresh_dir("relative"), banded = fresh_dir("banded");
  const auto r = run("run " + noisy + " --controller lqr --out " + relative.string());
  ASSERT_EQ(r.status, 0) << r.out;
  // The metrics table's row of an output ("  xi  0->2 m ...").
  auto row = [](const std::string& out, const std::string& output) {
    const auto at = out.find("\n  " + output + " ");
    return at == std::string::npos ? std::string() : out.substr(at + 1, out.find('\n', at + 1) - at - 1);
  };
  for (const char* o : {"xi", "eta", "psi"}) EXPECT_NE(row(r.out, o).find("never"), std::string::npos) << r.out;
  EXPECT_EQ(row(r.out, "zeta").find("never"), std::string::npos) << r.out;  // 2 cm of 1 m: met
  EXPECT_NE(r.out.find("stays within +-2 % of |step| around the reference"), std::string::npos) << r.out;
  const auto b = run("run " + noisy + band + " --controller lqr --out " + banded.string());
  ASSERT_EQ(b.status, 0) << b.out;
  for (const char* o : {"xi", "eta", "zeta", "psi"}) {
    ASSERT_FALSE(row(b.out, o).empty()) << b.out;
    EXPECT_EQ(row(b.out, o).find("never"), std::string::npos) << b.out;
  }
  EXPECT_NE(b.out.find("stays within its settling band (metrics.band: xi +-0.5 m, eta +-0.5 m, zeta +-0.05 m, "
                       "psi +-2 deg) around the reference"),
            std::string::npos)
      << b.out;
  const auto j = nlohmann::json::parse(slurp(banded / "metrics.json"));
  for (const auto& o : j["outputs"]) EXPECT_FALSE(o["settling_time_s"].is_null()) << o["output"];
  EXPECT_EQ(j["settling_band"]["absolute"]["eta"], 0.5);
  EXPECT_NEAR(j["settling_band"]["absolute"]["psi"].get<double>(), 2.0 * std::numbers::pi / 180.0, 1e-15);

  const fs::path cmp = fresh_dir("compare");
  const auto c = run("compare " + noisy + band + " --controllers lqr,pid --out " + cmp.string());
  ASSERT_EQ(c.status, 0) << c.out;
  const auto lqr = nlohmann::json::parse(slurp(cmp / "lqr" / "metrics.json"));
  EXPECT_EQ(lqr["outputs"], j["outputs"]);  // the same run, scored the same
  const auto pid = nlohmann::json::parse(slurp(cmp / "pid" / "metrics.json"));
  EXPECT_EQ(pid["outputs"][0]["settling_band"], 0.5);
  EXPECT_EQ(pid["definitions"], j["definitions"]);

  const auto bad = run("run " + noisy + " --set metrics.band.zeta=-1 --out " + fresh_dir("bad").string());
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("hover.toml: key 'metrics.band.zeta': must be > 0 (got -1)"), std::string::npos) << bad.out;
}

TEST(ScenarioPaths, ACopiedScenarioFindsItsVehicleAndVehicleOverrides) {
  const fs::path dir = fresh_dir("copy");
  // A scenario copied elsewhere with its vehicle beside it: "vehicle.toml" resolves from the file.
  fs::copy_file(source_path("vehicles/bluerov2-heavy.toml"), dir / "vehicle.toml");
  std::string text = slurp(source_path("scenarios/bluerov2-depth.toml"));
  const auto at = text.find("vehicle = ");
  text.replace(at, text.find('\n', at) - at, "vehicle = \"vehicle.toml\"");
  std::ofstream(dir / "mine.toml") << text;
  const auto r = run("run " + (dir / "mine.toml").string() + " --set duration=20 --no-plots --out " + (dir / "o").string());
  ASSERT_EQ(r.status, 0) << r.out;
  // --vehicle replaces it (relative to the working directory), e.g. with a missing file: exit 2.
  const auto v = run("run " + (dir / "mine.toml").string() + " --vehicle /nonexistent/v.toml --no-plots --out " +
                     (dir / "o2").string());
  EXPECT_EQ(v.status, 2);
  EXPECT_NE(v.out.find("/nonexistent/v.toml: no such file"), std::string::npos) << v.out;
  const auto ok = run("run " + (dir / "mine.toml").string() + " --vehicle " + source_path("vehicles/bluerov2-heavy.toml") +
                      " --set duration=20 --no-plots --out " + (dir / "o3").string());
  EXPECT_EQ(ok.status, 0) << ok.out;
}

TEST(PaperCommand, FindsItsScenariosByNameInAnyFolder) {
  const fs::path dir = fresh_dir("scenarios");
  for (const char* n : {"depth", "heading", "hover"}) {
    std::string text = slurp(source_path(std::string("scenarios/") + n + ".toml"));
    const auto at = text.find("vehicle = ");
    text.replace(at, text.find('\n', at) - at, "vehicle = \"" + source_path("vehicles/jiaolong.toml") + "\"");
    std::ofstream(dir / (std::string("my-") + n + ".toml")) << text;
  }
  std::ofstream(dir / "notes.toml") << "this is = not a scenario\n";
  const auto r = run("paper --scenarios " + dir.string() + " --set duration=40 --no-plots --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "hover" / "mpc" / "trajectory.csv"));
  fs::remove(dir / "my-heading.toml");
  const auto missing = run("paper --scenarios " + dir.string() + " --no-plots --out " + (dir / "out2").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.out.find("no scenario file with name = \"heading\""), std::string::npos) << missing.out;
}

}  // namespace
