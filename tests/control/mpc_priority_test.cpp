// [mpc.saturation_priority] (control/mpc_settings.hpp SaturationPriority, control/mpc_supervisor.hpp): a DOF held at its thrust limit
// while its error grows and the QP's plan does not bring it back gets its output weight lowered
// (and restored when it recovers); nothing changes while no DOF saturates; the step stays
// allocation-free.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <Eigen/Dense>

#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/qp/active_set.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.5;

struct Core {
  VehicleModel model;
  IncrementalMpc mpc;
  explicit Core(const MpcSettings& s)
      : model(test::jiaolong()), mpc(model, kTs, s, 4) {
    const ThrusterLimits& lim = model.vehicle().thrusters;
    mpc.set_limits(Eigen::VectorXd(lim.min), Eigen::VectorXd(lim.max),
                   Eigen::VectorXd((lim.max - lim.min) * (kTs / s.rate_full_range_s)));
    mpc.set_input_weight(Eigen::MatrixXd(mpc.settings().R->asDiagonal()));
    mpc.reset(model, Vec8::Zero(), Eigen::VectorXd::Zero(4));
  }
};

MpcSettings with_priority() {
  MpcSettings s;
  s.saturation_priority.enabled = true;
  return s;
}

// The sway measurement runs away at 0.2 m/s whatever the thrust (a current the thrusters cannot
// hold), then comes back to the reference and stays there.
TEST(MpcSaturationPriority, LowersTheWeightOfASaturatedDofAndRestoresItExactly) {
  EXPECT_TRUE(MpcSettings{}.saturation_priority.enabled);  // on by default (docs/mpc.md)
  const MpcSettings s = with_priority();
  Core c(s);
  Measurement m;
  const Vec4 r = Vec4::Zero();
  bool saw_saturated = false, others_untouched = true, stages_ran = false;
  double lowest = 1.0;
  int first_saturated = -1;
  Eigen::internal::set_is_malloc_allowed(false);  // any allocation aborts the test program
  for (int k = 0; k < 160; ++k) {
    m.t = kTs * k;
    m.y = Vec4(0.0, k < 80 ? -0.1 * k : 0.0, 0.0, 0.0);
    const StepResult res = c.mpc.step(c.model, m, r, nullptr);
    if (!usable(res.info.status)) others_untouched = false;
    stages_ran = stages_ran || res.info.held_outputs != 0;  // the lexicographic stages, under the guard
    if (c.mpc.supervisor().saturated()[1] && first_saturated < 0) first_saturated = k;
    saw_saturated = saw_saturated || c.mpc.supervisor().saturated()[1];
    lowest = std::min(lowest, c.mpc.supervisor().weights()[1]);
    for (int i : {0, 2, 3}) {
      if (c.mpc.supervisor().saturated()[static_cast<std::size_t>(i)] || c.mpc.supervisor().weights()[i] != 1.0) {
        others_untouched = false;
      }
    }
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(saw_saturated);
  EXPECT_TRUE(stages_ran);
  EXPECT_TRUE(others_untouched);
  // The level filter needs 2.3 time constants (4.6 s) at the limit; the thrust first ramps up.
  EXPECT_GE(first_saturated, 9);
  EXPECT_LE(first_saturated, 30);
  EXPECT_DOUBLE_EQ(lowest, s.saturation_priority.weight_factor);
  // Recovered: no DOF saturated, every weight 1 and the QP's output weights the configured Q.
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(c.mpc.supervisor().saturated()[static_cast<std::size_t>(i)]) << i;
    EXPECT_EQ(c.mpc.supervisor().weights()[i], 1.0) << i;
    EXPECT_EQ(c.mpc.qp().output_weights()[i], (*c.mpc.settings().Q)[i]) << i;
  }
  std::printf("sway saturated from sample %d; lowest weight %g\n", first_saturated, lowest);
}

