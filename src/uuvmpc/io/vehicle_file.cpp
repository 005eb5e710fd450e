#include "uuvmpc/io/vehicle_file.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/thruster_file.hpp"
#include "uuvmpc/model/dynamics.hpp"

namespace uuvmpc::io {

Vehicle load_vehicle(const std::string& path) {
  const toml::table root_table = parse_toml_file(path);
  TableReader root(root_table, path, "");
  // Every key of a table declared before any is read: a missing required key is reported as
  // missing, not as a typo of a neighbour read later ([thrusters] missing beside [[thruster]]).
  root.declare({"name", "body", "hydrodynamics", "linear_damping", "thrusters", "thruster", "sensors"});
  Vehicle v;
  v.name = root.string("name");

  TableReader body = root.table("body");
  {
    KeyDeclarer d(body);
    Vehicle::body_fields(v, d);  // body.Iz missing beside body.Ix is missing, not a typo
    SettingsReader r(body);
    Vehicle::body_fields(v, r);
  }
  body.finish();

  TableReader hydro = root.table("hydrodynamics");
  hydro.declare({"coefficients", "munk_moment"});
  for (const HydroCoefficientInfo& c : kHydroCoefficients) {
    if (c.length_power != 0) hydro.declare({c.key});  // Yvdot missing beside Yrdot
  }
  const bool primed = hydro.choice_or("coefficients", "dimensional", {"dimensional", "primed"}) == "primed";
  v.munk_moment = hydro.boolean_or("munk_moment", false);
  std::optional<TableReader> linear = root.table_if("linear_damping");
  for (const HydroCoefficientInfo& c : kHydroCoefficients) {
    const Range range = coefficient_range(c);
    double value = 0.0;
    if (c.length_power == 0) {  // linear damping: its own table, dimensional only
      if (linear) value = linear->number_or(c.key, 0.0, range);
    } else {
      value = c.required ? hydro.number(c.key, range) : hydro.number_or(c.key, 0.0, range);
      if (primed) value *= primed_scale(v, c.length_power);
    }
    v.hydro.*c.member = value;
  }
  // Ideal-fluid added mass is symmetric: one of Yrdot / Nvdot may be given for both.
  const bool has_yr = hydro.has("Yrdot"), has_nv = hydro.has("Nvdot");
  if (has_yr && !has_nv) v.hydro.Nvdot = v.hydro.Yrdot;
  if (has_nv && !has_yr) v.hydro.Yrdot = v.hydro.Nvdot;
  if (has_yr && has_nv && std::abs(v.hydro.Yrdot - v.hydro.Nvdot) > 1e-9 * std::max(1.0, std::abs(v.hydro.Yrdot))) {
    hydro.fail("Nvdot", "must equal Yrdot (the added-mass matrix is symmetric)");
  }
  hydro.finish();
  if (linear) linear->finish();

  TableReader thr = root.table("thrusters");
  declare_fields(thr, v.thrusters);
  {
    SettingsReader r(thr);
    ThrusterLimits::fields(v.thrusters, r);
  }
  if (!thr.has("min")) v.thrusters.min = -v.thrusters.max;
  thr.finish();
  v.thruster_layout = read_thruster_layout(root);  // [[thruster]] entries, optional
  if (auto t = root.table_if("sensors")) read_settings(*t, v.sensors);
  root.finish();

  try {
    VehicleModel check(v);  // every range (Vehicle::validate) and the mass matrix
  } catch (const SettingError& e) {
    root.throw_setting_error(e);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{}: [hydrodynamics] added mass: {}", path, e.what()));
  }
  return v;
}

nlohmann::json vehicle_to_json(const Vehicle& v, bool primed) {
  using nlohmann::json;
  const VehicleModel model(v);
  json j;
  j["name"] = v.name;
  j["body"] = {{"rho", v.rho},   {"length", v.length}, {"mass", v.mass}, {"Iz", v.Iz}, {"net_buoyancy", v.net_buoyancy},
               {"Ix", v.Ix},     {"Iy", v.Iy},         {"zG", v.zG}, {"height", v.hull_height()},
               {"height_given", v.height.has_value()}};
  json hydro = json::object(), lin = json::object(), pr = json::object();
  for (const HydroCoefficientInfo& c : kHydroCoefficients) {
    const double value = v.hydro.*c.member;
    if (c.length_power == 0) {
      lin[c.key] = value;
    } else {
      hydro[c.key] = value;
      pr[c.key] = value / primed_scale(v, c.length_power);
    }
  }
  hydro["munk_moment"] = v.munk_moment;
  j["hydrodynamics"] = hydro;
  j["linear_damping"] = lin;
  if (primed) j["primed"] = pr;
  json M = json::array();
  for (int i = 0; i < 4; ++i) {
    M.push_back({model.mass_matrix()(i, 0), model.mass_matrix()(i, 1), model.mass_matrix()(i, 2), model.mass_matrix()(i, 3)});
  }
  j["mass_matrix"] = M;
  auto vec = [](const Vec4& x) { return json::array({x[0], x[1], x[2], x[3]}); };
  j["thrusters"] = {{"max", vec(v.thrusters.max)}, {"min", vec(v.thrusters.min)},
                    {"time_constant", v.thrusters.time_constant}};
  if (!v.thruster_layout.empty()) {
    j["thruster"] = thruster_layout_to_json(v.thruster_layout);
    j["allocation_matrix"] = allocation_matrix_to_json(v.thruster_layout);  // rows X Y Z K M N
  }
  j["units"] = "SI: N, N*m, kg, m, s; coefficients are forces on the vehicle";
  return j;
}

}  // namespace uuvmpc::io
