#pragma once
// How a scenario's controllers reach the water: the [actuation] table.
//
//   mode = "wrench-box"    the controller's wrench [X Y Z N] goes to the plant as generalised
//                          thrust, clipped per DOF to the vehicle's box and lagged per DOF
//                          (sim/plant.hpp; the paper's model and the default)
//          "allocated"     every sample the wrench goes through the constrained allocator
//                          (control/thrust_allocation.hpp, rate-limited from the previous
//                          thrusts), and the thruster plant (sim/thruster_plant.hpp) executes the
//                          thrusts of the plant vehicle's [[thruster]] layout
//          "thruster-mpc"  the controller decides the thrusts itself (Controller::thruster_command())
//   detect_after           s: default delay after which the allocator and the controller learn of a
//                          [[disturbance.thruster_fault]] (each fault may give its own)
//   priority, regularisation   the allocator's settings (AllocationSettings)
//
// The closed loop (study/closed_loop.hpp) tells the allocator (set_efficiency) and the controller
// (Controller::set_thruster_health) at the first sample at or after time + detect_after.
#include <array>

#include "uuvmpc/control/thrust_allocation.hpp"
#include "uuvmpc/control/thruster_mpc.hpp"
#include "uuvmpc/core/settings.hpp"

namespace uuvmpc {

enum class ActuationMode { kWrenchBox, kAllocated, kThrusterMpc };
inline constexpr std::array<ChoiceName<ActuationMode>, 3> kActuationModeNames{
    {{"wrench-box", ActuationMode::kWrenchBox},
     {"allocated", ActuationMode::kAllocated},
     {"thruster-mpc", ActuationMode::kThrusterMpc}}};

struct ActuationSettings {
  ActuationMode mode = ActuationMode::kWrenchBox;
  double detect_after = 0.5;  ///< s, default detection delay of thruster faults
  AllocationSettings allocation;
  /// mode thruster-mpc: the MPC takes every setting of [mpc] but its control horizon, which is
  /// this one (7 thrusters x Nc unknowns; 3 keeps its step near the wrench MPC's,
  /// docs/benchmarks.md), and the cost of moving a thruster by its full capacity in a sample (docs/mpc.md).
  int thruster_mpc_Nc = kThrusterMpcNc;
  double thruster_weight = kThrusterMpcWeight;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.choice("mode", s.mode, kActuationModeNames);
    v.number("detect_after", s.detect_after, Range::closed(0.0, 1e6), "s");
    AllocationSettings::fields(s.allocation, v);
    v.integer("thruster_mpc_Nc", s.thruster_mpc_Nc, 1, MpcSettings::kMaxNc);
    v.number("thruster_weight", s.thruster_weight, Range::closed(0.0, 1e9));
  }
  /// Ranges and the allocator's settings. Throws SettingError.
  void validate() const {
    validate_fields(*this);
    allocation.validate();
  }
  /// The plant is driven through its thrusters (any mode but wrench-box).
  [[nodiscard]] bool thruster_level() const noexcept { return mode != ActuationMode::kWrenchBox; }
};

}  // namespace uuvmpc
