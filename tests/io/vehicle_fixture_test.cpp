// The shipped vehicles built in code (tests/support/vehicles.hpp, for the tests below io) are the
// vehicles their files give: every field of io::load_vehicle's result, number for number.
#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "support/test_names.hpp"
#include "support/test_paths.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/io/settings_json.hpp"
#include "uuvmpc/io/vehicle_file.hpp"

namespace uuvmpc {
namespace {

using nlohmann::json;

/// Every field of a vehicle, walked through the same field lists the file reader reads
/// (core/settings.hpp). Numbers stay doubles, so that two vehicles compare equal only when every
/// number is the same double. Every sensor's fields are written, declared or not, and whether it
/// is declared besides.
json every_field(const Vehicle& v) {
  json j = json::object();
  j["name"] = v.name;
  json body = json::object();
  io::SettingsJsonWriter body_writer(body);
  Vehicle::body_fields(v, body_writer);
  j["body"] = body;
  j["munk_moment"] = v.munk_moment;
  for (const HydroCoefficientInfo& c : kHydroCoefficients) j["hydro"][c.key] = v.hydro.*c.member;
  j["thrusters"] = io::settings_json(v.thrusters);
  j["thruster"] = json::array();
  for (const Thruster& t : v.thruster_layout.thrusters) {
    json one = io::settings_json(t);
    one["name"] = t.name;
    j["thruster"].push_back(one);
  }
  SensorSuite sensors = v.sensors;
  j["declared"] = {sensors.position.enabled, sensors.depth.enabled, sensors.heading.enabled,
                   sensors.dvl.enabled, sensors.gyro.enabled};
  sensors.position.enabled = sensors.depth.enabled = sensors.heading.enabled = sensors.dvl.enabled =
      sensors.gyro.enabled = true;  // an undeclared sensor's fields are compared too
  j["sensors"] = io::settings_json(sensors);
  return j;
}

/// "" when the two are equal, else the JSON patch that turns `expected` into `actual`.
std::string difference(const Vehicle& actual, const Vehicle& expected) {
  const json a = every_field(actual), e = every_field(expected);
  return a == e ? "" : json::diff(e, a).dump();
}

class VehicleFixture : public ::testing::TestWithParam<test::ShippedVehicle> {};

TEST_P(VehicleFixture, EqualsItsShippedFileFieldByField) {
  const Vehicle from_file = io::load_vehicle(test::source_path(GetParam().file));
  EXPECT_EQ(difference(GetParam().make(), from_file), "") << GetParam().file;
}

INSTANTIATE_TEST_SUITE_P(Vehicles, VehicleFixture, ::testing::ValuesIn(test::kShippedVehicles),
                         test::FileMemberParamName());

TEST(VehicleFixture, CoversEveryShippedVehicleOfTheTests) {
  ASSERT_EQ(std::size(test::kShippedVehicles), std::size(test::kVehicleFiles));
  for (std::size_t i = 0; i < std::size(test::kVehicleFiles); ++i) {
    EXPECT_EQ(std::string(test::kShippedVehicles[i].file), test::kVehicleFiles[i]);
  }
}

// The comparison itself: a change of any one number, a name or a flag, in any part of a
// vehicle, is a difference.
TEST(VehicleFixture, ComparisonSeesAChangeInEveryPart) {
  const Vehicle base = test::small_rov();
  ASSERT_EQ(difference(base, base), "");
  const auto changed = [&](auto&& change) {
    Vehicle v = base;
    change(v);
    return !difference(v, base).empty();
  };
  EXPECT_TRUE(changed([](Vehicle& v) { v.name += " "; }));
  EXPECT_TRUE(changed([](Vehicle& v) { v.zG = std::nextafter(v.zG, 1.0); }));
  EXPECT_TRUE(changed([](Vehicle& v) { v.height.reset(); }));
  EXPECT_TRUE(changed([](Vehicle& v) { v.munk_moment = true; }));
  EXPECT_TRUE(changed([](Vehicle& v) { v.hydro.Nvw = -1e-12; }));  // a cross term, 0 in the file
  EXPECT_TRUE(changed([](Vehicle& v) { v.thrusters.min[2] = -201.0; }));
  EXPECT_TRUE(changed([](Vehicle& v) { v.thruster_layout.thrusters.back().direction.z() = -0.999; }));
  EXPECT_TRUE(changed([](Vehicle& v) { v.thruster_layout.thrusters.back().dead_band = 0.1; }));
  EXPECT_TRUE(changed([](Vehicle& v) { v.thruster_layout.thrusters.pop_back(); }));
  EXPECT_TRUE(changed([](Vehicle& v) { v.sensors.heading.noise_std[0] *= 1.0 + 1e-15; }));
  EXPECT_TRUE(changed([](Vehicle& v) { v.sensors.gyro.enabled = false; }));
  EXPECT_TRUE(changed([](Vehicle& v) { v.sensors.seed = 4; }));
  Vehicle undeclared = test::jiaolong();  // no sensors declared: their values still count
  Vehicle other = undeclared;
  other.sensors.dvl.noise_std[1] = 0.5;
  EXPECT_NE(difference(other, undeclared), "");
}

}  // namespace
}  // namespace uuvmpc
