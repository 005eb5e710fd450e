#include "uuvmpc/study/closed_loop.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <optional>

#include "uuvmpc/study/guidance.hpp"

#include <fmt/format.h>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/sim/sensor_fault.hpp"

namespace uuvmpc {

void check_run_size(double duration, double Ts, double dt) {
  const double samples = duration / Ts;
  if (!(samples <= kMaxLoggedSamples)) {
    throw SettingError("duration", fmt::format("duration / sample_time = {:g} / {:g} s = {:.3g} samples: at most {:g} "
                                               "logged samples per run (about 0.4 kB each); shorten duration or "
                                               "raise sample_time",
                                               duration, Ts, samples, kMaxLoggedSamples));
  }
  const double steps = duration / dt;
  if (!(steps <= kMaxPlantSteps)) {
    throw SettingError("duration", fmt::format("duration / plant.dt = {:g} / {:g} s = {:.3g} plant steps: at most {:g} "
                                               "per run; shorten duration or raise plant.dt",
                                               duration, dt, steps, kMaxPlantSteps));
  }
}

ClosedLoopResult run_closed_loop(Plant& plant, Controller& controller, const ReferenceSchedule& reference,
                                 double duration, const ClosedLoopOptions& options) {
  using Clock = std::chrono::steady_clock;
  ClosedLoopResult out;
  const double Ts = controller.sample_time();
  check_run_size(duration, Ts, plant.settings().dt);
  const auto n = static_cast<long>(std::floor(duration / Ts + 1e-9));
  out.samples.reserve(static_cast<std::size_t>(n) + 1);
  SensorFaultInjector faults(plant.settings().disturbance.sensor_faults);
  Vec4 command = plant.delivered_thrust();
  std::optional<LosGuidance> guidance;
  if (reference.has_waypoints()) guidance.emplace(reference);
  const int np = reference.known_ahead() ? std::max(0, controller.preview_samples()) : 0;
  ReferencePreview preview(4, np);
  double solve_sum = 0.0, step_sum = 0.0;
  long steps_done = n;
  Vec4 guidance_y = plant.state().tail<4>();
  for (long k = 0; k < n; ++k) {
    const double t = plant.time();
    Measurement m = plant.measure();
    const std::uint8_t faulted = faults.apply(m);
    if (faulted != 0) {
      out.sensor_fault_samples++;
      for (int i = 0; i < 4; ++i) out.sensor_fault_samples_by_output[i] += (faulted >> i) & 1;
    }
    // Guidance sees only valid channels (a faulted one keeps its last valid value).
    for (int i = 0; i < 4; ++i) {
      if (m.valid[i] && std::isfinite(m.y[i])) guidance_y[i] = m.y[i];
    }
    const Vec4 r = guidance ? guidance->update(t, guidance_y) : reference.at(t);
    for (int j = 0; j < np; ++j) preview.col(j) = reference.at(t + (j + 1) * Ts);
    const auto t0 = Clock::now();
    const StepResult res = np > 0 ? controller.step(m, r, preview) : controller.step(m, r);
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    if (options.on_sample) options.on_sample(m, res, controller);
    if (usable(res.info.status) && res.command.allFinite()) command = res.command;
    out.status_counts[static_cast<int>(res.info.status)]++;
    solve_sum += res.info.solve_time_s;
    step_sum += wall;
    out.solve_time_max_s = std::max(out.solve_time_max_s, res.info.solve_time_s);
    out.step_time_max_s = std::max(out.step_time_max_s, wall);
    out.samples.push_back({t, plant.state(), plant.delivered_thrust(), command, r, res.info, plant.roll_pitch(), faulted,
                           guidance ? guidance->leg() : -1});
    plant.advance(command, Ts);
    if (plant.failed()) {
      out.plant_failure = PlantFailure{t, fmt::format("{}; the run stopped there", plant.failure_reason())};
      steps_done = k + 1;
      break;
    }
    if (!plant.state().allFinite() || !plant.delivered_thrust().allFinite()) {
      out.plant_failure = PlantFailure{
          t, fmt::format("the plant's state stopped being finite between t = {:g} s and t = {:g} s (the vehicle's "
                         "dynamics are too stiff for the plant's step dt = {:g} s, or a coefficient or the current "
                         "is extreme); the run stopped there",
                         t, t + Ts, plant.settings().dt)};
      steps_done = k + 1;
      break;
    }
    if (options.progress) options.progress(plant.time(), duration);
  }
  if (!out.plant_failure) {
    const Vec4 r_end = guidance ? (out.samples.empty() ? reference.initial : out.samples.back().reference)
                                : reference.at(plant.time());
    LoggedSample last{plant.time(), plant.state(), plant.delivered_thrust(), command, r_end, {},
                      plant.roll_pitch(), 0, guidance ? guidance->leg() : -1};
    out.samples.push_back(last);
  }
  out.plant_substeps_max = plant.max_substeps();
  if (steps_done > 0) {
    out.solve_time_mean_s = solve_sum / static_cast<double>(steps_done);
    out.step_time_mean_s = step_sum / static_cast<double>(steps_done);
  }
  return out;
}

}  // namespace uuvmpc
