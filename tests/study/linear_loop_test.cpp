// The linear loop of control/linear_loop.hpp: its analysis (L4-L6) checked on a loop whose poles,
// noise and margins are known in closed form, and the loops of the MPC and the LQR checked
// against the controllers themselves (the unconstrained MPC's law) and against simulated noise.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "support/open_water.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/linear_loop.hpp"
#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/sim/plant.hpp"
#include "uuvmpc/study/closed_loop.hpp"

namespace uuvmpc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Four integrators x+ = x + u with u = -k (x + v): the loop gain at the plant input is
// L(z) = k / (z - 1), so |L| = 1 at 2 sin(theta/2) = k with phase margin 90 deg - theta/2, the
// phase is -180 deg at theta = pi where |L| = k/2 (gain margin 2/k), the pole is 1 - k and the
// noise v (variance 1) gives var u = k^2 (1 + k^2 / (1 - (1 - k)^2)) ... written out below.
TEST(LinearLoop, AnalysisOfALoopKnownInClosedForm) {
  const double k = 0.5, Ts = 0.5;
  LinearLoop L;
  L.A = (1.0 - k) * Eigen::MatrixXd::Identity(4, 4);
  L.G = -k * Eigen::MatrixXd::Identity(4, 4);  // x+ = (1 - k) x - k v
  L.U = -k * Eigen::MatrixXd::Identity(4, 4);  // u = -k x - k v
  L.Du = -k * Eigen::MatrixXd::Identity(4, 4);
  L.T = L.U;
  L.Y = Eigen::MatrixXd::Identity(4, 4);
  L.Bw = Eigen::MatrixXd::Identity(4, 4);
  L.noise_var = Eigen::VectorXd::Ones(4);
  const LoopAnalysis a = analyse_loop(L, Ts, true);
  EXPECT_TRUE(a.stable);
  EXPECT_NEAR(a.max_pole_magnitude, 1.0 - k, 1e-12);
  const double var_x = k * k / (1.0 - (1.0 - k) * (1.0 - k));
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(a.output_std[i], std::sqrt(var_x), 1e-9);
    EXPECT_NEAR(a.command_std[i], std::sqrt(k * k * var_x + k * k), 1e-9);
    const LoopMargins& m = a.margins[static_cast<std::size_t>(i)];
    const double theta = 2.0 * std::asin(k / 2.0);
    EXPECT_NEAR(m.phase_margin_deg, 90.0 - theta / 2.0 * 180.0 / std::numbers::pi, 0.2);
    EXPECT_NEAR(m.crossover_rad_s, theta / Ts, 0.01 * theta / Ts);
    EXPECT_NEAR(m.delay_margin_s, (std::numbers::pi / 2.0 - theta / 2.0) / (theta / Ts), 0.02);
    EXPECT_NEAR(m.gain_margin_db, 20.0 * std::log10(2.0 / k), 0.05);
  }
  // An unstable loop is said to be, with infinite noise.
  L.A = 1.01 * Eigen::MatrixXd::Identity(4, 4);
  const LoopAnalysis b = analyse_loop(L, Ts, false);
  EXPECT_FALSE(b.stable);
  EXPECT_TRUE(std::isinf(b.thrust_std[0]));
}

SensorSuite noisy_suite(bool multirate) {
  SensorSuite s;
  s.position.enabled = s.depth.enabled = s.heading.enabled = s.dvl.enabled = s.gyro.enabled = true;
  s.position.noise_std[0] = 0.2;
  s.depth.noise_std[0] = 0.02;
  s.heading.noise_std[0] = 0.5 * kDeg;
  s.dvl.noise_std << 0.01, 0.01, 0.01;
  s.gyro.noise_std[0] = 0.001;
  if (multirate) {
    s.position.timing.rate = 1.0;
    s.position.timing.latency = 1.0;
    s.depth.timing.rate = 10.0;
    s.heading.timing.rate = 10.0;
    s.dvl.timing.rate = 5.0;
  }
  return s;
}

