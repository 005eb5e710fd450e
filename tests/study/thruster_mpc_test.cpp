// The thruster-level MPC (control/thruster_mpc.hpp): the wrench MPC's equal on an identity
// layout, closed loops on Jiao-long's seven thrusters through the thruster plant, thruster
// limits and rate limits at every step, reconfiguration after a lost thruster, real time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "support/open_water.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/control/thruster_mpc.hpp"
#include "uuvmpc/sim/plant.hpp"
#include "uuvmpc/sim/thruster_plant.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.5;   // s, the paper scenarios' sample time
constexpr double kDt = 0.01;  // s, plant step
constexpr double kDeg = std::numbers::pi / 180.0;

/// One closed loop: rigid-body plant (its own per-DOF saturation and lag off) driven by the
/// thruster plant's wrench B f, the thruster plant driven by the controller's f.
struct ThrusterRun {
  std::vector<double> t;
  std::vector<Vec8> x;                 ///< plant state at each sample
  std::vector<Eigen::VectorXd> f;      ///< commanded thrusts
  std::vector<Eigen::VectorXd> delivered;
  std::vector<StepStatus> status;
  double worst_limit_excess = 0.0;     ///< N, largest excess of a command over its bounds in force
  double worst_rate_excess = 0.0;      ///< N, largest |df| beyond df_max
  double worst_delivered_excess = 0.0; ///< N, delivered thrust beyond the thruster's limits
};

using Event = std::function<void(double t, ThrusterMpcController&, ThrusterPlant&)>;

/// The plant loses thruster `lost` from t_lose on; the controller is told once, at t_tell.
Event lose_then_tell(Eigen::Index lost, double t_lose, double t_tell) {
  return [lost, t_lose, t_tell, told = false](double t, ThrusterMpcController& ctrl, ThrusterPlant& tp) mutable {
    if (t >= t_lose) tp.set_efficiency(lost, 0.0);
    if (t >= t_tell && !told) {
      Eigen::VectorXd health = Eigen::VectorXd::Ones(7);
      health[lost] = 0.0;
      ctrl.set_thruster_health({health.data(), 7});
      told = true;
    }
  };
}

ThrusterRun run_thrusters(ThrusterMpcController& c, const Vec4& target, double duration, const Event& event = {},
                          bool prepare = false) {
  PlantSettings ps = test::open_water();
  ps.saturate = false;      // the thruster plant limits each thruster
  ps.thruster_lag = false;  // and lags it
  Plant plant(test::shared_jiaolong_model(), ps, Vec8::Zero());
  ThrusterPlant thrusters(test::shared_jiaolong_model()->vehicle().thruster_layout);
  c.reset(Vec8::Zero(), Vec4::Zero());
  const Eigen::Index n = c.num_thrusters();
  const Eigen::VectorXd lo = test::shared_jiaolong_model()->vehicle().thruster_layout.lower_limits();
  const Eigen::VectorXd hi = test::shared_jiaolong_model()->vehicle().thruster_layout.upper_limits();
  Eigen::VectorXd f_prev = Eigen::VectorXd::Zero(n);
  ThrusterRun run;
  const int samples = static_cast<int>(std::lround(duration / kTs));
  for (int k = 0; k < samples; ++k) {
    const double t = k * kTs;
    if (event) event(t, c, thrusters);
    const Measurement m = plant.measure();
    const StepResult r = c.step(m, target);
    const std::span<const double> cmd = c.thruster_command();
    EXPECT_EQ(static_cast<Eigen::Index>(cmd.size()), n);
    const Eigen::VectorXd f = Eigen::Map<const Eigen::VectorXd>(cmd.data(), n);
    // The wrench reported is B f with the health the controller believes.
    EXPECT_LE((r.command - c.allocation_matrix() * f).norm(), 1e-9 * (1.0 + r.command.norm())) << "t " << t;
    for (Eigen::Index i = 0; i < n; ++i) {
      run.worst_limit_excess = std::max({run.worst_limit_excess, f[i] - c.f_max()[i], c.f_min()[i] - f[i]});
      run.worst_rate_excess = std::max(run.worst_rate_excess, std::abs(f[i] - f_prev[i]) - c.df_max()[i]);
    }
    f_prev = f;
    if (prepare) c.prepare();  // between the samples, as a real-time loop would
    for (int j = 0; j < static_cast<int>(std::lround(kTs / kDt)); ++j) {
      EXPECT_TRUE(thrusters.step(f, kDt));
      plant.step(thrusters.wrench4(), kDt);
    }
    const Eigen::VectorXd& d = thrusters.delivered();
    for (Eigen::Index i = 0; i < n; ++i) {
      run.worst_delivered_excess = std::max({run.worst_delivered_excess, d[i] - hi[i], lo[i] - d[i]});
    }
    run.t.push_back(t);
    run.x.push_back(plant.state());
    run.f.push_back(f);
    run.delivered.push_back(d);
    run.status.push_back(r.info.status);
  }
  return run;
}

