// The scenario's absolute settling band ([metrics] band = {xi = .., eta = .., zeta = .., psi_deg = ..}):
// read strictly, used by every step the run scores (last steps, legs), by the campaign's
// failure criterion and limit-cycle detection, by the figures' time axis, and stated in
// metrics.json and the definitions. Outputs without one keep the relative default.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "support/synthetic_run.hpp"
#include "support/temp_files.hpp"
#include "support/scenario_error.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/analysis/limit_cycle.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/campaign.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// scenarios/depth.toml with `band` in its [metrics] table, written beside the test.
std::string depth_with_band(const std::string& band) {
  std::string s = test::read_file(test::source_path("scenarios/depth.toml"));
  const std::string from = "vehicle = \"../", to = "vehicle = \"" + test::source_path("") + "/";
  s.replace(s.find(from), from.size(), to);
  return test::write_temp("scenario.toml", s + "band = " + band + "\n");
}

TEST(SettlingBand, ReadInMetresAndDegreesForTheOutputsItNames) {
  const Scenario plain = io::load_scenario(test::source_path("scenarios/depth.toml"));
  for (const auto& b : plain.settling_band) EXPECT_FALSE(b.has_value());

  const std::string path = depth_with_band("{zeta = 0.03, psi_deg = 0.5}");
  const Scenario sc = io::load_scenario(path);
  EXPECT_FALSE(sc.settling_band[0].has_value());
  EXPECT_FALSE(sc.settling_band[1].has_value());
  EXPECT_EQ(sc.settling_band[2], 0.03);
  ASSERT_TRUE(sc.settling_band[3].has_value());
  EXPECT_DOUBLE_EQ(*sc.settling_band[3], 0.5 * kDeg);

  // A dotted override (--set, a campaign's [set] and [vary]) changes one key of the file's
  // inline table and keeps the others; on a file without a band it makes the table.
  toml::table o;
  o.insert("metrics.band.zeta", 0.05);
  o.insert("metrics.band.xi", 1);  // an integer is a number
  const Scenario over = io::load_scenario(path, o);
  EXPECT_EQ(over.settling_band[0], 1.0);
  EXPECT_EQ(over.settling_band[2], 0.05);
  EXPECT_DOUBLE_EQ(over.settling_band[3].value_or(0.0), 0.5 * kDeg);
  const Scenario made = io::load_scenario(test::source_path("scenarios/depth.toml"), o);
  EXPECT_EQ(made.settling_band[2], 0.05);
  EXPECT_FALSE(made.settling_band[3].has_value());
}

TEST(SettlingBand, BadValuesAndUnknownKeysAreRefusedNamingFileAndKey) {
  const std::string path = depth_with_band("{zeta = 0.03}");
  auto with = [&](const std::string& key, auto value) {
    toml::table o;
    o.insert(key, value);
    return test::scenario_error(path, o);
  };
  EXPECT_EQ(with("metrics.band.zeta", -1.0), path + ": key 'metrics.band.zeta': must be > 0 (got -1)");
  EXPECT_EQ(with("metrics.band.xi", 0.0), path + ": key 'metrics.band.xi': must be > 0 (got 0)");
  EXPECT_EQ(with("metrics.band.psi_deg", std::nan("")), path + ": key 'metrics.band.psi_deg': must be a finite number > 0 (got nan)");
  EXPECT_EQ(with("metrics.band.eta", INFINITY), path + ": key 'metrics.band.eta': must be a finite number > 0 (got inf)");
  EXPECT_EQ(with("metrics.band.zeta", "wide"), path + ": key 'metrics.band.zeta': must be a number > 0");
  EXPECT_EQ(with("metrics.band.psi", 0.5), path + ": unknown key 'metrics.band.psi' (allowed here: eta, psi_deg, xi, zeta)");
  EXPECT_EQ(with("metrics.band.zeta_m", 0.5), path + ": unknown key 'metrics.band.zeta_m' (did you mean 'zeta'?)");
  EXPECT_EQ(with("metrics.bands", 0.5), path + ": unknown key 'metrics.bands' (did you mean 'band'?)");
  const std::string scalar = depth_with_band("0.1");
  EXPECT_EQ(test::scenario_error(scalar, {}), scalar + ": key 'metrics.band': must be a table");
}

/// Steps of zeta to 1 m at 0 s and to 3 m at 50 s, each reached within one sample and then held
/// 0.05 m short: outside the default band (2 % of 1 m and of 2 m) for good, inside +-0.06 m.
Scenario two_steps() {
  Scenario sc = test::synthetic_base();
  sc.reference.steps = {{0.0, Vec4(0, 0, 1, 0)}, {50.0, Vec4(0, 0, 3, 0)}};
  return sc;
}
Vec4 short_of_two_steps(double t) { return Vec4(0, 0, t < 5.0 ? 0.0 : t < 55.0 ? 0.95 : 2.95, 0); }

