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
// (Self is the struct, const for checking, mutable for reading). Besides numbers, vectors, angles
// and choices a list may hold strings, file paths (string(), file(): a reader resolves a relative
// path against the file's folder), arrays of tables (tables(): std::vector<T> of a T with its
// own fields), and sections (section(key, f): a sub-table whose fields the callable f lists, for
// a table that is no struct of its own). SettingsValidator walks that
// list and throws SettingError naming the dotted key, e.g. `estimator.position_std`; the
// reader of a TOML table walks the same list, so an error in a file names the key the user wrote
// (`lqr.estimator.position_std`). Relations between fields (Nc <= Np) are checked by the
// struct's validate() after the field list.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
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
  /// A time whose default is +infinity ("never"); a value given is checked like number().
  void number_or_never(const char* key, double x, Range range, const char* unit = "") const {
    if (x != std::numeric_limits<double>::infinity()) number(key, x, range, unit);
  }
  /// Strings and file paths: a reader checks that a required one is given; nothing else to check.
  void string(const char* /*key*/, const std::string& /*x*/) const {}
  void required_string(const char* /*key*/, const std::string& /*x*/) const {}
  void file(const char* /*key*/, const std::string& /*x*/) const {}
  void required_file(const char* /*key*/, const std::string& /*x*/) const {}
  /// A string that must be one of `allowed`.
  void choice(const char* key, const std::string& x, const std::vector<std::string>& allowed) const {
    if (std::find(allowed.begin(), allowed.end(), x) == allowed.end()) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(key, "must be one of " + list + " (got \"" + x + "\")");
    }
  }
  /// A list of values, each one of `names`.
  template <class E, std::size_t K>
  void choices(const char* key, const std::vector<E>& xs, const std::array<ChoiceName<E>, K>& names) const {
    for (std::size_t i = 0; i < xs.size(); ++i) choice((std::string(key) + "[" + std::to_string(i) + "]").c_str(), xs[i], names);
  }
  /// An angle a file may leave out; checked when given.
  void optional_angle(const char* key, const std::optional<double>& x, Range range, const char* unit = "") const {
    if (x) angle(key, *x, range, unit);
  }
  void required_pose(const char* key, const Eigen::Matrix<double, 4, 1>& x, Range range, const char* unit = "") const {
    pose(key, x, range, unit);
  }
  /// A fixed-size array of numbers a file may leave out.
  template <std::size_t N>
  void optional_array(const char* key, const std::optional<std::array<double, N>>& x, Range range,
                      const char* /*unit*/ = "") const {
    if (!x) return;
    for (std::size_t i = 0; i < N; ++i) {
      if (const std::string p = range_problem(range, (*x)[i]); !p.empty()) fail(std::string(key) + "[" + std::to_string(i) + "]", p);
    }
  }
  /// An array of tables: each element's field list (T::fields) and validate(), keys `key[i].`.
  template <class T>
  void tables(const char* key, const std::vector<T>& xs) const {
    tables(key, xs, [](const T& x, const SettingsValidator& v) { T::fields(x, v); });
  }
  /// The same with the elements' field list given as `fields(element, visitor)`.
  template <class T, class Fields>
  void tables(const char* key, const std::vector<T>& xs, Fields&& fields) const {
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const SettingsValidator sub(join_key(prefix_, std::string(key) + "[" + std::to_string(i) + "]"));
      fields(xs[i], sub);
      if constexpr (requires { xs[i].validate(); }) sub.table("", xs[i]);
    }
  }
  /// Either a vector (key = [x, y, z]) or an array of tables ([[key]]), whichever is non-empty.
  template <int N, class T>
  void vector_or_tables(const char* key, const Eigen::Matrix<double, N, 1>& x, const std::vector<T>& xs, Range range,
                        const char* unit = "") const {
    if (xs.empty()) vector(key, x, range, unit);
    else tables(key, xs);
  }
  /// A sub-table whose fields `f(visitor)` lists.
  template <class F>
  void section(const char* key, F&& f) const {
    const SettingsValidator sub(join_key(prefix_, key));
    f(sub);
  }
  template <class F>
  void required_section(const char* key, F&& f) const {
    section(key, f);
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

/// The dotted keys a file (and its overrides) gave, e.g. "sensors.dvl.rate", "sensors.dvl" for
/// the table itself, "reference.step[0].time": what the settings tree remembers of where a value
/// came from, so that a default derived from another key can be derived again.
using GivenKeys = std::set<std::string, std::less<>>;

namespace detail {

/// Walks a field list and calls leaf(dotted key, field) for every field (present() under the
/// table's own key): the field kinds reduced to one call, for copying fields by key.
template <class Leaf>
class FieldWalk {
 public:
  FieldWalk(Leaf& leaf, std::string prefix) : leaf_(leaf), prefix_(std::move(prefix)) {}
  template <class T, class... A> void number(const char* k, T& x, A&&...) { leaf_(join_key(prefix_, k), x); }
  template <class T, class... A> void required_number(const char* k, T& x, A&&...) { leaf_(join_key(prefix_, k), x); }
  template <class T, class... A> void integer(const char* k, T& x, A&&...) { leaf_(join_key(prefix_, k), x); }
  template <class T> void boolean(const char* k, T& x) { leaf_(join_key(prefix_, k), x); }
  template <class T, class... A> void angle(const char* k, T& x, A&&...) { leaf_(join_key(prefix_, k), x); }
  template <class T> void present(T& x) { leaf_(prefix_, x); }
  template <class T, class... A> void vector(const char* k, T& x, A&&...) { leaf_(join_key(prefix_, k), x); }
  template <class T, class... A> void required_vector(const char* k, T& x, A&&...) { leaf_(join_key(prefix_, k), x); }
  template <class T, class... A> void optional_vector(const char* k, T& x, A&&...) { leaf_(join_key(prefix_, k), x); }
  template <class T, class... A> void optional_number(const char* k, T& x, A&&...) { leaf_(join_key(prefix_, k), x); }
  template <class T, class... A> void pose(const char* k, T& x, A&&...) { leaf_(join_key(prefix_, k), x); }
  template <class T, class... A> void choice(const char* k, T& x, A&&...) { leaf_(join_key(prefix_, k), x); }
  template <class S> void table(const char* k, S& s) {
    FieldWalk sub(leaf_, join_key(prefix_, k));
    std::remove_const_t<S>::fields(s, sub);
  }

 private:
  Leaf& leaf_;
  std::string prefix_;
};

}  // namespace detail

/// `base` with each field that `given` names (under `prefix`) taken from `from`: e.g. a vehicle's
/// sensors overridden key by key by a scenario's [sensors] (prefix "sensors"). S::fields must use
/// the kinds of plain settings (numbers, vectors, choices, tables).
template <class S>
void overlay_given(S& base, const S& from, std::string_view prefix, const GivenKeys& given) {
  std::map<std::string, const void*, std::less<>> source;
  auto index = [&](const std::string& key, const auto& x) { source.emplace(key, &x); };
  detail::FieldWalk<decltype(index)> indexer(index, std::string(prefix));
  S::fields(from, indexer);
  auto copy = [&](const std::string& key, auto& x) {
    if (given.contains(key)) x = *static_cast<const std::remove_reference_t<decltype(x)>*>(source.at(key));
  };
  detail::FieldWalk<decltype(copy)> copier(copy, std::string(prefix));
  S::fields(base, copier);
}

}  // namespace uuvmpc
