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
// the keys, ranges and units come from that one description. A whole settings tree (a scenario)
// is read from its root by walk_settings() with a ReadContext: the folder its relative file paths
// are resolved against, the keys given (recorded), and, for overrides, a patch that sets only the
// keys it holds on a tree read before.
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
  /// The dotted path of this table ("" for the root).
  [[nodiscard]] const std::string& where() const noexcept { return where_; }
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
  template <class... A> void number_or_never(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void string(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void required_string(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void file(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void required_file(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void choices(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void optional_angle(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void optional_array(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void required_pose(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void tables(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void vector_or_tables(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void section(const char* key, A&&...) { t_.declare({key}); }
  template <class... A> void required_section(const char* key, A&&...) { t_.declare({key}); }

 private:
  TableReader& t_;
};

/// How a settings tree is read (walk_settings): where its relative file paths start, where the
/// keys given are recorded, and whether it is a patch (an override's keys on a tree read before:
/// a required key may be absent, an array of tables given replaces the whole array).
struct ReadContext {
  std::string folder;           ///< relative file paths are resolved against it
  GivenKeys* given = nullptr;   ///< each key read is added (dotted: "mpc.Np", "reference.step[0].time")
  bool patch = false;
};

/// A file path as written, resolved against context.folder (lexically normal); as is without a
/// context.
std::string resolve_file(const ReadContext* context, const std::string& file);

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
  explicit SettingsReader(TableReader& table, const ReadContext* context = nullptr) : t_(table), c_(context) {}

  void number(const char* key, double& x, Range range, const char* /*unit*/ = "") {
    if (given(key)) x = t_.number(key, range);
  }
  void required_number(const char* key, double& x, Range range, const char* /*unit*/ = "") {
    if (given(key) || !patch()) x = t_.number(key, range);
  }
  template <int N>
  void required_vector(const char* key, Eigen::Matrix<double, N, 1>& x, Range range, const char* /*unit*/ = "") {
    if (given(key) || !patch()) x = t_.vector<N>(key, range);
  }
  template <class T>
  void integer(const char* key, T& x, long long lo, long long hi, const char* /*unit*/ = "") {
    if (given(key)) x = static_cast<T>(t_.integer(key, lo, hi));
  }
  void boolean(const char* key, bool& x) {
    if (given(key)) x = t_.boolean_or(key, x);
  }
  /// An angle in degrees in the file, radians in `x`; the range is in radians.
  void angle(const char* key, double& x, Range range, const char* /*unit*/ = "") {
    if (given(key)) x = t_.number(key, in_degrees(range)) * kDegree;
  }
  void optional_angle(const char* key, std::optional<double>& x, Range range, const char* /*unit*/ = "") {
    if (given(key)) x = t_.number(key, in_degrees(range)) * kDegree;
  }
  /// The table being read was given: a declared sensor (kept as it was when a patch gives a
  /// key of a table the tree had: its `enabled = false` stays).
  void present(bool& x) {
    if (!(patch() && table_given_before_)) x = true;
  }
  template <int N>
  void vector(const char* key, Eigen::Matrix<double, N, 1>& x, Range range, const char* /*unit*/ = "") {
    if (given(key)) x = t_.vector<N>(key, range);
  }
  template <int N>
  void optional_vector(const char* key, std::optional<Eigen::Matrix<double, N, 1>>& x, Range range,
                       const char* /*unit*/ = "") {
    if (given(key)) x = t_.vector<N>(key, range);
  }
  template <std::size_t N>
  void optional_array(const char* key, std::optional<std::array<double, N>>& x, Range range, const char* /*unit*/ = "") {
    if (!given(key)) return;
    const std::vector<double> v = t_.numbers(key, range, N, N);
    std::array<double, N> a{};
    std::copy(v.begin(), v.end(), a.begin());
    x = a;
  }
  void optional_number(const char* key, std::optional<double>& x, Range range, const char* /*unit*/ = "") {
    if (given(key)) x = t_.number(key, range);
  }
  /// A file gives a finite value; the default may be +infinity.
  void number_or_never(const char* key, double& x, Range range, const char* unit = "") { number(key, x, range, unit); }
  /// [xi eta zeta psi] with psi in degrees in the file (a block of a longer vector too).
  void pose(const char* key, Eigen::Ref<Vec4> x, Range range, const char* /*unit*/ = "") {
    if (given(key)) read_pose(key, x, range);
  }
  void required_pose(const char* key, Vec4& x, Range range, const char* /*unit*/ = "") {
    if (given(key) || !patch()) read_pose(key, x, range);
  }
  template <class E, std::size_t K>
  void choice(const char* key, E& x, const std::array<ChoiceName<E>, K>& names) {
    if (!given(key)) return;
    std::vector<std::string> allowed;
    for (const auto& n : names) allowed.emplace_back(n.name);
    const std::string s = t_.choice_or(key, choice_name(names, x), allowed);
    for (const auto& n : names) {
      if (s == n.name) x = n.value;
    }
  }
  /// A string that must be one of `allowed`.
  void choice(const char* key, std::string& x, const std::vector<std::string>& allowed) {
    if (given(key)) x = t_.choice_or(key, x, allowed);
  }
  /// A non-empty array of names, each one of `names`.
  template <class E, std::size_t K>
  void choices(const char* key, std::vector<E>& xs, const std::array<ChoiceName<E>, K>& names) {
    if (!given(key)) return;
    std::vector<std::string> allowed;
    for (const auto& n : names) allowed.emplace_back(n.name);
    xs.clear();
    for (const std::string& s : t_.strings(key, allowed)) {
      for (const auto& n : names) {
        if (s == n.name) xs.push_back(n.value);
      }
    }
  }
  void string(const char* key, std::string& x) {
    if (given(key)) x = t_.string(key);
  }
  void required_string(const char* key, std::string& x) {
    if (given(key) || !patch()) x = t_.string(key);
  }
  /// A file path, resolved against the context's folder.
  void file(const char* key, std::string& x) {
    if (given(key)) x = resolve_file(c_, t_.string(key));
  }
  void required_file(const char* key, std::string& x) {
    if (given(key) || !patch()) x = resolve_file(c_, t_.string(key));
  }
  template <class S>
  void table(const char* key, S& s) {
    section(key, [&s](auto& v) { S::fields(s, v); });
  }
  /// A sub-table whose fields `f(visitor)` lists; its keys are declared before any is read.
  template <class F>
  void section(const char* key, F&& f) {
    const bool before = c_ != nullptr && c_->given != nullptr && c_->given->contains(t_.path(key));
    if (!given(key)) return;
    TableReader sub = t_.table(key);
    KeyDeclarer declarer(sub);
    f(declarer);
    SettingsReader r(sub, c_);
    r.table_given_before_ = before;
    f(r);
    sub.finish();
  }
  template <class F>
  void required_section(const char* key, F&& f) {
    if (!t_.has(key) && !patch()) (void)t_.table(key);  // "is required (a table)"
    section(key, f);
  }
  /// An array of tables: the elements given replace those held; each element's fields are
  /// T::fields, or `fields(element, visitor)` when given.
  template <class T>
  void tables(const char* key, std::vector<T>& xs) {
    tables(key, xs, [](T& x, auto& v) { T::fields(x, v); });
  }
  template <class T, class Fields>
  void tables(const char* key, std::vector<T>& xs, Fields&& fields) {
    if (!given(key)) return;
    forget_elements(key);
    xs.clear();
    for (TableReader& e : t_.tables(key)) {
      T x;
      KeyDeclarer declarer(e);
      fields(x, declarer);
      SettingsReader r(e, c_);
      fields(x, r);
      e.finish();
      xs.push_back(std::move(x));
    }
  }
  /// A vector (key = [x, y, z]) or an array of tables ([[key]]): the one given replaces the other.
  template <int N, class T>
  void vector_or_tables(const char* key, Eigen::Matrix<double, N, 1>& x, std::vector<T>& xs, Range range,
                        const char* unit = "") {
    if (t_.has_tables(key)) {
      tables(key, xs);
    } else if (t_.has(key)) {
      vector(key, x, range, unit);
      forget_elements(key);
      xs.clear();
    } else {
      (void)t_.has_declared(key);
    }
  }

 private:
  static constexpr double kDegree = std::numbers::pi / 180.0;
  static constexpr Range in_degrees(Range r) { return {r.lo / kDegree, r.hi / kDegree, r.lo_open, r.hi_open}; }
  [[nodiscard]] bool patch() const noexcept { return c_ != nullptr && c_->patch; }
  /// True when `key` is in the table (recorded as given); declares it either way.
  bool given(const char* key) {
    if (!t_.has_declared(key)) return false;
    if (c_ != nullptr && c_->given != nullptr) c_->given->insert(t_.path(key));
    return true;
  }
  /// An array replaced: the keys given of its former elements are not the new ones'.
  void forget_elements(const char* key) {
    if (c_ == nullptr || c_->given == nullptr) return;
    const std::string prefix = t_.path(key) + "[";
    for (auto it = c_->given->lower_bound(prefix); it != c_->given->end() && it->starts_with(prefix);) {
      it = c_->given->erase(it);
    }
  }
  void read_pose(const char* key, Eigen::Ref<Vec4> x, Range range) {
    x = t_.vector<4>(key, range);
    x[3] *= kDegree;
  }

  TableReader& t_;
  const ReadContext* c_;
  bool table_given_before_ = false;  ///< this table was in the tree before the patch
};

/// Reads a settings tree from its root table `t` (S::fields, from the root down: sub-tables and
/// arrays of tables included), refuses unknown keys; no validate() (the owner checks the tree
/// once its files are read). Errors name the file and the dotted key.
template <class S>
void walk_settings(TableReader& t, S& s, const ReadContext& context) {
  declare_fields(t, s);
  SettingsReader r(t, &context);
  S::fields(s, r);
  t.finish();
}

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
