#pragma once
// One description of every setting: key, allowed range and unit, written once per settings
// struct and used both by its validate() and by the file reader (io layer).
//
// A settings struct lists its fields in a static member template
//
//   template <class Self, class Visitor> static void fields(Self& s, Visitor& v) {
//     v.integer("Np", s.Np, 1, 400, "samples");
//     v.vector("Q", s.Q, Range::non_negative(), "m^-2, rad^-2");
//     v.choice("solver", s.solver, kSolverNames);
//     v.table("estimator", s.estimator);
//   }
//
// (Self is the struct, const for checking, mutable for reading). SettingsValidator walks that
// list and throws SettingError naming the dotted key, e.g. `estimator.position_std`; the
// reader of a TOML table walks the same list, so an error in a file names the key the user wrote
// (`lqr.estimator.position_std`). Relations between fields (Nc <= Np) are checked by the
// struct's validate() after the field list.
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace uuvmpc {

/// An allowed interval for a number.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static constexpr Range any() { return {}; }
  static constexpr Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static constexpr Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static constexpr Range negative() { return {-std::numeric_limits<double>::infinity(), 0.0, false, true}; }
  static constexpr Range non_positive() { return {-std::numeric_limits<double>::infinity(), 0.0, false, false}; }
  static constexpr Range closed(double a, double b) { return {a, b, false, false}; }
  static constexpr Range left_open(double a, double b) { return {a, b, true, false}; }
  /// NaN is never contained.
  [[nodiscard]] bool contains(double x) const noexcept;
  /// "> 0", "in [0, 1]", "a finite number", ...
  [[nodiscard]] std::string describe() const;
  /// "a finite number" without bounds, else "a number " + describe() ("a number in [0, 1]").
  [[nodiscard]] std::string as_number() const;
};

/// "must be > 0 (got -1)" when x is outside the range or not finite; empty when it is fine.
std::string range_problem(Range range, double x);
/// Same for an integer interval [lo, hi].
std::string integer_problem(long long lo, long long hi, long long x);

/// A setting that was rejected: the dotted key and what is allowed. what() is
/// "key 'Nc': must be an integer in [1, 50] (got 0)".
class SettingError : public std::invalid_argument {
 public:
  SettingError(std::string key, std::string problem);
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  [[nodiscard]] const std::string& problem() const noexcept { return problem_; }
  /// The same error with `prefix.` in front of the key (for nested settings).
  [[nodiscard]] SettingError prefixed(std::string_view prefix) const;

 private:
  std::string key_, problem_;
};

/// Joins a table path and a key: ("mpc", "Np") -> "mpc.Np", ("", "Np") -> "Np".
std::string join_key(std::string_view prefix, std::string_view key);

/// The allowed name nearest to `name` (edit distance, case-insensitive) if it is close enough to
/// be a typo (distance <= max(1, |name| / 3)); nullopt otherwise.
std::optional<std::string> nearest_name(std::string_view name, const std::vector<std::string>& allowed);

/// Name of one value of an enumerated setting.
template <class E>
struct ChoiceName {
  const char* name;
  E value;
};

template <class E, std::size_t K>
const char* choice_name(const std::array<ChoiceName<E>, K>& names, E value) noexcept {
  for (const auto& n : names) {
    if (n.value == value) return n.name;
  }
  return "?";
}

template <class E, std::size_t K>
std::string choice_list(const std::array<ChoiceName<E>, K>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "\"" : ", \"") + std::string(n.name) + "\"";
  return s;
}

/// Checks each listed field against its range; throws SettingError with the dotted key.
class SettingsValidator {
 public:
  explicit SettingsValidator(std::string prefix = "") : prefix_(std::move(prefix)) {}

  // The unit documents the field; messages give the range alone, as the file reader does.
  void number(const char* key, double x, Range range, const char* /*unit*/ = "") const {
    if (const std::string p = range_problem(range, x); !p.empty()) fail(key, p);
  }
  /// A number a file must give (no default); checked like number().
  void required_number(const char* key, double x, Range range, const char* unit = "") const {
    number(key, x, range, unit);
  }
  template <int N>
  void required_vector(const char* key, const Eigen::Matrix<double, N, 1>& x, Range range,
                       const char* unit = "") const {
    vector(key, x, range, unit);
  }
  void integer(const char* key, long long x, long long lo, long long hi, const char* /*unit*/ = "") const {
    if (const std::string p = integer_problem(lo, hi, x); !p.empty()) fail(key, p);
  }
  void boolean(const char* /*key*/, bool /*x*/) const {}
  /// An angle: radians here, degrees in files (the reader converts); checked like number().
  void angle(const char* key, double x, Range range, const char* unit = "") const { number(key, x, range, unit); }
  /// Set by a reader when the struct's table is given at all (a declared sensor); nothing to check.
  void present(bool /*x*/) const {}
  template <int N>
  void vector(const char* key, const Eigen::Matrix<double, N, 1>& x, Range range, const char* /*unit*/ = "") const {
    for (int i = 0; i < N; ++i) {
      if (const std::string p = range_problem(range, x[i]); !p.empty()) {
        fail(std::string(key) + "[" + std::to_string(i) + "]", p);
      }
    }
  }
  /// A pose-like [xi eta zeta psi] vector (files give psi in degrees; SI radians here).
  void pose(const char* key, const Eigen::Matrix<double, 4, 1>& x, Range range, const char* unit = "") const {
    vector(key, x, range, unit);
  }
  template <int N>
  void optional_vector(const char* key, const std::optional<Eigen::Matrix<double, N, 1>>& x, Range range,
                       const char* unit = "") const {
    if (x) vector(key, *x, range, unit);
  }
  /// A number a file may leave out (nullopt: the owner derives a default); checked when given.
  void optional_number(const char* key, const std::optional<double>& x, Range range, const char* unit = "") const {
    if (x) number(key, *x, range, unit);
  }
  template <class E, std::size_t K>
  void choice(const char* key, E x, const std::array<ChoiceName<E>, K>& names) const {
    for (const auto& n : names) {
      if (n.value == x) return;
    }
    fail(key, "must be one of " + choice_list(names));
  }
  /// Nested settings: their own validate(), keys prefixed with `key.`.
  template <class S>
  void table(const char* key, const S& s) const {
    try {
      s.validate();
    } catch (const SettingError& e) {
      throw e.prefixed(join_key(prefix_, key));
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw SettingError(join_key(prefix_, key), problem);
  }

 private:
  std::string prefix_;
};

/// Runs the field list of `s` through a validator (throws SettingError).
template <class S>
void validate_fields(const S& s) {
  SettingsValidator v;
  S::fields(s, v);
}

}  // namespace uuvmpc
