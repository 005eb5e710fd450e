// Campaign sampling (distributions, grid, determinism), shards, percentiles and limit cycles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "uuvmpc/analysis/limit_cycle.hpp"
#include "uuvmpc/io/campaign_file.hpp"
#include "uuvmpc/io/campaign_report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/campaign.hpp"
#include "support/test_paths.hpp"

namespace uuvmpc {
namespace {

CampaignDefinition one_key(const std::string& distribution, long long runs, std::uint64_t seed = 7) {
  CampaignDefinition def;
  def.controllers = {"mpc"};
  def.runs = runs;
  def.seed = seed;
  def.vary.push_back({"x", "x", std::nullopt, io::parse_distribution(distribution)});
  def.validate();
  return def;
}

std::vector<double> draws(const CampaignDefinition& def) {
  std::vector<double> x;
  for (long long i = 0; i < def.total_runs(); ++i) x.push_back(*campaign_point(def, i).values[0].number());
  return x;
}

double mean(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double variance(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}

constexpr long long kN = 20000;

// Tolerances: 5 standard errors of the estimate (a false failure has probability ~6e-7).
TEST(CampaignSampling, UniformHasItsMomentsAndBounds) {
  const auto x = draws(one_key("uniform(0.5, 1.5)", kN));
  EXPECT_GE(*std::min_element(x.begin(), x.end()), 0.5);
  EXPECT_LT(*std::max_element(x.begin(), x.end()), 1.5);
  const double sd = 1.0 / std::sqrt(12.0);
  EXPECT_NEAR(mean(x), 1.0, 5 * sd / std::sqrt(kN));
  // Var of the sample variance of a uniform: (mu4 - sigma^4) / n with mu4 = 1/80 (width 1).
  EXPECT_NEAR(variance(x), 1.0 / 12.0, 5 * std::sqrt((1.0 / 80.0 - 1.0 / 144.0) / kN));
  // Both halves equally likely.
  const auto below = std::count_if(x.begin(), x.end(), [](double v) { return v < 1.0; });
  EXPECT_NEAR(static_cast<double>(below) / kN, 0.5, 5 * 0.5 / std::sqrt(kN));
}

TEST(CampaignSampling, NormalHasItsMeanAndSd) {
  const auto x = draws(one_key("normal(2.0, 0.3)", kN));
  EXPECT_NEAR(mean(x), 2.0, 5 * 0.3 / std::sqrt(kN));
  // Var of s^2 for a normal: 2 sigma^4 / (n - 1).
  EXPECT_NEAR(variance(x), 0.09, 5 * std::sqrt(2.0 / (kN - 1)) * 0.09);
  const auto within = std::count_if(x.begin(), x.end(), [](double v) { return std::abs(v - 2.0) < 0.3; });
  EXPECT_NEAR(static_cast<double>(within) / kN, 0.682689, 5 * std::sqrt(0.68 * 0.32 / kN));
}

TEST(CampaignSampling, TruncatedNormalStaysInItsBoundsWithTheTruncatedMean) {
  const double mu = 1.0, sd = 0.3, lo = 0.5, hi = 2.0;
  const auto x = draws(one_key("normal(1.0, 0.3, 0.5, 2.0)", kN));
  EXPECT_GE(*std::min_element(x.begin(), x.end()), lo);
  EXPECT_LE(*std::max_element(x.begin(), x.end()), hi);
  // Mean of the truncated normal: mu + sd (phi(a) - phi(b)) / (Phi(b) - Phi(a)).
  auto phi = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi); };
  const double a = (lo - mu) / sd, b = (hi - mu) / sd;
  const double Z = normal_probability(0.0, 1.0, a, b);
  const double expected = mu + sd * (phi(a) - phi(b)) / Z;
  EXPECT_GT(std::abs(expected - mu), 0.01);  // the truncation moves the mean measurably
  EXPECT_NEAR(mean(x), expected, 5 * sd / std::sqrt(kN));
}

TEST(CampaignSampling, IntegerAndChoiceAreUniformOverTheirValues) {
  const auto x = draws(one_key("integer(1, 6)", 6000));
  std::map<double, int> count;
  for (double v : x) count[v]++;
  ASSERT_EQ(count.size(), 6u);
  EXPECT_EQ(count.begin()->first, 1.0);
  EXPECT_EQ(count.rbegin()->first, 6.0);
  for (const auto& [v, n] : count) EXPECT_NEAR(n, 1000, 5 * std::sqrt(1000 * 5.0 / 6.0)) << v;

  const CampaignDefinition def = one_key("choice(3, 5, 8)", 3000);
  std::map<std::string, int> literal_count;
  for (long long i = 0; i < def.total_runs(); ++i) {
    const ParameterValue v = campaign_point(def, i).values[0];
    EXPECT_TRUE(std::holds_alternative<long long>(v.v));  // an integer key stays an integer
    literal_count[v.literal()]++;
  }
  ASSERT_EQ(literal_count.size(), 3u);
  for (const auto& [v, n] : literal_count) EXPECT_NEAR(n, 1000, 5 * std::sqrt(1000 * 2.0 / 3.0)) << v;
}

TEST(CampaignSampling, GridRunsEveryCombinationWithEverySample) {
  CampaignDefinition def;
  def.controllers = {"mpc"};
  def.runs = 5;
  def.seed = 3;
  def.vary.push_back({"a", "a", std::nullopt, io::parse_distribution("grid(0.25, 0.5)")});
  def.vary.push_back({"u", "u", std::nullopt, io::parse_distribution("uniform(0, 1)")});
  def.vary.push_back({"b", "b", std::nullopt, io::parse_distribution("grid(1, 2, 3)")});
  def.validate();
  ASSERT_EQ(def.grid_size(), 6);
  ASSERT_EQ(def.total_runs(), 30);
  std::set<std::tuple<long long, std::string, std::string>> seen;
  std::map<long long, std::set<std::string>> sampled;
  for (long long i = 0; i < def.total_runs(); ++i) {
    const RunPoint p = campaign_point(def, i);
    EXPECT_EQ(p.sample, i / 6);
    EXPECT_EQ(p.grid, i % 6);
    seen.emplace(p.sample, p.values[0].literal(), p.values[2].literal());
    sampled[p.sample].insert(p.values[1].literal());
  }
  EXPECT_EQ(seen.size(), 30u);  // 5 samples x 2 x 3, none twice
  for (const auto& [s, u] : sampled) EXPECT_EQ(u.size(), 1u) << "sample " << s << " has one value of u for every combination";
  EXPECT_EQ(sampled.size(), 5u);
}

TEST(CampaignSampling, ValuesDependOnlyOnSeedSampleAndKey) {
  CampaignDefinition def = one_key("uniform(0, 1)", 100, 11);
  const ParameterValue v42 = campaign_point(def, 42).values[0];
  // Another key beside it, and a larger campaign, change nothing of this key's values.
  def.vary.push_back({"other", "other", std::nullopt, io::parse_distribution("normal(0, 1)")});
  def.runs = 1000;
  EXPECT_EQ(campaign_point(def, 42).values[0], v42);
  // Another seed changes them.
  def.seed = 12;
  EXPECT_NE(campaign_point(def, 42).values[0], v42);
}

TEST(CampaignSampling, ShardsPartitionTheRuns) {
  for (long long total : {0LL, 1LL, 7LL, 100LL, 1001LL}) {
    for (long long n : {1LL, 2LL, 3LL, 4LL, 9LL, 150LL}) {
      long long next = 0;
      for (long long i = 1; i <= n; ++i) {
        const auto [first, end] = shard_range(total, {i, n});
        EXPECT_EQ(first, next) << total << " " << i << "/" << n;
        EXPECT_GE(end, first);
        EXPECT_LE(end - first, total / n + 1);
        next = end;
      }
      EXPECT_EQ(next, total);
    }
  }
  EXPECT_THROW((void)shard_range(10, {0, 4}), std::invalid_argument);
  EXPECT_THROW((void)shard_range(10, {5, 4}), std::invalid_argument);
}

TEST(CampaignSampling, LiteralsReadBackAsTheSameValue) {
  for (double x : {1.0, 0.1, 1e-20, 123456789.125, -2.5, 1e300}) {
    const ParameterValue back = io::parse_literal(float_literal(x));
    ASSERT_TRUE(std::holds_alternative<double>(back.v)) << float_literal(x);
    EXPECT_EQ(std::get<double>(back.v), x);
  }
  EXPECT_EQ(float_literal(1.0), "1.0");
  EXPECT_EQ(io::parse_literal("3").literal(), "3");
  EXPECT_EQ(io::parse_literal("\"hildreth\"").literal(), "\"hildreth\"");
  EXPECT_EQ(io::parse_literal("[0.1, 0, -2]").literal(), "[0.1, 0.0, -2.0]");
  EXPECT_EQ(io::parse_literal("true").literal(), "true");
}

TEST(CampaignSummary, PercentilesInterpolateBetweenOrderStatistics) {
  const std::vector<double> x = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(percentile_sorted(x, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile_sorted(x, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(percentile_sorted(x, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(percentile_sorted(x, 0.05), 1.15);  // h = 0.15
  EXPECT_DOUBLE_EQ(percentile_sorted({5.0}, 0.95), 5.0);
  EXPECT_THROW((void)percentile_sorted({}, 0.5), std::invalid_argument);
}

TEST(LimitCycle, ASustainedOscillationSwingsAndASettledResponseDoesNot) {
  std::vector<double> t, osc, settled;
  for (int k = 0; k <= 400; ++k) {
    t.push_back(0.1 * k);  // 40 s
    osc.push_back(1.0 + 0.05 * std::sin(2 * std::numbers::pi * t.back() / 10.0));  // 5 % amplitude, 10 s period
    settled.push_back(1.0 - std::exp(-t.back()));
  }
  // From 20 s: two periods, four half-waves outside the 2 % band (above, below, above, below),
  // three swings between them.
  EXPECT_EQ(band_swings(t, osc, 1.0, 0.02, 20.0), 3);
  EXPECT_EQ(band_swings(t, osc, 1.0, 0.02, 0.0), 7);
  EXPECT_TRUE(has_limit_cycle(t, osc, 1.0, 0.02, 20.0));
  EXPECT_FALSE(has_limit_cycle(t, osc, 1.0, 0.06, 20.0));  // inside a wider band
  EXPECT_EQ(band_swings(t, settled, 1.0, 0.02, 20.0), 0);
  EXPECT_EQ(band_swings(t, settled, 1.0, 0.02, 0.0), 0);  // leaves the band on one side only
}

// The runner on a short depth campaign: 1 and 2 threads give identical rows, and a row is what
// the same run gives alone.
TEST(CampaignRunner, ThreadCountsChangeNothing) {
  CampaignDefinition def;
  def.file = "in-test";
  def.scenario = test::source_path("scenarios/depth.toml");
  def.controllers = {"mpc", "pid"};
  def.runs = 6;
  def.seed = 5;
  def.set = {{"duration", {40.0}}};
  def.vary.push_back({"mpc.Nc", "mpc.Nc", std::nullopt, io::parse_distribution("choice(3, 5)")});
  def.vary.push_back({"disturbance.current[2]", "disturbance.current", 2, io::parse_distribution("uniform(-0.05, 0.05)")});
  def.base_arrays["disturbance.current"] = {0.0, 0.0, 0.0};
  def.validate();
  const ScenarioFactory factory = io::campaign_scenario_factory(def);
  CampaignOptions one, two;
  two.jobs = 2;
  const CampaignTable a = uuvmpc::run_campaign(def, factory, one);
  const CampaignTable b = uuvmpc::run_campaign(def, factory, two);
  ASSERT_EQ(a.rows.size(), 12u);
  EXPECT_EQ(io::campaign_csv(a), io::campaign_csv(b));
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    EXPECT_EQ(a.rows[i].run, static_cast<long long>(i / 2));
    EXPECT_EQ(a.rows[i].controller, def.controllers[i % 2]);
  }
  // Row 7 (run 3, pid) against the experiment run alone with the same overrides.
  const RunPoint p = campaign_point(def, 3);
  const Scenario sc = factory(run_overrides(def, p.values));
  EXPECT_EQ(sc.plant.disturbance.current.before[2], *p.values[1].number());
  const CampaignRow alone = campaign_row(run_experiment(sc, "pid"), sc.evaluated_outputs);
  EXPECT_EQ(alone.metrics, a.rows[7].metrics);
  EXPECT_EQ(alone.reasons, a.rows[7].reasons);
}

// A run whose values the factory refuses is a row with reason "rejected" and the message; a
// refusal of the first run's values stops the campaign instead.
TEST(CampaignRunner, RefusedValuesAreRejectedRowsAfterTheFirstRun) {
  CampaignDefinition def;
  def.scenario = test::source_path("scenarios/depth.toml");
  def.controllers = {"pid"};
  def.runs = 4;
  def.set = {{"duration", {30.0}}};
  def.vary.push_back({"duration", "duration", std::nullopt, io::parse_distribution("uniform(30, 31)")});
  const ScenarioFactory base = io::campaign_scenario_factory(def);
  int calls = 0;
  const ScenarioFactory refuse_third = [&](const std::vector<Override>& o) {
    if (++calls == 4) throw std::runtime_error("refused here");  // validation, runs 0, 1, then 2
    return base(o);
  };
  const CampaignTable t = uuvmpc::run_campaign(def, refuse_third, {});
  ASSERT_EQ(t.rows.size(), 4u);
  EXPECT_EQ(t.rows[2].reasons, std::vector<std::string>{kReasonRejected});
  EXPECT_EQ(t.rows[2].note, "refused here");
  EXPECT_FALSE(t.rows[2].metrics[0].has_value());
  EXPECT_TRUE(t.rows[3].metrics[0].has_value());
  const CampaignSummary s = summarise_campaign(t, def.controllers);
  ASSERT_EQ(s.controllers.size(), 1u);
  EXPECT_EQ(s.controllers[0].runs, 4u);
  EXPECT_GE(s.controllers[0].failed, 1u);
  EXPECT_NE(std::find(s.controllers[0].failures.begin(), s.controllers[0].failures.end(), 2u),
            s.controllers[0].failures.end());

  const ScenarioFactory refuse_all = [](const std::vector<Override>&) -> Scenario { throw std::runtime_error("no"); };
  EXPECT_THROW((void)uuvmpc::run_campaign(def, refuse_all, {}), std::runtime_error);
}

// The command of a row, read back as `uuvmpc run` reads it (scenario, controller, --set k=v
// with TOML values), runs the same experiment: the same metrics to the last bit.
TEST(CampaignRunner, ReproduceCommandRepeatsTheRow) {
  CampaignDefinition def;
  def.scenario = test::source_path("scenarios/depth.toml");
  def.controllers = {"lqr", "mpc"};
  def.runs = 3;
  def.seed = 9;
  def.set = {{"duration", {40.0}}, {"disturbance.current", {std::vector<double>{0.0, 0.0, 0.0}}}};
  def.vary.push_back({"mpc.Np", "mpc.Np", std::nullopt, io::parse_distribution("choice(30, 40)")});
  def.vary.push_back({"disturbance.current[0]", "disturbance.current", 0, io::parse_distribution("uniform(-0.1, 0.1)")});
  def.base_arrays["disturbance.current"] = {0.0, 0.0, 0.0};
  const CampaignTable t = uuvmpc::run_campaign(def, io::campaign_scenario_factory(def), {});
  for (const CampaignRow& row : t.rows) {
    const std::string cmd = io::reproduce_command(def, row);
    ASSERT_EQ(cmd.rfind("uuvmpc run " + def.scenario + " --controller " + row.controller, 0), 0u) << cmd;
    std::vector<Override> overrides;
    for (std::size_t p = cmd.find(" --set "); p != std::string::npos;) {
      const std::size_t next = cmd.find(" --set ", p + 1);
      std::string arg = cmd.substr(p + 7, next == std::string::npos ? std::string::npos : next - p - 7);
      if (arg.front() == '\'') arg = arg.substr(1, arg.size() - 2);
      const std::size_t eq = arg.find('=');
      overrides.emplace_back(arg.substr(0, eq), io::parse_literal(arg.substr(eq + 1)));
      p = next;
    }
    ASSERT_EQ(overrides.size(), 3u) << cmd;  // duration, the current (whole array), mpc.Np
    const Scenario sc = io::campaign_scenario_factory(def)(overrides);
    const CampaignRow again = campaign_row(run_experiment(sc, row.controller), sc.evaluated_outputs);
    EXPECT_EQ(again.metrics, row.metrics) << cmd;
  }
}

}  // namespace
}  // namespace uuvmpc
