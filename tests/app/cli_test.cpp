// The command line: outputs of vehicle/model/simulate, and exit status 2 with one clear line for
// every kind of bad input, leaving no output file behind.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/test_names.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"

namespace {

using uuvmpc::test::CliRun;
using uuvmpc::test::run;

std::string jiaolong() { return uuvmpc::test::source_path("vehicles/jiaolong.toml"); }

// One folder per test (ctest runs the tests as parallel processes); the CLI creates it.
std::filesystem::path fresh_dir(const std::string& name) { return uuvmpc::test::fresh_path("uuvmpc-cli-test", name); }

TEST(Cli, VehiclePrintsResolvedParameters) {
  const CliRun r = run("vehicle " + jiaolong());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["body"]["mass"], 22000.0);
  EXPECT_EQ(j["hydrodynamics"]["Xudot"], -6800.0);
  EXPECT_EQ(j["mass_matrix"][0][0], 28800.0);
}

TEST(Cli, ModelPrintsXdotAndTheLpvMatrices) {
  const CliRun r = run("model --vehicle " + jiaolong() + " --state 1,0.2,0.1,0.05,0,0,0,0.3 --thrust 1000,0,0,0");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["xdot"].size(), 8u);
  ASSERT_EQ(j["A"].size(), 8u);
  ASSERT_EQ(j["A"][0].size(), 8u);
  ASSERT_EQ(j["B"].size(), 8u);
  ASSERT_EQ(j["B"][0].size(), 4u);
  const double x[8] = {1, 0.2, 0.1, 0.05, 0, 0, 0, 0.3}, tau[4] = {1000, 0, 0, 0};
  for (int i = 0; i < 8; ++i) {  // xdot = A x + B tau + d, printed consistently
    double s = j["d"][i].get<double>();
    for (int k = 0; k < 8; ++k) s += j["A"][i][k].get<double>() * x[k];
    for (int k = 0; k < 4; ++k) s += j["B"][i][k].get<double>() * tau[k];
    EXPECT_NEAR(s, j["xdot"][i].get<double>(), 1e-12);
  }
  EXPECT_NEAR(j["xdot"][4].get<double>(), std::cos(0.3) - 0.2 * std::sin(0.3), 1e-12);
}

TEST(Cli, SimulateWritesTheTrajectory) {
  const auto dir = fresh_dir("sim");
  const CliRun r = run("simulate --vehicle " + jiaolong() + " --thrust 0,0,1750,0 --duration 20 --dt 0.01 --out " +
                    dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(dir / "trajectory.csv");
  std::string header, line, last;
  std::getline(in, header);
  EXPECT_EQ(header, "t,u,v,w,r,xi,eta,zeta,psi,Tx,Ty,Tz,Mz,p,q,phi,theta");
  int rows = 0;
  while (std::getline(in, line)) {
    last = line;
    ++rows;
  }
  EXPECT_EQ(rows, 2001);
  EXPECT_EQ(last.rfind("20.0000,", 0), 0u) << last;
  EXPECT_NE(last.find(",1750"), std::string::npos);  // the lag has long settled to the command
}

struct BadCli {
  const char* args;      // {V} = the Jiao-long file
  const char* expected;  // substring of the one-line message
  const char* name;      // test name suffix
};

class BadInput : public ::testing::TestWithParam<BadCli> {};

TEST_P(BadInput, ExitsWithStatus2AndNoOutputFile) {
  const auto dir = fresh_dir("bad");
  std::string args = GetParam().args;
  for (auto p = args.find("{V}"); p != std::string::npos; p = args.find("{V}")) args.replace(p, 3, jiaolong());
  for (auto p = args.find("{D}"); p != std::string::npos; p = args.find("{D}")) args.replace(p, 3, dir.string());
  const CliRun r = run(args);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(GetParam().expected), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "trajectory.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(
        BadCli{"vehicle /nonexistent.toml", "/nonexistent.toml: no such file", "vehicle_missing_file"},
        BadCli{"model --vehicle {V} --state 1,2,3", "--state: expected 8 comma-separated numbers, got 3",
               "model_state_too_short"},
        BadCli{"model --vehicle {V} --state 1,2,3,4,5,6,7,nan", "--state: values must be finite", "model_state_nan"},
        BadCli{"model --vehicle {V} --state 1,2,3,4,5,6,7,x", "--state: 'x' is not a number",
               "model_state_not_a_number"},
        BadCli{"model --vehicle {V} --state 0,0,0,0,0,0,0,0 --thrust 1,2,3,inf", "--thrust: values must be finite",
               "model_thrust_inf"},
        BadCli{"simulate --vehicle {V} --thrust 0,0,0,0 --duration 10 --dt 0 --out {D}", "--dt: time step must be > 0",
               "simulate_zero_dt"},
        BadCli{"simulate --vehicle {V} --thrust 0,0,0,0 --duration -1 --out {D}", "--duration: must be > 0",
               "simulate_negative_duration"},
        BadCli{"simulate --vehicle /nonexistent.toml --thrust 0,0,0,0 --duration 1 --out {D}", "no such file",
               "simulate_missing_vehicle_file"},
        BadCli{"simulate --vehicle {V} --thrust 0,0,0 --duration 1 --out {D}", "--thrust: expected 4",
               "simulate_thrust_too_short"},
        BadCli{"simulate --vehicle {V} --duration 1 --out {D}", "--thrust is required", "simulate_thrust_missing"},
        BadCli{"frobnicate", "unknown sub-command 'frobnicate'", "unknown_subcommand"},
        // An --out that cannot be a directory is bad input (exit 2), not an internal error (exit 1).
        BadCli{"simulate --vehicle {V} --thrust 0,0,0,0 --duration 1 --out /dev/null/x",
               "uuvmpc: error: /dev/null/x: cannot create the output directory (Not a directory)", "out_not_a_directory"}),
    uuvmpc::test::NameMemberParamName());

}  // namespace
