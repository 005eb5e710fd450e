#pragma once
// Reading a file whole, and writing test inputs into a folder of the running test's own
// (ctest runs the tests as parallel processes, so no two tests share a file).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace uuvmpc::test {

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// The path <tmp>/<group>/<suite.test>/<name> of the running test's own, removed if it was there
/// (for a folder the program under test must create itself).
inline std::filesystem::path fresh_path(const std::string& group, const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string id = std::string(info->test_suite_name()) + "." + info->name();
  std::replace(id.begin(), id.end(), '/', '_');
  const auto d = std::filesystem::temp_directory_path() / group / id / name;
  std::filesystem::remove_all(d);
  return d;
}

/// An empty folder at fresh_path(group, name).
inline std::filesystem::path fresh_dir(const std::string& group, const std::string& name) {
  const auto d = fresh_path(group, name);
  std::filesystem::create_directories(d);
  return d;
}

/// Writes `text` to <tmp>/uuvmpc-io-test/<suite.test>/<name> and returns the path.
inline std::string write_temp(const std::string& name, const std::string& text) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string id = std::string(info->test_suite_name()) + "." + info->name();
  std::replace(id.begin(), id.end(), '/', '_');
  const auto dir = std::filesystem::temp_directory_path() / "uuvmpc-io-test" / id;
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

}  // namespace uuvmpc::test
