#pragma once
// What the vehicle's sensors give a controller each sample: earth-frame position and heading
// (the paper's output y of eq. 11). Used by the plant (sim) that produces it and by the
// controllers (control) that consume it, so it lives here, below both.
#include "uuvmpc/model/types.hpp"

namespace uuvmpc {

struct Measurement {
  double t = 0.0;         ///< time of the sample, s
  Vec4 y = Vec4::Zero();  ///< [xi eta zeta psi], m and rad
};

}  // namespace uuvmpc