TEST(SettlingBand, EveryStepOfTheOutputIsScoredInItsBand) {
  Scenario sc = two_steps();
  const ExperimentResult relative = test::synthetic_run(sc, short_of_two_steps);
  ASSERT_EQ(relative.legs.size(), 2u);
  ASSERT_EQ(relative.outputs.size(), 1u);
  EXPECT_FALSE(relative.outputs[0].m.settling_time_s.has_value());
  EXPECT_DOUBLE_EQ(relative.outputs[0].m.band, 0.02 * 2.0);
  for (const LegMetrics& l : relative.legs) {
    ASSERT_EQ(l.steps.size(), 1u);
    EXPECT_FALSE(l.steps[0].m.settling_time_s.has_value());
  }

  sc.settling_band[2] = 0.06;
  const ExperimentResult r = test::synthetic_run(sc, short_of_two_steps);
  // Entry into +-0.06 m between the samples at 4.5 s (e = 1) and 5 s (e = 0.05), and at 54.5 s
  // (e = 2.05) and 55 s (e = 0.05), interpolated.
  const double first = 4.5 + 0.5 * (1.0 - 0.06) / (1.0 - 0.05);
  const double second = 4.5 + 0.5 * (2.05 - 0.06) / (2.05 - 0.05);
  ASSERT_EQ(r.legs[0].steps.size(), 1u);
  ASSERT_EQ(r.legs[1].steps.size(), 1u);
  EXPECT_NEAR(r.legs[0].steps[0].m.settling_time_s.value_or(-1.0), first, 1e-12);
  EXPECT_NEAR(r.legs[1].steps[0].m.settling_time_s.value_or(-1.0), second, 1e-12);
  EXPECT_NEAR(r.outputs[0].m.settling_time_s.value_or(-1.0), second, 1e-12);
  EXPECT_EQ(r.outputs[0].m.band, 0.06);
  EXPECT_EQ(r.legs[0].steps[0].m.band, 0.06);
  // Nothing else changes.
  EXPECT_EQ(r.outputs[0].m.overshoot_pct, relative.outputs[0].m.overshoot_pct);
  EXPECT_EQ(r.outputs[0].m.steady_state_error_pct, relative.outputs[0].m.steady_state_error_pct);
  EXPECT_EQ(r.outputs[0].m.iae, relative.outputs[0].m.iae);
  EXPECT_FALSE(r.metric_settings_for(0).absolute_band.has_value());
  EXPECT_EQ(r.metric_settings_for(2).absolute_band, 0.06);
}

TEST(SettlingBand, MetricsJsonAndDefinitionsStateTheBandEachOutputUsed) {
  Scenario sc = two_steps();
  const ExperimentResult relative = test::synthetic_run(sc, short_of_two_steps);
  // Without a band the definitions are the relative ones, word for word.
  EXPECT_EQ(io::metric_definitions(relative), step_metric_definitions(relative.metric_settings));
  nlohmann::json j = io::experiment_to_json(relative);
  EXPECT_TRUE(j["settling_band"]["absolute"]["zeta"].is_null());
  EXPECT_EQ(j["settling_band"]["relative"], 0.02);
  EXPECT_EQ(j["outputs"][0]["settling_band"], 0.02 * 2.0);

  sc.settling_band[2] = 0.06;
  const ExperimentResult r = test::synthetic_run(sc, short_of_two_steps);
  j = io::experiment_to_json(r);
  EXPECT_EQ(j["settling_band"]["absolute"]["zeta"], 0.06);
  EXPECT_TRUE(j["settling_band"]["absolute"]["psi"].is_null());
  EXPECT_EQ(j["outputs"][0]["settling_band"], 0.06);
  EXPECT_EQ(j["legs"][0]["steps"][0]["settling_band"], 0.06);
  const std::string settling = io::metric_definitions(r)[3];
  EXPECT_NE(settling.find("stays within +-0.06 m (metrics.band) around the reference"), std::string::npos) << settling;
  EXPECT_EQ(j["definitions"][3], settling);

  // Two outputs, one with a band (degrees in the text): both named.
  sc.evaluated_outputs = {2, 3};
  sc.reference.steps = {{0.0, Vec4(0, 0, 1, 10 * kDeg)}};
  sc.settling_band = {std::nullopt, std::nullopt, std::nullopt, 0.5 * kDeg};
  const ExperimentResult mixed = test::synthetic_run(sc, [](double) { return Vec4(0, 0, 1, 10 * kDeg); });
  const std::string both = io::metric_definitions(mixed)[3];
  EXPECT_NE(both.find("within its settling band (metrics.band: psi +-0.5 deg; zeta: +-2 % of |step|) around"),
            std::string::npos)
      << both;
}

