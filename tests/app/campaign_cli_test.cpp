// `uuvmpc campaign`: thread counts and shards change no result, merge gives the unsharded files,
// the summary's statistics are those of runs.csv, and bad campaign files exit 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "uuvmpc/io/plots.hpp"
#include "support/cli.hpp"
#include "support/temp_files.hpp"
#include "support/test_names.hpp"
#include "support/test_paths.hpp"

namespace uuvmpc {
namespace {
namespace fs = std::filesystem;

const std::string kCampaign = test::source_path("tests/campaigns/small-depth.toml");
const char* const kFiles[] = {"runs.csv", "summary.md", "summary.json", "campaign.json"};

std::string out_dir(const std::string& name) {
  const fs::path dir = fs::path(test::write_temp(".keep", "")).parent_path() / name;
  fs::remove_all(dir);
  return dir.string();
}

std::string campaign(const std::string& args) {
  const test::CliRun r = test::run("campaign " + args);
  EXPECT_EQ(r.status, 0) << r.out;
  return r.out;
}

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  // runs.csv of this campaign has no quoted fields (numbers and plain words only).
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(test::read_file(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

TEST(CampaignCli, OneAndTwoJobsWriteIdenticalFiles) {
  const std::string a = out_dir("jobs1"), b = out_dir("jobs2");
  campaign(kCampaign + " --out " + a + " --jobs 1 --no-plots");
  campaign(kCampaign + " --out " + b + " --jobs 2 --no-plots");
  for (const char* f : kFiles) {
    const std::string x = test::read_file(a + "/" + f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_EQ(x, test::read_file(b + "/" + f)) << f;
  }
}

TEST(CampaignCli, ShardsMergedAreTheUnshardedRun) {
  const std::string whole = out_dir("whole");
  campaign(kCampaign + " --out " + whole + " --jobs 2 --no-plots");
  std::string dirs;
  for (int i = 1; i <= 3; ++i) {
    const std::string d = out_dir("shard" + std::to_string(i));
    campaign(kCampaign + " --out " + d + " --jobs 1 --no-plots --shard " + std::to_string(i) + "/3");
    dirs += " " + d;
  }
  const std::string merged = out_dir("merged");
  campaign("merge" + dirs + " --out " + merged + " --no-plots");
  for (const char* f : kFiles) EXPECT_EQ(test::read_file(whole + "/" + f), test::read_file(merged + "/" + f)) << f;
  // The shards hold 24 / 3 = 8 rows each, in run order.
  const auto rows = read_csv(dirs.substr(dirs.rfind(' ') + 1) + "/runs.csv");
  ASSERT_EQ(rows.size(), 1u + 8u);
  EXPECT_EQ(rows[1][0], "8");

  // A missing shard, and a shard given twice, are refused.
  const std::string first = dirs.substr(1, dirs.find(' ', 1) - 1);
  test::CliRun r = test::run("campaign merge " + first + " --out " + out_dir("bad1"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("shard 2/3 is missing"), std::string::npos) << r.out;
  r = test::run("campaign merge" + dirs + " " + first + " --out " + out_dir("bad2"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("both are shard 1/3"), std::string::npos) << r.out;
}

// Counts, percentiles and failures of summary.json recomputed from runs.csv.
TEST(CampaignCli, SummaryIsWhatRunsCsvSays) {
  const std::string dir = out_dir("summary");
  campaign(kCampaign + " --out " + dir + " --no-plots");
  const auto rows = read_csv(dir + "/runs.csv");
  const std::vector<std::string>& h = rows.front();
  ASSERT_EQ(rows.size(), 1u + 6u * 2u * 2u);  // samples x grid values x controllers
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(h.begin(), h.end(), name) - h.begin());
  };
  ASSERT_LT(col("zeta.settling_time_s"), h.size());
  // Grid: every sample has both sample times, the sampled values are the same for both.
  std::map<std::string, std::map<std::string, std::string>> by_sample;
  for (std::size_t i = 1; i < rows.size(); ++i) by_sample[rows[i][col("sample")]][rows[i][col("sample_time")]] = rows[i][col("mpc.Nc")];
  ASSERT_EQ(by_sample.size(), 6u);
  for (const auto& [s, g] : by_sample) {
    ASSERT_EQ(g.size(), 2u) << s;
    EXPECT_EQ(g.begin()->second, g.rbegin()->second) << s;
  }

  const nlohmann::json j = nlohmann::json::parse(test::read_file(dir + "/summary.json"));
  ASSERT_EQ(j["controllers"].size(), 2u);
  for (const auto& c : j["controllers"]) {
    const std::string name = c["controller"];
    std::vector<std::size_t> mine;
    for (std::size_t i = 1; i < rows.size(); ++i) {
      if (rows[i][col("controller")] == name) mine.push_back(i);
    }
    EXPECT_EQ(c["runs"], mine.size());
    std::size_t failed = 0;
    for (std::size_t i : mine) failed += rows[i][col("outcome")] == "failed" ? 1 : 0;
    EXPECT_EQ(c["failed"], failed);
    EXPECT_EQ(c["failures"].size(), failed);
    std::size_t checked = 0;
    for (std::size_t k = col("reasons") + 1; k + 1 < h.size(); ++k) {
      std::vector<double> v;
      for (std::size_t i : mine) {
        if (!rows[i][k].empty()) v.push_back(std::stod(rows[i][k]));
      }
      if (v.empty()) {
        EXPECT_FALSE(c["metrics"].contains(h[k])) << h[k];
        continue;
      }
      std::sort(v.begin(), v.end());
      // Type 7: h = (n - 1) p, linear between the order statistics around it.
      auto pct = [&](double p) {
        const double x = (static_cast<double>(v.size()) - 1) * p;
        const auto lo = static_cast<std::size_t>(x);
        const std::size_t hi = std::min(lo + 1, v.size() - 1);
        return v[lo] + (x - static_cast<double>(lo)) * (v[hi] - v[lo]);
      };
      const auto& m = c["metrics"][h[k]];
      const double tol = 1e-12 * std::max(1.0, std::abs(v.back()));
      EXPECT_EQ(m["n"], v.size()) << h[k];
      EXPECT_NEAR(m["p5"].get<double>(), pct(0.05), tol) << h[k];
      EXPECT_NEAR(m["p50"].get<double>(), pct(0.5), tol) << h[k];
      EXPECT_NEAR(m["p95"].get<double>(), pct(0.95), tol) << h[k];
      EXPECT_EQ(m["max"].get<double>(), v.back()) << h[k];
      ++checked;
    }
    EXPECT_GT(checked, 20u);
  }
}

struct BadCampaign {
  std::string name, text;
  std::vector<std::string> expected;  // substrings of the one-line message
};

const std::string kScenario = "scenario = \"" + test::source_path("scenarios/depth.toml") + "\"\n";
const std::string kHead = kScenario + "controllers = [\"mpc\"]\nruns = 3\nseed = 1\n";

// Settling bands in a campaign: a depth step with 0.05 m depth noise. In +-2 % of the 1 m step no run
// settles; with metrics.band.zeta = 0.1 m (in [set] or as a grid of [vary]) every run does. An
// absolute band of 0.02 m is the relative default on this step, to the last bit.
TEST(CampaignCli, TheScenariosBandDecidesNotSettled) {
  const std::string head = kScenario +
                           "controllers = [\"mpc\"]\nruns = 3\nseed = 3\n[set]\nduration = 60.0\n"
                           "\"disturbance.noise_std\" = [0.2, 0.2, 0.05, 0.5]\n";
  const std::string seeds = "[vary]\n\"disturbance.seed\" = \"integer(1, 1000)\"\n";
  auto run = [&](const std::string& name, const std::string& text) {
    const std::string dir = out_dir(name);
    campaign(test::write_temp(name + ".toml", text) + " --out " + dir + " --no-plots --jobs 1");
    return dir;
  };
  const std::string relative = run("relative", head + seeds);
  const std::string set = run("set", head + "\"metrics.band.zeta\" = 0.1\n" + seeds);
  const std::string grid = run("grid", head + seeds + "\"metrics.band.zeta\" = \"grid(0.02, 0.1)\"\n");

  auto column = [](const std::vector<std::vector<std::string>>& rows, const std::string& name) {
    return static_cast<std::size_t>(std::find(rows[0].begin(), rows[0].end(), name) - rows[0].begin());
  };
  const auto r = read_csv(relative + "/runs.csv"), s = read_csv(set + "/runs.csv"), g = read_csv(grid + "/runs.csv");
  ASSERT_EQ(r.size(), 1u + 3u);
  ASSERT_EQ(s.size(), 1u + 3u);
  ASSERT_EQ(g.size(), 1u + 6u);
  for (std::size_t i = 1; i < r.size(); ++i) {
    EXPECT_EQ(r[i][column(r, "reasons")], "not_settled") << i;
    EXPECT_EQ(r[i][column(r, "zeta.settling_band")], "0.02") << i;
    EXPECT_EQ(s[i][column(s, "outcome")], "ok") << i;
    EXPECT_EQ(s[i][column(s, "zeta.settling_band")], "0.1") << i;
    EXPECT_FALSE(s[i][column(s, "zeta.settling_time_s")].empty()) << i;
    // The grid: sample i - 1 with 0.02 m (row 2i - 1) and 0.1 m (row 2i).
    const auto& tight = g[2 * i - 1];
    const auto& wide = g[2 * i];
    EXPECT_EQ(tight[column(g, "metrics.band.zeta")], "0.02");
    EXPECT_EQ(tight[column(g, "reasons")], "not_settled");
    EXPECT_EQ(wide[column(g, "outcome")], "ok");
    // The same metrics as the relative band's run and the [set] run, column by column.
    for (std::size_t c = column(g, "reasons") + 1; c + 1 < g[0].size(); ++c) {
      EXPECT_EQ(tight[c], r[i][column(r, g[0][c])]) << g[0][c];
      EXPECT_EQ(wide[c], s[i][column(s, g[0][c])]) << g[0][c];
    }
  }
  const nlohmann::json rj = nlohmann::json::parse(test::read_file(relative + "/summary.json"));
  const nlohmann::json sj = nlohmann::json::parse(test::read_file(set + "/summary.json"));
  EXPECT_EQ(rj["controllers"][0]["reasons"]["not_settled"], 3);
  EXPECT_EQ(sj["controllers"][0]["failed"], 0);
  EXPECT_EQ(sj["controllers"][0]["metrics"]["zeta.settling_time_s"]["n"], 3);
  EXPECT_NE(test::read_file(set + "/summary.md").find("`metrics.band`"), std::string::npos);
}

class CampaignBadFile : public ::testing::TestWithParam<BadCampaign> {};

TEST_P(CampaignBadFile, ExitsTwoNamingFileKeyAndWhatIsAllowed) {
  const std::string path = test::write_temp("bad.toml", GetParam().text);
  const std::string out = out_dir("out");
  const test::CliRun r = test::run("campaign " + path + " --out " + out + " --no-plots");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(path), std::string::npos) << r.out;
  for (const std::string& s : GetParam().expected) EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_FALSE(fs::exists(out + "/runs.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    Files, CampaignBadFile,
    ::testing::Values(
        BadCampaign{"unknown_distribution", kHead + "[vary]\n\"mpc.Np\" = \"unifrom(1, 2)\"\n",
                    {"'vary.mpc.Np'", "did you mean 'uniform'", "normal(mean, sd, lo, hi)"}},
        BadCampaign{"uniform_lo_not_below_hi", kHead + "[vary]\nduration = \"uniform(2, 1)\"\n",
                    {"'vary.duration'", "lo < hi"}},
        BadCampaign{"normal_sd_zero", kHead + "[vary]\nduration = \"normal(60, 0)\"\n", {"'vary.duration'", "sd > 0"}},
        BadCampaign{"normal_three_arguments", kHead + "[vary]\nduration = \"normal(60, 1, 50)\"\n",
                    {"'vary.duration'", "normal(mean, sd) or normal(mean, sd, lo, hi)"}},
        BadCampaign{"truncation_without_mass", kHead + "[vary]\nduration = \"normal(60, 1, 100, 200)\"\n",
                    {"'vary.duration'", "0.1 %"}},
        BadCampaign{"vary_not_a_string", kHead + "[vary]\nduration = 60\n", {"'vary.duration'", "[set]"}},
        BadCampaign{"missing_runs", kScenario + "controllers = [\"mpc\"]\nseed = 1\n", {"'runs'", "integer"}},
        BadCampaign{"zero_runs", kScenario + "controllers = [\"mpc\"]\nruns = 0\nseed = 1\n", {"'runs'", "[1, 100000000]"}},
        BadCampaign{"unknown_controller", kScenario + "controllers = [\"mpc\", \"mcp\"]\nruns = 3\nseed = 1\n",
                    {"key 'controllers[1]': must be one of mpc, pid, fuzzy-pid, lqr, nmpc (got \"mcp\")"}},
        BadCampaign{"missing_controllers", kScenario + "runs = 3\nseed = 1\n",
                    {"key 'controllers': is required (a non-empty array of strings among mpc, pid, fuzzy-pid, lqr, nmpc)"}},
        BadCampaign{"unknown_top_key", kHead + "sed = 3\n", {"unknown key 'sed'"}},
        BadCampaign{"unknown_scenario_key", kHead + "[vary]\n\"mpc.Npp\" = \"choice(10, 20)\"\n",
                    {"'vary.mpc.Npp'", "did you mean 'Np'"}},
        BadCampaign{"value_out_of_range", kHead + "[vary]\n\"mpc.Np\" = \"grid(10, 401)\"\n",
                    {"'vary.mpc.Np'", "[0, 400]"}},
        BadCampaign{"float_for_integer_key", kHead + "[vary]\n\"mpc.Np\" = \"uniform(10, 20)\"\n",
                    {"'vary.mpc.Np'", "integer"}},
        BadCampaign{"controller_refuses", kHead + "[vary]\n\"mpc.Nc\" = \"grid(5, 500)\"\n", {"'vary.mpc.Nc'"}},
        BadCampaign{"index_without_array", kHead + "[vary]\n\"disturbance.current[0]\" = \"uniform(0, 1)\"\n",
                    {"'vary.disturbance.current[0]'", "[set]"}},
        BadCampaign{"index_outside_array",
                    kHead + "[set]\n\"disturbance.current\" = [0.0, 0.0, 0.0]\n[vary]\n\"disturbance.current[3]\" = \"uniform(0, 1)\"\n",
                    {"'vary.disturbance.current[3]'", "3 elements"}},
        BadCampaign{"missing_scenario_file", "scenario = \"nowhere.toml\"\ncontrollers = [\"mpc\"]\nruns = 3\nseed = 1\n",
                    {"key 'scenario': ", "nowhere.toml: no such file"}},
        BadCampaign{"band_not_positive", kHead + "[vary]\n\"metrics.band.zeta\" = \"grid(0.1, -1)\"\n",
                    {"'vary.metrics.band.zeta'", "must be > 0 (got -1)"}},
        BadCampaign{"band_zero_in_set", kHead + "[set]\n\"metrics.band.zeta\" = 0.0\n",
                    {"'set.metrics.band.zeta'", "must be > 0 (got 0)"}},
        BadCampaign{"band_unknown_output", kHead + "[set]\n\"metrics.band.depth\" = 0.1\n",
                    {"unknown key 'metrics.band.depth'", "zeta"}},
        BadCampaign{"syntax_error", kHead + "[vary\n", {"TOML syntax error"}}),
    [](const ::testing::TestParamInfo<BadCampaign>& p) { return test::test_name(p.param.name); });

// Figures as a person reads them: a metric against a random seed is not drawn,
// a varied quantity is; the CDF is written. (The legend placement, the per-controller colours of
// io/plots.hpp and the CDF's "n of N runs" legend are in the gnuplot scripts.)
TEST(CampaignCli, NoFigureAgainstASeed) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  std::string text = test::read_file(kCampaign);
  const std::string from = "scenario = \"../../", to = "scenario = \"" + test::source_path("") + "/";
  text.replace(text.find(from), from.size(), to);
  text += "\"disturbance.seed\" = \"integer(1, 1000)\"\n";
  const std::string dir = out_dir("campaign-seed-figures");
  campaign(test::write_temp("seed-figures.toml", text) + " --out " + dir + " --jobs 2");
  EXPECT_TRUE(fs::exists(fs::path(dir) / "cdf.png"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "vs-disturbance_current_2_.png"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "vs-disturbance_seed.png"));
}

TEST(Figures, EachControllerKeepsItsColour) {
  EXPECT_EQ(io::controller_colour("mpc", 0), io::controller_colour("mpc", 3));
  EXPECT_EQ(io::controller_colour("mpc", 2), io::controller_colour("mpc (2 of 16 runs; 14 missing)", 0));
  EXPECT_NE(io::controller_colour("pid", 0), io::controller_colour("fuzzy-pid", 0));
  EXPECT_NE(io::controller_colour("mpc", 0), io::controller_colour("lqr", 0));
  EXPECT_NE(io::controller_colour("pidx", 0), io::controller_colour("pid", 0));  // a name, not a prefix
}

TEST(CampaignCli, BadOptionsExitTwo) {
  for (const std::string args : {"--shard 0/3", "--shard 4/3", "--shard 1", "--shard a/b", "--jobs 0"}) {
    const test::CliRun r = test::run("campaign " + kCampaign + " --out " + out_dir("o") + " " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
  }
  const test::CliRun r = test::run("campaign --out " + out_dir("o"));
  EXPECT_EQ(r.status, 2) << r.out;
}

}  // namespace
}  // namespace uuvmpc
