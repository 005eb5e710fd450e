// The MPC's observer with the thrusters' lag and optional velocity channels
// (control/extended_observer.hpp), and the lag model it runs on (model/discretise.hpp).
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#include "uuvmpc/control/extended_observer.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "support/test_paths.hpp"

#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {
namespace {

const VehicleModel& jiaolong() {
  static const VehicleModel model(io::load_vehicle(test::source_path("vehicles/jiaolong.toml")));
  return model;
}

Vec8 moving_state() {
  Vec8 x;
  x << 0.3, -0.1, 0.2, 0.02, 1.0, -0.5, 2.0, 0.3;
  return x;
}

TEST(ActuatedModel, LagBlockIsTheExactFirstOrderStep) {
  const double Ts = 0.5, tau = jiaolong().vehicle().thrusters.time_constant;
  ASSERT_GT(tau, 0.0);
  const ActuatedModel m = discretise_actuated(jiaolong(), moving_state(), Ts, true);
  ASSERT_TRUE(m.lag);
  const double a = std::exp(-Ts / tau);
  EXPECT_LE((m.Ad.bottomRightCorner<4, 4>() - a * Mat4::Identity()).norm(), 1e-12);
  EXPECT_LE((m.Bd.bottomRows<4>() - (1.0 - a) * Mat4::Identity()).norm(), 1e-12);
  EXPECT_LE((m.Ad.bottomLeftCorner<4, 8>().norm()), 1e-15);  // T does not depend on x
}

TEST(ActuatedModel, DeliveredThrustHeldAtTheCommandGivesTheModelWithoutLag) {
  // With T(k) = u and u held, T stays u: the x part must then step exactly as the lag-free
  // model, i.e. Ad[x,x] = Ad8 and Ad[x,T] + Bd[x] = Bd8 (and the same affine term).
  const double Ts = 0.5;
  const DiscreteModel d8 = discretise_vehicle(jiaolong(), moving_state(), Ts);
  const ActuatedModel m = discretise_actuated(jiaolong(), moving_state(), Ts, true);
  const double scale = d8.Bd.norm();
  EXPECT_LE((m.Ad.topLeftCorner<8, 8>() - d8.Ad).norm(), 1e-12);
  EXPECT_LE((Mat84(m.Ad.topRightCorner<8, 4>() + m.Bd.topRows<8>()) - d8.Bd).norm(), 1e-10 * scale);
  EXPECT_LE((m.dd.head<8>() - d8.dd).norm(), 1e-10 * (1.0 + d8.dd.norm()));
}

TEST(ActuatedModel, WithoutLagTheThrustStatesAreDecoupledZeros) {
  const double Ts = 0.5;
  const DiscreteModel d8 = discretise_vehicle(jiaolong(), moving_state(), Ts);
  for (const ActuatedModel& m : {discretise_actuated(jiaolong(), moving_state(), Ts, false), actuated_without_lag(d8)}) {
    EXPECT_FALSE(m.lag);
    EXPECT_EQ(Mat8(m.Ad.topLeftCorner<8, 8>()), d8.Ad);
    EXPECT_EQ(Mat84(m.Bd.topRows<8>()), d8.Bd);
    EXPECT_EQ(m.Ad.rightCols<4>().norm(), 0.0);
    EXPECT_EQ(m.Ad.bottomRows<4>().norm(), 0.0);
    EXPECT_EQ(m.Bd.bottomRows<4>().norm(), 0.0);
    const DiscreteModel back = m.vehicle_part();
    EXPECT_EQ(back.Ad, d8.Ad);
    EXPECT_EQ(back.Bd, d8.Bd);
  }
}

TEST(ActuatedModel, PredictsThePlantWithLagOverOneSample) {
  // The plant (RK4, dt 1 ms) from rest with T(0) = 0 and a held command: one sample of the
  // linearised lag model at rest agrees to the (small) nonlinearity of one sample.
  const double Ts = 0.5;
  PlantSettings ps;
  ps.dt = 1e-3;
  Plant plant(jiaolong(), ps, Vec8::Zero());
  const Vec4 u(2000.0, 400.0, 1000.0, 2000.0);
  plant.advance(u, Ts);
  const ActuatedModel m = discretise_actuated(jiaolong(), Vec8::Zero(), Ts, true);
  const Vec12 z = m.Bd * u + m.dd;
  EXPECT_LE((z.tail<4>() - plant.delivered_thrust()).norm(), 1e-6 * u.norm());
  EXPECT_LE((z.head<8>() - plant.state()).norm(), 1e-3 * plant.state().norm());
  // The lag-free model gets the velocities clearly wrong (about twice too fast here).
  const DiscreteModel d8 = discretise_vehicle(jiaolong(), Vec8::Zero(), Ts);
  const Vec8 x8 = d8.Bd * u + d8.dd;
  EXPECT_GT((x8 - plant.state()).head<4>().norm(), 10.0 * (z.head<8>() - plant.state()).head<4>().norm());
}

TEST(ExtendedObserver, WithoutLagTheStateEstimateIsTheEightStateObserver) {
  const double Ts = 0.5;
  const DiscreteModel d8 = discretise_vehicle(jiaolong(), Vec8::Zero(), Ts);
  const ActuatedModel m = actuated_without_lag(d8);
  ExtendedObserver ext(ExtendedObserverSettings{}, jiaolong().vehicle().thrusters);
  StateObserver ref(ObserverSettings{});
  ext.reset(Vec8::Zero(), Vec4::Zero(), m);
  ref.reset(Vec8::Zero(), d8);
  EXPECT_LE((Mat84(ext.gain().topLeftCorner<8, 4>()) - ref.gain()).norm(), 1e-8 * ref.gain().norm());
  EXPECT_EQ(ext.gain().bottomRows<4>().norm(), 0.0);
  EXPECT_EQ(ext.gain().rightCols<4>().norm(), 0.0);  // no velocity channels
  Vec8 x = moving_state();
  const Vec4 u(800.0, -200.0, 400.0, 300.0);
  for (int k = 0; k < 40; ++k) {
    Measurement meas;
    meas.y = x.tail<4>();
    ASSERT_EQ(ext.update(m, u, meas), ObserverStatus::kOk);
    ASSERT_EQ(ref.update(d8, u, meas.y), ObserverStatus::kOk);
    ASSERT_LE((ext.estimate() - ref.estimate()).norm(), 1e-9 * (1.0 + ref.estimate().norm())) << "sample " << k;
    x = d8.Ad * x + d8.Bd * u + d8.dd;
  }
  EXPECT_EQ(ext.thrust_estimate().norm(), 0.0);
}

TEST(ExtendedObserver, WithLagItEstimatesTheDeliveredThrust) {
  // On the lag model itself, from a wrong estimate of both the state and the delivered thrust.
  const double Ts = 0.5;
  const ActuatedModel m = discretise_actuated(jiaolong(), Vec8::Zero(), Ts, true);
  ExtendedObserver obs(ExtendedObserverSettings{}, jiaolong().vehicle().thrusters);
  obs.reset(Vec8::Zero(), Vec4::Zero(), m);
  Vec12 z = Vec12::Zero();
  z.head<8>() = moving_state();
  z.tail<4>() << 1500.0, -300.0, 800.0, 1000.0;
  const Vec4 u(800.0, -200.0, 400.0, 300.0);
  for (int k = 0; k < 80; ++k) {
    Measurement meas;
    meas.y = z.segment<4>(4);
    ASSERT_EQ(obs.update(m, u, meas), ObserverStatus::kOk);
    z = m.Ad * z + m.Bd * u + m.dd;
  }
  const Vec12 err = z - obs.extended_estimate();
  EXPECT_LE(err.head<4>().cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LE(err.segment<4>(4).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LE(err.tail<4>().cwiseAbs().maxCoeff(), 1e-2 * u.cwiseAbs().maxCoeff());
}

TEST(ExtendedObserver, AnUnmeasuredVelocityChannelHasNoGain) {
  const ActuatedModel m = discretise_actuated(jiaolong(), Vec8::Zero(), 0.5, true);
  ExtendedObserver obs(ExtendedObserverSettings{}, jiaolong().vehicle().thrusters);
  obs.reset(Vec8::Zero(), Vec4::Zero(), m);
  Measurement meas;
  meas.nu = Vec4(0.2, 0.0, 0.1, 0.0);
  meas.measured_velocities = 0b0101;  // u and w only
  ASSERT_EQ(obs.update(m, Vec4::Zero(), meas), ObserverStatus::kOk);
  EXPECT_GT(obs.gain().col(4).norm(), 0.0);
  EXPECT_EQ(obs.gain().col(5).norm(), 0.0);
  EXPECT_GT(obs.gain().col(6).norm(), 0.0);
  EXPECT_EQ(obs.gain().col(7).norm(), 0.0);
  EXPECT_EQ(obs.innovation()(5), 0.0);
  EXPECT_DOUBLE_EQ(obs.innovation()(4), 0.2);
}

TEST(ExtendedObserver, UpdateAllocatesNothing) {
  const ActuatedModel m = discretise_actuated(jiaolong(), Vec8::Zero(), 0.5, true);
  for (GainUpdate g : {GainUpdate::kRiccatiStep, GainUpdate::kSteadyState}) {
    ExtendedObserverSettings s;
    s.gain_update = g;
    ExtendedObserver obs(s, jiaolong().vehicle().thrusters);
    obs.reset(Vec8::Zero(), Vec4::Zero(), m);
    Measurement meas;
    meas.y = Vec4(0.1, 0.0, 0.2, 0.01);
    Eigen::internal::set_is_malloc_allowed(false);
    ObserverStatus a = obs.update(m, Vec4::Zero(), meas);
    meas.measured_velocities = 0b1111;  // a change of channels re-solves the steady state
    ObserverStatus b = obs.update(m, Vec4::Zero(), meas);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(a, ObserverStatus::kOk);
    EXPECT_EQ(b, ObserverStatus::kOk);
  }
}

}  // namespace
}  // namespace uuvmpc
