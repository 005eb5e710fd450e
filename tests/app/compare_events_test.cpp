// compare's per-leg step metrics, disturbance rejection and figure window, on
// hover-current (a 0.1/0.1/0.02 m/s current from 60 s of 200 s, after the hover step has settled).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/csv_columns.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using uuvmpc::test::read_csv_columns;
using uuvmpc::test::run;
using uuvmpc::test::source_path;

fs::path fresh_dir(const std::string& name) { return uuvmpc::test::fresh_dir("uuvmpc-compare-events-test", name); }
std::string slurp(const fs::path& p) { return uuvmpc::test::read_file(p.string()); }

const json& output_entry(const json& outputs, const std::string& name) {
  for (const json& o : outputs) {
    if (o["output"] == name) return o;
  }
  ADD_FAILURE() << "no output " << name;
  return outputs;
}

/// compare of hover-current with lqr and mpc, run once for the tests below.
class HoverCurrentCompare : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test of this suite as its own process, each with this set-up: a folder of
    // the process's own, so that two of them never write the same files.
    dir_ = new fs::path(fs::temp_directory_path() / "uuvmpc-compare-events-test" /
                        ("hover-current-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    const auto r = run("compare " + source_path("scenarios/hover-current.toml") + " --controllers lqr,mpc --no-plots --out " +
                       dir_->string());
    status_ = r.status;
    out_ = new std::string(r.out);
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(*dir_, ignored);
    delete dir_;
    delete out_;
  }
  static fs::path* dir_;
  static std::string* out_;
  static int status_;
};
fs::path* HoverCurrentCompare::dir_ = nullptr;
std::string* HoverCurrentCompare::out_ = nullptr;
int HoverCurrentCompare::status_ = -1;

// The LQR's sway excursion after the current sets in: the table's peak is the trajectory's
// largest |ref_eta - eta| from 60 s to the end, and the recovery time agrees with the band.
TEST_F(HoverCurrentCompare, LqrSwayPeakAfterTheCurrentIsTheTrajectorysAndItsRecoveryFitsTheBand) {
  ASSERT_EQ(status_, 0) << *out_;
  const json c = json::parse(slurp(*dir_ / "comparison.json"));
  const json& events = c["disturbances"]["events"];
  ASSERT_EQ(events.size(), 1u) << events;
  const json& ev = events[0];
  EXPECT_EQ(ev["kind"], "current");
  EXPECT_DOUBLE_EQ(ev["time_s"].get<double>(), 60.0);
  EXPECT_DOUBLE_EQ(ev["end_s"].get<double>(), 200.0);
  const json& eta = output_entry(ev["runs"]["lqr"], "eta");

  const auto csv = read_csv_columns((*dir_ / "lqr" / "trajectory.csv").string());
  const auto& t = csv.at("t");
  const auto& y = csv.at("eta");
  const auto& r = csv.at("ref_eta");
  double peak = 0.0, peak_t = 0.0, at_onset = NAN;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < 60.0 - 1e-9) continue;
    if (std::isnan(at_onset)) at_onset = r[k] - y[k];
    if (std::abs(r[k] - y[k]) > peak) {
      peak = std::abs(r[k] - y[k]);
      peak_t = t[k];
    }
  }
  // A real excursion, well outside the 2 cm band (8.7 cm measured; an earlier LQR
  // moved 33 cm), so the cross-check below compares a meaningful number.
  EXPECT_GT(peak, 0.05);
  EXPECT_NEAR(eta["peak_abs_error"].get<double>(), peak, 1e-3);
  EXPECT_NEAR(std::abs(eta["peak_error"].get<double>()), peak, 1e-3);
  EXPECT_NEAR(eta["peak_after_onset_s"].get<double>(), peak_t - 60.0, 1e-9);
  EXPECT_NEAR(eta["error_at_onset"].get<double>(), at_onset, 1e-3);
  // The band is the settling band of the eta step 0 -> 1 m at 0 s: 2 % of 1 m.
  const double band = eta["band"].get<double>();
  EXPECT_DOUBLE_EQ(band, 0.02);
  EXPECT_EQ(eta["band_source"], "step");
  EXPECT_TRUE(eta["left_band"].get<bool>());
  const double hold = eta["hold_s"].get<double>();
  EXPECT_DOUBLE_EQ(hold, 40.0);  // metrics.final_window fits in the 140 s window
  if (eta["recovered"].get<bool>()) {
    const double rec = 60.0 + eta["recovery_time_s"].get<double>();
    EXPECT_LE(rec, 200.0 - hold + 1e-9);
    // Inside the band from the entry on (the CSV's 6-digit rounding allowed), outside just before.
    double before = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] > rec + 1e-9) {
        EXPECT_LE(std::abs(r[k] - y[k]), band + 1e-5) << "t = " << t[k];
      }
      if (t[k] <= rec + 1e-9 && t[k] >= 60.0) before = std::abs(r[k] - y[k]);
    }
    EXPECT_GE(before, band - 1e-5);
  } else {
    EXPECT_TRUE(eta["recovery_time_s"].is_null());
    // Outside the band somewhere in the hold (the last 40 s).
    double worst = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] >= 200.0 - hold) worst = std::max(worst, std::abs(r[k] - y[k]));
    }
    EXPECT_GT(worst, band - 1e-5);
  }
  // The same number in comparison.md's disturbance table (m, 3 decimals) and on the terminal.
  const std::string md = slurp(*dir_ / "comparison.md");
  EXPECT_NE(md.find("## Disturbance rejection"), std::string::npos) << md;
  const std::string row_start = "| eta (m) | +-0.020 (step) | lqr | ";
  const auto at = md.find(row_start);
  ASSERT_NE(at, std::string::npos) << md;
  const std::string row = md.substr(at, md.find('\n', at) - at);
  // | output | band | controller | error at onset | peak error | peak at | recovery |
  std::vector<std::string> cells;
  for (std::size_t p = 1, q; (q = row.find('|', p)) != std::string::npos; p = q + 1) cells.push_back(row.substr(p, q - p));
  ASSERT_GE(cells.size(), 7u) << row;
  EXPECT_NEAR(std::abs(std::stod(cells[4])), peak, 1e-3) << row;
  EXPECT_NE(out_->find(row_start), std::string::npos) << *out_;
}

