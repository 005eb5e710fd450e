#pragma once
// A settings struct as JSON, walked through its field list (S::fields, core/settings.hpp): the
// keys and units of the files (angles and a pose's psi in degrees, choices by name), so that a
// table written here can be given back in a scenario file. Non-finite numbers are written as the
// strings "inf" and "-inf"; an optional value not given is left out, as is a table its struct
// marks as not given (present(): an undeclared sensor).
#include <cmath>
#include <numbers>
#include <optional>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "uuvmpc/core/settings.hpp"

namespace uuvmpc::io {

class SettingsJsonWriter {
 public:
  explicit SettingsJsonWriter(nlohmann::json& out) : j_(out) {}

  void number(const char* key, double x, Range /*range*/, const char* /*unit*/ = "") { j_[key] = value(x); }
  void required_number(const char* key, double x, Range range, const char* unit = "") { number(key, x, range, unit); }
  void optional_number(const char* key, const std::optional<double>& x, Range range, const char* unit = "") {
    if (x) number(key, *x, range, unit);
  }
  template <class T>
  void integer(const char* key, T x, long long /*lo*/, long long /*hi*/, const char* /*unit*/ = "") {
    j_[key] = x;
  }
  void boolean(const char* key, bool x) { j_[key] = x; }
  void angle(const char* key, double x, Range /*range*/, const char* /*unit*/ = "") { j_[key] = value(x / kDegree); }
  void present(bool x) {
    has_present_ = true;
    present_ = x;
  }
  template <int N>
  void vector(const char* key, const Eigen::Matrix<double, N, 1>& x, Range /*range*/, const char* /*unit*/ = "") {
    j_[key] = array(x, -1);
  }
  template <int N>
  void required_vector(const char* key, const Eigen::Matrix<double, N, 1>& x, Range range, const char* unit = "") {
    vector(key, x, range, unit);
  }
  template <int N>
  void optional_vector(const char* key, const std::optional<Eigen::Matrix<double, N, 1>>& x, Range range,
                       const char* unit = "") {
    if (x) vector(key, *x, range, unit);
  }
  /// [xi eta zeta psi]: psi in degrees.
  void pose(const char* key, const Eigen::Matrix<double, 4, 1>& x, Range /*range*/, const char* /*unit*/ = "") {
    j_[key] = array(x, 3);
  }
  template <class E, class Names>
  void choice(const char* key, E x, const Names& names) {
    j_[key] = choice_name(names, x);
  }
  template <class S>
  void table(const char* key, const S& s) {
    nlohmann::json sub = nlohmann::json::object();
    SettingsJsonWriter w(sub);
    S::fields(s, w);
    if (w.has_present_ && !w.present_) return;
    j_[key] = std::move(sub);
  }

 private:
  static constexpr double kDegree = std::numbers::pi / 180.0;
  static nlohmann::json value(double x) {
    if (std::isfinite(x)) return x;
    if (std::isnan(x)) return "nan";
    return x > 0 ? "inf" : "-inf";
  }
  template <int N>
  static nlohmann::json array(const Eigen::Matrix<double, N, 1>& x, int angle_index) {
    nlohmann::json a = nlohmann::json::array();
    for (Eigen::Index i = 0; i < x.size(); ++i) a.push_back(value(i == angle_index ? x[i] / kDegree : x[i]));
    return a;
  }

  nlohmann::json& j_;
  bool has_present_ = false;
  bool present_ = false;
};

/// The fields of `s` as a JSON object (SettingsJsonWriter).
template <class S>
nlohmann::json settings_json(const S& s) {
  nlohmann::json j = nlohmann::json::object();
  SettingsJsonWriter w(j);
  S::fields(s, w);
  return j;
}

}  // namespace uuvmpc::io
