// The layers include only layers below them (src/CMakeLists.txt):
//   core  <-  model, qp, analysis  <-  sim, control  <-  study  <-  io  <-  app
// Layers of the same rank do not include each other (sim never includes control, qp never
// model). Read from the sources, so a new include of a higher layer fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <vector>

namespace {

const std::map<std::string, int> kRank = {{"core", 0}, {"model", 1}, {"qp", 1},    {"analysis", 1}, {"sim", 2},
                                          {"control", 2}, {"study", 3}, {"io", 4}, {"app", 5}};

/// The layer a line `#include "uuvmpc/<layer>/..."` names, if any.
std::optional<std::string> included_layer(const std::string& line) {
  static const std::regex include(R"(^\s*#\s*include\s*[<"]uuvmpc/([a-z_]+)/)");
  std::smatch m;
  if (std::regex_search(line, m, include)) return m[1].str();
  return std::nullopt;
}

/// True when a file of layer `from` may include a header of layer `to`.
bool allowed(const std::string& from, const std::string& to) {
  if (from == to) return true;
  const auto a = kRank.find(from), b = kRank.find(to);
  if (a == kRank.end() || b == kRank.end()) return false;  // an unknown layer is an error too
  return b->second < a->second;
}

TEST(Layering, RuleSeesWhatItMustForbid) {
  ASSERT_EQ(included_layer("#include \"uuvmpc/control/controller.hpp\""), "control");
  ASSERT_EQ(included_layer("#include <uuvmpc/sim/plant.hpp>"), "sim");
  EXPECT_FALSE(included_layer("#include <Eigen/Core>").has_value());
  EXPECT_FALSE(allowed("sim", "control"));  // the mistake this test was written for
  EXPECT_FALSE(allowed("qp", "model"));
  EXPECT_FALSE(allowed("io", "app"));
  EXPECT_FALSE(allowed("model", "nonexistent"));
  EXPECT_TRUE(allowed("study", "sim"));
  EXPECT_TRUE(allowed("control", "qp"));
  EXPECT_TRUE(allowed("model", "core"));
}

TEST(Layering, NoFileIncludesALayerAboveItsOwn) {
  const std::filesystem::path root = std::filesystem::path(UUVMPC_SOURCE_DIR) / "src" / "uuvmpc";
  std::vector<std::string> offences;
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const std::filesystem::path rel = std::filesystem::relative(entry.path(), root);
    if (rel.begin() == rel.end() || std::next(rel.begin()) == rel.end()) continue;  // the umbrella header
    const std::string layer = rel.begin()->string();
    ASSERT_TRUE(kRank.contains(layer)) << "folder src/uuvmpc/" << layer << " is no known layer";
    ++files;
    std::ifstream in(entry.path());
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (const auto to = included_layer(line); to && !allowed(layer, *to)) {
        offences.push_back(rel.string() + ":" + std::to_string(n) + ": " + line);
      }
    }
  }
  EXPECT_GT(files, 50);  // the scan did find the sources
  for (const std::string& o : offences) ADD_FAILURE() << o;
}

}  // namespace
