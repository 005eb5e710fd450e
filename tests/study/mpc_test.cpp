// The MPC of the paper (control/mpc.hpp): prediction, eq. 14, constraints, closed loop, real time.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <cstdio>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "support/hover_loop.hpp"
#include "support/open_water.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/model/kinematics.hpp"
#include "uuvmpc/study/closed_loop.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.5;  // s, the paper scenarios' sample time

class MpcActuator : public ::testing::TestWithParam<ActuatorModel> {};

std::string actuator_name(const ::testing::TestParamInfo<ActuatorModel>& info) {
  return info.param == ActuatorModel::kLag ? "Lag" : "None";
}

TEST_P(MpcActuator, PredictionMatchesTheAugmentedModelRolledForward) {
  const VehicleModel model(test::jiaolong());
  MpcSettings s;
  s.Np = 12;
  s.Nc = 3;
  s.actuator_model = GetParam();
  const MpcController mpc(model, kTs, s);
  const bool lag = GetParam() == ActuatorModel::kLag;
  ASSERT_EQ(mpc.core().models_lag(), lag);  // Jiao-long's time constant is 0.3 s
  const int n = mpc.core().model_states();
  ASSERT_EQ(n, lag ? 12 : 8);
  MpcPrediction p = mpc.core().prediction();  // the controller's prediction part, at x below
  ASSERT_EQ(p.F().cols(), n + 4);
  Vec8 x;
  x << 0.4, 0.1, -0.05, 0.02, 3, -2, 5, 0.6;
  const ActuatedModel md = discretise_actuated(model, x, kTs, lag);
  p.build(md);
  Eigen::VectorXd xa(n + 4);
  xa.head<8>() << 0.01, -0.02, 0.005, 0.001, 0.2, 0.1, -0.03, 0.004;
  if (lag) xa.segment<4>(8) << 30.0, -20.0, 15.0, 40.0;  // increments of the delivered thrust
  xa.tail<4>() << 3, -2, 5, 0.6;
  Eigen::VectorXd dU = Eigen::VectorXd::LinSpaced(12, -50, 80);
  const Eigen::VectorXd Y = p.F() * xa + p.Phi() * dU;
  // Roll eqs. 6-7 forward by hand on z = [x; T] (or x).
  Vec12 dz = Vec12::Zero();
  dz.head(n) = xa.head(n);
  Vec4 y = xa.tail<4>();
  for (int i = 0; i < s.Np; ++i) {
    const Vec4 du = i < s.Nc ? Vec4(dU.segment<4>(4 * i)) : Vec4::Zero();
    dz = md.Ad * dz + md.Bd * du;
    y += dz.segment<4>(4);
    ASSERT_LE((Y.segment<4>(4 * i) - y).norm(), 1e-12 * (1 + y.norm())) << "sample " << i;
  }
  if (lag) {
    // The command reaches the positions only through the lag: no direct effect in one sample
    // beyond what the lagged thrust gives, i.e. the first Markov block is Cm Bd = the lag's share.
    const Mat4 first = p.Phi().block<4, 4>(0, 0);
    EXPECT_LE((first - Mat4(md.Bd.middleRows<4>(4))).norm(), 1e-15);
  }
}

