// A sensor fault's jump on psi is given in degrees in a file and held in radians inside; the one
// number of output "all" stays as written (metres, and degrees on psi: SensorFault::offset()).
#include <gtest/gtest.h>

#include <numbers>
#include <string>

#include "support/temp_files.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/io/settings_json.hpp"

namespace uuvmpc {
namespace {

Scenario with_jump(const std::string& output, double value) {
  const std::string text = "name = \"jump\"\nvehicle = \"" + test::source_path("vehicles/jiaolong.toml") +
                           "\"\nduration = 20.0\n[reference]\n[[reference.step]]\ntime = 0.0\n"
                           "value = [0.0, 0.0, 1.0, 0.0]\n[[disturbance.sensor_fault]]\nkind = \"jump\"\n"
                           "time = 5.0\nduration = 1.0\noutput = \"" + output + "\"\nvalue = " +
                           std::to_string(value) + "\n";
  return io::load_scenario(test::write_temp("jump.toml", text));
}

TEST(SensorFaultUnits, PsiJumpInDegreesInTheFileIsRadiansInside) {
  const Scenario sc = with_jump("psi", 10.0);
  ASSERT_EQ(sc.plant.disturbance.sensor_faults.size(), 1U);
  const SensorFault& f = sc.plant.disturbance.sensor_faults[0];
  EXPECT_DOUBLE_EQ(f.value, 10.0 * std::numbers::pi / 180.0);
  EXPECT_DOUBLE_EQ(f.offset()[3], 10.0 * std::numbers::pi / 180.0);
  // The record of the run gives it back in the file's degrees.
  EXPECT_NEAR(io::settings_json(f).at("value").get<double>(), 10.0, 1e-12);
}

TEST(SensorFaultUnits, AllJumpKeepsTheFilesNumber) {
  const SensorFault& f = with_jump("all", 3.0).plant.disturbance.sensor_faults.at(0);
  EXPECT_DOUBLE_EQ(f.value, 3.0);
  EXPECT_DOUBLE_EQ(f.offset()[2], 3.0);
  EXPECT_DOUBLE_EQ(f.offset()[3], 3.0 * std::numbers::pi / 180.0);
  EXPECT_DOUBLE_EQ(io::settings_json(f).at("value").get<double>(), 3.0);
}

}  // namespace
}  // namespace uuvmpc
