// A scenario's [plant] table: its own vehicle file and [plant.scale]. The
// controllers keep the scenario's vehicle; the keys work as dotted overrides; bad values name the
// key and its range.
#include <gtest/gtest.h>

#include <string>

#include "support/temp_files.hpp"
#include "support/scenario_error.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc {
namespace {

std::string scenario_with_plant(const std::string& plant_table) {
  return "name = \"p\"\nvehicle = \"" + test::source_path("vehicles/jiaolong.toml") +
         "\"\nduration = 20.0\n[reference]\n[[reference.step]]\ntime = 0.0\nvalue = [0.0, 0.0, 1.0, 0.0]\n" +
         plant_table;
}

TEST(PlantTable, ScaleOverridesReachThePlantSettingsOnly) {
  const std::string path = test::source_path("scenarios/depth.toml");
  const Scenario plain = io::load_scenario(path);
  toml::table o;
  o.insert("plant.scale.added_mass", 0.5);
  o.insert("plant.scale.damping", 1.3);
  o.insert("plant.scale.mass", 0.9);
  o.insert("plant.scale.thruster_lag", 2.0);
  o.insert("plant.scale.net_buoyancy", -150.0);
  const Scenario sc = io::load_scenario(path, o);
  EXPECT_DOUBLE_EQ(sc.plant.scale.added_mass, 0.5);
  EXPECT_DOUBLE_EQ(sc.plant.scale.damping, 1.3);
  EXPECT_DOUBLE_EQ(sc.plant.scale.mass, 0.9);
  EXPECT_DOUBLE_EQ(sc.plant.scale.thruster_lag, 2.0);
  EXPECT_DOUBLE_EQ(sc.plant.scale.net_buoyancy, -150.0);
  // The controllers' vehicle is the file's, unchanged.
  EXPECT_FALSE(sc.plant_vehicle.has_value());
  EXPECT_DOUBLE_EQ(sc.vehicle.hydro.Xudot, plain.vehicle.hydro.Xudot);
  EXPECT_DOUBLE_EQ(sc.vehicle.mass, plain.vehicle.mass);
  EXPECT_DOUBLE_EQ(sc.vehicle.thrusters.time_constant, plain.vehicle.thrusters.time_constant);
  EXPECT_EQ(sc.plant_base_vehicle_file(), sc.vehicle_file);
}

TEST(PlantTable, TheControllersModelIsTheScenariosVehicleAndThePlantIsScaled) {
  toml::table o;
  o.insert("plant.scale.added_mass", 0.5);
  o.insert("plant.scale.mass", 1.1);
  o.insert("duration", 25.0);
  const Scenario sc = io::load_scenario(test::source_path("scenarios/depth.toml"), o);
  for (const char* controller : {"mpc", "pid", "lqr"}) {
    int samples = 0;
    ClosedLoopOptions options;
    options.on_sample = [&](const Measurement&, const StepResult&, const Controller& c) {
      ++samples;
      EXPECT_DOUBLE_EQ(c.model().vehicle().mass, sc.vehicle.mass);
      EXPECT_DOUBLE_EQ(c.model().vehicle().hydro.Zwdot, sc.vehicle.hydro.Zwdot);
    };
    const ExperimentResult r = run_experiment(sc, controller, options);
    EXPECT_GT(samples, 0);
    EXPECT_DOUBLE_EQ(r.plant.scale.added_mass, 0.5);
    EXPECT_DOUBLE_EQ(r.plant.scale.mass, 1.1);
    EXPECT_EQ(r.plant.vehicle_file, sc.vehicle_file);
    EXPECT_EQ(r.plant.model, "4dof");
    EXPECT_FALSE(r.plant.own_vehicle);
  }
  // The scaled plant answers differently from the unscaled one to the same controller.
  toml::table same;
  same.insert("duration", 25.0);
  const Scenario plain = io::load_scenario(test::source_path("scenarios/depth.toml"), same);
  const ExperimentResult a = run_experiment(sc, "pid"), b = run_experiment(plain, "pid");
  EXPECT_GT(std::abs(a.loop.samples.back().x[kZeta] - b.loop.samples.back().x[kZeta]), 1e-4);
}

TEST(PlantTable, PlantVehicleFileIsRelativeToTheScenario) {
  const std::string path = test::source_path("scenarios/depth.toml");
  toml::table o;
  o.insert("plant.vehicle", "../vehicles/rexrov.toml");
  const Scenario sc = io::load_scenario(path, o);
  ASSERT_TRUE(sc.plant_vehicle.has_value());
  EXPECT_EQ(sc.plant_vehicle_file, test::source_path("vehicles/rexrov.toml"));
  EXPECT_EQ(sc.plant_base_vehicle().name, sc.plant_vehicle->name);
  EXPECT_NE(sc.plant_vehicle->name, sc.vehicle.name);
  EXPECT_EQ(sc.vehicle_file, test::source_path("vehicles/jiaolong.toml"));
  o.insert("duration", 25.0);
  const ExperimentResult r = run_experiment(io::load_scenario(path, o), "pid");
  EXPECT_TRUE(r.plant.own_vehicle);
  EXPECT_EQ(r.plant.vehicle_name, sc.plant_vehicle->name);
}

TEST(PlantTable, BadValuesNameTheKey) {
  const std::string file = test::write_temp("s.toml", scenario_with_plant("[plant.scale]\nmass = 0.0\n"));
  EXPECT_EQ(test::scenario_error(file), file + ": key 'plant.scale.mass': must be in [0.1, 10] (got 0)");
  const std::string depth = test::source_path("scenarios/depth.toml");
  toml::table neg;
  neg.insert("plant.scale.added_mass", -1.0);
  EXPECT_EQ(test::scenario_error(depth, neg), depth + ": key 'plant.scale.added_mass': must be in [0.1, 10] (got -1)");
  toml::table nan;
  nan.insert("plant.scale.damping", std::nan(""));
  EXPECT_NE(test::scenario_error(depth, nan).find("key 'plant.scale.damping': must be a finite number"), std::string::npos)
      << test::scenario_error(depth, nan);
  toml::table typo;
  typo.insert("plant.scale.dampin", 1.0);
  EXPECT_EQ(test::scenario_error(depth, typo), depth + ": unknown key 'plant.scale.dampin' (did you mean 'damping'?)");
  toml::table missing;
  missing.insert("plant.vehicle", "no-such-vehicle.toml");
  EXPECT_NE(test::scenario_error(depth, missing).find(depth + ": key 'plant.vehicle': "), std::string::npos)
      << test::scenario_error(depth, missing);
  toml::table wrong_type;
  wrong_type.insert("plant.vehicle", 3);
  EXPECT_NE(test::scenario_error(depth, wrong_type).find("'plant.vehicle'"), std::string::npos) << test::scenario_error(depth, wrong_type);
}

}  // namespace
}  // namespace uuvmpc
