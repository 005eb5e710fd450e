#include "uuvmpc/study/controller_settings.hpp"

namespace uuvmpc {

ControllerSettingsRecord controller_settings_record(const Controller& c) {
  ControllerSettingsRecord r;
  r.sample_time = c.sample_time();
  if (const Estimator* e = c.state_estimator()) r.estimator = e->settings();
  if (const auto* mpc = dynamic_cast<const MpcController*>(&c)) {
    r.table = "mpc";
    r.settings = mpc->settings();
  } else if (const auto* tmpc = dynamic_cast<const ThrusterMpcController*>(&c)) {
    r.table = "mpc";
    r.settings = tmpc->settings();
  } else if (const auto* pid = dynamic_cast<const PidController*>(&c)) {
    r.table = "pid";
    r.settings = pid->settings();
  } else if (const auto* fuzzy = dynamic_cast<const FuzzyPidController*>(&c)) {
    r.table = "fuzzy_pid";
    r.settings = fuzzy->settings();
  } else if (const auto* lqr = dynamic_cast<const LqrController*>(&c)) {
    r.table = "lqr";
    r.settings = lqr->settings();
  }
  return r;
}

}  // namespace uuvmpc
