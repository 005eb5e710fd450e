#pragma once
// Vehicle files (TOML, one per vehicle under vehicles/). Format, with every key checked:
//
//   name = "..."
//   [body]          rho, length, mass, Iz (all > 0); net_buoyancy (W - B, N, default 0)
//   [hydrodynamics] coefficients = "dimensional" | "primed"  (primed: scaled by 1/2 rho L^n)
//                   munk_moment = false
//                   required: Xudot Yvdot Zwdot Nrdot (added mass, <= 0), Xuu Yvv Zww Nrr (<= 0)
//                   optional (default 0): Yrdot Nvdot and the cross terms of eq. 4
//   [linear_damping] optional: Xu Yv Zw Nr (<= 0), always dimensional SI
//   [thrusters]     max = [Tx Ty Tz Mz] (> 0), min = [...] (< 0, default -max), time_constant (s, >= 0)
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "uuvmpc/model/vehicle.hpp"

namespace uuvmpc::io {

/// Loads and validates a vehicle file; throws ConfigError naming file, key and allowed range.
Vehicle load_vehicle(const std::string& path);

/// Resolved dimensional parameters (and the mass matrix) as JSON; with `primed`, also every
/// coefficient in the paper's nondimensional form.
nlohmann::json vehicle_to_json(const Vehicle& v, bool primed = false);

}  // namespace uuvmpc::io
