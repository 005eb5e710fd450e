#pragma once
// References the closed loop follows: [xi eta zeta psi] as a function of time (SI, radians).
//
// Three kinds, one per scenario (the scenario file's [reference] table, io/scenario_file.hpp):
// - timed steps: piecewise constant, `initial` until the first step, then each step's value;
// - timed via-points (or a trajectory file's rows): `initial` at t = 0, then through each point's
//   value at its time, linearly or by a minimum-jerk blend between consecutive points, held
//   after the last;
// - waypoints: a path from the initial position through each waypoint, followed by line-of-sight
//   guidance (study/guidance.hpp); the reference then depends on where the vehicle is, so it is
//   not known ahead (known_ahead() is false) and at() gives only the path's start.
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <vector>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

enum class Interpolation { kLinear, kMinimumJerk };
inline constexpr std::array<ChoiceName<Interpolation>, 2> kInterpolationNames{
    {{"linear", Interpolation::kLinear}, {"minimum-jerk", Interpolation::kMinimumJerk}}};

/// Minimum-jerk blend s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on tau in [0, 1]: s(0) = 0,
/// s(1) = 1, zero velocity and acceleration at both ends (Flash & Hogan 1985).
[[nodiscard]] inline double minimum_jerk(double tau) noexcept {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

/// A waypoint of a path followed by LOS guidance: position, the speed of the leg that ends here
/// (m/s, along the path) and how long the reference stays here after arrival.
struct Waypoint {
  Vec3 position = Vec3::Zero();  ///< xi, eta, zeta (m)
  double speed = 0.5;            ///< m/s on the leg to this waypoint (a file's default: guidance.speed)
  double hold = 0.0;             ///< s at this waypoint after arrival

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.required_number("xi", s.position[0], Range::any(), "m");
    v.required_number("eta", s.position[1], Range::any(), "m");
    v.required_number("zeta", s.position[2], Range::any(), "m");
    v.number("speed", s.speed, Range::left_open(0.0, 100.0), "m/s");
    v.number("hold", s.hold, Range::closed(0.0, 1e6), "s");
  }
};

/// Line-of-sight guidance settings (a scenario's [reference.guidance] table).
struct GuidanceSettings {
  double lookahead = 8.0;          ///< lookahead distance Delta along the path, m
  double acceptance_radius = 1.0;  ///< a waypoint is reached within this distance, m
  double speed = 0.5;              ///< default leg speed, m/s

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.number("lookahead", s.lookahead, Range::left_open(0.0, 1e4), "m");
    v.number("acceptance_radius", s.acceptance_radius, Range::left_open(0.0, 1e4), "m");
    v.number("speed", s.speed, Range::left_open(0.0, 100.0), "m/s");
  }
  void validate() const { validate_fields(*this); }
};

struct ReferenceSchedule {
  /// `time` within the run (its range is the scenario's: [0, duration]).
  struct Step {
    double time = 0.0;
    Vec4 value = Vec4::Zero();

    template <class Self, class V>
    static void fields(Self& s, V& v, Range time) {
      v.required_number("time", s.time, time, "s");
      v.required_pose("value", s.value, Range::any(), "m, rad (deg in files)");
    }
  };
  /// A via-point: the reference passes through `value` at `time`; `interpolation` is that of
  /// the segment that ends here.
  /// In a file each component is a key of its own; one not given is the point before's.
  struct Point {
    double time = 0.0;
    Vec4 value = Vec4::Zero();
    Interpolation interpolation = Interpolation::kLinear;

    template <class Self, class V>
    static void fields(Self& s, V& v, Range time) {
      v.required_number("time", s.time, time, "s");
      v.number("xi", s.value[0], Range::any(), "m");
      v.number("eta", s.value[1], Range::any(), "m");
      v.number("zeta", s.value[2], Range::any(), "m");
      v.angle("psi_deg", s.value[3], Range::any(), "rad (deg in files)");
      v.choice("interpolation", s.interpolation, kInterpolationNames);
    }
  };
  Vec4 initial = Vec4::Zero();
  std::vector<Step> steps;         ///< sorted by time (piecewise-constant reference)
  std::vector<Point> points;       ///< sorted by time, times > 0 (via-points / trajectory)
  std::vector<Waypoint> waypoints; ///< a path for LOS guidance (from the initial position)
  GuidanceSettings guidance;
  /// The segments' interpolation where a point names none (a file's [reference] interpolation).
  Interpolation interpolation = Interpolation::kLinear;

  /// The keys of a scenario's [reference] table for a run of `duration` s (its trajectory file
  /// is the scenario's key).
  template <class Self, class V>
  static void fields(Self& s, V& v, double duration) {
    const Range in_run = Range::closed(0.0, duration);
    v.pose("initial", s.initial, Range::any(), "m, rad (deg in files)");
    v.tables("step", s.steps, [in_run](auto& step, auto& w) { Step::fields(step, w, in_run); });
    v.tables("point", s.points, [in_run](auto& point, auto& w) { Point::fields(point, w, in_run); });
    v.tables("waypoint", s.waypoints);
    v.choice("interpolation", s.interpolation, kInterpolationNames);
    v.table("guidance", s.guidance);
  }

  [[nodiscard]] bool has_waypoints() const noexcept { return !waypoints.empty(); }
  /// True when at(t) is the reference at every future t (steps, points): the MPC may preview it.
  [[nodiscard]] bool known_ahead() const noexcept { return waypoints.empty(); }

  /// The reference at time t. No allocation.
  [[nodiscard]] Vec4 at(double t) const noexcept {
    if (!points.empty()) return point_at(t);
    Vec4 r = initial;
    for (const Step& s : steps) {
      if (t + 1e-9 >= s.time) r = s.value;
    }
    return r;
  }

 private:
  [[nodiscard]] Vec4 point_at(double t) const noexcept {
    if (t >= points.back().time) return points.back().value;
    // The first point whose time is > t ends the segment containing t.
    const auto it = std::upper_bound(points.begin(), points.end(), t,
                                     [](double tt, const Point& p) { return tt < p.time; });
    const double t0 = it == points.begin() ? 0.0 : std::prev(it)->time;
    const Vec4& v0 = it == points.begin() ? initial : std::prev(it)->value;
    if (t <= t0) return v0;
    const double tau = (t - t0) / (it->time - t0);
    const double s = it->interpolation == Interpolation::kMinimumJerk ? minimum_jerk(tau) : tau;
    return v0 + s * (it->value - v0);
  }
};

}  // namespace uuvmpc
