#pragma once
// The paper's hover step (section IV.D: xi = 2 m, eta = 1 m, zeta = 1 m, psi = 10 deg from rest
// at the origin, in open water) in the closed loop of an MpcController on Jiao-long, with or
// without Controller::prepare() between the samples: the run the MPC tests compare.
#include <numbers>

#include "support/open_water.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/study/closed_loop.hpp"

namespace uuvmpc::test {

inline Vec4 hover_target() { return Vec4(2.0, 1.0, 1.0, 10.0 * std::numbers::pi / 180.0); }

inline ClosedLoopResult hover_loop(const MpcSettings& s, double Ts, double duration, bool prepare) {
  static const VehicleModel model(jiaolong());
  MpcController mpc(model, Ts, s);
  mpc.reset(Vec8::Zero(), Vec4::Zero());
  Plant plant(model, open_water(), Vec8::Zero());
  ReferenceSchedule ref;
  ref.initial = hover_target();
  ClosedLoopOptions o;
  o.prepare = prepare;
  return run_closed_loop(plant, mpc, ref, duration, o);
}

}  // namespace uuvmpc::test
