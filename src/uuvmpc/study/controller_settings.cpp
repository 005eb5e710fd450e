#include "uuvmpc/study/controller_settings.hpp"

#include "uuvmpc/study/scenario.hpp"

namespace uuvmpc {
namespace {

/// Records the settings of `c` if it is a C, under the scenario table `table`.
template <class C>
bool record_if(const Controller& c, const char* table, ControllerSettingsRecord& r) {
  const auto* typed = dynamic_cast<const C*>(&c);
  if (typed == nullptr) return false;
  r.table = table;
  r.settings = typed->settings();
  return true;
}

}  // namespace

ControllerSettingsRecord controller_settings_record(const Controller& c) {
  ControllerSettingsRecord r;
  r.sample_time = c.sample_time();
  if (const Estimator* e = c.state_estimator()) r.estimator = e->settings();
  // The thruster-level MPC takes the [mpc] table too (its Nc and weight from [actuation]).
  (void)(record_if<MpcController>(c, settings_table(ControllerKind::kMpc), r) ||
         record_if<ThrusterMpcController>(c, settings_table(ControllerKind::kMpc), r) ||
         record_if<PidController>(c, settings_table(ControllerKind::kPid), r) ||
         record_if<FuzzyPidController>(c, settings_table(ControllerKind::kFuzzyPid), r) ||
         record_if<LqrController>(c, settings_table(ControllerKind::kLqr), r));
  return r;
}

}  // namespace uuvmpc
