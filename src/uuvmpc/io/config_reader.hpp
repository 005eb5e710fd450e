#pragma once
// Strict reading of TOML configuration files (vehicles, scenarios).
//
// Every value is checked where it is read: type, finiteness and allowed range. Unknown keys are
// refused (a typo must not silently fall back to a default), with the nearest allowed key as a
// suggestion. Errors are ConfigError exceptions whose message names the file, the dotted key and
// what is allowed ("f.toml: key 'mpc.Nc': must be an integer in [1, 50] (got 0)"); the command
// line prints it as one line and exits with status 2.
//
// Settings structs that describe their fields (core/settings.hpp) are read by read_settings():
// the keys, ranges and units come from that one description.
#include <initializer_list>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/types.hpp"

namespace uuvmpc::io {

/// `text` as one printable line: control characters (a newline in a quoted key, the bytes of a
/// binary file) become '?'.
std::string one_line(std::string_view text);

/// Bad input in a file: what() is one line naming the file and the key (control characters of
/// the input are replaced, so the message never spans lines). The file and the dotted key are
/// kept as data too, so that a caller (a campaign naming its own key) need not read them back
/// out of the message.
class ConfigError : public std::runtime_error {
 public:
  /// An error of a whole file or of the command line (no such file, TOML syntax): no key.
  explicit ConfigError(const std::string& what) : std::runtime_error(one_line(what)) {}
  /// An error about one key: what() is "file: key 'key': problem".
  ConfigError(std::string file, std::string key, std::string problem);
  /// An error about one key with a message of its own ("file: unknown key 'x' (did you mean ...)").
  static ConfigError about(const std::string& what, std::string file, std::string key);

  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  /// The dotted key the error is about ("mpc.Nc"); empty for an error of the whole file.
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  /// What is wrong with the key ("must be an integer in [1, 50] (got 0)"); empty without a key.
  [[nodiscard]] const std::string& problem() const noexcept { return problem_; }

 private:
  std::string file_, key_, problem_;
};

/// Parses a TOML file; syntax errors become ConfigError with line and column.
toml::table parse_toml_file(const std::string& path);

/// Reads the keys of one TOML table, remembering which were read so that finish() can refuse
/// the rest. `where` is the dotted path of the table ("" for the root).
class TableReader {
 public:
  TableReader(const toml::table& table, std::string file, std::string where);

  [[nodiscard]] bool has(std::string_view key) const;
  /// Remembers `keys` as allowed keys of this table before any is read, so that a missing
  /// required key is reported as missing and not as a typo of an allowed key read later.
  void declare(std::initializer_list<std::string_view> keys);
  /// has(), and remembers `key` as an allowed key of this table (for "did you mean").
  [[nodiscard]] bool has_declared(std::string_view key);
  /// Runs s.validate(); a SettingError becomes a ConfigError naming the file and this table.
  template <class S>
  void validate(const S& s) const {
    try {
      s.validate();
    } catch (const SettingError& e) {
      throw_setting_error(e);
    }
  }
  [[noreturn]] void throw_setting_error(const SettingError& e) const;
  [[nodiscard]] double number(std::string_view key, Range range);
  [[nodiscard]] double number_or(std::string_view key, double fallback, Range range);
  [[nodiscard]] long long integer(std::string_view key, long long lo, long long hi);
  [[nodiscard]] long long integer_or(std::string_view key, long long fallback, long long lo, long long hi);
  [[nodiscard]] bool boolean_or(std::string_view key, bool fallback);
  [[nodiscard]] std::string string(std::string_view key);
  [[nodiscard]] std::string string_or(std::string_view key, std::string fallback);
  /// A string that must be one of `allowed`.
  [[nodiscard]] std::string choice_or(std::string_view key, std::string fallback,
                                      const std::vector<std::string>& allowed);
  /// An array of exactly 4 numbers, each in `range`.
  [[nodiscard]] Vec4 vec4(std::string_view key, Range range);
  [[nodiscard]] Vec4 vec4_or(std::string_view key, const Vec4& fallback, Range range);
  /// An array of exactly N numbers, each in `range`.
  template <int N>
  [[nodiscard]] Eigen::Matrix<double, N, 1> vector(std::string_view key, Range range) {
    const std::vector<double> v = numbers(key, range, 0, N);
    return Eigen::Map<const Eigen::Matrix<double, N, 1>>(v.data());
  }
  /// An array of numbers of at least min_size elements (exactly `exact` when it is > 0), each in range.
  [[nodiscard]] std::vector<double> numbers(std::string_view key, Range range, std::size_t min_size = 1,
                                            std::size_t exact = 0);
  /// A non-empty array of strings, each one of `allowed`.
  [[nodiscard]] std::vector<std::string> strings(std::string_view key, const std::vector<std::string>& allowed);
  /// A sub-table; required or optional.
  [[nodiscard]] TableReader table(std::string_view key);
  [[nodiscard]] std::optional<TableReader> table_if(std::string_view key);
  /// True if `key` is present and an array of tables ([[key]] in the file).
  [[nodiscard]] bool has_tables(std::string_view key) const;
  /// An array of tables (e.g. [[references]]); empty if absent.
  [[nodiscard]] std::vector<TableReader> tables(std::string_view key);

  /// Throws if a key was present but never read (naming the nearest allowed key).
  void finish() const;

  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] std::string path(std::string_view key) const;
  /// Throws a ConfigError about `key` of this table.
  [[noreturn]] void fail(std::string_view key, std::string_view what) const;

