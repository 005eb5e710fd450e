// The vehicle's discrete-time models (model/discretise.hpp): eq. 5 discretised by zero-order hold.
#include "uuvmpc/model/discretise.hpp"

#include "uuvmpc/model/zoh.hpp"

namespace uuvmpc {

DiscreteModel discretise_vehicle(const VehicleModel& model, const Vec8& x, double Ts) noexcept {
  LpvModel lpv;
  model.lpv(x, lpv);
  return discretise_vehicle(model, lpv, Ts);
}

DiscreteModel discretise_vehicle(const VehicleModel& model, const LpvModel& lpv, double Ts) noexcept {
  DiscreteModel out;
  discretise_zoh<8, 4>(lpv.A, lpv.B, Ts, out.Ad, out.Bd);
  out.dd.noalias() = out.Bd * model.restoring_forces();
  return out;
}

ActuatedModel actuated_without_lag(const DiscreteModel& m) noexcept {
  ActuatedModel out;
  out.Ad.setZero();
  out.Ad.topLeftCorner<8, 8>() = m.Ad;
  out.Bd.topRows<8>() = m.Bd;
  out.dd.head<8>() = m.dd;
  out.lag = false;
  return out;
}

ActuatedModel discretise_actuated(const VehicleModel& model, const Vec8& x, double Ts, bool lag) noexcept {
  LpvModel lpv;
  model.lpv(x, lpv);
  return discretise_actuated(model, lpv, Ts, lag);
}

ActuatedModel discretise_actuated(const VehicleModel& model, const LpvModel& lpv, double Ts, bool lag) noexcept {
  const double tau = model.vehicle().thrusters.time_constant;
  if (!lag || !(tau > 0.0)) return actuated_without_lag(discretise_vehicle(model, lpv, Ts));
  Mat12 Ac = Mat12::Zero();
  Ac.topLeftCorner<8, 8>() = lpv.A;
  Ac.topRightCorner<8, 4>() = lpv.B;
  Ac.bottomRightCorner<4, 4>() = -Mat4::Identity() / tau;
  Eigen::Matrix<double, 12, 5> Bc = Eigen::Matrix<double, 12, 5>::Zero();
  Bc.bottomLeftCorner<4, 4>() = Mat4::Identity() / tau;
  Bc.topRightCorner<8, 1>() = lpv.B * model.restoring_forces();
  ActuatedModel out;
  Eigen::Matrix<double, 12, 5> Bd;
  discretise_zoh<12, 5>(Ac, Bc, Ts, out.Ad, Bd);
  out.Bd = Bd.leftCols<4>();
  out.dd = Bd.col(4);
  out.lag = true;
  return out;
}

}  // namespace uuvmpc
