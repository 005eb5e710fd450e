#pragma once
// The PID gains the baselines had before they were computed from the vehicle: what the default
// tuning (control/default_tuning.hpp) must reproduce for Jiao-long, so that the paper's tables
// (docs/results.md) do not change.
#include "uuvmpc/control/pid.hpp"

namespace uuvmpc::test {

/// The former hand-typed defaults (pole placement on Jiao-long at omega = 0.2, 0.2, 0.25, 0.25).
inline PidGains former_jiaolong_gains() {
  PidGains g;
  g.kp << 3456.0, 6780.0, 10593.75, 29718.75;
  g.ki << 230.4, 452.0, 882.8125, 2476.5625;
  g.kd << 17069.0, 32870.0, 41475.0, 110025.0;
  return g;
}

}  // namespace uuvmpc::test