// The vehicle models' Am has exact zero and identity blocks, which MpcPrediction::build's recursion
// uses; a model that couples those blocks must take the general product and still give F and Phi
// of eqs. 8-10. (Jiao-long's lag model with couplings added by hand in each block the pattern
// leaves out: nu rows in eta columns, the eta block, T rows in nu and eta columns, T off-diagonal.)
TEST(Mpc, PredictionOfAModelOutsideTheVehiclePatternMatchesTheRolledForwardModel) {
  const VehicleModel model(test::jiaolong());
  MpcSettings s;
  s.Np = 12;
  s.Nc = 3;
  const MpcController mpc(model, kTs, s);
  ASSERT_EQ(mpc.core().model_states(), 12);
  MpcPrediction p = mpc.core().prediction();
  Vec8 x;
  x << 0.4, 0.1, -0.05, 0.02, 3, -2, 5, 0.6;
  const ActuatedModel base = discretise_actuated(model, x, kTs, true);
  const std::vector<std::pair<int, int>> couplings{{0, 5}, {6, 6}, {9, 1}, {10, 7}, {8, 11}};
  for (const auto& [r, c] : couplings) {
    ActuatedModel md = base;
    md.Ad(r, c) += 0.01;
    p.build(md);
    Eigen::VectorXd xa(16);
    xa.head<12>() << 0.01, -0.02, 0.005, 0.001, 0.2, 0.1, -0.03, 0.004, 30.0, -20.0, 15.0, 40.0;
    xa.tail<4>() << 3, -2, 5, 0.6;
    const Eigen::VectorXd dU = Eigen::VectorXd::LinSpaced(12, -50, 80);
    const Eigen::VectorXd Y = p.F() * xa + p.Phi() * dU;
    Vec12 dz = xa.head<12>();
    Vec4 y = xa.tail<4>();
    for (int i = 0; i < s.Np; ++i) {
      const Vec4 du = i < s.Nc ? Vec4(dU.segment<4>(4 * i)) : Vec4::Zero();
      dz = md.Ad * dz + md.Bd * du;
      y += dz.segment<4>(4);
      ASSERT_LE((Y.segment<4>(4 * i) - y).norm(), 1e-12 * (1 + y.norm())) << "Ad(" << r << ", " << c << "), sample " << i;
    }
  }
}

TEST(Mpc, UnconstrainedMoveEqualsEquation14) {
  Vehicle v = test::jiaolong();
  v.thrusters.max *= 1e4;  // limits far away: the QP's optimum is the unconstrained one
  v.thrusters.min *= 1e4;
  const VehicleModel model(v);
  // Rs of eq. 12 itself (reference_time 0), and the reference trajectory from y(k) (MpcSettings::
  // reference_time): w(k+i) = a w(k+i-1) + (1 - a) r, w(k) = y(k), a = exp(-Ts / T).
  const Vec4 T_ref(2.0, 3.0, 4.0, 5.0);
  for (const bool shaped : {false, true})
  for (QpSolverChoice solver : {QpSolverChoice::kHildreth, QpSolverChoice::kActiveSet}) {
    MpcSettings s;
    s.solver = solver;
    s.reference_time = shaped ? T_ref : Vec4::Zero();
    s.rate_limit = Vec4::Constant(1e9);
    s.Q = Vec4(1.0, 2.0, 0.5, 3.0);
    MpcController mpc(model, kTs, s);
    Vec8 x0 = Vec8::Zero();
    x0.tail<4>() << 1.0, -0.5, 2.0, 0.1;
    const Vec4 u0(100, -20, 50, 10);
    mpc.reset(x0, u0);
    const Vec4 r(1.5, -0.2, 2.5, 0.3);
    const StepResult res = mpc.step({0.0, x0.tail<4>()}, r);
    ASSERT_EQ(res.info.status, StepStatus::kOk);
    // Eq. 14 with the output weight: dU = (Phi' Qbar Phi + Rbar)^-1 Phi' Qbar (Rs - F x_a).
    const Eigen::MatrixXd& Phi = mpc.core().prediction().Phi();
    const MpcSettings& used = mpc.settings();  // Np and R from the vehicle
    const Eigen::VectorXd Qbar = s.Q->replicate(used.Np, 1);
    const Eigen::VectorXd Rbar = used.R->replicate(used.Nc, 1);
    Eigen::VectorXd Rs = r.replicate(used.Np, 1);
    if (shaped) {
      Vec4 w = x0.tail<4>();
      for (int i = 0; i < used.Np; ++i) {
        for (int j = 0; j < 4; ++j) {
          const double a = std::exp(-kTs / T_ref[j]);
          w[j] = a * w[j] + (1.0 - a) * r[j];
        }
        Rs.segment<4>(4 * i) = w;
      }
    }
    const Eigen::MatrixXd lhs = Phi.transpose() * Qbar.asDiagonal() * Phi + Eigen::MatrixXd(Rbar.asDiagonal());
    const Eigen::VectorXd dU = lhs.ldlt().solve(Phi.transpose() * Qbar.asDiagonal() * (Rs - mpc.core().prediction().F() * mpc.core().augmented_state()));
    EXPECT_LE((mpc.last_move_sequence() - dU).norm(), 1e-8 * dU.norm());
    EXPECT_LE((res.command - (u0 + dU.head<4>())).norm(), 1e-8 * dU.head<4>().norm());
    EXPECT_EQ(res.info.qp_iterations, 0);  // the unconstrained optimum is feasible: no sweep
  }
}

