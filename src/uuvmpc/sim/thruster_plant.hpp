#pragma once
// Thruster-level actuation: each thruster of a layout (model/thrusters.hpp) turns its commanded
// thrust into delivered thrust with its own limits, dead band, thrust curve, rate limit, lag and
// health, and the layout sums them into the wrench on the vehicle (tau = B f).
//
// Per thruster i and step dt, from the command c_i (N):
//   1. limits      c = clamp(c_i, -max_reverse, max_forward)
//   2. dead band   c = 0 when |c| < dead_band (the propeller does not start)
//   3. curve       with kt, max_rpm: n = sign(c) sqrt(|c| / kt) limited to max_rpm, c = kt n|n|
//   4. lag         s += (1 - exp(-dt / T)) (c - s)   (first-order lag, exact for a held command;
//                  T = time_constant, s = c when T = 0)
//   5. rate        |s_new - s_old| <= rate_limit dt   (only with an explicit rate_limit)
//   6. health      delivered f_i = efficiency_i s    (efficiency in [0, 1]; 0 = lost)
// The wrench is B f with B the layout's allocation matrix (rows X Y Z K M N).
// mean_wrench() is the mean of B f over the last step: per thruster the exact mean of the lag
// over dt, c + (s_old - c) (T / dt) (1 - exp(-dt / T)) (c when T = 0; the mean of the two ends
// when the rate limit acted), times its health. A rigid body integrated over the step with that
// wrench held gets the thrusters' impulse right.
//
// The scenarios use it when their [actuation] mode is not "wrench-box" (sim/plant.hpp,
// PlantSettings::thruster_level): the Plant then steps it with the per-thruster command and
// drives the rigid body with its wrench (wrench4() for the 4-DOF model, wrench() for the 6-DOF
// one), its own per-DOF saturation and lag switched off (nothing is lagged twice).
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "uuvmpc/model/thrusters.hpp"
#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

/// Loss of thrust of one named thruster (a scenario's [[disturbance.thruster_fault]]): from `time`
/// on, thruster `name` delivers `efficiency` x its thrust (0 = lost). The closed loop tells the
/// allocator and the controller `detect_after` seconds later (the scripted detection delay).
struct ThrusterFaultEvent {
  std::string name;           ///< a thruster of the plant's layout (not a field: the reader checks it)
  double time = 0.0;          ///< s
  double efficiency = 0.0;    ///< in [0, 1]
  double detect_after = 0.5;  ///< s, >= 0 (the reader's default: [actuation] detect_after)

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.required_number("time", s.time, Range::closed(0.0, 1e9), "s");
    v.required_number("efficiency", s.efficiency, Range::closed(0.0, 1.0));
    v.number("detect_after", s.detect_after, Range::closed(0.0, 1e6), "s");
  }
  void validate() const { validate_fields(*this); }
};

class ThrusterPlant {
 public:
  /// Validates the layout (SettingError) and allocates every workspace.
  explicit ThrusterPlant(ThrusterLayout layout);

  /// Delivered thrusts back to `thrust` (size n; clamped into the limits), or to 0.
  void reset() noexcept;
  bool reset(const Eigen::Ref<const Eigen::VectorXd>& thrust) noexcept;

  /// Advances every thruster by dt (> 0) holding `command` (size n, N). Returns false (and
  /// changes nothing) for a command of the wrong size, non-finite values or dt <= 0.
  bool step(const Eigen::Ref<const Eigen::VectorXd>& command, double dt) noexcept;

  /// Efficiency of thruster i in [0, 1] (clamped; 0 = lost). Out-of-range i is ignored.
  void set_efficiency(Eigen::Index i, double efficiency) noexcept;
  /// By name; false if no thruster has that name.
  bool set_efficiency(std::string_view name, double efficiency) noexcept;
  [[nodiscard]] const Eigen::VectorXd& efficiency() const noexcept { return efficiency_; }

  /// Delivered thrust of each thruster (N, signed along its direction).
  [[nodiscard]] const Eigen::VectorXd& delivered() const noexcept { return delivered_; }
  /// B f: the wrench on the vehicle, rows X Y Z K M N.
  [[nodiscard]] Vec6 wrench() const noexcept;
  /// The mean of B f over the last step (see above); wrench() before any step.
  [[nodiscard]] Vec6 mean_wrench() const noexcept;
  /// The 4-DOF part [X Y Z N] = [Tx Ty Tz Mz].
  [[nodiscard]] Vec4 wrench4() const noexcept;

  [[nodiscard]] const ThrusterLayout& layout() const noexcept { return layout_; }
  [[nodiscard]] Eigen::Index size() const noexcept { return layout_.size(); }

 private:
  ThrusterLayout layout_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> B_;
  Eigen::VectorXd state_;       // n, lagged thrust before health
  Eigen::VectorXd delivered_;   // n
  Eigen::VectorXd efficiency_;  // n
  Eigen::VectorXd mean_;        // n, mean delivered thrust over the last step
};

}  // namespace uuvmpc