/// Overshoot of output i (0 xi .. 3 psi) past `target` from 0, as a fraction of the step.
double overshoot(const ThrusterRun& run, int i, double target) {
  double worst = 0.0;
  for (const Vec8& x : run.x) worst = std::max(worst, (x[4 + i] - target) / target);
  return worst;
}

/// First time after which output i stays within `band` x |target| of the target.
double settling_time(const ThrusterRun& run, int i, double target, double band) {
  double t_settle = 0.0;
  for (std::size_t k = 0; k < run.x.size(); ++k) {
    if (std::abs(run.x[k][4 + i] - target) > band * std::abs(target)) t_settle = run.t[k] + kTs;
  }
  return t_settle;
}

int fallbacks(const ThrusterRun& run) {
  return static_cast<int>(std::count(run.status.begin(), run.status.end(), StepStatus::kQpFallback));
}

int unusable_steps(const ThrusterRun& run) {
  return static_cast<int>(std::count_if(run.status.begin(), run.status.end(), [](StepStatus s) { return !usable(s); }));
}

void expect_within_limits(const ThrusterRun& run) {
  EXPECT_LE(run.worst_limit_excess, 1e-6) << "commanded thrust beyond its bounds";
  EXPECT_LE(run.worst_rate_excess, 1e-6) << "commanded thrust changed faster than its rate limit";
  EXPECT_LE(run.worst_delivered_excess, 1e-9) << "delivered thrust beyond its limits";
  EXPECT_EQ(unusable_steps(run), 0);
}

TEST(ThrusterMpc, BuildsFromTheLayoutWithItsLimitsRatesAndLag) {
  ThrusterMpcController c(test::shared_jiaolong_model(), kTs);
  const ThrusterLayout& layout = test::shared_jiaolong_model()->vehicle().thruster_layout;
  ASSERT_EQ(c.num_thrusters(), 7);
  EXPECT_TRUE(c.models_lag());  // every thruster 0.3 s: the wrench lag is exact
  EXPECT_TRUE(c.thrusters().equal_time_constants());
  EXPECT_EQ(c.thrusters().model_time_constant(), 0.3);
  const Eigen::MatrixXd B6 = layout.matrix();
  for (int r = 0; r < 4; ++r) {
    EXPECT_EQ(Eigen::VectorXd(c.allocation_matrix().row(r).transpose()),
              Eigen::VectorXd(B6.row(kAllocationRows4Dof[static_cast<std::size_t>(r)]).transpose()));
  }
  for (Eigen::Index i = 0; i < 7; ++i) {
    const Thruster& t = layout.thrusters[static_cast<std::size_t>(i)];
    EXPECT_EQ(c.f_min()[i], -t.max_reverse);
    EXPECT_EQ(c.f_max()[i], t.max_forward);
    EXPECT_DOUBLE_EQ(c.df_max()[i], t.rate() * kTs);  // (max_forward + max_reverse) / T x Ts
  }
  // Rv = B^T diag(R) B + diag(thruster_weight / c^2): symmetric positive definite though B has a
  // three-dimensional null space.
  const Eigen::MatrixXd& Rv = c.input_weight();
  EXPECT_LE((Rv - Rv.transpose()).norm(), 1e-15 * Rv.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Rv).eigenvalues().minCoeff(), 0.0);
  EXPECT_NEAR(Rv(4, 4) - c.allocation_matrix().col(4).cwiseAbs2().dot(*c.settings().R), 0.005 / (875.0 * 875.0), 1e-20);
  // The command is empty for a wrench controller, f for this one.
  MpcController wrench(test::shared_jiaolong_model(), kTs);
  EXPECT_TRUE(wrench.thruster_command().empty());
  EXPECT_EQ(c.thruster_command().size(), 7U);
}