TEST(Mpc, ConstraintRowsAreEquation15) {
  const VehicleModel model(test::jiaolong());
  MpcSettings s;
  s.Nc = 3;
  MpcController mpc(model, kTs, s);
  const Eigen::MatrixXd& M = mpc.qp_constraints();
  ASSERT_EQ(M.rows(), 48);
  ASSERT_EQ(M.cols(), 12);
  // C1 u(k-1) + C2 dU is the predicted input sequence: row block i of C2 sums dU blocks 0..i.
  Eigen::VectorXd dU = Eigen::VectorXd::LinSpaced(12, 1, 12);
  const Eigen::VectorXd Md = M * dU;
  for (int i = 0; i < 3; ++i) {
    Vec4 cumulative = Vec4::Zero();
    for (int j = 0; j <= i; ++j) cumulative += dU.segment<4>(4 * j);
    EXPECT_EQ(Vec4(Md.segment<4>(12 + 4 * i)), cumulative);
    EXPECT_EQ(Vec4(Md.segment<4>(4 * i)), -cumulative);
    EXPECT_EQ(Vec4(Md.segment<4>(36 + 4 * i)), Vec4(dU.segment<4>(4 * i)));
  }
}

struct LoopCheck {
  ClosedLoopResult result;
  Vec4 du_max, u_min, u_max;
};

LoopCheck hover_run(const MpcSettings& settings, const Current& current, double duration, const Vec4& target,
                    const Vec4& noise_std = Vec4::Zero()) {
  static const VehicleModel model(test::jiaolong());
  MpcSettings s = settings;
  s.estimator.sensors = with_shorthand(SensorSuite{}, noise_std);  // the estimator is told the noise
  MpcController mpc(model, kTs, s);
  mpc.reset(Vec8::Zero(), Vec4::Zero());
  PlantSettings ps = test::open_water();
  ps.disturbance.current.before = current;
  ps.disturbance.current.after = current;
  ps.disturbance.noise_std = noise_std;
  Plant plant(model, ps, Vec8::Zero());
  ReferenceSchedule ref;
  ref.initial = target;
  LoopCheck out{run_closed_loop(plant, mpc, ref, duration), mpc.du_max(), Vec4(mpc.core().qp().v_min()), Vec4(mpc.core().qp().v_max())};
  return out;
}

void expect_limits_respected(const LoopCheck& c) {
  Vec4 prev = Vec4::Zero();
  for (const LoggedSample& s : c.result.samples) {
    for (int i = 0; i < 4; ++i) {
      ASSERT_LE(s.command[i], c.u_max[i] * (1 + 1e-12)) << "t " << s.t;
      ASSERT_GE(s.command[i], c.u_min[i] * (1 + 1e-12)) << "t " << s.t;
      ASSERT_LE(std::abs(s.command[i] - prev[i]), c.du_max[i] * (1 + 1e-9)) << "rate, t " << s.t << " dof " << i;
      ASSERT_LE(s.thrust[i], c.u_max[i] * (1 + 1e-12));
      ASSERT_GE(s.thrust[i], c.u_min[i] * (1 + 1e-12));
    }
    prev = s.command;
  }
}

