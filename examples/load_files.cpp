// Loads a vehicle file and a scenario file with the io layer and prints a summary. The loaders
// check every key; a bad file throws uuvmpc::io::ConfigError naming the file and the key.
//
//   load_files [vehicle.toml [scenario.toml]]   (default: the installed jiaolong.toml, depth.toml)
#include <cstdio>
#include <exception>
#include <string>

#include <uuvmpc/uuvmpc.hpp>

int main(int argc, char** argv) try {
  const std::string data = UUVMPC_EXAMPLES_DATA_DIR;
  const std::string vehicle_file = argc > 1 ? argv[1] : data + "/vehicles/jiaolong.toml";
  const std::string scenario_file = argc > 2 ? argv[2] : data + "/scenarios/depth.toml";

  const uuvmpc::Vehicle vehicle = uuvmpc::io::load_vehicle(vehicle_file);
  const uuvmpc::VehicleModel model(vehicle);  // checks the mass matrix too
  std::printf("vehicle %s: %s\n", vehicle_file.c_str(), vehicle.name.c_str());
  std::printf("  mass %.0f kg, length %.2f m, heave mass with added mass %.0f kg\n", vehicle.mass, vehicle.length,
              model.mass_matrix()(uuvmpc::kHeave, uuvmpc::kHeave));
  std::printf("  thrust max [Tx Ty Tz Mz] = [%.0f %.0f %.0f %.0f], lag %.2f s\n", vehicle.thrusters.max(0),
              vehicle.thrusters.max(1), vehicle.thrusters.max(2), vehicle.thrusters.max(3),
              vehicle.thrusters.time_constant);

  const uuvmpc::Scenario scenario = uuvmpc::io::load_scenario(scenario_file);
  std::printf("scenario %s: %s\n", scenario_file.c_str(), scenario.name.c_str());
  std::printf("  vehicle %s (%s)\n", scenario.vehicle.name.c_str(), scenario.vehicle_file.c_str());
  std::printf("  duration %.1f s, sample time %.2f s, controller %s, %zu reference step(s)\n", scenario.duration,
              scenario.sample_time, scenario.controller.c_str(), scenario.reference.steps.size());

  bool ok = vehicle.mass > 0.0 && scenario.duration > 0.0 && scenario.sample_time > 0.0;
  ok = ok && !scenario.reference.steps.empty();
  if (!ok) {
    std::fprintf(stderr, "FAILED: implausible vehicle or scenario values\n");
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 2;
}
