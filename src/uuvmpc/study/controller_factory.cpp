#include "uuvmpc/study/controller_factory.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace uuvmpc {

std::unique_ptr<Controller> make_controller(const std::string& name, const Scenario& sc,
                                            std::shared_ptr<const VehicleModel> model) {
  std::unique_ptr<Controller> c;
  if (sc.actuation.mode == ActuationMode::kThrusterMpc) {
    // TODO(issue 9): construct ThrusterMpcController (control/thruster_mpc.hpp, branch
    // thrustermpc) here, the one place controllers are built; the closed loop runs it through
    // Controller::thruster_command() / set_thruster_health().
    throw SettingError("actuation.mode", "thruster-mpc not available in this build");
  }
  // The table a file gives each controller's settings in, so errors name the key the user wrote.
  const char* table = name == "fuzzy-pid" ? "fuzzy_pid" : name.c_str();
  try {
    if (name == "mpc") {
      c = std::make_unique<MpcController>(std::move(model), sc.sample_time, sc.mpc);
    } else if (name == "pid") {
      c = std::make_unique<PidController>(std::move(model), sc.sample_time, sc.pid);
    } else if (name == "fuzzy-pid") {
      c = std::make_unique<FuzzyPidController>(std::move(model), sc.sample_time, sc.fuzzy_pid);
    } else if (name == "lqr") {
      c = std::make_unique<LqrController>(std::move(model), sc.sample_time, sc.lqr);
    } else {
      throw std::invalid_argument(
          fmt::format("unknown controller '{}' (allowed: {})", name, fmt::join(kControllerNames, ", ")));
    }
  } catch (const SettingError& e) {
    if (e.key() == "sample_time") throw;
    throw e.prefixed(table);
  } catch (const std::runtime_error& e) {  // a design (Riccati, factorisation) that failed on this vehicle
    throw SettingError("vehicle", fmt::format("the {} controller cannot be designed for it: {}", name, e.what()));
  }
  try {
    c->reset(sc.initial_state, Vec4::Zero());
  } catch (const std::runtime_error& e) {
    // The observer's or the controller's design at the initial state failed (e.g. a Riccati
    // equation of a model with coefficients near 1e308): the vehicle, not a bug.
    throw SettingError("vehicle", fmt::format("the {} controller cannot start from the initial state: {} (the "
                                              "vehicle's linearised model there is too extreme)",
                                              name, e.what()));
  }
  return c;
}

}  // namespace uuvmpc
