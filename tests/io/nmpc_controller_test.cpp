// The controller `nmpc` is the MPC of the scenario's own [mpc] (and [mpc.rti]) with formulation =
// "rti" forced, and nothing else changed: a run with it is bit for bit the run of `mpc` with
// `--set mpc.formulation=rti`, in every actuation mode, with sensors and noise; its settings
// record says "rti"; and it is not the LPV MPC (the formulation is really forced).
#include <algorithm>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/test_paths.hpp"
#include "uuvmpc/io/report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"
#include "uuvmpc/study/paper.hpp"

namespace uuvmpc {
namespace {

struct Case {
  const char* name;
  const char* scenario;
  std::vector<std::string> overrides;  // as `--set` gives them
};

Scenario load(const Case& c, std::vector<std::string> more = {}) {
  std::vector<std::string> all = c.overrides;
  all.insert(all.end(), more.begin(), more.end());
  return io::load_scenario(test::source_path(std::string("scenarios/") + c.scenario), io::parse_overrides(all));
}

MpcFormulation formulation_of(const ExperimentResult& r) {
  const auto& s = r.settings.controller.settings;
  if (const auto* m = std::get_if<MpcSettings>(&s)) return m->formulation;
  if (const auto* t = std::get_if<ThrusterMpcSettings>(&s)) return t->formulation;
  ADD_FAILURE() << "not an MPC's settings";
  return MpcFormulation::kLpv;
}

class Nmpc : public ::testing::TestWithParam<Case> {};

TEST_P(Nmpc, IsTheMpcWithFormulationRtiBitForBit) {
  const ExperimentResult nmpc = run_experiment(load(GetParam()), "nmpc");
  const ExperimentResult rti = run_experiment(load(GetParam(), {"mpc.formulation=\"rti\""}), "mpc");
  const ExperimentResult lpv = run_experiment(load(GetParam()), "mpc");
  EXPECT_EQ(nmpc.controller, "nmpc");
  ASSERT_GT(nmpc.loop.samples.size(), 10U);
  ASSERT_EQ(nmpc.loop.samples.size(), rti.loop.samples.size());
  double lpv_difference = 0.0;
  for (std::size_t k = 0; k < nmpc.loop.samples.size(); ++k) {
    const LoggedSample& a = nmpc.loop.samples[k];
    const LoggedSample& b = rti.loop.samples[k];
    ASSERT_TRUE(a.x == b.x) << "state at sample " << k;
    ASSERT_TRUE(a.command == b.command) << "command at sample " << k;
    ASSERT_TRUE(a.thrust == b.thrust) << "thrust at sample " << k;
    ASSERT_EQ(a.info.status, b.info.status) << k;
    ASSERT_EQ(a.info.qp_iterations, b.info.qp_iterations) << k;
    lpv_difference = std::max(lpv_difference, (a.command - lpv.loop.samples[k].command).cwiseAbs().maxCoeff());
  }
  EXPECT_EQ(nmpc.loop.actuation.commanded, rti.loop.actuation.commanded);
  // Another controller than the default MPC: its commands differ by more than round-off (N).
  EXPECT_GT(lpv_difference, 1.0);
  // The record: formulation "rti" under the [mpc] table, and otherwise the settings of mpc + --set.
  EXPECT_EQ(formulation_of(nmpc), MpcFormulation::kRti);
  EXPECT_EQ(formulation_of(lpv), MpcFormulation::kLpv);
  const nlohmann::json a = io::experiment_to_json(nmpc)["settings"];
  const nlohmann::json b = io::experiment_to_json(rti)["settings"];
  EXPECT_EQ(a, b);
  EXPECT_EQ(a["mpc"]["formulation"], "rti") << a.dump();
}

INSTANTIATE_TEST_SUITE_P(
    Scenarios, Nmpc,
    ::testing::Values(Case{"hover", "hover.toml", {}},
                      Case{"hover_sensors_current", "hover-current.toml", {"duration=90.0"}},
                      Case{"six_dof", "robust-6dof.toml", {"duration=40.0"}},
                      Case{"allocated", "hover-thruster-fault.toml", {"actuation.mode=\"allocated\""}},
                      Case{"thruster_mpc", "hover-thruster-fault.toml", {"actuation.mode=\"thruster-mpc\""}},
                      Case{"rti_settings", "depth.toml", {"mpc.rti.max_iterations=3", "mpc.rti.substeps=2"}}),
    [](const ::testing::TestParamInfo<Case>& p) { return std::string(p.param.name); });

// The paper's tables keep its MPC and the three baselines: nmpc is compared with the MPC apart.
TEST(Nmpc, IsAControllerNameButNotOneOfThePapersTables) {
  EXPECT_NE(std::find(kControllerNames.begin(), kControllerNames.end(), "nmpc"), kControllerNames.end());
  EXPECT_EQ(controller_kind("nmpc"), ControllerKind::kNmpc);
  EXPECT_STREQ(settings_table(ControllerKind::kNmpc), "mpc");
  EXPECT_EQ(std::find(kPaperControllerNames.begin(), kPaperControllerNames.end(), "nmpc"),
            kPaperControllerNames.end());
}

}  // namespace
}  // namespace uuvmpc
