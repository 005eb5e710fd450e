// The controller name `nmpc` on the command line: `run --controller nmpc` is byte for byte `run
// --controller mpc --set mpc.formulation="rti"` (trajectory and recorded settings), `compare
// --controllers mpc,nmpc` runs both formulations on the same plant, and a misspelt name is
// refused with exit 2 and the list of the allowed ones.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"

namespace {

namespace fs = std::filesystem;
using uuvmpc::test::run;
using uuvmpc::test::source_path;

fs::path fresh_dir(const std::string& name) { return uuvmpc::test::fresh_dir("uuvmpc-nmpc-cli-test", name); }
std::string slurp(const fs::path& p) { return uuvmpc::test::read_file(p.string()); }

TEST(NmpcCommandLine, RunIsTheMpcWithFormulationRtiByteForByte) {
  const std::string sc = source_path("scenarios/hover-current.toml") + " --set duration=60 --no-plots --out ";
  const fs::path nmpc = fresh_dir("nmpc"), rti = fresh_dir("rti"), lpv = fresh_dir("lpv");
  const auto a = run("run " + sc + nmpc.string() + " --controller nmpc");
  ASSERT_EQ(a.status, 0) << a.out;
  EXPECT_NE(a.out.find("hover-current with nmpc"), std::string::npos) << a.out;
  const auto b = run("run " + sc + rti.string() + " --controller mpc --set 'mpc.formulation=\"rti\"'");
  ASSERT_EQ(b.status, 0) << b.out;
  const auto c = run("run " + sc + lpv.string() + " --controller mpc");
  ASSERT_EQ(c.status, 0) << c.out;
  const std::string csv = slurp(nmpc / "trajectory.csv");
  ASSERT_GT(csv.size(), 1000u);
  EXPECT_EQ(csv, slurp(rti / "trajectory.csv"));
  EXPECT_NE(csv, slurp(lpv / "trajectory.csv"));  // the formulation is forced, not the default's
  const auto ja = nlohmann::json::parse(slurp(nmpc / "metrics.json"));
  const auto jb = nlohmann::json::parse(slurp(rti / "metrics.json"));
  EXPECT_EQ(ja["controller"], "nmpc");
  EXPECT_EQ(ja["settings"], jb["settings"]);
  EXPECT_EQ(ja["settings"]["mpc"]["formulation"], "rti");
  EXPECT_EQ(nlohmann::json::parse(slurp(lpv / "metrics.json"))["settings"]["mpc"]["formulation"], "lpv");
  EXPECT_EQ(ja["tracking"], jb["tracking"]);
}

TEST(NmpcCommandLine, CompareRunsBothFormulationsOnTheSamePlant) {
  const fs::path dir = fresh_dir("compare");
  const auto r = run("compare " + source_path("scenarios/depth.toml") + " --controllers mpc,nmpc --no-plots --out " +
                     dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("| mpc |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| nmpc |"), std::string::npos) << r.out;
  const auto cmp = nlohmann::json::parse(slurp(dir / "comparison.json"));
  EXPECT_EQ(cmp["controllers"], nlohmann::json({"mpc", "nmpc"}));
  EXPECT_EQ(cmp["runs"]["mpc"]["settings"]["mpc"]["formulation"], "lpv");
  EXPECT_EQ(cmp["runs"]["nmpc"]["settings"]["mpc"]["formulation"], "rti");
  EXPECT_EQ(cmp["runs"]["mpc"]["settings"]["plant"], cmp["runs"]["nmpc"]["settings"]["plant"]);
  EXPECT_EQ(cmp["runs"]["mpc"]["settings"]["estimator"], cmp["runs"]["nmpc"]["settings"]["estimator"]);
}

TEST(NmpcCommandLine, AnUnknownNameListsTheAllowedOnes) {
  const std::string sc = source_path("scenarios/depth.toml") + " --no-plots --out " + fresh_dir("bad").string();
  const auto r = run("run " + sc + " --controller nmcp");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("nmcp not in {mpc,pid,fuzzy-pid,lqr,nmpc}"), std::string::npos) << r.out;
  const auto c = run("compare " + sc + " --controllers mpc,nmcp");
  EXPECT_EQ(c.status, 2) << c.out;
  EXPECT_NE(c.out.find("unknown controller 'nmcp' (allowed: mpc, pid, fuzzy-pid, lqr, nmpc)"), std::string::npos)
      << c.out;
  const auto f = run("run " + sc + " --set 'controller=\"nmcp\"'");
  EXPECT_EQ(f.status, 2) << f.out;
  EXPECT_NE(f.out.find("key 'controller': must be one of mpc, pid, fuzzy-pid, lqr, nmpc (got \"nmcp\")"),
            std::string::npos)
      << f.out;
}

}  // namespace
