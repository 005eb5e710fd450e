// `uuvmpc qp-study`: a short run whose measurements must have the properties the study claims:
// the exact reference is a KKT point, the active-set rows agree with it, Hildreth's default
// settings never call a wrong answer "solved", the counts add up, and the recorded QPs replay.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/qp/qp_problem.hpp"

namespace {

using uuvmpc::test::CliRun;
using uuvmpc::test::run;

constexpr double kDuration = 15.0;  // s per manoeuvre: the constrained transient and a bit beyond

struct Study {
  CliRun cli;
  std::filesystem::path dir;
  nlohmann::json j;
  std::map<std::string, nlohmann::json> config;  // by name
};

const Study& study() {
  static const Study s = [] {
    Study st;
    // One directory per process: ctest runs the tests of this file in parallel processes.
    st.dir = std::filesystem::temp_directory_path() / ("uuvmpc-qp-study-test-" + std::to_string(getpid()));
    std::filesystem::remove_all(st.dir);
    st.cli = run("qp-study --vehicle " + uuvmpc::test::source_path("vehicles/jiaolong.toml") + " --duration " +
                 std::to_string(kDuration) + " --out " + st.dir.string() + " --qp-files");
    std::ifstream in(st.dir / "qp-study.json");
    if (in) {
      st.j = nlohmann::json::parse(in);
      for (const auto& c : st.j["configurations"]) st.config[c["name"].get<std::string>()] = c;
    }
    return st;
  }();
  return s;
}

TEST(QpStudy, RunsAndPrintsTheTable) {
  const Study& s = study();
  ASSERT_EQ(s.cli.status, 0) << s.cli.out;
  EXPECT_NE(s.cli.out.find("hildreth_textbook_cold"), std::string::npos) << s.cli.out;
  EXPECT_NE(s.cli.out.find("active_set_warm"), std::string::npos) << s.cli.out;
  ASSERT_TRUE(s.j.is_object());
  const double Ts = s.j["settings"]["Ts"].get<double>();
  const int per_run = static_cast<int>(kDuration / Ts + 1e-9);
  ASSERT_EQ(s.j["manoeuvres"].size(), 3u);
  EXPECT_EQ(s.j["qps"].get<int>(), 3 * per_run);
  for (const auto& r : s.j["manoeuvres"]) {
    EXPECT_EQ(r["samples"].get<int>(), per_run);
    EXPECT_EQ(r["steps_not_ok"].get<int>(), 0) << r["name"];
  }
  // The manoeuvres start with steps large enough to hit the limits.
  EXPECT_GT(s.j["qps_with_active_constraints"].get<int>(), 0);
}

TEST(QpStudy, TheReferenceIsExact) {
  const auto& ref = study().j["reference"];
  ASSERT_TRUE(ref.is_object());
  EXPECT_EQ(ref["not_solved"].get<int>(), 0);
  EXPECT_LE(ref["max_violation"].get<double>(), 1e-8);  // N, on bounds of hundreds of N
  EXPECT_LE(ref["max_stationarity_relative"].get<double>(), 1e-9);
  EXPECT_LE(ref["max_complementarity_relative"].get<double>(), 1e-9);
  // The loop's own (warm-started) active-set answers are the reference's.
  EXPECT_LE(ref["loop_applied_error_max"].get<double>(), 1e-8);
}

TEST(QpStudy, ActiveSetAgreesWithTheReference) {
  const Study& s = study();
  ASSERT_EQ(s.config.count("active_set_cold"), 1u);
  const auto& cold = s.config.at("active_set_cold");
  EXPECT_EQ(cold["first_move_error_max"].get<double>(), 0.0);
  EXPECT_EQ(cold["move_error_max"].get<double>(), 0.0);
  EXPECT_EQ(cold["solved"].get<int>(), cold["qps"].get<int>());
  EXPECT_EQ(cold["cap_hit"].get<int>(), 0);
  const auto& warm = s.config.at("active_set_warm");
  EXPECT_EQ(warm["solved"].get<int>(), warm["qps"].get<int>());
  EXPECT_LE(warm["move_error_max"].get<double>(), 1e-9);
}

TEST(QpStudy, HildrethDefaultSolvedMeansOptimal) {
  const Study& s = study();
  for (const char* name : {"hildreth_default_cold", "hildreth_default_warm", "hildreth_sweeps_cold",
                           "hildreth_sweeps_2000_cold", "hildreth_sweeps_10000_cold", "hildreth_sweeps_10000_warm"}) {
    ASSERT_EQ(s.config.count(name), 1u) << name;
    const auto& c = s.config.at(name);
    EXPECT_EQ(c["solved_not_optimal"].get<int>(), 0) << name;
    // Every answer is "solved" or a cap hit, and a cap hit is the only way to be off.
    EXPECT_EQ(c["solved"].get<int>() + c["cap_hit"].get<int>(), c["qps"].get<int>()) << name;
    if (c["cap_hit"].get<int>() == 0) {
      EXPECT_LE(c["move_error_max"].get<double>(), 1e-6) << name;
    }
    EXPECT_LE(c["iterations_max"].get<int>(), c["max_sweeps"].get<int>()) << name;
  }
  // More sweeps never hit the cap more often.
  EXPECT_LE(s.config.at("hildreth_sweeps_10000_cold")["cap_hit"].get<int>(),
            s.config.at("hildreth_sweeps_cold")["cap_hit"].get<int>());
  // Polishing only ends the sweeps early: a failed attempt leaves them as they were, so cold it
  // never takes more sweeps than the sweeps alone, QP by QP (warm, the starts differ with the
  // answers handed on, so there it is a measured property). Every answer is the exact one.
  for (const char* mode : {"_cold", "_warm"}) {
    const auto& polished = s.config.at(std::string("hildreth_default") + mode);
    const auto& sweeps = s.config.at(std::string("hildreth_sweeps") + mode);
    EXPECT_TRUE(polished["polish"].get<bool>());
    EXPECT_FALSE(sweeps["polish"].get<bool>());
    EXPECT_LE(polished["cap_hit"].get<int>(), sweeps["cap_hit"].get<int>()) << mode;
    EXPECT_LE(polished["iterations_max"].get<int>(), sweeps["iterations_max"].get<int>()) << mode;
    EXPECT_EQ(polished["cap_hit"].get<int>(), 0) << mode;
    EXPECT_LE(polished["move_error_max"].get<double>(), 1e-9) << mode;
  }
}

TEST(QpStudy, TextbookRuleIsCountedHonestly) {
  const Study& s = study();
  const auto& c = s.config.at("hildreth_textbook_cold");
  EXPECT_EQ(c["max_sweeps"].get<int>(), 38);
  EXPECT_EQ(c["stop_rule"], "multiplier_change");
  EXPECT_LE(c["iterations_max"].get<int>(), 38);
  EXPECT_EQ(c["solved"].get<int>() + c["cap_hit"].get<int>(), c["qps"].get<int>());
  EXPECT_LE(c["solved_not_optimal"].get<int>(), c["solved"].get<int>());
  EXPECT_LE(c["first_move_error_median"].get<double>(), c["first_move_error_max"].get<double>());
  // The restriction to constrained QPs is a subset.
  const auto& a = c["on_qps_with_active_constraints"];
  EXPECT_EQ(a["qps"].get<int>(), s.j["qps_with_active_constraints"].get<int>());
  EXPECT_LE(a["cap_hit"].get<int>(), c["cap_hit"].get<int>());
}

TEST(QpStudy, RecordedQpsReplay) {
  const Study& s = study();
  const auto n = s.j["settings"]["n"].get<Eigen::Index>();
  const auto m = s.j["settings"]["m"].get<Eigen::Index>();
  const double Ts = s.j["settings"]["Ts"].get<double>();
  const int per_run = static_cast<int>(kDuration / Ts + 1e-9);
  uuvmpc::qp::ActiveSetSolver exact(n, m);
  uuvmpc::qp::HildrethSolver hildreth(n, m);
  for (const char* name : {"hover.qp", "depth.qp", "heading.qp"}) {
    std::ifstream in(s.dir / name);
    ASSERT_TRUE(in) << name;
    uuvmpc::qp::QpProblem p;
    int count = 0;
    while (uuvmpc::qp::read_qp_text(in, p)) {
      ++count;
      ASSERT_EQ(p.H.rows(), n);
      ASSERT_EQ(p.A.rows(), m);
      ASSERT_EQ(exact.solve(p.H, p.f, p.A, p.b), uuvmpc::qp::QpStatus::kSolved) << name << " #" << count;
      if (hildreth.solve(p.H, p.f, p.A, p.b) == uuvmpc::qp::QpStatus::kSolved) {
        const double scale = std::max(1.0, exact.result().x.cwiseAbs().maxCoeff());
        EXPECT_LE((hildreth.result().x - exact.result().x).cwiseAbs().maxCoeff(), 1e-5 * scale) << name << " #" << count;
      }
    }
    EXPECT_EQ(count, per_run) << name;
  }
  std::ifstream in(s.dir / "active.qp");
  ASSERT_TRUE(in);
  uuvmpc::qp::QpProblem p;
  int count = 0;
  while (uuvmpc::qp::read_qp_text(in, p)) {
    ++count;
    ASSERT_EQ(exact.solve(p.H, p.f, p.A, p.b), uuvmpc::qp::QpStatus::kSolved);
    EXPECT_GT(exact.result().active_constraints, 0) << "active.qp #" << count;
  }
  EXPECT_EQ(count, s.j["qps_with_active_constraints"].get<int>());
}

TEST(QpStudy, BadOptions) {
  for (const auto& [args, expected] :
       {std::pair<std::string, std::string>{"qp-study --duration 0", "--duration: must be > 0"},
        {"qp-study --qp-files", "--qp-files: needs --out"},
        {"qp-study --vehicle /nonexistent.toml --duration 1", "/nonexistent.toml"},
        // The study measures the wrench MPC: a thruster-level scenario is refused, naming it.
        {"qp-study " + uuvmpc::test::source_path("scenarios/hover-thruster-fault.toml") + " --duration 1",
         "has thruster-level actuation"}}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  }
}

}  // namespace