TEST(ThrusterMpc, RefusesAVehicleWithoutThrustersAndAZeroWeightWithRedundantOnes) {
  Vehicle v = test::shared_jiaolong_model()->vehicle();
  v.thruster_layout.thrusters.clear();
  try {
    ThrusterMpcController c(VehicleModel(v), kTs);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "thruster") << e.what();
  }
  ThrusterMpcSettings s;
  s.thruster_weight = 0.0;
  try {
    ThrusterMpcController c(test::shared_jiaolong_model(), kTs, s);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "thruster_weight") << e.what();
  }
  s = {};
  s.thruster_weight = -1.0;
  EXPECT_THROW(ThrusterMpcController(test::shared_jiaolong_model(), kTs, s), SettingError);
  s = {};
  s.Nc = 0;  // the MPC's own settings are validated as the wrench MPC's
  try {
    ThrusterMpcController c(test::shared_jiaolong_model(), kTs, s);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "Nc") << e.what();
  }
}

// With thrusters whose allocation matrix is the identity on X Y Z N, the per-DOF box as limits
// and the wrench MPC's rate, the thruster MPC's QP is the wrench MPC's: same commands, same
// statuses, through a constrained hover transient and its settling (identical to 1e-6 N).
TEST(ThrusterMpc, OnAnIdentityLayoutItIsTheWrenchMpc) {
  const Vehicle& v = test::shared_jiaolong_model()->vehicle();
  ThrusterSet identity;
  identity.B = Eigen::Matrix4d::Identity();
  identity.lower = v.thrusters.min;
  identity.upper = v.thrusters.max;
  identity.rate = Eigen::VectorXd::Zero(4);  // none: the full range in rate_full_range_s, as the wrench MPC
  identity.time_constant = Eigen::VectorXd::Constant(4, v.thrusters.time_constant);
  for (QpSolverChoice solver : {QpSolverChoice::kHildreth, QpSolverChoice::kActiveSet}) {
    ThrusterMpcSettings ts;
    ts.solver = solver;
    ts.thruster_weight = 0.0;  // B has full rank: no regularisation needed
    MpcSettings ws = ts;
    ThrusterMpcController thr(test::shared_jiaolong_model(), kTs, identity, ts);
    MpcController wrench(test::shared_jiaolong_model(), kTs, ws);
    ASSERT_EQ(thr.df_max(), Eigen::VectorXd(wrench.du_max()));
    Plant plant(test::shared_jiaolong_model(), test::open_water(), Vec8::Zero());
    const Vec4 target(2.0, 1.0, 1.0, 10.0 * kDeg);
    double worst = 0.0;
    int constrained = 0;
    for (int k = 0; k < 160; ++k) {
      const Measurement m = plant.measure();
      const StepResult a = wrench.step(m, target);
      const StepResult b = thr.step(m, target);
      ASSERT_EQ(a.info.status, b.info.status) << "step " << k;
      const Eigen::Map<const Eigen::Vector4d> f(thr.thruster_command().data());
      worst = std::max({worst, (a.command - b.command).cwiseAbs().maxCoeff(), (a.command - f).cwiseAbs().maxCoeff()});
      constrained += a.info.active_constraints > 0 ? 1 : 0;
      plant.advance(a.command, kTs);
    }
    std::printf("    identity layout, solver %d: largest command difference %.3g N, %d constrained steps of 160\n",
                static_cast<int>(solver), worst, constrained);
    EXPECT_LE(worst, 1e-6) << "solver " << static_cast<int>(solver);
    EXPECT_GT(constrained, 3);  // the cross-check covers constrained steps
  }
}

TEST(ThrusterMpc, DepthStepSettlesWithEveryThrusterInsideItsLimits) {
  ThrusterMpcController c(test::shared_jiaolong_model(), kTs);
  const double depth = 10.0;
  const ThrusterRun run = run_thrusters(c, Vec4(0.0, 0.0, depth, 0.0), 120.0);
  expect_within_limits(run);
  std::printf("    thruster-mpc depth 10 m: overshoot %.2f %%, 2 %% settling %.1f s, fallback %d of %zu\n",
              100.0 * overshoot(run, 2, depth), settling_time(run, 2, depth, 0.02), fallbacks(run), run.status.size());
  EXPECT_LE(overshoot(run, 2, depth), 0.05);
  EXPECT_LE(settling_time(run, 2, depth, 0.02), 60.0);
  EXPECT_NEAR(run.x.back()[6], depth, 1e-3 * depth);
  for (int i : {0, 1, 3}) EXPECT_NEAR(run.x.back()[4 + i], 0.0, 1e-3) << "output " << i;
}

