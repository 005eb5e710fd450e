#pragma once
// Strict reading of TOML configuration files (vehicles, scenarios).
//
// Every value is checked where it is read: type, finiteness and allowed range. Unknown keys are
// refused (a typo must not silently fall back to a default). Errors are ConfigError exceptions
// whose message names the file, the key and what is allowed; the command line prints it as one
// line and exits with status 2.
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "uuvmpc/model/types.hpp"

namespace uuvmpc::io {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An allowed interval for a number, with its human-readable description.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range negative() { return {-std::numeric_limits<double>::infinity(), 0.0, false, true}; }
  static Range non_positive() { return {-std::numeric_limits<double>::infinity(), 0.0, false, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  [[nodiscard]] bool contains(double x) const;
  [[nodiscard]] std::string describe() const;
};

/// Parses a TOML file; syntax errors become ConfigError with line and column.
toml::table parse_toml_file(const std::string& path);

/// Reads the keys of one TOML table, remembering which were read so that finish() can refuse
/// the rest. `where` is the dotted path of the table ("" for the root).
class TableReader {
 public:
  TableReader(const toml::table& table, std::string file, std::string where);

  [[nodiscard]] bool has(std::string_view key) const;
  [[nodiscard]] double number(std::string_view key, Range range);
  [[nodiscard]] double number_or(std::string_view key, double fallback, Range range);
  [[nodiscard]] int integer(std::string_view key, int lo, int hi);
  [[nodiscard]] int integer_or(std::string_view key, int fallback, int lo, int hi);
  [[nodiscard]] bool boolean_or(std::string_view key, bool fallback);
  [[nodiscard]] std::string string(std::string_view key);
  [[nodiscard]] std::string string_or(std::string_view key, std::string fallback);
  /// A string that must be one of `allowed`.
  [[nodiscard]] std::string choice_or(std::string_view key, std::string fallback,
                                      const std::vector<std::string>& allowed);
  /// An array of exactly 4 numbers, each in `range`.
  [[nodiscard]] Vec4 vec4(std::string_view key, Range range);
  [[nodiscard]] Vec4 vec4_or(std::string_view key, const Vec4& fallback, Range range);
  /// An array of numbers of any length (at least min_size), each in range.
  [[nodiscard]] std::vector<double> numbers(std::string_view key, Range range, std::size_t min_size = 1);
  /// A non-empty array of strings, each one of `allowed`.
  [[nodiscard]] std::vector<std::string> strings(std::string_view key, const std::vector<std::string>& allowed);
  /// A sub-table; required or optional.
  [[nodiscard]] TableReader table(std::string_view key);
  [[nodiscard]] std::optional<TableReader> table_if(std::string_view key);
  /// An array of tables (e.g. [[references]]); empty if absent.
  [[nodiscard]] std::vector<TableReader> tables(std::string_view key);

  /// Throws if a key was present but never read.
  void finish() const;

  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] std::string path(std::string_view key) const;
  /// Throws a ConfigError about `key` of this table.
  [[noreturn]] void fail(std::string_view key, std::string_view what) const;

 private:
  const toml::node* get(std::string_view key);
  [[nodiscard]] double to_number(const toml::node& n, std::string_view key, Range range) const;

  const toml::table* table_;
  std::string file_;
  std::string where_;
  std::set<std::string, std::less<>> read_;
};

}  // namespace uuvmpc::io
