#include "uuvmpc/study/controller_factory.hpp"

#include <fmt/format.h>

namespace uuvmpc {

std::unique_ptr<Controller> make_controller(const std::string& name, const Scenario& sc,
                                            std::shared_ptr<const VehicleModel> model) {
  std::unique_ptr<Controller> c;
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
  }
  c->reset(sc.initial_state, Vec4::Zero());
  return c;
}

}  // namespace uuvmpc