TEST(ThrusterMpc, HeadingStepSettlesWithEveryThrusterInsideItsLimits) {
  ThrusterMpcController c(test::shared_jiaolong_model(), kTs);
  const double psi = 30.0 * kDeg;
  const ThrusterRun run = run_thrusters(c, Vec4(0.0, 0.0, 0.0, psi), 120.0);
  expect_within_limits(run);
  std::printf("    thruster-mpc heading 30 deg: overshoot %.2f %%, 2 %% settling %.1f s, fallback %d of %zu\n",
              100.0 * overshoot(run, 3, psi), settling_time(run, 3, psi, 0.02), fallbacks(run), run.status.size());
  EXPECT_LE(overshoot(run, 3, psi), 0.05);
  EXPECT_LE(settling_time(run, 3, psi, 0.02), 60.0);
  EXPECT_NEAR(run.x.back()[7], psi, 1e-3 * psi);
  for (int i : {0, 1, 2}) EXPECT_NEAR(run.x.back()[4 + i], 0.0, 1e-3) << "output " << i;
}

TEST(ThrusterMpc, HoverReachesItsTargetAfterLosingASternThruster) {
  ThrusterMpcController c(test::shared_jiaolong_model(), kTs);
  const Vec4 target(2.0, 1.0, 1.0, 10.0 * kDeg);
  const Eigen::Index lost = *test::shared_jiaolong_model()->vehicle().thruster_layout.index("stern_port_upper");
  constexpr double kFault = 10.0, kDetect = 2.0;  // s: mid-manoeuvre, then a detection delay
  const ThrusterRun run = run_thrusters(c, target, 150.0, lose_then_tell(lost, kFault, kFault + kDetect));
  expect_within_limits(run);
  std::printf("    thruster-mpc hover, stern_port_upper lost at 10 s (told at 12 s): final error %.2e %.2e %.2e %.2e, "
              "2 %% settling xi %.1f eta %.1f zeta %.1f psi %.1f s\n",
              run.x.back()[4] - target[0], run.x.back()[5] - target[1], run.x.back()[6] - target[2],
              run.x.back()[7] - target[3], settling_time(run, 0, target[0], 0.02), settling_time(run, 1, target[1], 0.02),
              settling_time(run, 2, target[2], 0.02), settling_time(run, 3, target[3], 0.02));
  EXPECT_EQ(c.f_min()[lost], 0.0);
  EXPECT_EQ(c.f_max()[lost], 0.0);
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    if (run.t[k] >= kFault + kDetect) {
      ASSERT_EQ(run.f[k][lost], 0.0) << "t " << run.t[k];
    }
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(run.x.back()[4 + i], target[i], 2e-3 * std::max(1.0, std::abs(target[i]))) << "output " << i;
  }
}

TEST(ThrusterMpc, TheNonlinearFormulationReachesItsTargetAfterLosingAThrusterWithoutAllocating) {
  // formulation = "rti" (control/mpc_rti.hpp) with the thrusters as its inputs: u = B f.
  ThrusterMpcSettings s;
  s.formulation = MpcFormulation::kRti;
  ThrusterMpcController c(test::shared_jiaolong_model(), kTs, s);
  const Vec4 target(2.0, 1.0, 1.0, 10.0 * kDeg);
  const Eigen::Index lost = *test::shared_jiaolong_model()->vehicle().thruster_layout.index("stern_port_upper");
  const ThrusterRun run = run_thrusters(c, target, 150.0, lose_then_tell(lost, 10.0, 12.0), true);
  expect_within_limits(run);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(run.x.back()[4 + i], target[i], 2e-3 * std::max(1.0, std::abs(target[i]))) << "output " << i;
  }
  // Its steps allocate nothing either (a fresh run from rest, with preparations between).
  c.reset(Vec8::Zero(), Vec4::Zero());
  Measurement m;
  Eigen::internal::set_is_malloc_allowed(false);
  int unusable = 0;
  for (int k = 0; k < 10; ++k) {
    m.t = kTs * k;
    unusable += usable(c.step(m, target).info.status) ? 0 : 1;
    c.prepare();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(unusable, 0);
}

