#pragma once
// The scenario reader's message for a file with overrides: what a test of a bad value compares.
#include <string>

#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/scenario_file.hpp"

namespace uuvmpc::test {

/// io::load_scenario(path, overrides)'s ConfigError message, "" when the file is accepted.
inline std::string scenario_error(const std::string& path, const toml::table& overrides = {}) {
  try {
    (void)io::load_scenario(path, overrides);
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace uuvmpc::test
