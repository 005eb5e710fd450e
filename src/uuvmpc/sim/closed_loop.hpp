#pragma once
// Closed-loop simulation: a controller sampling a plant every Ts with a zero-order hold in between.
//
//   every Ts:  y = plant.measure();  (command, info) = controller.step(y, r(t));  plant.advance(command, Ts)
//
// A step whose status is not usable() keeps the previous command (the controller already holds
// it, but the loop does not trust that); every status is counted and logged.
#include <functional>
#include <string>
#include <vector>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {

/// Piecewise-constant reference: `initial` until the first step, then each step's value from its time.
struct ReferenceSchedule {
  struct Step {
    double time = 0.0;
    Vec4 value = Vec4::Zero();
  };
  Vec4 initial = Vec4::Zero();
  std::vector<Step> steps;  ///< sorted by time
  [[nodiscard]] Vec4 at(double t) const noexcept;
};

struct LoggedSample {
  double t = 0.0;
  Vec8 x = Vec8::Zero();          ///< true plant state
  Vec4 thrust = Vec4::Zero();     ///< delivered thrust at t
  Vec4 command = Vec4::Zero();    ///< command computed at t (held until t + Ts)
  Vec4 reference = Vec4::Zero();  ///< reference at t
  StepInfo info;
};

struct ClosedLoopResult {
  std::vector<LoggedSample> samples;   ///< one per controller sample, plus the final state
  int status_counts[6] = {0, 0, 0, 0, 0, 0};  ///< indexed by StepStatus
  double solve_time_mean_s = 0.0;
  double solve_time_max_s = 0.0;
  double step_time_mean_s = 0.0;   ///< wall time of whole controller steps
  double step_time_max_s = 0.0;
  [[nodiscard]] int count(StepStatus s) const noexcept { return status_counts[static_cast<int>(s)]; }
};

/// Called after each sample with (t, duration) so long runs can show progress.
using ProgressCallback = std::function<void(double, double)>;

ClosedLoopResult run_closed_loop(Plant& plant, Controller& controller, const ReferenceSchedule& reference,
                                 double duration, const ProgressCallback& progress = {});

}  // namespace uuvmpc
