// The nonlinear MPC by real-time iteration (control/mpc_rti.hpp) in closed loop: the plan it
// expects against the nonlinear model, SQP to convergence, prepare(), real time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>
#include <vector>

#include "support/hover_loop.hpp"
#include "support/open_water.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/model/kinematics.hpp"
#include "uuvmpc/study/closed_loop.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.5;
constexpr double kDeg = std::numbers::pi / 180.0;

MpcSettings rti_settings(int iterations = 1) {
  MpcSettings s;
  s.formulation = MpcFormulation::kRti;
  s.rti.max_iterations = iterations;
  s.rti.tolerance = 1e-10;
  return s;
}

/// The plan's outputs against an independent roll-out of its own thrusts: the continuous
/// nonlinear model (x' = f(x, T + R(psi)^T d), T' = (u - T) / tau) by RK4 at Ts / 200, from the
/// plan's start. Returns the largest position error (m) and heading error (rad).
std::pair<double, double> plan_mismatch(const VehicleModel& model, const MpcPlan& p, bool lag) {
  const double tau = model.vehicle().thrusters.time_constant;
  const int fine = 200;
  const double h = kTs / fine;
  Vec8 x = p.start.head<8>();
  Vec4 T = p.start.segment<4>(8);
  const Vec4 d = p.start.tail<4>();
  using Vec12d = Eigen::Matrix<double, 12, 1>;
  const auto rhs = [&](const Vec12d& s, const Vec4& u) {
    const Vec8 xs = s.head<8>();
    const double c = std::cos(xs[kPsi]), sn = std::sin(xs[kPsi]);
    const Vec4 force(c * d[0] + sn * d[1], -sn * d[0] + c * d[1], d[2], d[3]);
    const Vec4 Ts_ = lag ? Vec4(s.tail<4>()) : u;
    Vec12d out;
    out.head<8>() = model.derivative(xs, Ts_ + force);
    out.tail<4>() = lag ? Vec4((u - s.tail<4>()) / tau) : Vec4::Zero();
    return out;
  };
  double pos = 0.0, psi = 0.0;
  Vec12d s;
  s << x, T;
  for (int t = 0; t < p.thrust.rows(); ++t) {
    const Vec4 u = p.thrust.row(t).transpose();
    for (int i = 0; i < fine; ++i) {
      const Vec12d k1 = rhs(s, u), k2 = rhs(s + 0.5 * h * k1, u), k3 = rhs(s + 0.5 * h * k2, u), k4 = rhs(s + h * k3, u);
      s += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    for (int o = 0; o < 3; ++o) pos = std::max(pos, std::abs(s[kXi + o] - p.outputs(t, o)));
    psi = std::max(psi, std::abs(s[kPsi] - p.outputs(t, 3)));
  }
  return {pos, psi};
}

/// A turn while moving: surge at 1 m/s along the heading, then a 90 deg turn (the reference
/// moves with the vehicle's path), measured over the first `samples` steps of the turn.
struct PlanErrors {
  double pos = 0.0, psi = 0.0;
  int sqp_iterations_max = 0;
  std::vector<double> pos_each;  ///< per sample
  /// The median of the per-sample position errors.
  [[nodiscard]] double pos_median() const {
    std::vector<double> v = pos_each;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  }
  /// The last step's plan of `mpc` against the fine roll-out, and its SQP iterations.
  void add(const VehicleModel& model, const MpcController& mpc) {
    const MpcPlan p = mpc.plan();
    EXPECT_TRUE(p.valid);
    const auto [pos_k, psi_k] = plan_mismatch(model, p, mpc.core().models_lag());
    pos = std::max(pos, pos_k);
    psi = std::max(psi, psi_k);
    pos_each.push_back(pos_k);
    sqp_iterations_max = std::max(sqp_iterations_max, mpc.core().last_iterations());
  }
};

PlanErrors turn_while_moving(const MpcSettings& s, int samples) {
  static const VehicleModel model(test::jiaolong());
  MpcController mpc(model, kTs, s);
  Vec8 x0 = Vec8::Zero();
  x0[kU] = 1.0;
  mpc.reset(x0, Vec4::Zero());
  Plant plant(model, test::open_water(), x0);
  PlanErrors e;
  for (int k = 0; k < 40 + samples; ++k) {
    const double t = k * kTs;
    // 1 m/s north for 20 s, then a 90 deg turn to the east at the same speed.
    const double t_turn = 20.0;
    Vec4 r(std::min(t, t_turn) + 5.0, std::max(0.0, t - t_turn), 0.0, t < t_turn ? 0.0 : 90.0 * kDeg);
    Measurement m = plant.measure();
    m.t = t;
    const StepResult res = mpc.step(m, r);
    EXPECT_TRUE(usable(res.info.status)) << "t " << t;
    if (k >= 40) e.add(model, mpc);
    plant.advance(res.command, kTs);
  }
  return e;
}

TEST(Rti, ConvergedSqpPlanMatchesAFineNonlinearRollOut) {
  // At convergence the linearisation point is the answer: the plan's outputs are the RK4 map's,
  // which a roll-out at Ts / 200 of the continuous model must reproduce to 1 mm.
  const PlanErrors sqp = turn_while_moving(rti_settings(30), 20);
  const PlanErrors rti = turn_while_moving(rti_settings(1), 20);
  const PlanErrors lpv = turn_while_moving(MpcSettings{}, 20);
  std::printf("[ measured ] plan against a fine nonlinear roll-out, 90 deg turn at 1 m/s, largest (median) over "
              "20 samples: LPV %.4g (%.4g) m / %.4g deg, RTI %.4g (%.4g) m / %.4g deg, SQP %.4g (%.4g) m / %.4g deg "
              "(%d QPs at most)\n",
              lpv.pos, lpv.pos_median(), lpv.psi / kDeg, rti.pos, rti.pos_median(), rti.psi / kDeg, sqp.pos,
              sqp.pos_median(), sqp.psi / kDeg, sqp.sqp_iterations_max);
  EXPECT_LE(sqp.pos, 1e-3);
  EXPECT_LE(sqp.psi, 1e-3);
  EXPECT_LT(sqp.sqp_iterations_max, 30) << "SQP converged within its iterations";
  // The reason for the nonlinear MPC: the LPV plan's own outputs are far off on this manoeuvre.
  EXPECT_GT(lpv.pos, 10.0 * sqp.pos);
}

/// A 5 m dive from rest (the heave thrust saturates), the plan's mismatch over its first samples.
PlanErrors dive(const MpcSettings& s, int samples) {
  static const VehicleModel model(test::jiaolong());
  MpcController mpc(model, kTs, s);
  mpc.reset(Vec8::Zero(), Vec4::Zero());
  Plant plant(model, test::open_water(), Vec8::Zero());
  PlanErrors e;
  for (int k = 0; k < samples; ++k) {
    Measurement m = plant.measure();
    m.t = k * kTs;
    const StepResult res = mpc.step(m, Vec4(0.0, 0.0, 5.0, 0.0));
    EXPECT_TRUE(usable(res.info.status));
    e.add(model, mpc);
    plant.advance(res.command, kTs);
  }
  return e;
}

TEST(Rti, ConvergedSqpPlanOfADiveMatchesAFineNonlinearRollOut) {
  const PlanErrors sqp = dive(rti_settings(30), 30);
  const PlanErrors rti = dive(rti_settings(1), 30);
  const PlanErrors lpv = dive(MpcSettings{}, 30);
  std::printf("[ measured ] plan against a fine nonlinear roll-out, 5 m dive, largest (median) over 30 samples: "
              "LPV %.4g (%.4g) m, RTI %.4g (%.4g) m, SQP %.4g (%.4g) m (%d QPs at most)\n",
              lpv.pos, lpv.pos_median(), rti.pos, rti.pos_median(), sqp.pos, sqp.pos_median(), sqp.sqp_iterations_max);
  EXPECT_LE(sqp.pos, 1e-3);
  EXPECT_LT(sqp.sqp_iterations_max, 30);
}

TEST(Rti, HoverTargetIsReachedWithinLimitsAndWithoutSteadyStateError) {
  for (int iterations : {1, 10}) {
    const ClosedLoopResult r = test::hover_loop(rti_settings(iterations), kTs, 150.0, true);
    const LoggedSample& last = r.samples.back();
    const Vec4 target(2.0, 1.0, 1.0, 10.0 * kDeg);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(last.x[4 + i], target[i], 1e-3 * std::abs(target[i])) << "output " << i;
    EXPECT_EQ(r.unusable_steps(), 0) << iterations;
  }
}

TEST(Rti, PrepareBetweenSamplesChangesNothingButWhereTheTimeGoes) {
  std::vector<std::pair<const char*, MpcSettings>> cases;
  cases.emplace_back("rti", rti_settings(1));
  MpcSettings every = rti_settings(1);
  every.relinearise_tolerance = 0.0;
  cases.emplace_back("rti, linearised every sample", every);
  cases.emplace_back("sqp", rti_settings(8));
  MpcSettings soft = rti_settings(1);
  soft.output_limits.zeta_max = 0.9;
  cases.emplace_back("rti, soft depth limit", soft);
  for (const auto& [label, s] : cases) {
    const ClosedLoopResult with = test::hover_loop(s, kTs, 30.0, true), without = test::hover_loop(s, kTs, 30.0, false);
    ASSERT_EQ(with.samples.size(), without.samples.size()) << label;
    int relinearised = 0, kept = 0;
    for (std::size_t k = 0; k < with.samples.size(); ++k) {
      ASSERT_TRUE((with.samples[k].command.array() == without.samples[k].command.array()).all()) << label << " " << k;
      ASSERT_EQ(with.samples[k].info.qp_iterations, without.samples[k].info.qp_iterations) << label << " " << k;
      ASSERT_EQ(with.samples[k].info.relinearised, without.samples[k].info.relinearised) << label << " " << k;
      if (k + 1 < with.samples.size()) (with.samples[k].info.relinearised ? relinearised : kept) += 1;  // (the last: no step)
    }
    EXPECT_GT(relinearised, 0) << label;
    std::printf("[ measured ] %s: %d of %d samples re-linearised\n", label, relinearised, relinearised + kept);
    if (s.relinearise_tolerance == 0.0) {
      EXPECT_EQ(kept, 0) << label;
    }
  }
}

TEST(Rti, StepAllocatesNothing) {
  const VehicleModel model(test::jiaolong());
  for (int iterations : {1, 6}) {
    for (bool soft : {false, true}) {
      MpcSettings s = rti_settings(iterations);
      if (soft) s.output_limits.zeta_max = 0.5;
      MpcController mpc(model, kTs, s);
      mpc.reset(Vec8::Zero(), Vec4::Zero());
      const MpcController::State saved = mpc.state();
      Measurement m;
      const Vec4 r(2.0, 1.0, 1.0, 0.2);
      Eigen::internal::set_is_malloc_allowed(false);
      int unusable = 0, constrained = 0;
      for (int k = 0; k < 20; ++k) {
        m.t = kTs * k;
        m.y = Vec4(0.02, 0.01, 0.01, 0.002) * k;
        const StepResult res = mpc.step(m, r);
        unusable += usable(res.info.status) ? 0 : 1;
        constrained += res.info.active_constraints > 0 ? 1 : 0;
        if (k % 3 != 0) mpc.prepare();
      }
      const bool restored = mpc.restore(saved);
      Eigen::internal::set_is_malloc_allowed(true);
      EXPECT_TRUE(restored);
      EXPECT_EQ(unusable, 0) << iterations << " " << soft;
      EXPECT_GT(constrained, 0) << iterations << " " << soft;
    }
  }
}

TEST(Rti, RestoredStateRepeatsTheSameStepsWithNewSensitivitiesEverySample) {
  // MpcController::restore(): with relinearise_tolerance = 0 nothing outside the state is kept,
  // so a restored controller repeats the original's steps bit for bit.
  const VehicleModel model(test::jiaolong());
  MpcSettings s = rti_settings(1);
  s.relinearise_tolerance = 0.0;
  MpcController a(model, kTs, s), b(model, kTs, s);
  a.reset(Vec8::Zero(), Vec4::Zero());
  b.reset(Vec8::Zero(), Vec4::Zero());
  const Vec4 r(2.0, 1.0, 1.0, 0.2);
  Measurement m;
  MpcController::State saved;
  std::vector<Vec4> original;
  for (int k = 0; k < 12; ++k) {
    m.t = kTs * k;
    m.y = Vec4(0.02, 0.01, 0.01, 0.002) * k * k;
    if (k == 6) saved = a.state();
    const StepResult res = a.step(m, r);
    if (k >= 6) original.push_back(res.command);
    a.prepare();
  }
  ASSERT_TRUE(b.restore(saved));
  for (int k = 6; k < 12; ++k) {
    m.t = kTs * k;
    m.y = Vec4(0.02, 0.01, 0.01, 0.002) * k * k;
    const StepResult res = b.step(m, r);
    EXPECT_TRUE((res.command.array() == original[static_cast<std::size_t>(k - 6)].array()).all()) << "sample " << k;
  }
}

TEST(Rti, SqpStopsAtAStationaryPoint) {
  // From SQP's answer, one more Gauss-Newton QP moves nothing beyond the tolerance: the answer
  // is a fixed point of the iteration (the first-order conditions of the OCP, as the QP's are).
  static const VehicleModel model(test::jiaolong());
  MpcSettings s = rti_settings(40);
  MpcController a(model, kTs, s);
  a.reset(Vec8::Zero(), Vec4::Zero());
  Plant plant(model, test::open_water(), Vec8::Zero());
  for (int k = 0; k < 6; ++k) {
    Measurement m = plant.measure();
    m.t = k * kTs;
    const StepResult res = a.step(m, Vec4(2.0, 1.0, 1.0, 0.5));
    ASSERT_TRUE(usable(res.info.status));
    EXPECT_LT(a.core().last_iterations(), 40) << "sample " << k;
    EXPECT_GT(a.core().last_iterations(), 1) << "sample " << k;
    plant.advance(res.command, kTs);
  }
}

}  // namespace
}  // namespace uuvmpc
