#pragma once
// `uuvmpc review`: the design check of a model-based controller and its estimator on a scenario,
// as MATLAB's MPC `review` does for its controllers. The closed loop is linearised where the
// scenario holds the vehicle (its final reference, at rest; control/linear_loop.hpp) and shows:
//   - its poles (stable or not, and how slow);
//   - the thrust noise the declared sensor noise causes (the loop's steady covariance), per DOF
//     in N or N m and as a fraction of the DOF's range max - min;
//   - the loop-at-a-time gain, phase and delay margins at the plant input;
//   - for the MPC: the QP Hessian's condition number and the horizon against the braking time;
//   - warnings in plain words where one of these is a problem.
#include <string>
#include <vector>

#include "uuvmpc/control/linear_loop.hpp"
#include "uuvmpc/study/scenario.hpp"

namespace uuvmpc {

struct ReviewResult {
  std::string scenario, controller;
  Vec8 operating_point = Vec8::Zero();  ///< where the loop is linearised
  LoopAnalysis loop;
  Vec4 thrust_range = Vec4::Ones();     ///< max - min per DOF
  Vec4 thrust_limit = Vec4::Ones();     ///< u_max = min(max, -min) per DOF
  std::vector<std::string> sensors;     ///< the noise channels of the loop (EquivalentSensors::names)
  // The MPC's (else NaN / 0).
  double hessian_condition = std::numeric_limits<double>::quiet_NaN();
  int horizon_samples = 0;
  double horizon_s = 0.0;
  Vec4 braking_time_s = Vec4::Zero();  ///< per DOF; for an MPC with its thrust-rate ramp
  Vec4 output_weight = Vec4::Zero();    ///< the Q the MPC uses (after its noise budget)
  Vec4 rule_output_weight = Vec4::Zero();  ///< the vehicle's rule before it
  double noise_budget = 0.0;
  Vec4 reference_time_s = Vec4::Zero();  ///< the MPC's reference trajectory (MpcSettings::reference_time)
  Vec4 preview_time_s = Vec4::Zero();    ///< how far ahead it is shown the reference (0: no preview)
  std::vector<std::string> warnings;
};

/// Reviews controller `name` ("mpc", "lqr"; the thruster-level MPC with [actuation] mode =
/// "thruster-mpc") on the scenario. Throws SettingError (key "controller") for a controller
/// without a model to review (PID, fuzzy PID).
ReviewResult review_controller(const Scenario& sc, const std::string& name);

}  // namespace uuvmpc