 private:
  const toml::node* get(std::string_view key);
  [[nodiscard]] double to_number(const toml::node& n, std::string_view key, Range range) const;
  /// A required key is missing: if an unknown key of the table looks like a typo of it, say so.
  [[noreturn]] void missing(std::string_view key, std::string_view what) const;

  const toml::table* table_;
  std::string file_;
  std::string where_;
  std::set<std::string, std::less<>> read_;   ///< keys present and read
  std::set<std::string, std::less<>> known_;  ///< every key asked for (present or not)
};

/// Declares every key of a settings struct's field list (S::fields) on a table, reading nothing:
/// run before the fields are read, a missing required key (body.Iz) is not taken for a typo of
/// an allowed neighbour that is read later (body.Ix).
class KeyDeclarer {
 public:
  explicit KeyDeclarer(TableReader& table) : t_(table) {}
  template <class... A> void number(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void required_number(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void required_vector(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void integer(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void boolean(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void angle(const char* key, A&&...) { t_.declare({key}); }
  template <class B> void present(B& /*x*/) {}
  template <class... A> void vector(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void optional_vector(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void optional_number(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void pose(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void choice(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void table(const char* key, A&&...) { t_.declare({key}); }

 private:
  TableReader& t_;
};

/// Declares the keys of S::fields on `t` (KeyDeclarer); `s` is not changed.
template <class S>
void declare_fields(TableReader& t, S& s) {
  KeyDeclarer d(t);
  S::fields(s, d);
}

/// Reads the fields of a settings struct (S::fields, core/settings.hpp) from a table: each key
/// present is read with its type and range; absent keys keep their value.
class SettingsReader {
 public:
  explicit SettingsReader(TableReader& table) : t_(table) {}

  void number(const char* key, double& x, Range range, const char* /*unit*/ = "") {
    x = t_.number_or(key, x, range);
  }
  void required_number(const char* key, double& x, Range range, const char* /*unit*/ = "") {
    x = t_.number(key, range);
  }
  template <int N>
  void required_vector(const char* key, Eigen::Matrix<double, N, 1>& x, Range range, const char* /*unit*/ = "") {
    x = t_.vector<N>(key, range);
  }
  template <class T>
  void integer(const char* key, T& x, long long lo, long long hi, const char* /*unit*/ = "") {
    x = static_cast<T>(t_.integer_or(key, static_cast<long long>(x), lo, hi));
  }
  void boolean(const char* key, bool& x) { x = t_.boolean_or(key, x); }
  /// An angle in degrees in the file, radians in `x`; the range is in radians.
  void angle(const char* key, double& x, Range range, const char* /*unit*/ = "") {
    constexpr double kDegree = std::numbers::pi / 180.0;
    const Range in_degrees{range.lo / kDegree, range.hi / kDegree, range.lo_open, range.hi_open};
    if (t_.has(key)) x = t_.number(key, in_degrees) * kDegree;
    else (void)t_.has_declared(key);
  }
  /// The table being read was given: a declared sensor.
  void present(bool& x) { x = true; }
  template <int N>
  void vector(const char* key, Eigen::Matrix<double, N, 1>& x, Range range, const char* /*unit*/ = "") {
    if (t_.has(key)) x = t_.vector<N>(key, range);
    else (void)t_.has_declared(key);
  }
  template <int N>
  void optional_vector(const char* key, std::optional<Eigen::Matrix<double, N, 1>>& x, Range range,
                       const char* unit = "") {
    if (t_.has(key)) {
      Eigen::Matrix<double, N, 1> v;
      vector(key, v, range, unit);
      x = v;
    } else {
      (void)t_.has_declared(key);
    }
  }
  void optional_number(const char* key, std::optional<double>& x, Range range, const char* /*unit*/ = "") {
    if (t_.has(key)) x = t_.number(key, range);
    else (void)t_.has_declared(key);
  }
  /// [xi eta zeta psi] with psi in degrees in the file.
  void pose(const char* key, Vec4& x, Range range, const char* unit = "") {
    if (!t_.has(key)) {
      (void)t_.has_declared(key);
      return;
    }
    vector(key, x, range, unit);
    x[3] *= std::numbers::pi / 180.0;
  }
  template <class E, std::size_t K>
  void choice(const char* key, E& x, const std::array<ChoiceName<E>, K>& names) {
    std::vector<std::string> allowed;
    for (const auto& n : names) allowed.emplace_back(n.name);
    const std::string s = t_.choice_or(key, choice_name(names, x), allowed);
    for (const auto& n : names) {
      if (s == n.name) x = n.value;
    }
  }
  template <class S>
  void table(const char* key, S& s) {
    if (auto sub = t_.table_if(key)) {
      declare_fields(*sub, s);
      SettingsReader r(*sub);
      S::fields(s, r);
      sub->finish();
    } else {
      (void)t_.has_declared(key);
    }
  }

 private:
  TableReader& t_;
};

/// Reads `s` from table `t` (S::fields), refuses unknown keys, then checks the whole struct
/// (S::validate: ranges and relations between fields); errors name the file and dotted key.
template <class S>
void read_settings(TableReader& t, S& s) {
  declare_fields(t, s);
  SettingsReader r(t);
  S::fields(s, r);
  t.finish();
  t.validate(s);
}

}  // namespace uuvmpc::io