TEST(ThrusterMpc, PrepareBetweenSamplesChangesNoThrust) {
  // A thruster is lost and the controller told between a prepare() and the step that follows:
  // the step must still answer exactly as without preparation (the health change drops the
  // prepared prediction and Hessian, not the model).
  const Vec4 target(2.0, 1.0, 1.0, 10.0 * kDeg);
  const Eigen::Index lost = *test::shared_jiaolong_model()->vehicle().thruster_layout.index("stern_port_upper");
  std::vector<ThrusterRun> runs;
  for (const bool prepare : {false, true}) {
    ThrusterMpcController c(test::shared_jiaolong_model(), kTs);
    runs.push_back(run_thrusters(c, target, 30.0, lose_then_tell(lost, 5.0, 7.0), prepare));
  }
  ASSERT_EQ(runs[0].f.size(), runs[1].f.size());
  for (std::size_t k = 0; k < runs[0].f.size(); ++k) {
    ASSERT_TRUE((runs[0].f[k].array() == runs[1].f[k].array()).all())
        << "t " << runs[0].t[k] << ": " << runs[1].f[k].transpose() << " against " << runs[0].f[k].transpose();
    ASSERT_EQ(runs[0].status[k], runs[1].status[k]) << "t " << runs[0].t[k];
  }
}

TEST(ThrusterMpc, PartialEfficiencyScalesItsColumnAndBadHealthIsIgnored) {
  ThrusterMpcController c(test::shared_jiaolong_model(), kTs);
  const Eigen::MatrixXd B = c.allocation_matrix();
  std::vector<double> health(7, 1.0);
  health[6] = 0.5;
  c.set_thruster_health(health);
  EXPECT_EQ(Eigen::VectorXd(c.allocation_matrix().col(6)), Eigen::VectorXd(0.5 * B.col(6)));
  EXPECT_EQ(c.f_max()[6], 870.0);  // still commanded over its whole range
  std::vector<double> wrong(6, 0.0);
  c.set_thruster_health(wrong);  // wrong size: ignored
  health[6] = std::nan("");
  c.set_thruster_health(health);  // not finite: ignored
  EXPECT_EQ(c.health()[6], 0.5);
  health[6] = 7.0;
  c.set_thruster_health(health);  // clamped into [0, 1]
  EXPECT_EQ(c.health()[6], 1.0);
}

TEST(ThrusterMpc, StepAndHealthChangesAllocateNothing) {
  ThrusterMpcController c(test::shared_jiaolong_model(), kTs);
  Measurement m;
  m.y = Vec4(0.1, -0.1, 0.2, 0.05);
  std::vector<double> health(7, 1.0);
  health[0] = 0.0;
  const Vec4 r(2.0, 1.0, 1.0, 0.2);
  ReferencePreview preview = ReferencePreview::Zero(4, c.preview_samples());
  preview.colwise() = r;
  int usable_steps = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 10; ++k) {
    m.t = k * kTs;
    if (k == 5) c.set_thruster_health(health);
    const StepResult a = c.step(m, r);
    c.prepare();
    const StepResult b = c.step(m, r, preview);
    usable_steps += (usable(a.info.status) ? 1 : 0) + (usable(b.info.status) ? 1 : 0);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(usable_steps, 20);
  EXPECT_EQ(c.thruster_command()[0], 0.0);
}

TEST(ThrusterMpc, RestoredStateRepeatsTheSameSteps) {
  ThrusterMpcController c(test::shared_jiaolong_model(), kTs);
  Measurement m;
  const Vec4 r(1.0, 0.5, 1.0, 0.2);
  for (int k = 0; k < 5; ++k) (void)c.step(m, r);
  const ThrusterMpcController::State saved = c.state();
  std::vector<Vec4> first, second;
  for (int k = 0; k < 5; ++k) first.push_back(c.step(m, r).command);
  ASSERT_TRUE(c.restore(saved));
  for (int k = 0; k < 5; ++k) second.push_back(c.step(m, r).command);
  // Equal to round-off, not bit for bit: the active-set fallback reuses the previous solve's
  // factorisation when its warm start begins with that solve's working set (qp/active_set.hpp),
  // a cache the state does not carry; refactorising gives the same solution to ~1e-12.
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(first[k][i], second[k][i], 1e-9 * (1.0 + std::abs(first[k][i]))) << k << " " << i;
  }
  MpcController wrench(test::shared_jiaolong_model(), kTs);
  EXPECT_FALSE(wrench.restore(saved));  // 7 inputs, not 4
}

}  // namespace
}  // namespace uuvmpc
