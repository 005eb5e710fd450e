// `uuvmpc allocate` and `uuvmpc vehicle --attainable`: their JSON, the files they write, and
// exit status 2 with one clear line for bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/temp_files.hpp"
#include "support/test_names.hpp"
#include "support/test_paths.hpp"

namespace {

using uuvmpc::test::CliRun;
using uuvmpc::test::run;

std::string jiaolong() { return uuvmpc::test::source_path("vehicles/jiaolong.toml"); }

// One folder per test (ctest runs the tests as parallel processes); the CLI creates it.
std::filesystem::path fresh_dir(const std::string& name) { return uuvmpc::test::fresh_path("uuvmpc-cli-test", name); }

TEST(AllocateCli, ExactWrenchPrintsThrustPerThruster) {
  const CliRun r = run("allocate --vehicle " + jiaolong() + " --wrench 1000,200,-300,400");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "exact");
  ASSERT_EQ(j["thrust"].size(), 7u);
  EXPECT_NEAR(j["thrust"]["bow_lateral"].get<double>(), 200.0, 1e-9);
  EXPECT_NEAR(j["thrust"]["vertical_port"].get<double>(), -150.0, 1e-9);
  EXPECT_NEAR(j["achieved"]["X"].get<double>(), 1000.0, 1e-9 * 1000);
  EXPECT_NEAR(j["achieved"]["N"].get<double>(), 400.0, 1e-9 * 1000);
  for (const char* k : {"X", "Y", "Z", "N"}) EXPECT_LE(std::abs(j["error"][k].get<double>()), 1e-9 * 1000);
}

TEST(AllocateCli, UnattainableWrenchIsSaturatedWithYawHeld) {
  const CliRun r = run("allocate --vehicle " + jiaolong() + " --wrench 0,870,0,-500 --compare");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "saturated");
  EXPECT_NEAR(j["achieved"]["N"].get<double>(), -500.0, 1e-6);
  EXPECT_NEAR(j["achieved"]["Y"].get<double>(), 716.25, 1e-4);
  EXPECT_NEAR(j["pseudo_inverse_clipped"]["error"]["N"].get<double>(), -492.0, 1e-6);
}

TEST(AllocateCli, FailedThrusterAndRateLimit) {
  CliRun r = run("allocate --vehicle " + jiaolong() + " --wrench 2000,0,0,0 --failed stern_port_upper");
  ASSERT_EQ(r.status, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "saturated");
  EXPECT_EQ(j["thrust"]["stern_port_upper"].get<double>(), 0.0);
  EXPECT_NEAR(j["achieved"]["X"].get<double>(), 1872.134, 1e-3);  // see thrust_allocation_test.cpp
  EXPECT_NEAR(j["achieved"]["N"].get<double>(), 0.0, 1e-6);
  EXPECT_EQ(j["failed"][0], "stern_port_upper");
  r = run("allocate --vehicle " + jiaolong() + " --wrench 3490,0,0,0 --previous 0,0,0,0,0,0,0 --dt 0.05");
  ASSERT_EQ(r.status, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "saturated");
  EXPECT_NEAR(j["thrust"]["stern_stbd_lower"].get<double>(), 1745.0 / 0.3 * 0.05, 1e-6);
}

TEST(AllocateCli, SixComponentsAndThrustCurve) {
  const CliRun r = run("allocate --vehicle " + uuvmpc::test::source_path("vehicles/rexrov.toml") +
                       " --wrench 500,0,-1000,0,0,100");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "exact");
  EXPECT_EQ(j["achieved"].size(), 6u);
  ASSERT_TRUE(j.contains("rpm"));
  const double f = j["thrust"]["thruster_4"].get<double>();
  EXPECT_NEAR(j["rpm"]["thruster_4"].get<double>(), std::copysign(std::sqrt(std::abs(f) / 3.39953e-6), f), 1e-6);
}

