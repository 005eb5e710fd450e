#pragma once
// References the closed loop follows: [xi eta zeta psi] as a function of time (SI, radians).
#include <vector>

#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

/// Piecewise-constant reference: `initial` until the first step, then each step's value from its time.
struct ReferenceSchedule {
  struct Step {
    double time = 0.0;
    Vec4 value = Vec4::Zero();
  };
  Vec4 initial = Vec4::Zero();
  std::vector<Step> steps;  ///< sorted by time
  [[nodiscard]] Vec4 at(double t) const noexcept {
    Vec4 r = initial;
    for (const Step& s : steps) {
      if (t + 1e-9 >= s.time) r = s.value;
    }
    return r;
  }
};

}  // namespace uuvmpc
