#pragma once
// The shipped vehicles (vehicles/*.toml) as values built in code, for the tests of the layers
// below io, which cannot read files. Each function builds the Vehicle that io::load_vehicle
// returns for its file (units resolved, directions normalised, the heading noise in radians);
// tests/io/vehicle_fixture_test.cpp proves them equal, field by field and number for number.
#include <cmath>
#include <memory>
#include <ostream>
#include <string>

#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/model/vehicle.hpp"

namespace uuvmpc::test {

Vehicle jiaolong();        ///< vehicles/jiaolong.toml
Vehicle bluerov2_heavy();  ///< vehicles/bluerov2-heavy.toml
Vehicle rexrov();          ///< vehicles/rexrov.toml
Vehicle small_rov();       ///< vehicles/small-rov.toml

/// Models of the two vehicles most tests use, built once per test program.
const VehicleModel& jiaolong_model();
const VehicleModel& small_rov_model();
/// jiaolong_model() for the controllers and plants that share their model.
const std::shared_ptr<const VehicleModel>& shared_jiaolong_model();

/// A shipped vehicle file and the function that builds it in code.
struct ShippedVehicle {
  const char* file;  ///< relative to the source tree, as in kVehicleFiles (test_paths.hpp)
  Vehicle (*make)();
};
/// In the order of kVehicleFiles; a test parameterised over it keeps the names the files gave
/// (FileMemberParamName, test_names.hpp: "vehicles/small-rov.toml" -> "small_rov").
inline const ShippedVehicle kShippedVehicles[] = {{"vehicles/jiaolong.toml", &jiaolong},
                                                  {"vehicles/bluerov2-heavy.toml", &bluerov2_heavy},
                                                  {"vehicles/rexrov.toml", &rexrov},
                                                  {"vehicles/small-rov.toml", &small_rov}};
/// How GoogleTest shows a parameter: by its file.
inline void PrintTo(const ShippedVehicle& v, std::ostream* os) { *os << v.file; }

/// Jiao-long with every cross term of eq. 4 and the sway-yaw added-mass coupling set (values of
/// no vehicle): what the models' identities are checked on, so that no term is tested as zero.
Vehicle fully_coupled_jiaolong();

/// Speed at which linear + quadratic damping balances a thrust T > 0: a s^2 + b s = T with
/// a = -quad, b = -lin (the coefficients of a vehicle, negative).
inline double terminal_speed(double quad, double lin, double T) {
  const double a = -quad, b = -lin;
  return a > 0 ? (-b + std::sqrt(b * b + 4 * a * T)) / (2 * a) : T / b;
}

}  // namespace uuvmpc::test
