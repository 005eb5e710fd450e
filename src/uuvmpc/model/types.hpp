#pragma once
// Fixed-size types of the 4-DOF model, in the paper's order (eq. 5):
//   state  X = [u v w r xi eta zeta psi]^T  (body velocities, then earth position and heading)
//   input  U = [Tx Ty Tz Mz]^T              (generalised thrust, N and N*m)
//   output y = [xi eta zeta psi]^T          (what is measured: position and heading)
// Units are SI and angles radians everywhere inside the library; zeta is positive down (depth).
#include <Eigen/Core>

namespace uuvmpc {

inline constexpr int kDof = 4;     // surge, sway, heave, yaw
inline constexpr int kStates = 8;  // 4 velocities + 4 positions

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Vec8 = Eigen::Matrix<double, 8, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Mat8 = Eigen::Matrix<double, 8, 8>;
using Mat84 = Eigen::Matrix<double, 8, 4>;
using Mat48 = Eigen::Matrix<double, 4, 8>;
using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

/// Index of each state in X.
enum StateIndex : int { kU = 0, kV = 1, kW = 2, kR = 3, kXi = 4, kEta = 5, kZeta = 6, kPsi = 7 };
/// Index of each generalised thrust in U (and of each DOF in the 4-DOF blocks).
enum DofIndex : int { kSurge = 0, kSway = 1, kHeave = 2, kYaw = 3 };

inline constexpr const char* kStateNames[kStates] = {"u", "v", "w", "r", "xi", "eta", "zeta", "psi"};
inline constexpr const char* kThrustNames[kDof] = {"Tx", "Ty", "Tz", "Mz"};
inline constexpr const char* kOutputNames[kDof] = {"xi", "eta", "zeta", "psi"};

}  // namespace uuvmpc