TEST(AttainableCli, WritesSlicesAndSummary) {
  const auto dir = fresh_dir("att");
  const CliRun r = run("vehicle " + jiaolong() + " --attainable --directions 36 --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(0, r.out.rfind('}') + 1));
  EXPECT_NEAR(j["axes"]["Tx"]["attainable"][1].get<double>(), 3490.0, 1e-6);
  EXPECT_NEAR(j["axes"]["Mz"]["attainable"][1].get<double>(), 2792.0, 1e-6);
  EXPECT_EQ(j["axes"]["Mz"]["box_inside"], true);
  ASSERT_EQ(j["slices"].size(), 3u);
  EXPECT_EQ(j["slices"][0]["slice"], "attainable_X_N");
  EXPECT_EQ(j["slices"][0]["box_corners_attainable"], 0);  // full surge with full yaw: never
  EXPECT_EQ(j["slices"][2]["box_corners_attainable"], 4);  // heave and yaw are independent
  for (const char* f : {"attainable_X_N.csv", "attainable_Y_N.csv", "attainable_Z_N.csv", "attainable.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
}

TEST(AllocateCli, AVehicleWithoutThrustersIsRefused) {
  const std::string text = uuvmpc::test::read_file(jiaolong());
  const std::string path = uuvmpc::test::write_temp("box.toml", text.substr(0, text.find("[[thruster]]")));
  for (const std::string& args : {"allocate --vehicle " + path + " --wrench 1,2,3,4",
                                  "vehicle " + path + " --attainable --out " + fresh_dir("x").string()}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("has no [[thruster]] entries"), std::string::npos) << r.out;
  }
}

struct BadCase {
  const char* what;
  std::string args;
  const char* expected;
};

class AllocateBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(AllocateBadInput, ExitsWithStatus2AndOneLine) {
  const BadCase& c = GetParam();
  const CliRun r = run(c.args);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(c.expected), std::string::npos) << c.what << ": " << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, AllocateBadInput,
    ::testing::Values(
        BadCase{"three numbers", "allocate --vehicle " + jiaolong() + " --wrench 1,2,3",
                "--wrench: expected 4 (X,Y,Z,N) or 6 (X,Y,Z,K,M,N) comma-separated numbers, got 3"},
        BadCase{"not a number", "allocate --vehicle " + jiaolong() + " --wrench 1,x,3,4", "--wrench: 'x' is not a number"},
        BadCase{"infinite", "allocate --vehicle " + jiaolong() + " --wrench 1,inf,3,4", "--wrench: values must be finite"},
        BadCase{"unknown thruster", "allocate --vehicle " + jiaolong() + " --wrench 1,2,3,4 --failed stern_port_uper",
                "--failed: no thruster 'stern_port_uper' in"},
        BadCase{"previous count", "allocate --vehicle " + jiaolong() + " --wrench 1,2,3,4 --previous 1,2 --dt 0.1",
                "--previous (7 thrusters): expected 7 comma-separated numbers, got 2"},
        BadCase{"previous without dt", "allocate --vehicle " + jiaolong() + " --wrench 1,2,3,4 --previous 0,0,0,0,0,0,0",
                "--dt: must be > 0 s (required with --previous)"},
        BadCase{"dt without previous", "allocate --vehicle " + jiaolong() + " --wrench 1,2,3,4 --dt 0.1",
                "--dt: needs --previous"},
        BadCase{"missing vehicle", "allocate --vehicle /nonexistent.toml --wrench 1,2,3,4", "/nonexistent.toml: no such file"},
        BadCase{"attainable without out", "vehicle " + jiaolong() + " --attainable", "--attainable: needs --out DIR"},
        BadCase{"out without attainable", "vehicle " + jiaolong() + " --out /tmp/x", "--out: only with --attainable"}),
    [](const ::testing::TestParamInfo<BadCase>& param_info) { return uuvmpc::test::test_name(param_info.param.what); });

}  // namespace
