#pragma once
// Vehicle parameters of the 4-DOF model, resolved to one dimensional SI set.
//
// Naming follows the paper's (Gertler-Hagen / DTNSRDC) coefficients; a file may give them primed
// (nondimensional, paper eq. 4) and the loader multiplies by 1/2 rho L^n. The exponent n of each
// coefficient is listed in kHydroCoefficients below. Linear damping (Fossen style, N*s/m) has no
// primed form without a reference speed and is always dimensional.
#include <array>
#include <optional>
#include <string>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/sensors.hpp"
#include "uuvmpc/model/thrusters.hpp"
#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

/// Hydrodynamic coefficients, dimensional SI. Sign convention: a force ON the vehicle, so
/// added-mass and damping coefficients are negative (or zero).
struct HydroCoefficients {
  // Added mass (kg, kg*m, kg*m^2). Yrdot/Nvdot couple sway and yaw (must be equal: M symmetric).
  double Xudot = 0, Yvdot = 0, Zwdot = 0, Nrdot = 0, Yrdot = 0, Nvdot = 0;
  // Linear damping (N*s/m, N*m*s): X = Xu*u, ... ; dominate at hovering speeds.
  double Xu = 0, Yv = 0, Zw = 0, Nr = 0;
  // Quadratic damping: X = Xuu*u|u|, Y = Yvv*v*sqrt(v^2+w^2), Z = Zww*w*sqrt(v^2+w^2), N = Nrr*r|r|.
  double Xuu = 0, Yvv = 0, Zww = 0, Nrr = 0;
  // Cross terms of the paper's eq. 4 (docs/equations.md, eq. 4):
  double Xrr = 0, Xvr = 0, Xvv = 0, Xww = 0;             // X: r^2, v r, v^2, w^2
  double Yur = 0, Yrr = 0, Yuv = 0, Yvw = 0;             // Y: u r, r|r|, u v, v w
  double Zrr = 0, Zvr = 0, Zuw = 0, Zuaw = 0, Zvv = 0;   // Z: r^2, v r, u w, u|w|, v^2
  double Nur = 0, Nuv = 0, Nvv = 0, Nvw = 0;             // N: u r, u v, v*sqrt(v^2+w^2), v w
  // Roll and pitch, used by the 6-DOF plant only (model/six_dof.hpp): added mass (kg*m^2),
  // linear (N*m*s) and quadratic (kg*m^2) damping: K = Kp p + Kpp p|p|, M = Mq q + Mqq q|q|.
  double Kpdot = 0, Mqdot = 0, Kp = 0, Mq = 0, Kpp = 0, Mqq = 0;
};

/// Description of one coefficient for loading, printing and nondimensionalising.
struct HydroCoefficientInfo {
  const char* key;          ///< key in the vehicle file and JSON output
  double HydroCoefficients::*member;
  int length_power;         ///< n in  dimensional = primed * 1/2 rho L^n ; 0 = no primed form
  const char* term;         ///< the term it multiplies, for documentation
  bool dissipative;         ///< must be <= 0 (damping, added mass)
  bool required = false;    ///< a vehicle file must give it (diagonal added mass, quadratic damping)
};

