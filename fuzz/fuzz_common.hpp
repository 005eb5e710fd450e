#pragma once
// Shared by the libFuzzer targets (fuzz/*_fuzz.cpp) and their plain replay driver
// (fuzz/replay_main.cpp). A target feeds one input to a parser the way the command line does and
// accepts exactly the outcomes the command line turns into exit status 0 or 2: success, or
// io::ConfigError / SettingError (bad input, one line naming the file). Any other exception is an
// internal error (exit 1 of `uuvmpc`), which a target reports by aborting, so the fuzzer records
// the input as a crash.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/io/config_reader.hpp"

namespace uuvmpc::fuzz {

/// A private scratch folder of this process (the parsers read files).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("uuvmpc-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string write_scratch(const std::string& name, std::string_view bytes) {
  const std::string path = (scratch_dir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

/// Writes the source tree's Jiao-long vehicle file as "vehicle.toml" into the scratch folder, once
/// (for targets whose input is a scenario or campaign that names it).
inline void write_source_vehicle() {
  static const bool written = [] {
    std::ifstream in(UUVMPC_FUZZ_VEHICLE, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.empty()) {
      std::fprintf(stderr, "fuzz: cannot read %s\n", UUVMPC_FUZZ_VEHICLE);
      std::abort();
    }
    (void)write_scratch("vehicle.toml", bytes);
    return true;
  }();
  (void)written;
}

/// A bad-input message must be one line (no control characters, no newline).
inline void check_one_line(const char* what) {
  for (const char* c = what; *c != '\0'; ++c) {
    if (static_cast<unsigned char>(*c) < 0x20 || *c == 0x7f) {
      std::fprintf(stderr, "fuzz: error message is not one printable line: %s\n", what);
      std::abort();
    }
  }
}

/// Runs `body`, accepting success and the bad-input exceptions; aborts on anything else.
template <class F>
void run_guarded(const char* target, F&& body) {
  try {
    body();
  } catch (const io::ConfigError& e) {
    check_one_line(e.what());
  } catch (const SettingError& e) {
    check_one_line(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz %s: internal error (exit 1 of uuvmpc): %s\n", target, e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz %s: unknown exception\n", target);
    std::abort();
  }
}

/// Splits "first<sep>second" at the first separator line (for two-file inputs).
inline std::pair<std::string_view, std::string_view> split_input(std::string_view data, std::string_view sep) {
  const auto k = data.find(sep);
  if (k == std::string_view::npos) return {data, {}};
  return {data.substr(0, k), data.substr(k + sep.size())};
}

}  // namespace uuvmpc::fuzz
