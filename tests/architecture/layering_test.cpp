// The layers include only layers below them (src/CMakeLists.txt):
//   core  <-  model, qp, analysis  <-  sim, control  <-  study  <-  io  <-  app
// Layers of the same rank do not include each other (sim never includes control, qp never
// model). Read from the sources, so a new include of a higher layer fails here.
//
// The tests mirror the sources: tests/<layer>/ holds the tests of src/uuvmpc/<layer>/ and
// includes only that layer and the layers below it, directly or through the support headers
// (tests/support/), so that its test program links that layer only (tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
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

/// The support file a line `#include "support/<name>"` names, if any.
std::optional<std::string> included_support(const std::string& line) {
  static const std::regex include(R"re(^\s*#\s*include\s*"support/([A-Za-z0-9_.-]+)")re");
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

TEST(Layering, RuleSeesTheSupportHeadersATestIncludes) {
  ASSERT_EQ(included_support("#include \"support/vehicles.hpp\""), "vehicles.hpp");
  EXPECT_FALSE(included_support("#include \"uuvmpc/support/x.hpp\"").has_value());
  EXPECT_FALSE(included_support("#include <gtest/gtest.h>").has_value());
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

// Folders of tests/ that are no layer's: the layering test itself, data files of the tests,
// the cross-checks against outside solvers (control and sim against IPOPT), the install and
// Slurm tests (CMake and shell scripts) and the support code.
const std::set<std::string> kExtraTestFolders = {"architecture", "campaigns", "crosscheck", "install", "slurm",
                                                 "support"};

/// Every file under `dir`, by its path relative to `dir`.
std::vector<std::filesystem::path> files_under(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) out.push_back(std::filesystem::relative(entry.path(), dir));
  }
  return out;
}

/// The layers each support file (by name) includes, directly or through the support files it
/// includes. A support file of no layer (test_names.hpp) maps to the empty set.
std::map<std::string, std::set<std::string>> support_layers(const std::filesystem::path& support) {
  std::map<std::string, std::set<std::string>> layers;
  std::map<std::string, std::set<std::string>> uses;
  for (const std::filesystem::path& rel : files_under(support)) {
    const std::string name = rel.string();
    layers[name];
    std::ifstream in(support / rel);
    for (std::string line; std::getline(in, line);) {
      if (const auto to = included_layer(line)) layers[name].insert(*to);
      if (const auto to = included_support(line)) uses[name].insert(*to);
    }
  }
  for (bool grew = true; grew;) {  // the closure over support files including support files
    grew = false;
    for (const auto& [name, used] : uses) {
      for (const std::string& u : used) {
        for (const std::string& l : layers[u]) grew = layers[name].insert(l).second || grew;
      }
    }
  }
  return layers;
}

TEST(TestLayering, EveryTestFolderIsALayerOrAKnownExtra) {
  const std::filesystem::path tests = std::filesystem::path(UUVMPC_SOURCE_DIR) / "tests";
  const std::filesystem::path src = std::filesystem::path(UUVMPC_SOURCE_DIR) / "src" / "uuvmpc";
  int layers = 0;
  for (const auto& entry : std::filesystem::directory_iterator(tests)) {
    if (!entry.is_directory()) continue;
    const std::string folder = entry.path().filename().string();
    if (kExtraTestFolders.contains(folder)) continue;
    EXPECT_TRUE(kRank.contains(folder) && std::filesystem::is_directory(src / folder))
        << "tests/" << folder << "/ names no layer (src/uuvmpc/" << folder << "/) and is no known extra folder";
    ++layers;
  }
  EXPECT_GE(layers, 8);  // model qp analysis sim control study io app
}

TEST(TestLayering, NoTestIncludesALayerAboveItsOwn) {
  const std::filesystem::path tests = std::filesystem::path(UUVMPC_SOURCE_DIR) / "tests";
  const auto support = support_layers(tests / "support");
  ASSERT_TRUE(support.contains("vehicles.hpp"));  // the scan did read the support files
  EXPECT_EQ(support.at("vehicles.hpp"), std::set<std::string>{"model"});
  std::vector<std::string> offences;
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(tests)) {
    const std::string layer = entry.path().filename().string();
    if (!entry.is_directory() || !kRank.contains(layer)) continue;
    for (const std::filesystem::path& rel : files_under(entry.path())) {
      ++files;
      std::ifstream in(entry.path() / rel);
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        const std::string where = "tests/" + layer + "/" + rel.string() + ":" + std::to_string(n) + ": " + line;
        if (const auto to = included_layer(line); to && !allowed(layer, *to)) offences.push_back(where);
        if (const auto header = included_support(line)) {
          const auto found = support.find(*header);
          if (found == support.end()) {
            offences.push_back(where + " (no such support file)");
            continue;
          }
          for (const std::string& to : found->second) {
            if (!allowed(layer, to)) offences.push_back(where + " (which includes uuvmpc/" + to + "/)");
          }
        }
      }
    }
  }
  EXPECT_GT(files, 60);  // the scan did find the tests
  for (const std::string& o : offences) ADD_FAILURE() << o;
}

}  // namespace
