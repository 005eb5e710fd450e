// The MPC never reports `ok` on a QP answer it did not verify, and every command is finite and
// within the thrust and rate limits, on random bounded measurements and references.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "support/test_names.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.5;

struct EdgeCase {
  std::string name;
  QpSolverChoice solver;
  bool textbook;
};

class MpcRandomInputs : public ::testing::TestWithParam<EdgeCase> {};

TEST_P(MpcRandomInputs, OkOnlyWhenVerifiedAndCommandsWithinLimits) {
  const VehicleModel model(test::jiaolong());
  MpcSettings s;
  s.solver = GetParam().solver;
  if (GetParam().textbook) s.hildreth = qp::HildrethSettings::textbook();
  MpcController mpc(model, kTs, s);
  mpc.reset(Vec8::Zero(), Vec4::Zero());
  const Vec4 u_min = mpc.core().qp().v_min();
  const Vec4 u_max = mpc.core().qp().v_max();
  const Vec4 du_max = mpc.du_max();
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> position(-50.0, 50.0);
  std::uniform_real_distribution<double> angle(-3.2, 3.2);
  std::uniform_int_distribution<int> hold(1, 40);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Measurement m;
  Vec4 r = Vec4::Zero();
  Vec4 u_prev = Vec4::Zero();
  int ok = 0, until_new_reference = 0;
  // 10^5 steps for the exact solver, 10^4 for textbook Hildreth; 2000 for Hildreth's 500-sweep
  // default, which is slow on saturated QPs.
  // Under AddressSanitizer (the debug preset, -O0) a tenth of that, to keep CI within its budget.
#if defined(__SANITIZE_ADDRESS__)
  constexpr int kScale = 10;
#else
  constexpr int kScale = 1;
#endif
  const int kSteps =
      (GetParam().solver == QpSolverChoice::kActiveSet ? 100000 : GetParam().textbook ? 10000 : 2000) / kScale;
  for (int k = 0; k < kSteps; ++k) {
    m.t = kTs * k;
    // Bounded but arbitrary: jumps in the measurement as well as in the reference.
    m.y << position(rng), position(rng), position(rng), angle(rng);
    // Now and then a channel is flagged invalid or reads NaN (a sensor fault): predicted through.
    for (int i = 0; i < 4; ++i) {
      const double p = unit(rng);
      m.valid[i] = p >= 0.03;
      if (p < 0.01) m.y[i] = std::nan("");
    }
    if (until_new_reference-- <= 0) {
      r << position(rng), position(rng), position(rng), angle(rng);
      until_new_reference = hold(rng);
    }
    const StepResult res = mpc.step(m, r);
    ASSERT_TRUE(res.command.allFinite()) << "step " << k;
    for (int i = 0; i < 4; ++i) {
      ASSERT_GE(res.command[i], u_min[i] - 1e-9 * (1 + std::abs(u_min[i]))) << "step " << k << " dof " << i;
      ASSERT_LE(res.command[i], u_max[i] + 1e-9 * (1 + std::abs(u_max[i]))) << "step " << k << " dof " << i;
      ASSERT_LE(std::abs(res.command[i] - u_prev[i]), du_max[i] * (1 + 1e-9) + 1e-9) << "step " << k << " dof " << i;
    }
    ASSERT_NE(res.info.status, StepStatus::kInvalidInput) << "step " << k;  // faults are predicted through
    if (res.info.status == StepStatus::kOk || res.info.status == StepStatus::kMeasurementFault) {
      ++ok;
      ASSERT_TRUE(res.info.qp_verified) << "step " << k << ": ok on an unverified QP answer";
      ASSERT_TRUE(std::isfinite(res.info.qp_max_violation)) << "step " << k;
    }
    u_prev = res.command;
  }
  // With such inputs the limits are active at almost every step: Hildreth's default and textbook
  // rules then rarely verify (the steps are qp_fallback), the active-set solver does.
  if (GetParam().solver == QpSolverChoice::kActiveSet) {
    EXPECT_GT(ok, 0);  // the verified path is exercised too
  }
}

INSTANTIATE_TEST_SUITE_P(
    Solvers, MpcRandomInputs,
    ::testing::Values(EdgeCase{"hildreth", QpSolverChoice::kHildreth, false},
                      EdgeCase{"hildreth_textbook", QpSolverChoice::kHildreth, true},
                      EdgeCase{"active_set", QpSolverChoice::kActiveSet, false}),
    test::NameMemberParamName{});

}  // namespace
}  // namespace uuvmpc