// A weight lowered at heading 0 acts on eta alone (the body sway axis is the earth eta axis).
TEST(MpcSaturationPriority, BodySwayWeightMapsOntoEtaAtHeadingZero) {
  const MpcSettings s = with_priority();
  Core c(s);
  Measurement m;
  bool checked = false;
  for (int k = 0; k < 60 && !checked; ++k) {
    m.y = Vec4(0.0, -0.1 * k, 0.0, 0.0);
    (void)c.mpc.step(c.model, m, Vec4::Zero(), nullptr);
    const double w = c.mpc.supervisor().weights()[1];
    if (w < 1.0) {
      // The weights of this step are applied to the next QP.
      m.y[1] -= 0.1;
      (void)c.mpc.step(c.model, m, Vec4::Zero(), nullptr);
      const Vec4 q = c.mpc.qp().output_weights(), Q = *c.mpc.settings().Q;
      EXPECT_DOUBLE_EQ(q[0], Q[0]);
      EXPECT_NEAR(q[1], Q[1] * w, 1e-12 * Q[1]);
      EXPECT_EQ(q[2], Q[2]);
      EXPECT_EQ(q[3], Q[3]);
      checked = true;
    }
  }
  EXPECT_TRUE(checked);
}

// Nothing saturates for long (a hover-sized step, the measurement following the reference): the
// weights never move, and the commands equal those with the priority off, bit for bit. (The
// lexicographic stages may act here: this measurement does not follow the commands, and the plan
// soon asks for full thrust that does not move it. In closed loop, the paper's hover is the same
// with and without them: tests/io/truth_plant_scenario_test.cpp.)
TEST(MpcSaturationPriority, NoChangeWhileNothingSaturates) {
  MpcSettings on = with_priority(), off;
  on.saturation_priority.lexicographic = false;
  off.saturation_priority.enabled = false;
  Core a(on), b(off);
  Measurement m;
  const Vec4 r(2.0, 1.0, 1.0, 0.17);
  for (int k = 0; k < 80; ++k) {
    m.t = kTs * k;
    m.y = r * (1.0 - std::exp(-0.05 * k));  // approaching the reference
    const StepResult ra = a.mpc.step(a.model, m, r, nullptr);
    const StepResult rb = b.mpc.step(b.model, m, r, nullptr);
    ASSERT_EQ(ra.command, rb.command) << k;
    ASSERT_EQ(a.mpc.supervisor().weights(), Vec4(Vec4::Ones())) << k;
  }
}

