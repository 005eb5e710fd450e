// MpcSettings::relinearise_tolerance: the time-variant MPC keeps its model (and F, Phi, E and
// the QP factorisations) while the quasi-LPV A at the estimate stays within the tolerance of the
// A it was built from, and re-linearises otherwise; 0 re-linearises every sample.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "support/open_water.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/study/closed_loop.hpp"

namespace uuvmpc {
namespace {

constexpr double kTs = 0.5;  // s

Vec4 hover_target() { return Vec4(2.0, 1.0, 1.0, 10.0 * std::numbers::pi / 180.0); }

/// What each step of a hover manoeuvre did: the estimate it linearised at (the observer's
/// before the step), whether it re-linearised, the Hessian it solved with, and its command.
struct Trace {
  std::vector<Vec8> estimate;
  std::vector<bool> relinearised;
  std::vector<Eigen::MatrixXd> hessian;
  std::vector<Vec4> command;
  std::vector<Vec8> plant;
};

Trace hover_trace(const MpcSettings& s, double duration) {
  MpcController mpc(test::jiaolong_model(), kTs, s);
  mpc.reset(Vec8::Zero(), Vec4::Zero());
  Plant plant(test::jiaolong_model(), test::open_water(), Vec8::Zero());
  Trace t;
  const int steps = static_cast<int>(duration / kTs);
  for (int k = 0; k < steps; ++k) {
    const Measurement m = plant.measure();
    t.estimate.push_back(mpc.estimator().vehicle_state());
    const StepResult res = mpc.step(m, hover_target());
    EXPECT_TRUE(usable(res.info.status)) << "step " << k;
    t.relinearised.push_back(res.info.relinearised);
    t.hessian.push_back(mpc.qp_hessian());
    t.command.push_back(res.command);
    for (int j = 0; j < 50; ++j) plant.step(res.command, kTs / 50);
    t.plant.push_back(plant.state());
  }
  return t;
}

double model_change(const Vec8& x, const Vec8& x_lin) {
  LpvModel a, b;
  test::jiaolong_model().lpv(x, a);
  test::jiaolong_model().lpv(x_lin, b);
  return kTs * (a.A - b.A).cwiseAbs().maxCoeff();
}

TEST(Relinearise, ZeroToleranceReLinearisesEverySample) {
  MpcSettings s;
  s.relinearise_tolerance = 0.0;
  const Trace t = hover_trace(s, 30.0);
  for (std::size_t k = 0; k < t.relinearised.size(); ++k) EXPECT_TRUE(t.relinearised[k]) << "step " << k;
}

TEST(Relinearise, KeptModelIsWithinTheToleranceOfTheEstimatesOwn) {
  const MpcSettings s;  // the default tolerance
  ASSERT_GT(s.relinearise_tolerance, 0.0);
  const Trace t = hover_trace(s, 90.0);
  ASSERT_TRUE(t.relinearised.front());  // the first step has nothing to keep
  Vec8 x_lin = t.estimate.front();
  int kept = 0, kept_after_60s = 0;
  for (std::size_t k = 1; k < t.estimate.size(); ++k) {
    const double change = model_change(t.estimate[k], x_lin);
    if (t.relinearised[k]) {
      // Re-linearised only because the operating point had moved beyond the tolerance.
      EXPECT_GT(change, s.relinearise_tolerance) << "step " << k;
      x_lin = t.estimate[k];
    } else {
      EXPECT_LE(change, s.relinearise_tolerance) << "step " << k;
      // A kept model keeps E bit for bit: the solvers reuse their factorisations.
      EXPECT_TRUE(t.hessian[k] == t.hessian[k - 1]) << "step " << k;
      ++kept;
      kept_after_60s += k * kTs >= 60.0 ? 1 : 0;
    }
  }
  // It does act: most of the manoeuvre's samples keep the model, every settled one does.
  EXPECT_GT(kept, static_cast<int>(t.estimate.size()) / 2);
  EXPECT_EQ(kept_after_60s, static_cast<int>(t.estimate.size()) - 120);
}

TEST(Relinearise, DefaultFollowsTheEverySampleControllerClosely) {
  MpcSettings every;
  every.relinearise_tolerance = 0.0;
  const Trace a = hover_trace(every, 90.0), b = hover_trace(MpcSettings{}, 90.0);
  ASSERT_EQ(a.plant.size(), b.plant.size());
  double position = 0.0, thrust = 0.0;
  for (std::size_t k = 0; k < a.plant.size(); ++k) {
    position = std::max(position, (a.plant[k].tail<4>() - b.plant[k].tail<4>()).cwiseAbs().maxCoeff());
    thrust = std::max(thrust, (a.command[k] - b.command[k]).cwiseAbs().maxCoeff());
  }
  // Measured 1.3e-7 m (rad) and a few mN: the kept models change the manoeuvre by far less than
  // any figure the metrics print. The bounds leave two decades.
  EXPECT_LT(position, 1e-5);
  EXPECT_LT(thrust, 1.0);  // N (the thrust limits are kN)
  EXPECT_GT(position, 0.0);  // the two are different controllers (else this test tests nothing)
}

TEST(Relinearise, KeptModelStepsAllocateNothingAndRestoreRepeatsThem) {
  MpcController mpc(test::jiaolong_model(), kTs);
  mpc.reset(Vec8::Zero(), Vec4::Zero());
  Plant plant(test::jiaolong_model(), test::open_water(), Vec8::Zero());
  std::vector<Measurement> ms;
  for (int k = 0; k < 160; ++k) {  // 80 s: settled
    ms.push_back(plant.measure());
    const StepResult res = mpc.step(ms.back(), hover_target());
    for (int j = 0; j < 50; ++j) plant.step(res.command, kTs / 50);
  }
  const MpcController::State saved = mpc.state();
  std::vector<Vec4> first, second;
  int kept = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 20; ++k) {
    const StepResult res = mpc.step(plant.measure(), hover_target());
    kept += res.info.relinearised ? 0 : 1;
    first.push_back(res.command);
  }
  const bool restored = mpc.restore(saved);
  for (int k = 0; k < 20; ++k) second.push_back(mpc.step(plant.measure(), hover_target()).command);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(restored);
  EXPECT_EQ(kept, 20);
  EXPECT_EQ(first, second);  // the restored state carries the kept model
}

TEST(Relinearise, ToleranceOutOfRangeIsRefusedByName) {
  MpcSettings s;
  s.relinearise_tolerance = -1e-3;
  try {
    MpcController mpc(test::jiaolong_model(), kTs, s);
    FAIL();
  } catch (const SettingError& e) {
    EXPECT_EQ(e.key(), "relinearise_tolerance") << e.what();
  }
  s.relinearise_tolerance = std::nan("");
  EXPECT_THROW(MpcController(test::jiaolong_model(), kTs, s), SettingError);
}

}  // namespace
}  // namespace uuvmpc
