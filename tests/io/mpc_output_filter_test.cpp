// [mpc] output = "measurement" with output_filter_time: the augmented state's output y(k) from a
// complementary filter (the estimator's prediction plus the low-passed innovation) instead of
// the raw measurement. The low-passed innovation keeps the tracking offset-free: with a constant
// current every output still reaches its reference exactly. (The default, output = "estimate",
// takes y from the estimator and does not use the filter.)
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_paths.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

TEST(MpcOutputFilter, StaysOffsetFreeUnderAConstantCurrent) {
  toml::table o;
  o.insert("duration", 300.0);
  o.insert("disturbance.noise_std", toml::array{0.0, 0.0, 0.0, 0.0});
  o.insert("mpc.output", "measurement");
  o.insert("mpc.output_filter_time", 10.0);
  const Scenario sc = io::load_scenario(test::source_path("scenarios/hover-current.toml"), o);
  ASSERT_EQ(sc.mpc.output_filter_time, 10.0);
  const ExperimentResult r = run_experiment(sc, "mpc");
  ASSERT_EQ(r.outputs.size(), 4u);
  for (const OutputMetrics& m : r.outputs) {
    EXPECT_LE(std::abs(m.m.steady_state_error_pct), 0.01) << kOutputNames[m.output];
    EXPECT_TRUE(m.m.settling_time_s.has_value()) << kOutputNames[m.output];
    EXPECT_LE(m.m.overshoot_pct, 5.0) << kOutputNames[m.output];  // measured 0.35 / 3.30 / 0.65 / 0.00 %
  }
}

// 0 (the default) is the paper's raw measurement: the same run sample for sample.
TEST(MpcOutputFilter, ZeroIsTheRawMeasurement) {
  toml::table o;
  o.insert("duration", 60.0);
  o.insert("mpc.output", "measurement");
  const Scenario a = io::load_scenario(test::source_path("scenarios/hover-current.toml"), o);
  o.insert("mpc.output_filter_time", 0.0);
  const Scenario b = io::load_scenario(test::source_path("scenarios/hover-current.toml"), o);
  const ExperimentResult ra = run_experiment(a, "mpc"), rb = run_experiment(b, "mpc");
  ASSERT_EQ(ra.loop.samples.size(), rb.loop.samples.size());
  for (std::size_t k = 0; k < ra.loop.samples.size(); ++k) ASSERT_EQ(ra.loop.samples[k].command, rb.loop.samples[k].command) << k;
}

}  // namespace
}  // namespace uuvmpc