TEST(Mpc, HoverTargetIsReachedWithinLimitsAndWithoutSteadyStateError) {
  const Vec4 target(2.0, 1.0, 1.0, 10.0 * std::numbers::pi / 180.0);
  const LoopCheck c = hover_run(MpcSettings{}, Current::Zero(), 150.0, target);
  expect_limits_respected(c);
  const LoggedSample& last = c.result.samples.back();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(last.x[4 + i], target[i], 1e-3 * std::abs(target[i])) << "output " << i;
  EXPECT_EQ(c.result.count(StepStatus::kQpInfeasible) + c.result.count(StepStatus::kNumericalError) +
                c.result.count(StepStatus::kQpNotConverged),
            0);
}

TEST(Mpc, TracksWithoutOffsetUnderAConstantCurrent) {
  const Vec4 target(2.0, 1.0, 1.0, 0.2);
  const LoopCheck c = hover_run(MpcSettings{}, Current(0.15, -0.1, 0.03), 300.0, target);
  expect_limits_respected(c);
  const LoggedSample& last = c.result.samples.back();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(last.x[4 + i], target[i], 2e-3) << "output " << i;
  // The current is held against by thrust, not by luck.
  EXPECT_GT(std::abs(last.thrust[0]), 10.0);
}

// Sum over samples of |command change| / limit: how much the thrusters are worked.
double thrust_variation(const LoopCheck& c) {
  double tv = 0.0;
  for (std::size_t k = 1; k < c.result.samples.size(); ++k) {
    tv += (c.result.samples[k].command - c.result.samples[k - 1].command).cwiseQuotient(c.u_max).cwiseAbs().sum();
  }
  return tv;
}

TEST(Mpc, UnderNoiseTheNoiseBudgetCalmsTheThrusters) {
  // With 5 cm / 1 cm / 0.2 deg noise and Q at the vehicle's rule as it is (noise_budget 0), the
  // noise reaches the thrust; the default budget lowers Q until the linear loop's thrust noise is
  // 5 % of each limit: the thrust activity falls by more than half and the hover still holds.
  MpcSettings loud, calm;
  loud.noise_budget = 0.0;
  const Vec4 target(2.0, 1.0, 1.0, 0.17), noise(0.05, 0.05, 0.01, 0.2 * std::numbers::pi / 180.0);
  const LoopCheck a = hover_run(loud, Current::Zero(), 120.0, target, noise);
  const LoopCheck b = hover_run(calm, Current::Zero(), 120.0, target, noise);
  expect_limits_respected(a);
  expect_limits_respected(b);
  EXPECT_LT(thrust_variation(b), 0.5 * thrust_variation(a));
  for (int i = 0; i < 4; ++i) {  // and it still ends near the target (noise-driven wander only)
    EXPECT_NEAR(b.result.samples.back().x[4 + i], target[i], 0.1 * std::abs(target[i])) << i;
  }
}

TEST(Mpc, TextbookHildrethFallsBackToTheExactSolverAndSaysSo) {
  MpcSettings s;
  s.hildreth = qp::HildrethSettings::textbook();
  const LoopCheck c = hover_run(s, Current::Zero(), 60.0, Vec4(2.0, 1.0, 1.0, 0.17));
  expect_limits_respected(c);
  EXPECT_GT(c.result.count(StepStatus::kQpFallback), 0);
  EXPECT_EQ(c.result.count(StepStatus::kQpNotConverged), 0);
}