inline constexpr std::array<HydroCoefficientInfo, 37> kHydroCoefficients{{
    {"Xudot", &HydroCoefficients::Xudot, 3, "du/dt", true, true},
    {"Yvdot", &HydroCoefficients::Yvdot, 3, "dv/dt", true, true},
    {"Zwdot", &HydroCoefficients::Zwdot, 3, "dw/dt", true, true},
    {"Nrdot", &HydroCoefficients::Nrdot, 5, "dr/dt", true, true},
    {"Yrdot", &HydroCoefficients::Yrdot, 4, "dr/dt (in Y)", false},
    {"Nvdot", &HydroCoefficients::Nvdot, 4, "dv/dt (in N)", false},
    {"Xu", &HydroCoefficients::Xu, 0, "u", true},
    {"Yv", &HydroCoefficients::Yv, 0, "v", true},
    {"Zw", &HydroCoefficients::Zw, 0, "w", true},
    {"Nr", &HydroCoefficients::Nr, 0, "r", true},
    {"Xuu", &HydroCoefficients::Xuu, 2, "u|u|", true, true},
    {"Yvv", &HydroCoefficients::Yvv, 2, "v sqrt(v^2+w^2)", true, true},
    {"Zww", &HydroCoefficients::Zww, 2, "w sqrt(v^2+w^2)", true, true},
    {"Nrr", &HydroCoefficients::Nrr, 5, "r|r|", true, true},
    {"Xrr", &HydroCoefficients::Xrr, 4, "r^2", false},
    {"Xvr", &HydroCoefficients::Xvr, 3, "v r", false},
    {"Xvv", &HydroCoefficients::Xvv, 2, "v^2", false},
    {"Xww", &HydroCoefficients::Xww, 2, "w^2", false},
    {"Yur", &HydroCoefficients::Yur, 3, "u r", false},
    {"Yrr", &HydroCoefficients::Yrr, 4, "r|r|", false},
    {"Yuv", &HydroCoefficients::Yuv, 2, "u v", false},
    {"Yvw", &HydroCoefficients::Yvw, 2, "v w", false},
    {"Zrr", &HydroCoefficients::Zrr, 4, "r^2", false},
    {"Zvr", &HydroCoefficients::Zvr, 3, "v r", false},
    {"Zuw", &HydroCoefficients::Zuw, 2, "u w", false},
    {"Zuaw", &HydroCoefficients::Zuaw, 2, "u|w|", false},
    {"Zvv", &HydroCoefficients::Zvv, 2, "v^2", false},
    {"Nur", &HydroCoefficients::Nur, 4, "u r", false},
    {"Nuv", &HydroCoefficients::Nuv, 3, "u v", false},
    {"Nvv", &HydroCoefficients::Nvv, 3, "v sqrt(v^2+w^2)", false},
    {"Nvw", &HydroCoefficients::Nvw, 3, "v w", false},
    {"Kpdot", &HydroCoefficients::Kpdot, 5, "dp/dt (6-DOF plant)", true},
    {"Mqdot", &HydroCoefficients::Mqdot, 5, "dq/dt (6-DOF plant)", true},
    {"Kp", &HydroCoefficients::Kp, 0, "p (6-DOF plant)", true},
    {"Mq", &HydroCoefficients::Mq, 0, "q (6-DOF plant)", true},
    {"Kpp", &HydroCoefficients::Kpp, 5, "p|p| (6-DOF plant)", true},
    {"Mqq", &HydroCoefficients::Mqq, 5, "q|q| (6-DOF plant)", true},
}};

/// Thrusters, in generalised (per-DOF) form: limits on [Tx Ty Tz Mz] and a first-order lag.
struct ThrusterLimits {
  Vec4 max = Vec4::Constant(1.0);   ///< largest positive thrust per DOF (N, N*m), > 0
  Vec4 min = Vec4::Constant(-1.0);  ///< most negative thrust per DOF, < 0
  double time_constant = 0.0;       ///< first-order lag, s (0 = ideal thrusters)

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.required_vector("max", s.max, Range::positive(), "N, N*m");
    v.vector("min", s.min, Range::negative(), "N, N*m");
    v.number("time_constant", s.time_constant, Range::closed(0.0, 60.0), "s");
  }
  void validate() const { validate_fields(*this); }
  /// min(max, -min) per DOF: the smaller of the two limits, reachable in both directions.
  [[nodiscard]] Vec4 smaller() const noexcept { return max.cwiseMin(-min); }
};

/// Range of a hydrodynamic coefficient: dissipative ones (damping, diagonal added mass) <= 0.
constexpr Range coefficient_range(const HydroCoefficientInfo& c) {
  return c.dissipative ? Range::non_positive() : Range::any();
}
/// The vehicle-file table a coefficient is given in: "hydrodynamics", or "linear_damping" for the
/// linear terms (always dimensional).
constexpr const char* coefficient_table(const HydroCoefficientInfo& c) {
  return c.length_power == 0 ? "linear_damping" : "hydrodynamics";
}

/// Everything the plant and the control model need to know about a vehicle (SI).
struct Vehicle {
  std::string name;
  double rho = 1025.0;     ///< water density, kg/m^3
  double length = 1.0;     ///< reference length L of the primed coefficients, m
  double mass = 1.0;       ///< m, kg
  double Iz = 1.0;         ///< yaw moment of inertia about the centre of buoyancy, kg*m^2
  double net_buoyancy = 0; ///< W - B, N; > 0 means heavy (sinks: +zeta, since zeta points down)
  // Used by the 6-DOF plant only (model/six_dof.hpp); 0 = not given (the 4-DOF model needs none).
  double Ix = 0.0;         ///< roll moment of inertia about the centre of buoyancy, kg*m^2
  double Iy = 0.0;         ///< pitch moment of inertia about the centre of buoyancy, kg*m^2
  double zG = 0.0;         ///< centre of gravity below the centre of buoyancy, m (for a submerged body
                           ///< the metacentric heights GM_T = GM_L = zG); 0 = neutral in roll/pitch
  /// Hull height (m, > 0), the vertical extent of the hull about the centre of buoyancy: how much
  /// of it is above the free surface (sim/plant.hpp, free_surface). Not given: hull_height() is
  /// kDefaultHeightRatio x length.
  std::optional<double> height;
  bool munk_moment = false;///< include added-mass Coriolis C_A(nu) nu (Munk moment in yaw)
  HydroCoefficients hydro;
  ThrusterLimits thrusters;
  ThrusterLayout thruster_layout;  ///< [[thruster]] entries; empty: only the per-DOF box above
  /// The navigation sensors the vehicle usually carries ([sensors]; a scenario's [sensors]
  /// overrides them key by key). None declared: the paper's outputs, model/sensors.hpp.
  SensorSuite sensors;

