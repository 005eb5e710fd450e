#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#include "uuvmpc/control/observer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "support/test_paths.hpp"

#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/model/kinematics.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {
namespace {

const VehicleModel& jiaolong() {
  static const VehicleModel model(io::load_vehicle(test::source_path("vehicles/jiaolong.toml")));
  return model;
}

Vec8 true_initial_state() {
  Vec8 x;
  x << 0.3, -0.1, 0.2, 0.02, 1.0, -0.5, 2.0, 0.3;
  return x;
}

class ObserverLinear : public ::testing::TestWithParam<GainUpdate> {};

TEST_P(ObserverLinear, ConvergesFromWrongInitialEstimate) {
  const double Ts = 0.2;
  const VehicleModel& vm = jiaolong();
  const DiscreteModel dm = discretise_vehicle(vm, Vec8::Zero(), Ts);
  ObserverSettings s;
  s.gain_update = GetParam();
  StateObserver obs(s);
  Vec8 x = true_initial_state();
  obs.reset(Vec8::Zero(), dm);
  const Vec4 e0 = (x - obs.estimate()).head<4>().cwiseAbs();
  Vec4 u;
  u << 800.0, -200.0, 400.0, 300.0;
  const int n = 40;  // 8 s
  for (int k = 0; k < n; ++k) {
    const Vec4 y = x.tail<4>();
    ASSERT_EQ(obs.update(dm, u, y), ObserverStatus::kOk);
    x = dm.Ad * x + dm.Bd * u + dm.dd;
  }
  const Vec8 err = x - obs.estimate();
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(std::abs(err(i)), 0.01 * e0(i)) << kStateNames[i];
  }
  for (int i = 4; i < 8; ++i) EXPECT_LT(std::abs(err(i)), 1e-3) << kStateNames[i];
}

std::string gain_update_name(const ::testing::TestParamInfo<GainUpdate>& info) {
  switch (info.param) {
    case GainUpdate::kRiccatiStep: return "riccati_step";
    case GainUpdate::kSteadyState: return "steady_state";
  }
  return "unknown";
}

INSTANTIATE_TEST_SUITE_P(Policies, ObserverLinear,
                         ::testing::Values(GainUpdate::kRiccatiStep, GainUpdate::kSteadyState), gain_update_name);

TEST(Observer, SteadyStateGainStabilisesErrorDynamics) {
  for (const double Ts : {0.1, 0.2, 0.5}) {
    const DiscreteModel dm = discretise_vehicle(jiaolong(), Vec8::Zero(), Ts);
    StateObserver obs(ObserverSettings{});
    obs.reset(Vec8::Zero(), dm);
    const Mat8 Acl = dm.Ad - obs.gain() * StateObserver::output_matrix();
    const double rho = Eigen::EigenSolver<Mat8>(Acl).eigenvalues().cwiseAbs().maxCoeff();
    EXPECT_LT(rho, 1.0) << "Ts=" << Ts;
    // the estimate converges in a few seconds: |lambda|^(5 s / Ts) < 0.1
    EXPECT_LT(std::pow(rho, 5.0 / Ts), 0.1) << "Ts=" << Ts << " rho=" << rho;
  }
}

TEST(Observer, RiccatiStepConvergesToSteadyStateGain) {
  const double Ts = 0.2;
  const DiscreteModel dm = discretise_vehicle(jiaolong(), Vec8::Zero(), Ts);
  ObserverSettings s;
  StateObserver ss(s);
  ss.reset(Vec8::Zero(), dm);
  StateObserver tv(s);
  tv.reset(Vec8::Zero(), discretise_vehicle(jiaolong(), true_initial_state(), Ts));  // other model
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(tv.update(dm, Vec4::Zero(), Vec4::Zero()), ObserverStatus::kOk);
  }
  EXPECT_LT((tv.gain() - ss.gain()).norm(), 1e-6 * ss.gain().norm());
}

class ObserverPlant : public ::testing::TestWithParam<GainUpdate> {};

TEST_P(ObserverPlant, ConvergesOnNonlinearPlantOpenLoop) {
  const double Ts = 0.2;
  const VehicleModel& vm = jiaolong();
  PlantSettings ps;
  ps.thruster_lag = false;
  const Vec8 x0 = true_initial_state();
  Plant plant(vm, ps, x0);
  ObserverSettings s;
  s.gain_update = GetParam();
  StateObserver obs(s);
  Vec8 xh0 = Vec8::Zero();
  xh0.tail<4>() = x0.tail<4>();  // positions from the first measurement, velocities unknown
  obs.reset(xh0, discretise_vehicle(vm, xh0, Ts));
  const Vec4 e0 = (x0 - xh0).head<4>().cwiseAbs();
  Vec4 max_late_err = Vec4::Zero();
  const int n = 100;
  for (int k = 0; k < n; ++k) {
    const double t = k * Ts;
    Vec4 u;
    u << 1500.0 * std::sin(0.05 * t), 300.0, -600.0 * std::cos(0.03 * t), 800.0 * std::sin(0.04 * t);
    const Measurement m = plant.measure();
    const DiscreteModel dm = discretise_vehicle(vm, obs.estimate(), Ts);
    ASSERT_EQ(obs.update(dm, u, m.y), ObserverStatus::kOk);
    plant.advance(u, Ts);
    if (k >= 60) {  // after 12 s
      max_late_err = max_late_err.cwiseMax((plant.state() - obs.estimate()).head<4>().cwiseAbs());
    }
  }
  // 1 % of the initial error, except sway: the model is frozen over each sample (LPV at x^, ZOH)
  // while the plant turns and accelerates, which leaves a bias of about 1.3 mm/s in v here
  // (the Coriolis term -m u r in sway); 2 % covers it.
  const double frac[4] = {0.01, 0.02, 0.01, 0.01};
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(max_late_err(i), frac[i] * e0(i)) << kStateNames[i] << " err " << max_late_err(i);
  }
}

