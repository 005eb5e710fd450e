// [[thruster]] entries of vehicle files: the shipped layouts, the allocation matrix, and bad
// input refused with the file, the key and what is allowed.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>

#include "support/temp_files.hpp"
#include "support/test_names.hpp"
#include "support/test_paths.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/vehicle_file.hpp"

namespace uuvmpc {
namespace {

std::string text_of(const std::string& file) { return test::read_file(test::source_path(file)); }

std::string load_error(const std::string& text) {
  const std::string path = test::write_temp("bad.toml", text);
  try {
    io::load_vehicle(path);
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

/// The vehicle file without its [[thruster]] entries (from the first one on; comments kept above).
std::string without_thrusters(const std::string& text) { return text.substr(0, text.find("[[thruster]]")); }

/// A vehicle file with only `entries` as its thruster layout.
std::string with_thrusters(const std::string& entries) {
  return without_thrusters(text_of("vehicles/jiaolong.toml")) + entries;
}

const char* const kGood = R"(
[[thruster]]
name = "a"
position = [1.0, 0.0, 0.0]
direction = [0.0, 1.0, 0.0]
max_forward = 100.0
max_reverse = 60.0
)";

TEST(ThrusterFile, ShippedLayouts) {
  EXPECT_EQ(io::load_vehicle(test::source_path("vehicles/jiaolong.toml")).thruster_layout.size(), 7);
  EXPECT_EQ(io::load_vehicle(test::source_path("vehicles/bluerov2-heavy.toml")).thruster_layout.size(), 8);
  EXPECT_EQ(io::load_vehicle(test::source_path("vehicles/rexrov.toml")).thruster_layout.size(), 8);
  EXPECT_EQ(io::load_vehicle(test::source_path("vehicles/small-rov.toml")).thruster_layout.size(), 8);
  for (const char* f : test::kVehicleFiles) {
    const Vehicle v = io::load_vehicle(test::source_path(f));
    for (const Thruster& t : v.thruster_layout.thrusters) {
      EXPECT_NEAR(t.direction.norm(), 1.0, 1e-15) << f << " " << t.name;  // normalised on load
      EXPECT_GT(t.max_forward, 0.0);
    }
  }
}

TEST(ThrusterFile, EveryThrusterValueIsTagged) {
  for (const char* f : test::kVehicleFiles) {
    const std::string text = text_of(f);
    std::istringstream lines(text.substr(text.find("[[thruster]]")));
    std::string line;
    int values = 0;
    while (std::getline(lines, line)) {
      if (!std::regex_search(line, std::regex("^[a-z_]+ = [-0-9\\[]"))) continue;
      EXPECT_TRUE(std::regex_search(line, std::regex("\\[(J|D|S|P)\\]"))) << f << ": " << line;
      ++values;
    }
    EXPECT_GE(values, 35) << f;
  }
}

TEST(ThrusterFile, AllocationMatrixIsForceAndMomentOfEachThruster) {
  const Vehicle v = io::load_vehicle(test::source_path("vehicles/jiaolong.toml"));
  const Eigen::MatrixXd B = v.thruster_layout.matrix();
  ASSERT_EQ(B.rows(), 6);
  ASSERT_EQ(B.cols(), 7);
  // stern_port_upper at (-3.6, -0.8, -0.5) pushing +x: X = 1, K = 0, M = z = -0.5, N = -y = 0.8.
  EXPECT_EQ(B.col(0), (Vec6() << 1, 0, 0, 0, -0.5, 0.8).finished());
  // bow_lateral at (3.2, 0, 0) pushing +y: Y = 1, N = x = 3.2.
  EXPECT_EQ(B.col(6), (Vec6() << 0, 1, 0, 0, 0, 3.2).finished());
  // vertical_stbd at (0, 1.2, 0) pushing +z: Z = 1, K = y = 1.2.
  EXPECT_EQ(B.col(5), (Vec6() << 0, 0, 1, 1.2, 0, 0).finished());
  // The ratings the box comes from.
  double stern = 0;
  for (int i = 0; i < 4; ++i) stern += v.thruster_layout.thrusters[static_cast<std::size_t>(i)].max_forward;
  EXPECT_EQ(stern, v.thrusters.max[0]);
  EXPECT_EQ(v.thruster_layout.thrusters[6].max_forward, v.thrusters.max[1]);
  EXPECT_EQ(v.thruster_layout.thrusters[4].max_forward + v.thruster_layout.thrusters[5].max_forward,
            v.thrusters.max[2]);
}

TEST(ThrusterFile, AVehicleWithoutALayoutKeepsItsBox) {
  const std::string path = test::write_temp("box.toml", without_thrusters(text_of("vehicles/jiaolong.toml")));
  const Vehicle v = io::load_vehicle(path);
  EXPECT_TRUE(v.thruster_layout.empty());
  EXPECT_EQ(v.thrusters.max, Vec4(3490, 870, 1750, 2790));
  const std::string good = test::write_temp("good.toml", with_thrusters(kGood));
  EXPECT_EQ(io::load_vehicle(good).thruster_layout.size(), 1);
}

struct BadThruster {
  const char* what;
  std::string from, to;  // replaced in kGood (or appended when `from` is empty)
  const char* expected;  // regex on the message
};

class BadThrusterEntry : public ::testing::TestWithParam<BadThruster> {};

TEST_P(BadThrusterEntry, IsRefusedWithFileKeyAndAllowed) {
  const BadThruster& c = GetParam();
  std::string entry = kGood;
  if (c.from.empty()) entry += c.to;
  else {
    ASSERT_NE(entry.find(c.from), std::string::npos) << c.from;
    entry.replace(entry.find(c.from), c.from.size(), c.to);
  }
  const std::string msg = load_error(with_thrusters(entry));
  EXPECT_NE(msg.find("bad.toml"), std::string::npos) << msg;
  EXPECT_TRUE(std::regex_search(msg, std::regex(c.expected))) << c.what << ": " << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadThrusterEntry,
    ::testing::Values(
        BadThruster{"non-unit direction", "direction = [0.0, 1.0, 0.0]", "direction = [0.0, 0.9, 0.0]",
                    "key 'thruster\\[0\\]\\.direction': must be a unit vector \\(\\|direction\\| = 0\\.9; allowed 1 \\+- 0\\.001\\)"},
        BadThruster{"zero direction", "direction = [0.0, 1.0, 0.0]", "direction = [0.0, 0.0, 0.0]",
                    "thruster\\[0\\]\\.direction': must be a unit vector"},
        BadThruster{"direction of 2", "direction = [0.0, 1.0, 0.0]", "direction = [0.0, 1.0]",
                    "thruster\\[0\\]\\.direction': must be an array of 3 numbers"},
        BadThruster{"negative reverse", "max_reverse = 60.0", "max_reverse = -60.0",
                    "thruster\\[0\\]\\.max_reverse': must be >= 0 \\(got -60\\)"},
        BadThruster{"zero forward", "max_forward = 100.0", "max_forward = 0.0",
                    "thruster\\[0\\]\\.max_forward': must be > 0"},
        BadThruster{"missing forward", "max_forward = 100.0", "", "thruster\\[0\\]\\.max_forward': is required"},
        BadThruster{"missing name", "name = \"a\"", "", "thruster\\[0\\]\\.name': is required"},
        BadThruster{"typo", "max_reverse = 60.0", "max_reverse = 60.0\nmax_forwad = 1.0",
                    "unknown key 'thruster\\[0\\]\\.max_forwad' \\(did you mean 'max_forward'\\?\\)"},
        BadThruster{"duplicate name", "", "[[thruster]]\nname = \"a\"\nposition = [0.0, 0.0, 0.0]\n"
                                         "direction = [1.0, 0.0, 0.0]\nmax_forward = 1.0\nmax_reverse = 1.0\n",
                    "key 'thruster\\[1\\]\\.name': must be unique \\(\"a\" is used twice\\)"},
        BadThruster{"bad name", "name = \"a\"", "name = \"a b\"", "thruster\\[0\\]\\.name': must be made of"},
        BadThruster{"kt without max_rpm", "", "kt = 1e-5\n",
                    "thruster\\[0\\]\\.max_rpm': the thrust curve needs both kt and max_rpm"},
        BadThruster{"curve too weak", "", "kt = 1e-5\nmax_rpm = 100.0\n",
                    "thruster\\[0\\]\\.max_rpm': the curve kt n\\|n\\| reaches only 0\\.1 N"},
        BadThruster{"dead band too large", "", "dead_band = 80.0\n", "thruster\\[0\\]\\.dead_band': must be below"},
        BadThruster{"non-finite lag", "", "time_constant = nan\n", "thruster\\[0\\]\\.time_constant': must be a finite number"},
        BadThruster{"not an array of tables", "[[thruster]]", "[thruster]", "key 'thruster': must be an array of tables"}),
    [](const ::testing::TestParamInfo<BadThruster>& param_info) { return test::test_name(param_info.param.what); });

}  // namespace
}  // namespace uuvmpc