  /// Height / length of a hull whose file gives no body.height. The shipped vehicles' envelopes
  /// (vehicles/*.toml) span 0.41 (Jiao-long 3.4 / 8.2 m) to 0.62 (RexROV 1.60 / 2.6 m), with the
  /// BlueROV2 Heavy at 0.56 and the small ROV at 0.57: 0.5 is within 25 % of each.
  static constexpr double kDefaultHeightRatio = 0.5;
  /// body.height if given, else kDefaultHeightRatio x length, m.
  [[nodiscard]] double hull_height() const noexcept { return height.value_or(kDefaultHeightRatio * length); }

  /// The [body] part of a vehicle (file table "body").
  template <class Self, class V>
  static void body_fields(Self& s, V& v) {
    v.required_number("rho", s.rho, Range::positive(), "kg/m^3");
    v.required_number("length", s.length, Range::positive(), "m");
    v.required_number("mass", s.mass, Range::positive(), "kg");
    v.required_number("Iz", s.Iz, Range::positive(), "kg*m^2");
    v.number("net_buoyancy", s.net_buoyancy, Range::any(), "N");
    v.number("Ix", s.Ix, Range::non_negative(), "kg*m^2");
    v.number("Iy", s.Iy, Range::non_negative(), "kg*m^2");
    v.number("zG", s.zG, Range::closed(0.0, 100.0), "m");
    v.optional_number("height", s.height, Range::positive(), "m");
  }
  /// Every field in its range (keys as in a vehicle file: "body.mass", "hydrodynamics.Xuu",
  /// "thrusters.max[2]"); throws SettingError. The mass matrix is checked by VehicleModel.
  void validate() const;
};

/// Multipliers on a vehicle's coefficients, for a plant that differs from the controllers' model
/// (a scenario's [plant.scale] table). Each multiplier is in [0.1, 10]; 1 leaves the vehicle as
/// it is. net_buoyancy is added (N, > 0 heavier).
///   added_mass    every added-mass coefficient (Xudot ... Nrdot, Yrdot = Nvdot, and the roll /
///                 pitch ones of the 6-DOF plant), hence also the Munk terms built from them
///   damping       every velocity coefficient: linear (Xu ...), quadratic (Xuu ...) and the cross
///                 terms of eq. 4 (Xrr ... Nvw), and the roll / pitch damping of the 6-DOF plant
///   mass          the rigid-body mass and every moment of inertia (the net buoyancy W - B is kept:
///                 the vehicle is assumed re-trimmed; change it with net_buoyancy)
///   thruster_lag  the thrusters' first-order time constant (the per-DOF one and every [[thruster]]'s)
struct VehicleScale {
  double added_mass = 1.0;
  double damping = 1.0;
  double mass = 1.0;
  double thruster_lag = 1.0;
  double net_buoyancy = 0.0;  ///< N, added to W - B
  /// x the true noise of every sensor (the plant's; the estimators keep the declared noise):
  /// sensors worse (or better) than their datasheet. Not a vehicle coefficient (identity()
  /// ignores it).
  double sensor_noise = 1.0;

  static constexpr Range kMultiplierRange = Range::closed(0.1, 10.0);
  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.number("added_mass", s.added_mass, kMultiplierRange, "x");
    v.number("damping", s.damping, kMultiplierRange, "x");
    v.number("mass", s.mass, kMultiplierRange, "x");
    v.number("thruster_lag", s.thruster_lag, kMultiplierRange, "x");
    v.number("net_buoyancy", s.net_buoyancy, Range::closed(-1e7, 1e7), "N");
    v.number("sensor_noise", s.sensor_noise, Range::closed(0.0, 100.0), "x");
  }
  void validate() const { validate_fields(*this); }
  /// True when every coefficient multiplier is 1 and nothing is added (sensor_noise aside).
  [[nodiscard]] bool identity() const noexcept {
    return added_mass == 1.0 && damping == 1.0 && mass == 1.0 && thruster_lag == 1.0 && net_buoyancy == 0.0;
  }
};

/// The vehicle with `scale` applied (see VehicleScale); the name is kept. Throws SettingError
/// for a scale out of range.
Vehicle scaled_vehicle(const Vehicle& vehicle, const VehicleScale& scale);

/// 1/2 rho L^n, the scale of a primed coefficient with length power n.
double primed_scale(const Vehicle& v, int length_power);

}  // namespace uuvmpc
