#pragma once
// Builds any of the project's controllers by name from a scenario's settings.
#include <memory>
#include <string>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/study/scenario.hpp"

namespace uuvmpc {

/// Builds the named controller ("mpc", "pid", "fuzzy-pid", "lqr", "nmpc": the MPC with
/// formulation = "rti") on `model` with the scenario's sample time and settings, reset to the
/// scenario's initial state. Throws SettingError with the
/// key as a scenario file writes it ("mpc.Nc", "lqr.input_weight[1]") for rejected settings, and
/// std::invalid_argument for an unknown name.
std::unique_ptr<Controller> make_controller(const std::string& name, const Scenario& scenario,
                                            std::shared_ptr<const VehicleModel> model);
/// The same for a controller given by kind (no unknown name to refuse).
std::unique_ptr<Controller> make_controller(ControllerKind kind, const Scenario& scenario,
                                            std::shared_ptr<const VehicleModel> model);

}  // namespace uuvmpc