/// Standard deviation of the delivered thrust of a run held at its start for 1200 s, from 100 s on.
Vec4 simulated_thrust_std(Controller& c, const SensorSuite& sensors) {
  PlantSettings ps = test::open_water();
  ps.sensors = sensors;
  ps.sensors.seed = 7;
  Plant plant(test::jiaolong_model(), ps, Vec8::Zero());
  ReferenceSchedule ref;
  ref.initial = Vec4::Zero();
  ClosedLoopOptions o;
  o.warm_up = false;
  const ClosedLoopResult r = run_closed_loop(plant, c, ref, 1200.0, o);
  Vec4 sum = Vec4::Zero(), sq = Vec4::Zero();
  int n = 0;
  for (const LoggedSample& s : r.samples) {
    if (s.t < 100.0) continue;
    sum += s.thrust;
    sq += s.thrust.cwiseProduct(s.thrust);
    ++n;
  }
  const Vec4 mean = sum / n;
  return (sq / n - mean.cwiseProduct(mean)).cwiseSqrt();
}

class LoopAgainstSimulation : public ::testing::TestWithParam<bool> {};

// The thrust noise the linear loop predicts against a simulated run held at one point with the
// same sensors (every sample; or at their rates, the fixes 1 s late): within x 1.3 either way for
// both the MPC and the LQR (measured: 0.91-1.08).
TEST_P(LoopAgainstSimulation, PredictedThrustNoiseMatchesASimulatedHold) {
  const double Ts = 0.5;
  EstimatorSettings est;
  est.sensors = noisy_suite(GetParam());
  MpcSettings ms;
  ms.estimator = est;
  MpcController mpc(test::jiaolong_model(), Ts, ms);
  const IncrementalMpc& probe = mpc.core();
  const ActuatedModel prediction = discretise_actuated(test::jiaolong_model(), Vec8::Zero(), Ts, probe.models_lag());
  const LoopAnalysis am =
      analyse_loop(mpc_loop(probe, prediction, loop_plant(test::jiaolong_model(), Vec8::Zero(), Ts), Vec8::Zero(), *probe.settings().Q), Ts);
  LqrSettings ls;
  ls.estimator = est;
  LqrController lqr(test::jiaolong_model(), Ts, ls);
  const LoopAnalysis al = analyse_loop(lqr_loop(lqr, Vec8::Zero()), Ts);
  const Vec4 sm = simulated_thrust_std(mpc, est.sensors), sl = simulated_thrust_std(lqr, est.sensors);
  for (int i = 0; i < 4; ++i) {
    std::printf("%s: mpc predicted %.3g simulated %.3g, lqr predicted %.3g simulated %.3g\n", kThrustNames[i],
                am.thrust_std[i], sm[i], al.thrust_std[i], sl[i]);
    EXPECT_LT(am.thrust_std[i] / sm[i], 1.3) << i;
    EXPECT_GT(am.thrust_std[i] / sm[i], 1.0 / 1.3) << i;
    EXPECT_LT(al.thrust_std[i] / sl[i], 1.3) << i;
    EXPECT_GT(al.thrust_std[i] / sl[i], 1.0 / 1.3) << i;
  }
  // The MPC's Q was lowered to its noise budget: the predicted command noise within it, or the
  // weight at its floor (sway here: its noise falls only slowly with the weight, 52 N at 1e-3 of
  // it, and the finite horizon's loop goes unstable below about 1e-4; review says so).
  const Vec4 u_max = test::jiaolong_model().vehicle().thrusters.max;
  const Vec4 start = *ms.resolved(test::jiaolong_model(), Ts).Q, q = *mpc.settings().Q;
  for (int i = 0; i < 4; ++i) {
    const bool within = am.command_std[i] <= 1.0001 * ms.noise_budget * u_max[i];
    const bool floor = q[i] <= 1.0001 * IncrementalMpc::kNoiseFitFloor * start[i];
    EXPECT_TRUE(within || floor) << i << ": " << am.command_std[i] << " N, weight " << q[i] / start[i];
  }
}

