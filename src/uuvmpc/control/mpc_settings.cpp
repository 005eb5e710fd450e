#include "uuvmpc/control/mpc_settings.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "uuvmpc/control/default_tuning.hpp"

namespace uuvmpc {

void SaturationPriority::validate() const {
  validate_fields(*this);
  if (!(leave < enter)) {
    SettingsValidator().fail("leave", fmt::format("must be < enter = {:g} (got {:g})", enter, leave));
  }
}

void MpcSettings::validate() const {
  validate_fields(*this);
  const SettingsValidator v;
  if (Np > 0 && Nc > Np) v.fail("Nc", fmt::format("must be <= Np = {} (got {})", Np, Nc));
  if (Q && !(Q->maxCoeff() > 0.0)) v.fail("Q", "at least one output weight must be > 0");
  if (output_limits.has_upper() && output_limits.has_lower() && !(output_limits.zeta_min < output_limits.upper())) {
    v.fail("output_limits.zeta_min", fmt::format("must be < the upper depth bound {:g} m (got {:g})",
                                                 output_limits.upper(), output_limits.zeta_min));
  }
}

MpcSettings MpcSettings::resolved(const VehicleModel& model, double Ts) const {
  validate();
  MpcSettings s = *this;
  const Vec4 rate = mpc_thrust_rate(model.vehicle().thrusters, s.rate_limit, s.rate_full_range_s);
  if (s.Np == 0) s.Np = std::max(mpc_default_horizon(model, Ts, rate), s.Nc);
  if (!s.Q) s.Q = mpc_default_output_weight(model.vehicle());
  if (!s.R) s.R = mpc_default_input_weight(model);
  if (!s.reference_time) s.reference_time = mpc_default_reference_time(model, rate);
  return s;
}

}  // namespace uuvmpc
