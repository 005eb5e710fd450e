// The shipped campaigns as they are, run whole with `uuvmpc campaign`: what docs/results.md says of
// them holds (campaigns/robust-jiaolong.toml: MPC and LQR fail no run, the MPC settles sooner at
// p50 and p95; campaigns/navigation-jiaolong.toml: the MPC fails no run and has the lowest p95
// IAE of the three controllers on every axis), and its tables are the rows the binary
// prints today.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"

namespace uuvmpc {
namespace {
namespace fs = std::filesystem;

struct CampaignOutput {
  nlohmann::json summary;
  std::string summary_md;
};

CampaignOutput run_campaign(const std::string& name) {
  const fs::path dir = fs::path(test::write_temp(".keep", "")).parent_path() / ("shipped-" + name);
  fs::remove_all(dir);
  const test::CliRun r = test::run("campaign " + test::source_path("campaigns/" + name + ".toml") + " --out " +
                                   dir.string() + " --no-plots --jobs 2");
  EXPECT_EQ(r.status, 0) << r.out;
  return {nlohmann::json::parse(test::read_file((dir / "summary.json").string())),
          test::read_file((dir / "summary.md").string())};
}

const nlohmann::json& controller(const nlohmann::json& summary, const std::string& name) {
  for (const auto& c : summary["controllers"]) {
    if (c["controller"] == name) return c;
  }
  ADD_FAILURE() << "no controller " << name;
  static const nlohmann::json none = nlohmann::json::object();
  return none;
}

double p(const nlohmann::json& c, const std::string& metric, const char* which) {
  return c["metrics"][metric][which].get<double>();
}

// Every controller row of summary.md's first table ("| mpc | 500 | ...") is in docs/results.md.
void expect_results_doc_has_rows(const std::string& summary_md, const std::string& campaign) {
  const std::string results = test::read_file(test::source_path("docs/results.md"));
  ASSERT_FALSE(results.empty()) << "docs/results.md is missing";
  std::istringstream in(summary_md);
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    for (const char* c : {"| mpc |", "| lqr |", "| pid |"}) {
      if (line.rfind(c, 0) == 0 && rows < 3) {
        ++rows;
        EXPECT_NE(results.find(line), std::string::npos)
            << "docs/results.md's " << campaign << " table differs from what `uuvmpc campaign` prints:\n"
            << line;
      }
    }
  }
  EXPECT_EQ(rows, 3);
}

TEST(ShippedCampaigns, RobustJiaolongMpcFailsNoRunAndSettlesSoonerThanTheLqr) {
  const CampaignOutput out = run_campaign("robust-jiaolong");
  const auto& mpc = controller(out.summary, "mpc");
  const auto& lqr = controller(out.summary, "lqr");
  EXPECT_EQ(mpc["runs"], 500);
  EXPECT_EQ(mpc["failed"], 0);
  EXPECT_EQ(lqr["failed"], 0);
  for (const char* q : {"p50", "p95"}) {
    EXPECT_LT(p(mpc, "zeta.settling_time_s", q), p(lqr, "zeta.settling_time_s", q)) << q;
  }
  expect_results_doc_has_rows(out.summary_md, "robust-jiaolong");
}

TEST(ShippedCampaigns, NavigationJiaolongMpcFailsNoRunAndHasTheLowestIaeOnEveryAxis) {
  const CampaignOutput out = run_campaign("navigation-jiaolong");
  const auto& mpc = controller(out.summary, "mpc");
  EXPECT_EQ(mpc["runs"], 500);
  EXPECT_EQ(mpc["failed"], 0);
  for (const char* o : {"xi", "eta", "zeta", "psi"}) {
    const std::string iae = std::string(o) + ".iae";
    for (const char* other : {"lqr", "pid"}) {
      EXPECT_LT(p(mpc, iae, "p95"), p(controller(out.summary, other), iae, "p95")) << o << " against " << other;
    }
  }
  expect_results_doc_has_rows(out.summary_md, "navigation-jiaolong");
}

}  // namespace
}  // namespace uuvmpc
