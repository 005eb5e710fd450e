#pragma once
// Zero-order-hold discretisation, exact: with the input held over one sample Ts,
//   exp([A B; 0 0] Ts) = [Ad Bd; 0 I],   x(k+1) = Ad x(k) + Bd u(k).
// Uses Eigen's matrix exponential (scaling and squaring with Pade approximants) on the fixed-size
// augmented matrix, so it allocates nothing. Kept apart from model/discretise.hpp because the
// matrix exponential is costly to compile: only the files that discretise a model of their own
// size include it (the vehicle's models are instantiated once, in model/discretise.cpp).
#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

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

}  // namespace uuvmpc
