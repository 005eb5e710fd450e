// ClosedLoopOptions::warm_up (Controller::warm_up): before the first sample a copy of the
// controller runs its real-time path and is discarded. The run itself must be the same bit for
// bit with and without it, for every controller and actuation mode, with measurement noise,
// sensor and thruster faults, waypoint guidance and a previewed reference; and the loop must
// give the warm-up the initial state as a noise-free measurement.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "uuvmpc/control/pid.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/study/experiment.hpp"
#include "support/test_paths.hpp"

namespace uuvmpc {
namespace {

struct Case {
  const char* name;
  const char* scenario;
  const char* controller;
  std::vector<std::string> overrides;  // as `--set` gives them
};

ExperimentResult run_case(const Case& c, bool warm_up) {
  const Scenario sc = io::load_scenario(test::source_path(std::string("scenarios/") + c.scenario),
                                        io::parse_overrides(c.overrides));
  ClosedLoopOptions options;
  options.warm_up = warm_up;
  return run_experiment(sc, c.controller, options);
}

class WarmUp : public ::testing::TestWithParam<Case> {};

TEST_P(WarmUp, LeavesTheRunBitForBitAsItIs) {
  const ExperimentResult cold = run_case(GetParam(), false);
  const ExperimentResult warm = run_case(GetParam(), true);
  ASSERT_GT(cold.loop.samples.size(), 10U);
  ASSERT_EQ(warm.loop.samples.size(), cold.loop.samples.size());
  for (std::size_t k = 0; k < cold.loop.samples.size(); ++k) {
    const LoggedSample& a = warm.loop.samples[k];
    const LoggedSample& b = cold.loop.samples[k];
    ASSERT_EQ(a.t, b.t) << k;
    ASSERT_TRUE(a.x == b.x) << "state at sample " << k;
    ASSERT_TRUE(a.command == b.command) << "command at sample " << k;
    ASSERT_TRUE(a.thrust == b.thrust) << "thrust at sample " << k;
    ASSERT_TRUE(a.reference == b.reference) << "reference at sample " << k;
    ASSERT_EQ(a.info.status, b.info.status) << k;
    ASSERT_EQ(a.info.qp_iterations, b.info.qp_iterations) << k;
  }
  EXPECT_EQ(warm.loop.actuation.commanded, cold.loop.actuation.commanded);
  EXPECT_EQ(warm.loop.relinearisations, cold.loop.relinearisations);
}

INSTANTIATE_TEST_SUITE_P(
    Controllers, WarmUp,
    ::testing::Values(Case{"mpc_hover", "hover.toml", "mpc", {}},
                      Case{"mpc_noise_current", "hover-current.toml", "mpc", {}},
                      Case{"mpc_active_set", "hover.toml", "mpc", {"mpc.solver=\"active-set\""}},
                      Case{"mpc_preview_output_limits", "depth.toml", "mpc",
                           {"mpc.preview=true", "mpc.output_limits.zeta_max=1.02"}},
                      Case{"mpc_sensor_fault", "depth-fault.toml", "mpc", {}},
                      Case{"mpc_waypoints", "mission-station-keeping.toml", "mpc", {}},
                      Case{"thruster_mpc_fault", "hover-thruster-fault.toml", "mpc", {"actuation.mode=\"thruster-mpc\""}},
                      Case{"pid", "hover-current.toml", "pid", {}},
                      Case{"fuzzy_pid", "hover-current.toml", "fuzzy-pid", {}},
                      Case{"lqr", "hover-current.toml", "lqr", {}}),
    [](const ::testing::TestParamInfo<Case>& p) { return std::string(p.param.name); });

/// A PID that records what the loop hands its warm-up.
class RecordingPid final : public Controller {
 public:
  explicit RecordingPid(std::shared_ptr<const VehicleModel> model) : Controller(model, 0.5), pid_(model, 0.5) {}
  [[nodiscard]] std::string_view name() const noexcept override { return "recording"; }
  void warm_up(const Measurement& m, const Vec4& reference, const ReferencePreview* preview) const override {
    calls.push_back({m, reference, preview != nullptr});
  }
  struct Call {
    Measurement m;
    Vec4 reference;
    bool preview;
  };
  mutable std::vector<Call> calls;

 protected:
  Vec4 on_reset(const Vec8& x0, const Vec4& u0) override {
    pid_.reset(x0, u0);
    return u0;
  }
  [[nodiscard]] StepResult compute(const Measurement& m, const Vec4& reference) noexcept override {
    return pid_.step(m, reference);
  }

 private:
  PidController pid_;
};

TEST(WarmUpCall, GetsTheInitialStateWithoutNoiseAndTheFirstReference) {
  const auto model = std::make_shared<const VehicleModel>(io::load_vehicle(test::source_path("vehicles/jiaolong.toml")));
  PlantSettings ps;
  ps.disturbance.noise_std = Vec4(0.1, 0.1, 0.1, 0.1);
  const Vec8 x0 = (Vec8() << 0.1, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 0.5).finished();
  ReferenceSchedule reference;
  reference.initial = Vec4(4.0, 5.0, 6.0, 0.25);
  for (bool enabled : {true, false}) {
    Plant plant(model, ps, x0);
    RecordingPid controller(model);
    controller.reset(x0, Vec4::Zero());
    ClosedLoopOptions options;
    options.warm_up = enabled;
    (void)run_closed_loop(plant, controller, reference, 5.0, options);
    if (!enabled) {
      EXPECT_TRUE(controller.calls.empty());
      continue;
    }
    ASSERT_EQ(controller.calls.size(), 1U);
    const RecordingPid::Call& c = controller.calls.front();
    EXPECT_EQ(c.m.t, 0.0);
    EXPECT_TRUE(c.m.y == x0.tail<4>()) << "the true outputs, no noise drawn";
    EXPECT_TRUE(c.m.nu == x0.head<4>());
    EXPECT_EQ(c.m.measured_velocities, 0x0F);
    EXPECT_TRUE(c.reference == reference.initial);
    EXPECT_FALSE(c.preview) << "this controller previews nothing";
  }
}

}  // namespace
}  // namespace uuvmpc
