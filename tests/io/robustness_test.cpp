// The MPC's robustness: with default settings on Jiao-long the MPC's depth, heading
// and hover steps settle (+-2 % band, peak-to-peak over the last 20 s <= 0.5 % of the step) with
// overshoot <= 5 % on plants whose coefficients differ from the controller's model: added mass
// x [0.5, 1.5], damping x [0.7, 1.3], mass x [0.9, 1.1] (corners and centre) and the thruster lag
// x 0.5 and x 2; and with a 1.0 s time constant known to the model, overshoot <= 2 %.
// The plant is built here from the scenario's vehicle with its coefficients scaled; the
// controller keeps the scenario's vehicle. Metrics as the analysis layer computes them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "support/test_names.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/controller_factory.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

struct Scale {
  double added_mass = 1, damping = 1, mass = 1, thruster_lag = 1;
};

Vehicle scaled(Vehicle v, const Scale& s) {
  HydroCoefficients& h = v.hydro;
  for (double* p : {&h.Xudot, &h.Yvdot, &h.Zwdot, &h.Nrdot, &h.Yrdot, &h.Nvdot}) *p *= s.added_mass;
  for (double* p : {&h.Xu, &h.Yv, &h.Zw, &h.Nr, &h.Xuu, &h.Yvv, &h.Zww, &h.Nrr}) *p *= s.damping;
  v.mass *= s.mass;
  v.Iz *= s.mass;
  v.thrusters.time_constant *= s.thruster_lag;
  return v;
}

struct Case {
  std::string scenario;  // file under scenarios/
  Scale scale;
  double model_time_constant = -1;  // > 0: the vehicle file's (model and plant) time constant
  double max_overshoot_pct = 5.0;
  std::string label;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const char* sc : {"depth", "heading", "hover"}) {
    for (double am : {0.5, 1.5})
      for (double dp : {0.7, 1.3})
        for (double ms : {0.9, 1.1}) {
          out.push_back({sc, {am, dp, ms, 1}, -1, 5.0,
                         std::string(sc) + "_am" + test::test_name(std::to_string(am).substr(0, 3)) + "_dp" +
                             test::test_name(std::to_string(dp).substr(0, 3)) + "_ms" +
                             test::test_name(std::to_string(ms).substr(0, 3))});
        }
    out.push_back({sc, {}, -1, 5.0, std::string(sc) + "_centre"});
    out.push_back({sc, {1, 1, 1, 0.5}, -1, 5.0, std::string(sc) + "_lag_x0_5"});
    out.push_back({sc, {1, 1, 1, 2.0}, -1, 5.0, std::string(sc) + "_lag_x2"});
    out.push_back({sc, {}, 1.0, 2.0, std::string(sc) + "_model_lag_1s"});
  }
  return out;
}

class MpcRobustness : public ::testing::TestWithParam<Case> {};

TEST_P(MpcRobustness, SettlesWithoutLimitCycleAndSmallOvershoot) {
  const Case& c = GetParam();
  toml::table ov;
  ov.insert_or_assign("duration", 200.0);
  Scenario sc = io::load_scenario(test::source_path("scenarios/" + c.scenario + ".toml"), ov);
  if (c.model_time_constant > 0) sc.vehicle.thrusters.time_constant = c.model_time_constant;
  auto ctl = make_controller("mpc", sc, std::make_shared<const VehicleModel>(sc.vehicle));
  Scenario plant_sc = sc;
  plant_sc.vehicle = scaled(sc.vehicle, c.scale);
  const ExperimentResult r = run_experiment(plant_sc, *ctl);
  ASSERT_FALSE(r.outputs.empty());
  const auto& S = r.loop.samples;
  const double t_end = S.back().t;
  for (const OutputMetrics& o : r.outputs) {
    double lo = 1e300, hi = -1e300;
    for (const LoggedSample& s : S) {
      if (s.t >= t_end - 20.0) {
        lo = std::min(lo, s.x[4 + o.output]);
        hi = std::max(hi, s.x[4 + o.output]);
      }
    }
    const double pp_pct = 100.0 * (hi - lo) / std::abs(o.m.step);
    SCOPED_TRACE(std::string(kOutputNames[o.output]));
    EXPECT_LE(o.m.overshoot_pct, c.max_overshoot_pct);
    EXPECT_TRUE(o.m.settling_time_s.has_value());
    EXPECT_LE(pp_pct, 0.5);
  }
  EXPECT_EQ(r.total_violations(), 0U);
}

INSTANTIATE_TEST_SUITE_P(JiaoLong, MpcRobustness, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.label; });

}  // namespace
}  // namespace uuvmpc
