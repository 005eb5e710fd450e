#pragma once
// A closed loop's log made up in the test (outputs known exactly), scored by evaluate_experiment:
// for tests of the metrics of a run without running one. Header only (tests/io and up, which
// link the io layer).
#include <functional>

#include "support/test_paths.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc::test {

/// scenarios/depth.toml without its reference: zeta evaluated, 100 s, no final window.
inline Scenario synthetic_base() {
  Scenario sc = io::load_scenario(source_path("scenarios/depth.toml"));
  sc.reference = ReferenceSchedule{};
  sc.evaluated_outputs = {2};
  sc.final_window_s.reset();
  sc.duration = 100.0;
  return sc;
}

/// Samples every 0.5 s over [0, 100] with y = f(t), reference from the schedule.
inline ExperimentResult synthetic_run(const Scenario& sc, const std::function<Vec4(double)>& y,
                                      const std::function<Vec4(double)>& command = [](double) { return Vec4::Zero(); }) {
  ExperimentResult r;
  for (int k = 0; k <= 200; ++k) {
    LoggedSample s;
    s.t = 0.5 * k;
    s.x.tail<4>() = y(s.t);
    s.reference = sc.reference.at(s.t);
    s.command = command(s.t);
    s.thrust = s.command;
    r.loop.samples.push_back(s);
  }
  evaluate_experiment(sc, r);
  return r;
}

}  // namespace uuvmpc::test
