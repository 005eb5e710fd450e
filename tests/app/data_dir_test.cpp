// Where the command line finds its data (app/data_dir.cpp): $UUVMPC_DATA_DIR, else
// <its directory>/../share/uuvmpc; never a path compiled into the binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/cli.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const std::filesystem::path& p) { return uuvmpc::test::read_file(p.string()); }

/// Replaces the (unique) line `duration = ...` of a scenario file.
void set_duration(const fs::path& scenario, double seconds) {
  std::string text = slurp(scenario);
  const auto at = text.find("\nduration = ");
  ASSERT_NE(at, std::string::npos) << scenario;
  const auto end = text.find('\n', at + 1);
  text.replace(at + 1, end - at - 1, "duration = " + std::to_string(seconds));
  std::ofstream(scenario) << text;
}

/// Time of the last row of a trajectory.csv.
double last_time(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return std::stod(last.substr(0, last.find(',')));
}

TEST(DataDir, BuildTreeMirrorsTheInstallLayout) {
  // bin/uuvmpc beside share/uuvmpc, as in an install prefix.
  const fs::path cli = UUVMPC_CLI_PATH;
  EXPECT_EQ(cli.parent_path().filename(), "bin");
  EXPECT_TRUE(fs::exists(cli.parent_path() / ".." / "share" / "uuvmpc" / "scenarios" / "depth.toml"));
  EXPECT_TRUE(fs::exists(cli.parent_path() / ".." / "share" / "uuvmpc" / "vehicles" / "jiaolong.toml"));
}

TEST(DataDir, PaperReadsTheScenariosOfUuvmpcDataDir) {
  const fs::path dir = fs::temp_directory_path() / "uuvmpc-data-dir-test";
  fs::remove_all(dir);
  fs::create_directories(dir / "data");
  fs::copy(uuvmpc::test::source_path("vehicles"), dir / "data" / "vehicles", fs::copy_options::recursive);
  fs::copy(uuvmpc::test::source_path("scenarios"), dir / "data" / "scenarios", fs::copy_options::recursive);
  // Shorter runs than the source tree's (120 s): the output shows which files were read.
  set_duration(dir / "data" / "scenarios" / "depth.toml", 31.5);
  set_duration(dir / "data" / "scenarios" / "heading.toml", 30.0);
  set_duration(dir / "data" / "scenarios" / "hover.toml", 30.0);
  const auto r = uuvmpc::test::run("paper --no-plots --out " + (dir / "out").string(),
                                   "UUVMPC_DATA_DIR=" + (dir / "data").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_DOUBLE_EQ(last_time(dir / "out" / "depth" / "mpc" / "trajectory.csv"), 31.5);
  EXPECT_DOUBLE_EQ(last_time(dir / "out" / "hover" / "lqr" / "trajectory.csv"), 30.0);
  fs::remove_all(dir);
}

TEST(DataDir, UuvmpcDataDirThatIsNoDirectoryExitsWith2) {
  const auto r = uuvmpc::test::run("paper --no-plots --out /nonexistent/out", "UUVMPC_DATA_DIR=/nonexistent");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("UUVMPC_DATA_DIR='/nonexistent' is not a directory"), std::string::npos) << r.out;
}

TEST(DataDir, BinaryWithoutShareBesideItSaysWhereItLookedAndExitsWith2) {
  // A copy of the binary in a folder with no ../share/uuvmpc: no fallback to the source tree.
  const fs::path dir = fs::weakly_canonical(fs::temp_directory_path()) / "uuvmpc-data-dir-missing-test";
  fs::remove_all(dir);
  fs::create_directories(dir / "bin");
  fs::copy_file(UUVMPC_CLI_PATH, dir / "bin" / "uuvmpc");
  const auto r = uuvmpc::test::run("paper --no-plots --out " + (dir / "out").string(), "env -u UUVMPC_DATA_DIR",
                                   (dir / "bin" / "uuvmpc").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("looked in " + (dir / "share" / "uuvmpc").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("set UUVMPC_DATA_DIR"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

}  // namespace