// The campaign's row: `settled`, `limit_cycle` and the swings count with the output's band.
TEST(SettlingBand, CampaignFailureCriterionAndLimitCycleUseIt) {
  Scenario sc = test::synthetic_base();
  sc.reference.steps = {{0.0, Vec4(0, 0, 1, 0)}};
  sc.final_window_s = 30.0;  // three periods of the oscillation below
  // Held at the reference with a 0.05 m, 10 s oscillation: outside +-0.02 m (and +-0.04 m)
  // at every peak, inside +-0.06 m throughout.
  auto oscillating = [](double t) { return Vec4(0, 0, 1.0 + 0.05 * std::sin(2 * std::numbers::pi * t / 10.0), 0); };
  const std::vector<std::string> columns = campaign_metric_columns(sc.evaluated_outputs);
  auto column = [&](const CampaignRow& row, const std::string& name) {
    return row.metrics.at(static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin()));
  };

  const CampaignRow relative = campaign_row(test::synthetic_run(sc, oscillating), sc.evaluated_outputs);
  EXPECT_EQ(relative.reasons, (std::vector<std::string>{kReasonNotSettled, kReasonLimitCycle}));
  EXPECT_EQ(column(relative, "zeta.settling_band"), 0.02);
  EXPECT_GE(column(relative, "zeta.swings").value_or(0.0), kLimitCycleMinSwings);

  sc.settling_band[2] = 0.04;
  const CampaignRow narrow = campaign_row(test::synthetic_run(sc, oscillating), sc.evaluated_outputs);
  EXPECT_EQ(narrow.reasons, relative.reasons);
  EXPECT_EQ(column(narrow, "zeta.settling_band"), 0.04);

  sc.settling_band[2] = 0.06;
  const CampaignRow wide = campaign_row(test::synthetic_run(sc, oscillating), sc.evaluated_outputs);
  EXPECT_TRUE(wide.reasons.empty()) << wide.reasons.front();
  EXPECT_EQ(column(wide, "settled"), 1.0);
  EXPECT_EQ(column(wide, "limit_cycle"), 0.0);
  EXPECT_EQ(column(wide, "zeta.swings"), 0.0);
  EXPECT_EQ(column(wide, "zeta.settling_time_s"), 0.0);  // never outside
  EXPECT_EQ(column(wide, "zeta.settling_band"), 0.06);
}

// The figures end a margin after the response settles: without steps, in the scenario's band.
TEST(SettlingBand, FigureTimeAxisEndsWhenTheResponseIsInItsBand) {
  Scenario sc = test::synthetic_base();
  sc.reference.points = {{40.0, Vec4(0, 0, 1, 0), Interpolation::kLinear}};
  auto short_of_it = [&](double t) { return Vec4(0, 0, sc.reference.at(t)[2] - 0.05, 0); };
  EXPECT_DOUBLE_EQ(figure_end_time(sc, {test::synthetic_run(sc, short_of_it)}), 100.0);  // never within 2 cm
  sc.settling_band[2] = 0.06;
  EXPECT_DOUBLE_EQ(figure_end_time(sc, {test::synthetic_run(sc, short_of_it)}), 40.0 + 10.0);
  // A current that changes after the response settled: the figure shows the whole run.
  sc.plant.disturbance.current.after = Current(0.1, 0.0, 0.0);
  sc.plant.disturbance.current.step_time = 70.0;
  EXPECT_DOUBLE_EQ(figure_end_time(sc, {test::synthetic_run(sc, short_of_it)}), sc.duration);
  sc.plant.disturbance.current.step_time = 20.0;  // before the settling: the margin rule again
  EXPECT_DOUBLE_EQ(figure_end_time(sc, {test::synthetic_run(sc, short_of_it)}), 40.0 + 10.0);
}

// 0.2 m position fixes, 0.015 m depth and 0.5 deg heading noise. In +-2 % of the
// step only the depth settles; in an absolute band that the noise allows, every output does
// (the largest errors after 20 s are 0.18 m, 0.22 m, 0.047 m and 0.53 deg), and a band
// narrower than the noise's effect (eta 0.1 m, where eta is off by 0.15 m after 100 s) is not met.
TEST(SettlingBand, NoisyHoverSettlesInAnAbsoluteBandAndNotInTheRelativeOne) {
  const std::string path = test::source_path("scenarios/hover.toml");
  auto run = [&](const std::string& band) {
    toml::table o;
    io::add_override(o, "disturbance.noise_std=[0.2, 0.2, 0.015, 0.5]");
    io::add_override(o, "duration=200.0");
    if (!band.empty()) io::add_override(o, "metrics.band=" + band);
    const ExperimentResult r = run_experiment(io::load_scenario(path, o), "lqr");
    EXPECT_EQ(r.outputs.size(), 4u);
    std::vector<bool> settled;
    for (const OutputMetrics& om : r.outputs) settled.push_back(om.m.settling_time_s.has_value());
    return settled;
  };
  EXPECT_EQ(run(""), (std::vector<bool>{false, false, true, false}));
  EXPECT_EQ(run("{xi = 0.5, eta = 0.5, zeta = 0.05, psi_deg = 2}"), (std::vector<bool>{true, true, true, true}));
  EXPECT_EQ(run("{xi = 0.5, eta = 0.1, psi_deg = 2}"), (std::vector<bool>{true, false, true, true}));
}

}  // namespace
}  // namespace uuvmpc
