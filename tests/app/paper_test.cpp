// `uuvmpc run` and `uuvmpc paper` end to end, and the results table of docs/results.md is what
// `uuvmpc paper` prints today.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"

namespace {

std::string slurp(const std::filesystem::path& p) { return uuvmpc::test::read_file(p.string()); }

TEST(PaperCommand, DocsResultsTableIsWhatPaperPrintsToday) {
  const auto dir = std::filesystem::temp_directory_path() / "uuvmpc-paper-test";
  std::filesystem::remove_all(dir);
  const auto r = uuvmpc::test::run("paper --no-plots --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string tables = slurp(dir / "tables.md");
  ASSERT_FALSE(tables.empty());
  EXPECT_NE(r.out.find(tables), std::string::npos);  // printed as written
  EXPECT_TRUE(std::filesystem::exists(dir / "report.md"));
  EXPECT_TRUE(std::filesystem::exists(dir / "hover" / "lqr" / "trajectory.csv"));
  const std::string results = slurp(uuvmpc::test::source_path("docs/results.md"));
  ASSERT_FALSE(results.empty()) << "docs/results.md is missing";
  EXPECT_NE(results.find(tables), std::string::npos)
      << "docs/results.md's results table differs from `uuvmpc paper`; run scripts/update-results.sh";
}

TEST(RunCommand, WritesTrajectoryWithReferencesAndMetrics) {
  const auto dir = std::filesystem::temp_directory_path() / "uuvmpc-run-test";
  std::filesystem::remove_all(dir);
  const auto r = uuvmpc::test::run("run " + uuvmpc::test::source_path("scenarios/depth.toml") +
                                   " --controller pid --no-plots --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("depth with pid"), std::string::npos) << r.out;
  std::ifstream csv(dir / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,u,v,w,r,xi,eta,zeta,psi,Tx,Ty,Tz,Mz,ref_xi,ref_eta,ref_zeta,ref_psi,sensor_fault,p,q,phi,theta,est_err_u,est_err_v,est_err_w,est_err_r,est_err_xi,est_err_eta,est_err_zeta,est_err_psi");
  const auto j = nlohmann::json::parse(slurp(dir / "metrics.json"));
  EXPECT_EQ(j["controller"], "pid");
  EXPECT_EQ(j["outputs"][0]["output"], "zeta");
  EXPECT_LT(j["outputs"][0]["steady_state_error_pct"].get<double>(), 1.0);
  EXPECT_EQ(j["thrust"]["Tz"]["limit_violations"], 0);
  ASSERT_TRUE(j.contains("warnings")) << "metrics.json must carry a warnings array";
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"].dump();
  EXPECT_EQ(r.out.find("WARNING"), std::string::npos) << r.out;
}

TEST(RunCommand, BadScenarioExitsWith2) {
  const auto r = uuvmpc::test::run("run /nonexistent/scenario.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("/nonexistent/scenario.toml: no such file"), std::string::npos) << r.out;
}

}  // namespace

namespace {

TEST(RunCommand, DrawsFiguresWithGnuplotAndSkipsThemWithANoteWithout) {
  const auto dir = std::filesystem::temp_directory_path() / "uuvmpc-run-figures-test";
  std::filesystem::remove_all(dir);
  const std::string args = "run " + uuvmpc::test::source_path("scenarios/heading.toml") + " --out ";
  // bootstrap.sh installs gnuplot, so the figures are drawn.
  const auto with = uuvmpc::test::run(args + (dir / "with").string());
  ASSERT_EQ(with.status, 0) << with.out;
  EXPECT_GT(std::filesystem::file_size(dir / "with" / "outputs.png"), 1000u);
  EXPECT_GT(std::filesystem::file_size(dir / "with" / "thrust.png"), 1000u);
  // Without gnuplot on the PATH: same data, a note, and success.
  const auto without = uuvmpc::test::run(args + (dir / "without").string(), "PATH=/nonexistent");
  EXPECT_EQ(without.status, 0) << without.out;
  EXPECT_NE(without.out.find("figures: skipped, gnuplot is not installed"), std::string::npos) << without.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "without" / "trajectory.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "without" / "outputs.png"));
}

TEST(MainCommand, PaperScriptRunsTheBinaryTheBuildMakes) {
  // scripts/paper.sh is the README's main command; it must name the CLI the build produces.
  std::ifstream in(uuvmpc::test::source_path("scripts/paper.sh"));
  const std::string script{std::istreambuf_iterator<char>(in), {}};
  const std::string cli = UUVMPC_CLI_PATH;
  if (cli.find("build/default/") == std::string::npos) GTEST_SKIP() << "not the default preset's build";
  const std::string relative = cli.substr(cli.find("build/default/"));
  EXPECT_NE(script.find(relative + " paper"), std::string::npos) << relative;
}

}  // namespace