// Per-leg step metrics of compare are those `run` writes to metrics.json for the same controller,
// and so are the disturbance metrics.
TEST_F(HoverCurrentCompare, PerLegAndDisturbanceMetricsEqualRunsMetricsJson) {
  ASSERT_EQ(status_, 0) << *out_;
  const fs::path dir = fresh_dir("run");
  const auto r = run("run " + source_path("scenarios/hover-current.toml") + " --controller lqr --no-plots --out " +
                     dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const json m = json::parse(slurp(dir / "metrics.json"));
  const json c = json::parse(slurp(*dir_ / "comparison.json"));
  const json& legs = c["step_legs"]["legs"];
  ASSERT_EQ(legs.size(), 1u);
  ASSERT_EQ(m["legs"].size(), 1u);
  EXPECT_EQ(legs[0]["leg"], m["legs"][0]["leg"]);
  EXPECT_EQ(legs[0]["runs"]["lqr"]["steps"], m["legs"][0]["steps"]);
  EXPECT_EQ(legs[0]["runs"]["lqr"]["steps"].size(), 4u);  // xi, eta, zeta, psi all step at 0 s
  EXPECT_EQ(c["disturbances"]["events"][0]["runs"]["lqr"], m["disturbances"]["events"][0]["outputs"]);
  // And the table row is the json's: the eta step's overshoot with lqr.
  const std::string md = slurp(*dir_ / "comparison.md");
  EXPECT_NE(md.find("## Step legs"), std::string::npos);
  double overshoot = -1.0;
  for (const json& s : m["legs"][0]["steps"]) {
    if (s["output"] == "eta") overshoot = s["overshoot_pct"].get<double>();
  }
  char expect[64];
  std::snprintf(expect, sizeof expect, "| 0 | 0.0 | eta | 0 -> 1 m | lqr | %.2f |", overshoot);
  EXPECT_NE(md.find(expect), std::string::npos) << expect << "\n" << md;
}

// The default figure window of hover-current is the whole run (the current comes after the
// settling); --window and [plots] window change it, the command line over the file; bad windows
// exit 2 naming the option or key and the range.
TEST(FigureWindow, OptionAndScenarioKeySetTheFiguresTimeAxis) {
  const std::string sc = source_path("scenarios/hover-current.toml");
  auto window_of = [](const fs::path& d) {
    const json c = json::parse(slurp(d / "comparison.json"));
    return std::make_pair(c["figures"]["window_s"].get<std::vector<double>>(), c["figures"]["window_source"].get<std::string>());
  };
  const fs::path a = fresh_dir("default");
  ASSERT_EQ(run("compare " + sc + " --controllers lqr --set duration=100 --out " + a.string()).status, 0);
  EXPECT_EQ(window_of(a).first, (std::vector<double>{0.0, 100.0}));
  EXPECT_EQ(window_of(a).second, "default");
  const fs::path b = fresh_dir("option");
  const auto rb = run("compare " + sc + " --controllers lqr --set duration=100 --window 50,80 --out " + b.string());
  ASSERT_EQ(rb.status, 0) << rb.out;
  EXPECT_EQ(window_of(b).first, (std::vector<double>{50.0, 80.0}));
  EXPECT_EQ(window_of(b).second, "--window");
  EXPECT_NE(slurp(b / "comparison.md").find("Figures: t = 50 to 80 s (--window)"), std::string::npos);
  EXPECT_GT(fs::file_size(b / "outputs.png"), 1000u);
  const fs::path c = fresh_dir("key");
  ASSERT_EQ(run("compare " + sc + " --controllers lqr --set duration=100 --set 'plots.window=[10, 90]' --no-plots --out " +
                c.string())
                .status,
            0);
  EXPECT_EQ(window_of(c).first, (std::vector<double>{10.0, 90.0}));
  EXPECT_EQ(window_of(c).second, "plots.window");
  const fs::path d = fresh_dir("both");
  ASSERT_EQ(run("compare " + sc + " --controllers lqr --set duration=100 --set 'plots.window=[10, 90]' --window 20,30 "
                "--no-plots --out " + d.string())
                .status,
            0);
  EXPECT_EQ(window_of(d).first, (std::vector<double>{20.0, 30.0}));
  // run draws its figures on the same axis and says so.
  const auto r = run("run " + sc + " --controller lqr --set duration=100 --window 20,30 --out " + fresh_dir("run").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("(t = 20 to 30 s, --window)"), std::string::npos) << r.out;

  const auto reversed = run("compare " + sc + " --controllers lqr --window 80,50 --no-plots --out " + fresh_dir("e1").string());
  EXPECT_EQ(reversed.status, 2);
  EXPECT_NE(reversed.out.find("--window T0,T1: must satisfy 0 <= T0 < T1 <= duration = 200 s, finite (got T0 = 80, T1 = 50)"),
            std::string::npos)
      << reversed.out;
  const auto text = run("run " + sc + " --window 0,abc --no-plots --out " + fresh_dir("e2").string());
  EXPECT_EQ(text.status, 2);
  EXPECT_NE(text.out.find("--window: 'abc' is not a number"), std::string::npos) << text.out;
  const auto beyond = run("compare " + sc + " --controllers lqr --set 'plots.window=[0, 300]' --no-plots --out " +
                          fresh_dir("e3").string());
  EXPECT_EQ(beyond.status, 2);
  EXPECT_NE(beyond.out.find("hover-current.toml: key 'plots.window': [T0, T1] (s) must satisfy 0 <= T0 < T1 <= "
                            "duration = 200 s, finite (got T0 = 0, T1 = 300)"),
            std::string::npos)
      << beyond.out;
  const auto nan = run("run " + sc + " --set 'plots.window=[nan, 3]' --no-plots --out " + fresh_dir("e4").string());
  EXPECT_EQ(nan.status, 2);
  EXPECT_NE(nan.out.find("key 'plots.window[0]': must be a finite number (got nan)"), std::string::npos) << nan.out;
  const auto typo = run("run " + sc + " --set 'plots.windo=[0, 3]' --no-plots --out " + fresh_dir("e5").string());
  EXPECT_EQ(typo.status, 2);
  EXPECT_NE(typo.out.find("unknown key 'plots.windo' (did you mean 'window'?)"), std::string::npos) << typo.out;
}

}  // namespace
