#pragma once
// The vehicle's discrete-time models for the controllers and observers: its quasi-LPV model
// (eq. 5) discretised exactly over one sample (zero-order hold, model/zoh.hpp), without and with
// the thrusters' first-order lag. Implemented in model/discretise.cpp.
#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

/// The sample times (s) a controller, its estimator and a scenario take: one range for all, so
/// that a scenario accepts exactly the sample times its controllers do.
inline constexpr Range kSampleTimeRange = Range::left_open(0.0, 60.0);

/// Discrete-time model of the vehicle for one sample: x(k+1) = Ad x(k) + Bd u(k) + dd.
struct DiscreteModel {
  Mat8 Ad = Mat8::Identity();
  Mat84 Bd = Mat84::Zero();
  Vec8 dd = Vec8::Zero();  ///< the affine term (net buoyancy) held over the sample
};

/// The vehicle's quasi-LPV model (eq. 5) at state x, discretised exactly over Ts. The affine term
/// d = B g (net buoyancy through the inverse mass matrix) is constant, so its ZOH is Bd g.
/// No allocation; the model every controller predicts with.
DiscreteModel discretise_vehicle(const VehicleModel& model, const Vec8& x, double Ts) noexcept;
/// The same from the quasi-LPV matrices already taken at x (model.lpv(x, lpv)). Taken by
/// structure (model/zoh_integrating.hpp) when A's eta columns are zero, as VehicleModel::lpv
/// builds it; otherwise discretise_vehicle_full.
DiscreteModel discretise_vehicle(const VehicleModel& model, const LpvModel& lpv, double Ts) noexcept;
/// The same by the full 12 x 12 exponential of [A B; 0 0] Ts, whatever A's pattern.
DiscreteModel discretise_vehicle_full(const VehicleModel& model, const LpvModel& lpv, double Ts) noexcept;

/// Sizes of the model with the thrusters' lag: z = [x (8); T (4)], T the delivered thrust.
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat12x4 = Eigen::Matrix<double, 12, 4>;

/// Discrete model of the vehicle with its first-order thruster lag, input the COMMANDED thrust u:
///   z(k+1) = Ad z(k) + Bd u(k) + dd,   z = [x; T],
/// from the continuous model (the plant's lag, sim/plant.hpp; Fossen 2011, sec. 14.1 for
/// actuator dynamics in the design model)
///   x' = A(x) x + B (T + g),   T' = (u - T) / tau,
/// discretised exactly (ZOH on u; the constant g enters as one more held input column).
/// `lag` false (or tau <= 0): the thrust is delivered at once, and the T states are decoupled and
/// zero: Ad = [Ad8 0; 0 0], Bd = [Bd8; 0], dd = [dd8; 0], so the x part is discretise_vehicle's.
struct ActuatedModel {
  Mat12 Ad = Mat12::Identity();
  Mat12x4 Bd = Mat12x4::Zero();
  Vec12 dd = Vec12::Zero();
  /// The effect on z(k+1) of a generalised force f held over the sample on top of the thrust
  /// (x' = A x + B (T + g + f)): z(k+1) gains Bf f. The net buoyancy g is one such force,
  /// dd = Bf g; the estimator's unknown slow force is another (control/estimator.hpp). Without
  /// the lag it is Bd (the thrust is such a force then).
  Mat12x4 Bf = Mat12x4::Zero();
  bool lag = false;  ///< the T states carry the lag (else they are decoupled zeros)
};

/// Embeds an 8-state model without lag (T states decoupled zeros).
ActuatedModel actuated_without_lag(const DiscreteModel& m) noexcept;

/// The vehicle's model at state x with the thrusters' lag when `lag` and the vehicle's
/// time constant > 0 (see ActuatedModel). No allocation.
ActuatedModel discretise_actuated(const VehicleModel& model, const Vec8& x, double Ts, bool lag) noexcept;
/// The same from the quasi-LPV matrices already taken at x (model.lpv(x, lpv)); by structure
/// as discretise_vehicle, else discretise_actuated_full.
ActuatedModel discretise_actuated(const VehicleModel& model, const LpvModel& lpv, double Ts, bool lag) noexcept;
/// The model with the lag by the full 17 x 17 exponential, whatever A's pattern. The vehicle's
/// time constant must be > 0.
ActuatedModel discretise_actuated_full(const VehicleModel& model, const LpvModel& lpv, double Ts) noexcept;

}  // namespace uuvmpc
