#pragma once
// Readable names for value-parameterised tests. The name generator (4th argument of
// INSTANTIATE_TEST_SUITE_P) must return a non-empty name made of [A-Za-z0-9_] only, unique
// within the suite; without one GoogleTest shows the parameter's index or a byte dump.
#include <string>
#include <string_view>

#include <gtest/gtest.h>

namespace uuvmpc::test {

/// Every run of characters outside [A-Za-z0-9] becomes one '_'; leading and trailing runs are
/// dropped: "fuzzy-pid" -> "fuzzy_pid", "zero mass" -> "zero_mass".
inline std::string test_name(std::string_view text) {
  std::string out;
  bool gap = false;
  for (const char c : text) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (!keep) {
      gap = !out.empty();
      continue;
    }
    if (gap) out += '_';
    gap = false;
    out += c;
  }
  return out;
}

/// A file path as a test name, without its folders and extension:
/// "vehicles/bluerov2-heavy.toml" -> "bluerov2_heavy".
inline std::string file_test_name(std::string_view path) {
  if (const auto slash = path.find_last_of('/'); slash != std::string_view::npos) path.remove_prefix(slash + 1);
  if (const auto dot = path.find_last_of('.'); dot != std::string_view::npos && dot > 0) path = path.substr(0, dot);
  return test_name(path);
}

/// Name generator for a suite whose parameter is a string: "active-set" -> "active_set".
struct StringParamName {
  template <class P>
  std::string operator()(const ::testing::TestParamInfo<P>& info) const {
    return test_name(info.param);
  }
};

/// Name generator for a suite whose parameter is a file path: "vehicles/rexrov.toml" -> "rexrov".
struct FileParamName {
  template <class P>
  std::string operator()(const ::testing::TestParamInfo<P>& info) const {
    return file_test_name(info.param);
  }
};

/// Name generator for a suite whose parameter is a struct with a `file` member (a path):
/// {"vehicles/small-rov.toml", ...} -> "small_rov", as FileParamName names the path itself.
struct FileMemberParamName {
  template <class P>
  std::string operator()(const ::testing::TestParamInfo<P>& info) const {
    return file_test_name(info.param.file);
  }
};

/// Name generator for a suite whose parameter is a struct with a `name` member.
struct NameMemberParamName {
  template <class P>
  std::string operator()(const ::testing::TestParamInfo<P>& info) const {
    return test_name(info.param.name);
  }
};

}  // namespace uuvmpc::test