// The lexicographic stages, checked against the definition solved here from the step's own QP
// data with a fresh exact solver: stage 1 (the sway DOF given up: xi and eta weighted 0), then
// the full QP with zeta and psi kept within the band of stage 1's prediction on every sample.
TEST(MpcSaturationPriority, LexicographicStagesMatchTheirDefinition) {
  const MpcSettings s = with_priority();
  ASSERT_TRUE(s.saturation_priority.lexicographic);  // on by default (docs/mpc.md)
  Core c(s);
  Measurement m;
  // Sway runs away while depth and heading are asked to step (they come, whatever the thrust:
  // the measurement is scripted, so heave and yaw may saturate and be given up too).
  const Vec4 r(0.0, 0.0, 1.0, 0.17);
  int checked = 0, first_held = -1, left_band = 0;
  for (int k = 0; k < 80; ++k) {
    m.t = kTs * k;
    m.y = Vec4(0.0, -0.1 * k, std::min(1.0, 0.02 * k), std::min(0.17, 0.004 * k));
    const bool given_up = c.mpc.supervisor().given_up()[1];
    const StepResult res = c.mpc.step(c.model, m, r, nullptr);
    ASSERT_TRUE(usable(res.info.status)) << k;
    ASSERT_FALSE(res.info.priority_failed) << k;
    if (!given_up) {
      ASSERT_EQ(res.info.held_outputs, 0) << k;
      continue;
    }
    if (first_held < 0) first_held = k;
    const unsigned mask = res.info.held_outputs;
    ASSERT_EQ(mask & 0b0011u, 0u) << k;  // xi and eta given up with sway
    if (mask == 0) continue;             // heave and yaw given up as well: nothing held first
    const IncrementalMpc& mpc = c.mpc;
    const Eigen::MatrixXd& E = mpc.qp().hessian();
    const Eigen::VectorXd& f = mpc.qp().linear();
    const Eigen::MatrixXd& M = mpc.qp().constraints();
    const Eigen::VectorXd& gamma = mpc.qp().bounds();
    const Eigen::MatrixXd& P = mpc.prediction().Phi();
    const Eigen::VectorXd& err = mpc.qp().prediction_error();
    const int np = mpc.settings().Np, n = static_cast<int>(f.size());
    Eigen::VectorXd q1 = mpc.qp().output_weights().replicate(np, 1);
    for (int i = 0; i < np; ++i) {
      for (int o = 0; o < 4; ++o) {
        if (!(mask & (1u << o))) q1[4 * i + o] = 0.0;
      }
    }
    Eigen::MatrixXd E1 = 2.0 * P.transpose() * q1.asDiagonal() * P;
    for (int j = 0; j < n / 4; ++j) E1.block(4 * j, 4 * j, 4, 4) += 2.0 * mpc.qp().input_weight();
    const Eigen::VectorXd f1 = -2.0 * P.transpose() * q1.cwiseProduct(err);
    qp::ActiveSetSolver single(n, M.rows()), stage1(n, M.rows()), stage2(n, M.rows() + 4 * np);
    ASSERT_EQ(single.solve(E, f, M, gamma), qp::QpStatus::kSolved);
    ASSERT_EQ(stage1.solve(E1, f1, M, gamma), qp::QpStatus::kSolved);
    const Eigen::VectorXd x1 = stage1.result().x, x0 = single.result().x;
    Eigen::MatrixXd M2(M.rows() + 4 * np, n);
    Eigen::VectorXd g2(M.rows() + 4 * np);
    M2.topRows(M.rows()) = M;
    g2.head(M.rows()) = gamma;
    const double band[2] = {s.saturation_priority.band_m, s.saturation_priority.band_deg * std::numbers::pi / 180.0};
    const Eigen::VectorXd y1 = P * x1;
    for (int o = 2, row = static_cast<int>(M.rows()); o < 4; ++o) {
      for (int i = 0; i < np; ++i, row += 2) {
        const bool held = (mask & (1u << o)) != 0;
        M2.row(row) = held ? Eigen::RowVectorXd(P.row(4 * i + o)) : Eigen::RowVectorXd::Zero(n);
        M2.row(row + 1) = -M2.row(row);
        g2[row] = held ? y1[4 * i + o] + band[o - 2] : 1.0;
        g2[row + 1] = held ? -y1[4 * i + o] + band[o - 2] : 1.0;
      }
    }
    ASSERT_EQ(stage2.solve(E, f, M2, g2), qp::QpStatus::kSolved);
    const Eigen::VectorXd& applied = mpc.solver().moves();
    // (A first answer that already meets the band is kept; it is then stage 2's optimum too.)
    const Eigen::VectorXd& expected = stage2.result().x;
    EXPECT_LE((applied - expected).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, expected.cwiseAbs().maxCoeff())) << k;
    // The held outputs' prediction is stage 1's, to the band, on every sample.
    const Eigen::VectorXd dy = P * (applied - x1);
    for (int i = 0; i < np; ++i) {
      for (int o = 2; o < 4; ++o) {
        if (mask & (1u << o)) {
          EXPECT_LE(std::abs(dy[4 * i + o]), band[o - 2] * (1.0 + 1e-6)) << k << " " << i;
        }
      }
    }
    // Stage 1 is the best the held outputs can do: the single QP's plan is no better for them.
    const auto J1 = [&](const Eigen::VectorXd& x) { return 0.5 * x.dot(E1 * x) + f1.dot(x); };
    EXPECT_LE(J1(x1), J1(x0) + 1e-9 * std::max(1.0, std::abs(J1(x0)))) << k;
    if ((M2 * x0 - g2).maxCoeff() > 1e-6) ++left_band;  // the single QP would have left the band
    ++checked;
  }
  EXPECT_GE(first_held, 1);
  EXPECT_GE(checked, 10);
  EXPECT_GE(left_band, 1);  // stage 2 changed the answer somewhere: the check above is not vacuous
  std::printf("lexicographic stages from sample %d, checked in %d samples, %d changed\n", first_held, checked,
              left_band);
}

TEST(MpcSaturationPriority, SettingsAreValidated) {
  MpcSettings s;
  s.saturation_priority.leave = 0.95;  // above enter = 0.9
  try {
    s.validate();
    FAIL() << "no error";
  } catch (const SettingError& e) {
    EXPECT_NE(std::string(e.what()).find("saturation_priority.leave"), std::string::npos) << e.what();
  }
  s = MpcSettings{};
  s.saturation_priority.weight_factor = 0.0;
  EXPECT_THROW(s.validate(), SettingError);
  s = MpcSettings{};
  s.saturation_priority.enter = 1.0;
  EXPECT_THROW(s.validate(), SettingError);
}

}  // namespace
}  // namespace uuvmpc
