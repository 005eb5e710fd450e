// `uuvmpc qp FILE.json`: answers of both solvers on a QP with a known solution, the infeasibility
// verdict of the active-set solver, and exit status 2 with one line naming the file for bad files.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/test_names.hpp"

namespace {

using uuvmpc::test::CliRun;
using uuvmpc::test::run;

std::filesystem::path scratch() {
  // One directory per process: ctest runs these tests in parallel processes.
  const auto d = std::filesystem::temp_directory_path() / ("uuvmpc-qp-cli-test-" + std::to_string(getpid()));
  std::filesystem::create_directories(d);
  return d;
}

std::string write_file(const std::string& name, const std::string& text) {
  const auto path = scratch() / name;
  std::ofstream(path) << text;
  return path.string();
}

// min 1/2 (x1^2 + x2^2) - x1 - x2  s.t.  x1 + x2 <= 1,  -x1 <= 0:
// the unconstrained minimum (1, 1) is cut off; x* = (0.5, 0.5), lambda* = (0.5, 0), J* = -0.75.
const char* const kKnownQp = R"({"H": [[1, 0], [0, 1]], "f": [-1, -1], "A": [[1, 1], [-1, 0]], "b": [1, 0]})";

class KnownSolution : public ::testing::TestWithParam<const char*> {};

TEST_P(KnownSolution, BothSolversFindIt) {
  const std::string file = write_file("known.json", kKnownQp);
  const CliRun r = run(std::string("qp ") + file + " --solver " + GetParam());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "solved");
  ASSERT_EQ(j["x"].size(), 2u);
  EXPECT_NEAR(j["x"][0].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(j["x"][1].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(j["objective"].get<double>(), -0.75, 1e-9);
  ASSERT_EQ(j["lambda"].size(), 2u);
  EXPECT_NEAR(j["lambda"][0].get<double>(), 0.5, 1e-8);
  EXPECT_NEAR(j["lambda"][1].get<double>(), 0.0, 1e-12);
  EXPECT_EQ(j["active_constraints"], 1);
  EXPECT_LE(j["max_violation"].get<double>(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Solvers, KnownSolution, ::testing::Values("hildreth", "active-set"),
                         uuvmpc::test::StringParamName());

TEST(QpCli, UnconstrainedProblemNeedsNoAandB) {
  const std::string file = write_file("free.json", R"({"H": [[2, 0], [0, 4]], "f": [-2, 4]})");
  const CliRun r = run("qp " + file);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "solved");
  EXPECT_NEAR(j["x"][0].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(j["x"][1].get<double>(), -1.0, 1e-12);
  EXPECT_NEAR(j["objective"].get<double>(), -3.0, 1e-12);
}

// A sweep cap of 0 or less is refused whichever solver is chosen (it was taken silently by the
// active set, and 0 by Hildreth as "the default").
TEST(QpCli, ASweepCapBelowOneIsRefused) {
  const std::string file = write_file("cap.json", R"({"H": [[2, 0], [0, 4]], "f": [-2, 4]})");
  for (const std::string solver : {"hildreth", "active-set"}) {
    for (const std::string cap : {"0", "-1"}) {
      const CliRun r = run("qp " + file + " --solver " + solver + " --max-sweeps " + cap);
      EXPECT_EQ(r.status, 2) << solver << " " << cap << "\n" << r.out;
      EXPECT_EQ(r.out, "uuvmpc: error: --max-sweeps: Value " + cap + " not in range 1 to 100000000\n") << solver;
    }
  }
}

TEST(QpCli, ContradictoryConstraints) {
  // x1 <= -1 and x1 >= 1.
  const std::string file =
      write_file("contradictory.json", R"({"H": [[1, 0], [0, 1]], "f": [0, 0], "A": [[1, 0], [-1, 0]], "b": [-1, -1]})");
  const CliRun exact = run("qp " + file + " --solver active-set");
  ASSERT_EQ(exact.status, 0) << exact.out;
  EXPECT_EQ(nlohmann::json::parse(exact.out)["status"], "infeasible");
  // Hildreth cannot prove infeasibility, but must not claim a solution either.
  const CliRun hildreth = run("qp " + file + " --solver hildreth");
  ASSERT_EQ(hildreth.status, 0) << hildreth.out;
  const auto j = nlohmann::json::parse(hildreth.out);
  EXPECT_EQ(j["status"], "max_iterations");
  EXPECT_GT(j["max_violation"].get<double>(), 0.0);
}

// The data are valid but the answer overflows: the status says so (never "solved"), exit 0 like
// any other honest answer, and NaN/inf print as null.
TEST(QpCli, OverflowingAnswerIsReportedAsNumericalFailure) {
  const std::string file = write_file("overflow_answer.json", R"({"H": [[1e-300]], "f": [1e300]})");
  for (const char* solver : {"hildreth", "active-set"}) {
    const CliRun r = run("qp " + file + " --solver " + solver);
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["status"], "invalid") << solver;
    EXPECT_EQ(j["defect"], "numerical_failure") << solver;
  }
}

struct BadFile {
  const char* name;
  const char* text;      // nullptr: the file does not exist
  const char* expected;  // substring of the message
};

class BadQpFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadQpFile, ExitsWithStatus2AndOneLineNamingTheFile) {
  const BadFile& c = GetParam();
  std::string file;
  if (c.text == nullptr) {
    file = (scratch() / c.name).string();
    std::filesystem::remove(file);
  } else {
    file = write_file(c.name, c.text);
  }
  const CliRun r = run("qp " + file);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find(file), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(c.expected), std::string::npos) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadQpFile,
    ::testing::Values(BadFile{"missing.json", nullptr, "no such file"},
                      BadFile{"syntax.json", R"({"H": [[1]], "f": [0],)", "JSON syntax error"},
                      BadFile{"no_f.json", R"({"H": [[1]]})", "key 'f': is required (an array of numbers, one per variable)"},
                      BadFile{"no_H.json", R"({"f": [0]})",
                              "key 'H': is required (an array of rows, n x n for n = the size of f)"},
                      BadFile{"lower_h.json", R"({"h": [[1]], "f": [0]})",
                              "unknown key 'h' (did you mean 'H'? allowed: H, f, A, b, Aeq, beq, lb, ub)"},
                      BadFile{"ragged.json", R"({"H": [[1, 0], [0]], "f": [0, 0]})", "key 'H': row 1"},
                      BadFile{"a_b.json", R"({"H": [[1]], "f": [0], "A": [[1], [2]], "b": [1]})",
                              "has 2 rows but 'b' has 1"},
                      BadFile{"not_pd.json", R"({"H": [[1, 0], [0, -1]], "f": [0, 0]})", "not_positive_definite"},
                      BadFile{"unknown.json", R"({"H": [[1]], "f": [0], "c": 1})", "unknown key 'c' (allowed: H, f, A, b, Aeq, beq, lb, ub)"},
                      // The input edge: every malformed input is exit 2 with one line naming
                      // the file and, when known, the field.
                      BadFile{"overflow.json", R"({"H": [[-1e400]], "f": [0]})",
                              "number out of range (in key 'H'): number overflow parsing '-1e400'"},
                      BadFile{"overflow_b.json", R"({"H": [[1]], "f": [0], "A": [[1]], "b": [1e999]})",
                              "number out of range (in key 'b')"},
                      BadFile{"duplicate.json", R"({"H": [[1]], "H": [[2]], "f": [0]})", "key 'H': given twice"},
                      BadFile{"duplicate_f.json", R"({"f": [0], "H": [[1]], "f": [1]})", "key 'f': given twice"},
                      BadFile{"type_h_string.json", R"({"H": "identity", "f": [0]})",
                              "key 'H': must be an array of rows"},
                      BadFile{"type_f_bool.json", R"({"H": [[1]], "f": [true]})", "key 'f[0]': must be a number"},
                      BadFile{"type_h_null.json", R"({"H": [[null]], "f": [0]})", "key 'H[0][0]': must be a number"},
                      BadFile{"type_top_array.json", R"([1, 2])", "must hold a JSON object"},
                      BadFile{"nan.json", R"({"H": [[1]], "f": [NaN]})", "(in key 'f')"},
                      BadFile{"inf.json", R"({"H": [[Infinity]], "f": [0]})", "(in key 'H')"},
                      BadFile{"size_h_f.json", R"({"H": [[1, 0], [0, 1]], "f": [0, 0, 0]})",
                              "key 'H': must be 3 x 3 to match f (got 2 rows)"},
                      BadFile{"size_h_rows.json", R"({"H": [[1, 0]], "f": [0, 0]})", "key 'H': must be 2 x 2"},
                      BadFile{"size_a_cols.json", R"({"H": [[1]], "f": [0], "A": [[1, 2]], "b": [1]})",
                              "key 'A': row 0 must be an array of 1 numbers"},
                      BadFile{"size_f_empty.json", R"({"H": [], "f": []})", "key 'f': must have at least one element"},
                      BadFile{"empty.json", "", "empty file"},
                      BadFile{"blank.json", "  \n\t \n", "empty file"},
                      BadFile{"binary.json", "\x89PNG\r\n\x1a\n\xff\xfe\x01\x02", "JSON syntax error at byte 1"},
                      BadFile{"binary_in_value.json", "{\"H\": [[1]], \"f\": [\x01\xff]}", "(in key 'f')"}),
    [](const ::testing::TestParamInfo<BadFile>& p) {
      std::string s = p.param.name;
      return s.substr(0, s.find('.'));
    });

}  // namespace