TEST(Mpc, HildrethAndActiveSetGiveTheSameClosedLoop) {
  MpcSettings a, b;
  a.solver = QpSolverChoice::kHildreth;
  b.solver = QpSolverChoice::kActiveSet;
  const Vec4 target(2.0, 1.0, 1.0, 0.17);
  const LoopCheck ca = hover_run(a, Current::Zero(), 60.0, target), cb = hover_run(b, Current::Zero(), 60.0, target);
  ASSERT_EQ(ca.result.samples.size(), cb.result.samples.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < ca.result.samples.size(); ++k) {
    worst = std::max(worst, (ca.result.samples[k].x - cb.result.samples[k].x).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 1e-5);
}

TEST(Mpc, WarmStartsChangeTheWorkNotTheAnswer) {
  // The exact solver from the previous multipliers (default), from them shifted one move forward
  // and cold: the same QPs, so the same closed loop to round-off; the work differs. Measured on
  // this transient (30 s): 78 working-set changes from the previous multipliers, 191 from the
  // shifted ones and 226 cold (the shift moves every active rate and thrust limit one move
  // earlier, while the receding plan mostly keeps them where they were).
  const Vec4 target(2.0, 1.0, 1.0, 10.0 * std::numbers::pi / 180.0);
  std::vector<LoopCheck> runs;
  std::vector<long> changes;
  for (const WarmStart w : {WarmStart::kPrevious, WarmStart::kShifted, WarmStart::kNone}) {
    MpcSettings s;
    s.solver = QpSolverChoice::kActiveSet;
    s.warm_start = w;
    runs.push_back(hover_run(s, Current::Zero(), 30.0, target));
    long sum = 0;
    for (const LoggedSample& k : runs.back().result.samples) sum += k.info.qp_iterations;
    changes.push_back(sum);
  }
  EXPECT_EQ(MpcSettings{}.warm_start, WarmStart::kPrevious);
  for (std::size_t r = 1; r < runs.size(); ++r) {
    ASSERT_EQ(runs[r].result.samples.size(), runs[0].result.samples.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < runs[0].result.samples.size(); ++k) {
      worst = std::max(worst, (runs[r].result.samples[k].command - runs[0].result.samples[k].command).cwiseAbs().maxCoeff());
    }
    EXPECT_LE(worst, 1e-6) << "N, warm start " << r;  // thrusts of hundreds of N
  }
  std::printf("[ measured ] working-set changes over 30 s: previous %ld, shifted %ld, cold %ld\n", changes[0],
              changes[1], changes[2]);
  EXPECT_LT(2 * changes[0], changes[1]);
  EXPECT_LT(changes[1], changes[2]);
}

TEST(Mpc, PrepareBetweenSamplesChangesNothingButWhereTheTimeGoes) {
  // prepare() does, between the samples, the work the next step would do before reading its
  // measurement (re-linearisation, prediction, Hessian, the QP's factor): the same computations
  // on the same data, so the run must be the same bit for bit, whatever the settings.
  std::vector<std::pair<const char*, MpcSettings>> cases;
  for (const QpSolverChoice solver : {QpSolverChoice::kHildreth, QpSolverChoice::kActiveSet}) {
    MpcSettings s;
    s.solver = solver;
    cases.emplace_back(solver == QpSolverChoice::kHildreth ? "hildreth" : "active set", s);
    s.relinearise_tolerance = 0.0;
    cases.emplace_back("every sample re-linearised", s);
    s.linearisation = Linearisation::kFixed;
    cases.emplace_back("fixed model", s);
  }
  MpcSettings soft;
  soft.output_limits.zeta_max = 0.9;  // below the 1 m reference: the soft rows and slack are active
  cases.emplace_back("soft output limit", soft);
  MpcSettings shifted;
  shifted.warm_start = WarmStart::kShifted;
  cases.emplace_back("shifted warm start", shifted);
  for (const auto& [label, s] : cases) {
    const ClosedLoopResult with = test::hover_loop(s, kTs, 30.0, true);
    const ClosedLoopResult without = test::hover_loop(s, kTs, 30.0, false);
    ASSERT_EQ(with.samples.size(), without.samples.size()) << label;
    int relinearised = 0, constrained = 0;
    for (std::size_t k = 0; k < with.samples.size(); ++k) {
      const StepInfo& a = with.samples[k].info;
      const StepInfo& b = without.samples[k].info;
      ASSERT_TRUE((with.samples[k].command.array() == without.samples[k].command.array()).all())
          << label << ", sample " << k << ": " << with.samples[k].command.transpose() << " against "
          << without.samples[k].command.transpose();
      ASSERT_EQ(a.status, b.status) << label << ", sample " << k;
      ASSERT_EQ(a.relinearised, b.relinearised) << label << ", sample " << k;
      ASSERT_EQ(a.qp_iterations, b.qp_iterations) << label << ", sample " << k;
      ASSERT_EQ(a.active_constraints, b.active_constraints) << label << ", sample " << k;
      relinearised += a.relinearised ? 1 : 0;
      constrained += a.active_constraints > 0 ? 1 : 0;
    }
    EXPECT_GT(constrained, 0) << label;  // the constrained paths were exercised
    if (s.linearisation == Linearisation::kFixed) {
      EXPECT_EQ(relinearised, 0) << label;
    } else {
      EXPECT_GT(relinearised, 1) << label;
    }
    // The time per sample is step() plus the prepare() before it; without prepare() it is step().
    EXPECT_LE(with.feedback_time_mean_s, with.step_time_mean_s) << label;
    EXPECT_LE(with.feedback_time_max_s, with.step_time_max_s) << label;
    EXPECT_EQ(without.feedback_time_mean_s, without.step_time_mean_s) << label;
    EXPECT_EQ(without.feedback_time_max_s, without.step_time_max_s) << label;
    EXPECT_LE(with.feedback_time_median_s, with.step_time_median_s) << label;
    EXPECT_EQ(without.feedback_time_median_s, without.step_time_median_s) << label;
    // The median is one of the samples' times: between the smallest (> 0) and the largest.
    for (const ClosedLoopResult* r : {&with, &without}) {
      EXPECT_GT(r->step_time_median_s, 0.0) << label;
      EXPECT_LE(r->step_time_median_s, r->step_time_max_s) << label;
    }
  }
}

TEST(Mpc, APreparedStepSurvivesStateAndRestore) {
  // The run state saved after prepare() restores to the same next step (the re-linearisation
  // prepare() did is still reported by that step); reset() forgets the preparation.
  const VehicleModel model(test::jiaolong());
  MpcController a(model, kTs), b(model, kTs), c(model, kTs);
  for (MpcController* mpc : {&a, &b, &c}) mpc->reset(Vec8::Zero(), Vec4::Zero());
  const Vec4 r(2.0, 1.0, 1.0, 0.2);
  Measurement m;
  for (int k = 0; k < 6; ++k) {
    m.t = kTs * k;
    m.y = Vec4(0.02, 0.01, 0.01, 0.002) * k * k;  // moving: every step re-linearises
    const StepResult ra = a.step(m, r);
    const StepResult rc = c.step(m, r);
    ASSERT_TRUE((ra.command.array() == rc.command.array()).all()) << "sample " << k;
    ASSERT_EQ(ra.info.relinearised, rc.info.relinearised) << "sample " << k;
    a.prepare();
  }
  const MpcController::State saved = a.state();
  ASSERT_TRUE(b.restore(saved));
  m.t += kTs;
  m.y += Vec4(0.05, 0.02, 0.02, 0.004);
  const StepResult ra = a.step(m, r), rb = b.step(m, r), rc = c.step(m, r);
  EXPECT_TRUE(ra.info.relinearised);
  for (const StepResult* x : {&rb, &rc}) {
    EXPECT_TRUE((x->command.array() == ra.command.array()).all()) << x->command.transpose() << " against "
                                                                   << ra.command.transpose();
    EXPECT_EQ(x->info.relinearised, ra.info.relinearised);
    EXPECT_EQ(x->info.qp_iterations, ra.info.qp_iterations);
  }
  // Prepared, then reset: the next step is a fresh controller's.
  a.prepare();
  a.reset(Vec8::Zero(), Vec4::Zero());
  MpcController fresh(model, kTs);
  fresh.reset(Vec8::Zero(), Vec4::Zero());
  const StepResult after_reset = a.step(m, r), of_fresh = fresh.step(m, r);
  EXPECT_TRUE((after_reset.command.array() == of_fresh.command.array()).all());
  EXPECT_EQ(after_reset.info.relinearised, of_fresh.info.relinearised);
}

TEST_P(MpcActuator, StepAllocatesNothing) {
  const VehicleModel model(test::jiaolong());
  for (QpSolverChoice solver : {QpSolverChoice::kHildreth, QpSolverChoice::kActiveSet}) {
    MpcSettings s;
    s.solver = solver;
    s.actuator_model = GetParam();
    MpcController mpc(model, kTs, s);
    mpc.reset(Vec8::Zero(), Vec4::Zero());
    Measurement m;
    const Vec4 r(2.0, 1.0, 1.0, 0.2);
    const MpcController::State saved = mpc.state();
    ASSERT_EQ(mpc.core().models_lag(), GetParam() == ActuatorModel::kLag);
    // Any allocation inside step() or restore() trips Eigen's assertion and aborts the test program.
    Eigen::internal::set_is_malloc_allowed(false);
    int unusable = 0, constrained = 0;
    for (int k = 0; k < 20; ++k) {  // constraints become active within these samples
      m.t = 0.5 * k;
      m.measured_velocities = (k % 2 == 0) ? 0 : 0x0F;  // with and without the velocity channels
      const StepResult res = mpc.step(m, r);
      unusable += usable(res.info.status) ? 0 : 1;
      constrained += res.info.active_constraints > 0 ? 1 : 0;
      if (k % 3 != 0) mpc.prepare();  // steps with and without a preparation before them
    }
    const bool restored = mpc.restore(saved);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_TRUE(restored);
    EXPECT_EQ(unusable, 0);
    EXPECT_GT(constrained, 0);  // the constrained (and fallback) paths were exercised too
  }
}

TEST(Mpc, InvalidReferenceHoldsTheLastCommand) {
  const VehicleModel model(test::jiaolong());
  MpcController mpc(model, kTs);
  mpc.reset(Vec8::Zero(), Vec4(10, 0, 0, 0));
  const StepResult res = mpc.step(Measurement{}, Vec4(0, 0, std::numeric_limits<double>::infinity(), 0));
  EXPECT_EQ(res.info.status, StepStatus::kInvalidInput);
  EXPECT_EQ(res.command, Vec4(10, 0, 0, 0));
  Measurement m;
  m.t = std::nan("");
  EXPECT_EQ(mpc.step(m, Vec4::Zero()).info.status, StepStatus::kInvalidInput);
}

// A NaN or flagged channel is replaced by the observer's prediction: the step is
// measurement_fault with a finite command, and the estimate is not corrected on that channel.
TEST(Mpc, InvalidMeasurementChannelIsPredictedThrough) {
  const VehicleModel model(test::jiaolong());
  MpcController mpc(model, kTs);
  mpc.reset(Vec8::Zero(), Vec4::Zero());
  Measurement m;
  m.y[2] = std::nan("");
  const StepResult res = mpc.step(m, Vec4(0, 0, 1, 0));
  EXPECT_EQ(res.info.status, StepStatus::kMeasurementFault);
  EXPECT_EQ(res.info.invalid_outputs, 1u << 2);
  EXPECT_TRUE(res.command.allFinite());
  EXPECT_GT(res.command[2], 0.0);  // still steering towards the depth reference
  // A flagged but finite value (an outlier of 10 m) is ignored as well: the step is the same as
  // with a NaN from the same state.
  MpcController a(model, kTs), b(model, kTs);
  a.reset(Vec8::Zero(), Vec4::Zero());
  b.reset(Vec8::Zero(), Vec4::Zero());
  Measurement outlier, nan;
  outlier.y[0] = 10.0;
  outlier.valid[0] = false;
  nan.y[0] = std::nan("");
  for (int k = 0; k < 5; ++k) {
    outlier.t = nan.t = k * kTs;
    const StepResult ra = a.step(outlier, Vec4(0, 0, 1, 0));
    const StepResult rb = b.step(nan, Vec4(0, 0, 1, 0));
    EXPECT_EQ(ra.info.status, StepStatus::kMeasurementFault);
    EXPECT_EQ(ra.command, rb.command) << "step " << k;
  }
}

// A controller keeps its model alive: built from a temporary (it owns a copy) or from a shared
// model (it shares it), it never holds a reference the caller could destroy.
TEST(Mpc, OwnsOrSharesItsModel) {
  MpcController from_temporary(VehicleModel(test::jiaolong()), kTs);
  auto shared = std::make_shared<const VehicleModel>(test::jiaolong());
  MpcController from_shared(shared, kTs);
  EXPECT_EQ(shared.use_count(), 2);
  EXPECT_EQ(&from_shared.model(), shared.get());
  shared.reset();  // the caller lets go; the controller's model lives on
  Measurement m;
  m.y = Vec4(0.0, 0.0, 0.1, 0.0);
  for (MpcController* c : {&from_temporary, &from_shared}) {
    const StepResult r = c->step(m, Vec4(0.0, 0.0, 1.0, 0.0));
    EXPECT_EQ(r.info.status, StepStatus::kOk);
    EXPECT_GT(r.command[kHeave], 0.0);  // pushes down towards the deeper reference
    EXPECT_EQ(c->model().vehicle().name, test::jiaolong().name);
  }
}

// The run state is a value: saved, stepped on, restored, the controller repeats itself exactly.
TEST(Mpc, RestoredStateRepeatsTheSameSteps) {
  MpcController mpc(VehicleModel(test::jiaolong()), kTs);
  Measurement m;
  const Vec4 r(1.0, 0.5, 1.0, 0.2);
  for (int k = 0; k < 5; ++k) (void)mpc.step(m, r);
  const MpcController::State saved = mpc.state();
  std::vector<Vec4> first, second;
  for (int k = 0; k < 5; ++k) first.push_back(mpc.step(m, r).command);
  ASSERT_TRUE(mpc.restore(saved));
  for (int k = 0; k < 5; ++k) second.push_back(mpc.step(m, r).command);
  // Equal to round-off, not bit for bit: the active-set fallback reuses the previous solve's
  // factorisation when its warm start begins with that solve's working set (qp/active_set.hpp),
  // a cache the state does not carry; refactorising gives the same solution to ~1e-12.
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(first[k][i], second[k][i], 1e-9 * (1.0 + std::abs(first[k][i]))) << k << " " << i;
  }
  MpcSettings other;
  other.Nc = 3;
  MpcController smaller(VehicleModel(test::jiaolong()), kTs, other);
  EXPECT_FALSE(smaller.restore(saved));  // a state of other sizes is refused
}

TEST(Mpc, BadSettingsAreRefusedByName) {
  const VehicleModel model(test::jiaolong());
  MpcSettings s;
  s.Nc = 50;
  s.Np = 10;
  try {
    MpcController mpc(model, kTs, s);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "Nc") << e.what();
    EXPECT_NE(std::string(e.what()).find("Np = 10"), std::string::npos) << e.what();
  }
  s = {};
  s.R = Vec4(1e-6, 1e-6, 0.0, 1e-6);
  EXPECT_THROW(MpcController(model, kTs, s), std::invalid_argument);
  s = {};
  s.hildreth.max_sweeps = 0;
  try {
    MpcController mpc(model, kTs, s);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "hildreth.max_sweeps") << e.what();
  }
  EXPECT_THROW(MpcController(model, 0.0), SettingError);
}

INSTANTIATE_TEST_SUITE_P(Models, MpcActuator, ::testing::Values(ActuatorModel::kLag, ActuatorModel::kNone),
                         actuator_name);

}  // namespace
}  // namespace uuvmpc
