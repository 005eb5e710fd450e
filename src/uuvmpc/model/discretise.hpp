#pragma once
// Zero-order-hold discretisation, exact: with the input held over one sample Ts,
//   exp([A B; 0 0] Ts) = [Ad Bd; 0 I],   x(k+1) = Ad x(k) + Bd u(k).
// Uses Eigen's matrix exponential (scaling and squaring with Pade approximants) on the fixed-size
// augmented matrix, so it allocates nothing.
#include <unsupported/Eigen/MatrixFunctions>

#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

template <int N, int M>
void discretise_zoh(const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, M>& B, double Ts,
                    Eigen::Matrix<double, N, N>& Ad, Eigen::Matrix<double, N, M>& Bd) noexcept {
  using Augmented = Eigen::Matrix<double, N + M, N + M>;
  Augmented aug = Augmented::Zero();
  aug.template topLeftCorner<N, N>() = A * Ts;
  aug.template topRightCorner<N, M>() = B * Ts;
  const Augmented e = aug.exp();
  Ad = e.template topLeftCorner<N, N>();
  Bd = e.template topRightCorner<N, M>();
}

/// Discrete-time model of the vehicle for one sample: x(k+1) = Ad x(k) + Bd u(k) + dd.
struct DiscreteModel {
  Mat8 Ad = Mat8::Identity();
  Mat84 Bd = Mat84::Zero();
  Vec8 dd = Vec8::Zero();  ///< the affine term (net buoyancy) held over the sample
};

/// The vehicle's quasi-LPV model (eq. 5) at state x, discretised exactly over Ts. The affine term
/// d = B g (net buoyancy through the inverse mass matrix) is constant, so its ZOH is Bd g.
/// No allocation; the model every controller predicts with.
inline DiscreteModel discretise_vehicle(const VehicleModel& model, const Vec8& x, double Ts) noexcept {
  LpvModel lpv;
  model.lpv(x, lpv);
  DiscreteModel out;
  discretise_zoh<8, 4>(lpv.A, lpv.B, Ts, out.Ad, out.Bd);
  out.dd.noalias() = out.Bd * model.restoring_forces();
  return out;
}

}  // namespace uuvmpc
