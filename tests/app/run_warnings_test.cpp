// metrics.json's "warnings": a run whose steps are mostly numerical_error or qp_fallback says so.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/io/report.hpp"

namespace uuvmpc {
namespace {

ExperimentResult run_with(int ok, int fallback, int numerical) {
  ExperimentResult r;
  r.scenario = "depth";
  r.controller = "mpc";
  r.loop.status_counts[static_cast<int>(StepStatus::kOk)] = ok;
  r.loop.status_counts[static_cast<int>(StepStatus::kQpFallback)] = fallback;
  r.loop.status_counts[static_cast<int>(StepStatus::kNumericalError)] = numerical;
  return r;
}

TEST(RunWarnings, HealthyRunHasAnEmptyWarningsArray) {
  const ExperimentResult r = run_with(90, 5, 5);
  EXPECT_TRUE(io::experiment_warnings(r).empty());
  const nlohmann::json j = io::experiment_to_json(r);
  ASSERT_TRUE(j.contains("warnings"));
  EXPECT_TRUE(j["warnings"].is_array());
  EXPECT_TRUE(j["warnings"].empty());
}

TEST(RunWarnings, MostStepsNumericalErrorOrFallbackIsAWarning) {
  const ExperimentResult r = run_with(40, 30, 31);
  const auto w = io::experiment_warnings(r);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("numerical_error or qp_fallback in 61 of 101 steps"), std::string::npos) << w[0];
  const nlohmann::json j = io::experiment_to_json(r);
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_EQ(j["warnings"][0], w[0]);
}

TEST(RunWarnings, ExactlyHalfIsNotMost) {
  EXPECT_TRUE(io::experiment_warnings(run_with(50, 50, 0)).empty());
  EXPECT_EQ(io::experiment_warnings(run_with(49, 0, 51)).size(), 1u);
}

}  // namespace
}  // namespace uuvmpc