INSTANTIATE_TEST_SUITE_P(Sensors, LoopAgainstSimulation, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "AtTheirRates" : "EverySample"; });

// mpc.noise_budget lowers the weight of the output whose sensor is noisy, and only that one (heave
// is decoupled from the other DOFs in the 4-DOF model).
TEST(LinearLoop, TheNoiseBudgetLowersOnlyWhatTheNoiseNeeds) {
  const double Ts = 0.5;
  MpcSettings quiet, noisy;
  quiet.estimator.sensors = with_shorthand(SensorSuite{}, Vec4::Zero());
  noisy.estimator.sensors = with_shorthand(SensorSuite{}, Vec4(0.0, 0.0, 0.05, 0.0));  // 5 cm depth noise only
  const MpcController a(test::jiaolong_model(), Ts, quiet), b(test::jiaolong_model(), Ts, noisy);
  const Vec4 qa = *a.settings().Q, qb = *b.settings().Q;
  EXPECT_EQ(qa[0], qb[0]);
  EXPECT_EQ(qa[1], qb[1]);
  EXPECT_LT(qb[2], 0.5 * qa[2]);  // heave's weight comes down
  EXPECT_EQ(qa[3], qb[3]);
}

// At rest the loop does not depend on the heading it holds (the plant, the sensors and the
// weights treat north and east alike): the MPC's loop at psi = 45 deg has the poles and thrust
// noise of the one at 0. The estimator's earth-frame disturbance is turned into the body frame at
// the operating point's heading; taken at 0 with the plant at 45 deg, the loop read unstable
// (|z| = 1.018 on scenarios/small-rov-hover.toml, which the simulation holds).
TEST(LinearLoop, MpcLoopDoesNotDependOnTheHeadingItHolds) {
  const double Ts = 0.5;
  EstimatorSettings est;
  est.sensors = noisy_suite(true);
  MpcSettings ms;
  ms.estimator = est;
  MpcController mpc(test::jiaolong_model(), Ts, ms);
  std::array<LoopAnalysis, 2> a;
  for (int k = 0; k < 2; ++k) {
    Vec8 x = Vec8::Zero();
    x(kPsi) = k == 0 ? 0.0 : 0.25 * std::numbers::pi;
    const IncrementalMpc& probe = mpc.core();
    const ActuatedModel prediction = discretise_actuated(test::jiaolong_model(), x, Ts, probe.models_lag());
    a[k] = analyse_loop(mpc_loop(probe, prediction, loop_plant(test::jiaolong_model(), x, Ts), x, *probe.settings().Q), Ts);
  }
  ASSERT_TRUE(a[0].stable);
  EXPECT_TRUE(a[1].stable);
  EXPECT_NEAR(a[1].max_pole_magnitude, a[0].max_pole_magnitude, 1e-9);
  // Heave and yaw are unchanged. The horizontal thrust noise is not quite: the slow force's random
  // walk is declared in the earth frame with north scaled by the surge limit and east by the sway
  // limit (estimator.hpp, E3), which at 45 deg no longer line up with the body (measured: the
  // horizontal variance 7 % higher at 45 deg on Jiao-long, whose surge limit is 3.5 x its sway's).
  EXPECT_NEAR(a[1].command_std[2], a[0].command_std[2], 1e-6 * a[0].command_std[2]);
  EXPECT_NEAR(a[1].command_std[3], a[0].command_std[3], 1e-6 * a[0].command_std[3]);
  EXPECT_NEAR(a[1].command_std.head<2>().squaredNorm(), a[0].command_std.head<2>().squaredNorm(),
              0.1 * a[0].command_std.head<2>().squaredNorm());
}

}  // namespace
}  // namespace uuvmpc