INSTANTIATE_TEST_SUITE_P(Policies, ObserverPlant,
                         ::testing::Values(GainUpdate::kRiccatiStep, GainUpdate::kSteadyState), gain_update_name);

TEST(Observer, NoisyPlantWithThrusterLagStaysClose) {
  const double Ts = 0.2;
  const VehicleModel& vm = jiaolong();
  PlantSettings ps;
  ps.disturbance.noise_std << 0.01, 0.003, 0.01, 0.001;  // the paper's R as variances
  const Vec8 x0 = true_initial_state();
  Plant plant(vm, ps, x0);
  StateObserver obs(ObserverSettings{});
  obs.reset(Vec8::Zero(), discretise_vehicle(vm, Vec8::Zero(), Ts));
  Vec4 max_late_err = Vec4::Zero();
  for (int k = 0; k < 300; ++k) {
    Vec4 u;
    u << 1000.0, 0.0, 500.0, std::sin(0.05 * k * Ts) * 500.0;
    const DiscreteModel dm = discretise_vehicle(vm, obs.estimate(), Ts);
    ASSERT_EQ(obs.update(dm, u, plant.measure().y), ObserverStatus::kOk);
    plant.advance(u, Ts);
    if (k >= 100) max_late_err = max_late_err.cwiseMax((plant.state() - obs.estimate()).head<4>().cwiseAbs());
  }
  // velocity errors driven by noise only: a few cm/s (m/s), < 0.01 rad/s
  EXPECT_LT(max_late_err(0), 0.05);
  EXPECT_LT(max_late_err(1), 0.03);
  EXPECT_LT(max_late_err(2), 0.05);
  EXPECT_LT(max_late_err(3), 0.01);
}

TEST(Observer, HeadingInnovationIsWrapped) {
  const double Ts = 0.2;
  const DiscreteModel dm = discretise_vehicle(jiaolong(), Vec8::Zero(), Ts);
  StateObserver obs(ObserverSettings{});
  Vec8 xh = Vec8::Zero();
  xh(kPsi) = M_PI - 0.05;
  obs.reset(xh, dm);
  Vec4 y = Vec4::Zero();
  y(3) = -M_PI + 0.05;  // 0.1 rad further on, across the wrap
  ASSERT_EQ(obs.update(dm, Vec4::Zero(), y), ObserverStatus::kOk);
  EXPECT_NEAR(obs.innovation()(3), 0.1, 1e-12);
  EXPECT_GT(obs.estimate()(kPsi), M_PI - 0.05);  // moved forward, not back by 2 pi
}

TEST(Observer, InvalidInputHoldsEstimate) {
  const DiscreteModel dm = discretise_vehicle(jiaolong(), Vec8::Zero(), 0.2);
  StateObserver obs(ObserverSettings{});
  obs.reset(true_initial_state(), dm);
  Vec4 y = Vec4::Zero();
  y(2) = std::nan("");
  EXPECT_EQ(obs.update(dm, Vec4::Zero(), y), ObserverStatus::kInvalidInput);
  EXPECT_EQ(obs.estimate(), true_initial_state());
  DiscreteModel bad = dm;
  bad.Ad(0, 0) = INFINITY;
  EXPECT_EQ(obs.update(bad, Vec4::Zero(), Vec4::Zero()), ObserverStatus::kNumericalError);
  EXPECT_EQ(obs.estimate(), true_initial_state());
}

TEST(Observer, SettingsValidationNamesField) {
  ObserverSettings s;
  s.measurement_weight(1) = 0.0;
  try {
    StateObserver obs(s);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("measurement_weight[1]"), std::string::npos) << e.what();
  }
  s = ObserverSettings{};
  s.process_weight(3) = std::nan("");
  try {
    StateObserver obs(s);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("process_weight[3]"), std::string::npos) << e.what();
  }
}

TEST(Observer, UpdateDoesNotAllocate) {
  const DiscreteModel dm = discretise_vehicle(jiaolong(), Vec8::Zero(), 0.2);
  for (const GainUpdate g : {GainUpdate::kRiccatiStep, GainUpdate::kSteadyState}) {
    ObserverSettings s;
    s.gain_update = g;
    StateObserver obs(s);
    obs.reset(Vec8::Zero(), dm);
    Vec4 y;
    y << 0.1, 0.2, 0.3, 0.4;
    ObserverStatus st1, st2;
    bool ok;
    Eigen::internal::set_is_malloc_allowed(false);
    st1 = obs.update(dm, Vec4::Ones(), y);
    st2 = obs.update(dm, Vec4::Ones(), y);
    ok = obs.recompute_steady_state(dm);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(st1, ObserverStatus::kOk);
    EXPECT_EQ(st2, ObserverStatus::kOk);
    EXPECT_TRUE(ok);
  }
}

}  // namespace
}  // namespace uuvmpc
