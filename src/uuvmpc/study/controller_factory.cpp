#include "uuvmpc/study/controller_factory.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "uuvmpc/control/thruster_mpc.hpp"

namespace uuvmpc {

std::unique_ptr<Controller> make_controller(const std::string& name, const Scenario& sc,
                                            std::shared_ptr<const VehicleModel> model) {
  const std::optional<ControllerKind> kind = controller_kind(name);
  if (!kind) {
    throw std::invalid_argument(
        fmt::format("unknown controller '{}' (allowed: {})", name, fmt::join(kControllerNames, ", ")));
  }
  return make_controller(*kind, sc, std::move(model));
}

std::unique_ptr<Controller> make_controller(ControllerKind kind, const Scenario& sc,
                                            std::shared_ptr<const VehicleModel> model) {
  std::unique_ptr<Controller> c;
  const char* name = choice_name(kControllerKindNames, kind);
  // mode thruster-mpc: the MPC decides the thruster forces itself (the closed loop applies its
  // thruster_command()); the other controllers' wrenches are allocated as in mode allocated.
  const bool mpc = kind == ControllerKind::kMpc || kind == ControllerKind::kNmpc;
  const bool thruster_mpc = sc.actuation.mode == ActuationMode::kThrusterMpc && mpc;
  try {
    // The one estimator of the model-based controllers, told of the scenario's sensors.
    const EstimatorSettings estimator = sc.estimator_settings();
    // nmpc: the scenario's own [mpc] and [mpc.rti] with the nonlinear formulation, nothing else changed.
    MpcSettings mpc_settings = sc.mpc;
    if (kind == ControllerKind::kNmpc) mpc_settings.formulation = MpcFormulation::kRti;
    switch (kind) {
      case ControllerKind::kMpc:
      case ControllerKind::kNmpc:
        if (thruster_mpc) {
          ThrusterMpcSettings ts;
          static_cast<MpcSettings&>(ts) = mpc_settings;
          ts.estimator = estimator;
          ts.Nc = sc.actuation.thruster_mpc_Nc;
          ts.thruster_weight = sc.actuation.thruster_weight;
          c = std::make_unique<ThrusterMpcController>(std::move(model), sc.sample_time, ts);
        } else {
          MpcSettings ms = mpc_settings;
          ms.estimator = estimator;
          c = std::make_unique<MpcController>(std::move(model), sc.sample_time, ms);
        }
        break;
      case ControllerKind::kPid: {
        const PidSettings s = with_navigation(sc.pid, sc.plant.sensors, estimator, sc.sample_time);
        c = std::make_unique<PidController>(std::move(model), sc.sample_time, s);
        break;
      }
      case ControllerKind::kFuzzyPid: {
        FuzzyPidSettings s = sc.fuzzy_pid;
        s.pid = with_navigation(s.pid, sc.plant.sensors, estimator, sc.sample_time);
        c = std::make_unique<FuzzyPidController>(std::move(model), sc.sample_time, s);
        break;
      }
      case ControllerKind::kLqr: {
        LqrSettings ls = sc.lqr;
        ls.estimator = estimator;
        c = std::make_unique<LqrController>(std::move(model), sc.sample_time, ls);
        break;
      }
    }
  } catch (const SettingError& e) {
    if (e.key() == "sample_time" || e.key().starts_with("estimator.")) throw;  // keys of the scenario's root
    // The thruster MPC's own settings are [actuation]'s keys, not [mpc]'s (Nc <= Np: its Nc).
    if (thruster_mpc && e.key() == "Nc") throw SettingError("actuation.thruster_mpc_Nc", e.problem());
    if (thruster_mpc && e.key() == "thruster_weight") throw SettingError("actuation.thruster_weight", e.problem());
    throw e.prefixed(settings_table(kind));
  } catch (const std::runtime_error& e) {  // a design (Riccati, factorisation) that failed on this vehicle
    throw SettingError("vehicle", fmt::format("the {} controller cannot be designed for it: {}", name, e.what()));
  }
  try {
    c->reset(sc.initial_state, Vec4::Zero());
  } catch (const std::runtime_error& e) {
    // The estimator's or the controller's design at the initial state failed (e.g. a Riccati
    // equation of a model with coefficients near 1e308): the vehicle, not a bug.
    throw SettingError("vehicle", fmt::format("the {} controller cannot start from the initial state: {} (the "
                                              "vehicle's linearised model there is too extreme)",
                                              name, e.what()));
  }
  return c;
}

}  // namespace uuvmpc
