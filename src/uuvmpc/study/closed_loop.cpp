#include "uuvmpc/study/closed_loop.hpp"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <optional>
#include <span>

#include <fmt/ranges.h>

#include "uuvmpc/study/guidance.hpp"

#include <fmt/format.h>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/kinematics.hpp"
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
  double solve_sum = 0.0, step_sum = 0.0, feedback_sum = 0.0;
  std::vector<double> step_times, feedback_times;  // for the medians
  step_times.reserve(static_cast<std::size_t>(n));
  feedback_times.reserve(static_cast<std::size_t>(n));
  // The preparation for the next sample, timed and counted with the sample it prepares.
  double prepare_wall = 0.0;
  const auto prepare_next = [&] {
    if (!options.prepare) return;
    const auto t0 = Clock::now();
    controller.prepare();
    prepare_wall = std::chrono::duration<double>(Clock::now() - t0).count();
  };
  long steps_done = n;
  Vec4 guidance_y = plant.state().tail<4>();

  // Thruster-level actuation: the allocator, the held thrusts and the health the loop has told.
  const ThrusterPlant* thrusters = plant.thruster_plant();
  if (options.actuation.thruster_level() != (thrusters != nullptr)) {
    throw SettingError("actuation.mode", fmt::format("\"{}\" needs a plant built {} thruster-level actuation",
                                                     choice_name(kActuationModeNames, options.actuation.mode),
                                                     thrusters ? "without" : "with"));
  }
  ActuationLog& act = out.actuation;
  std::optional<ThrustAllocator> allocator;
  Eigen::VectorXd thrust_command, health;
  Eigen::Index nt = 0;
  if (thrusters) {
    nt = thrusters->size();
    const ThrusterLayout& layout = thrusters->layout();
    act.mode = options.actuation.mode;
    act.names = layout.names();
    act.lower = layout.lower_limits();
    act.upper = layout.upper_limits();
    act.commanded.reserve((static_cast<std::size_t>(n) + 1) * static_cast<std::size_t>(nt));
    act.delivered.reserve(act.commanded.capacity());
    const ThrusterLayout& alloc_layout = options.allocation_layout.empty() ? layout : options.allocation_layout;
    if (alloc_layout.names() != act.names) {
      throw SettingError("plant.vehicle", fmt::format("the plant's thrusters ({}) must be the controllers' ({}) for "
                                                      "thruster-level actuation",
                                                      fmt::join(act.names, ", "), fmt::join(alloc_layout.names(), ", ")));
    }
    allocator.emplace(alloc_layout, options.actuation.allocation);  // rows X Y Z N
    thrust_command = Eigen::VectorXd::Zero(nt);
    health = Eigen::VectorXd::Ones(nt);
    for (const ThrusterFaultEvent& f : plant.settings().disturbance.thruster_faults) {
      act.faults.push_back({f.name, *layout.index(f.name), f.time, f.efficiency, f.detect_after, std::nullopt});
    }
  }
  auto log_thrusters = [&] {
    act.commanded.insert(act.commanded.end(), thrust_command.data(), thrust_command.data() + nt);
    act.delivered.insert(act.delivered.end(), thrusters->delivered().data(), thrusters->delivered().data() + nt);
  };

  if (options.warm_up && n > 0) {
    // The initial state as a noise-free measurement (plant.measure() would draw the noise),
    // velocities included so that their path is warm too; the schedule's reference (guidance
    // would advance its state).
    Measurement m0;
    m0.t = plant.time();
    m0.y = plant.state().tail<4>();
    m0.nu = plant.state().head<4>();
    m0.measured_velocities = 0x0F;
    for (int j = 0; j < np; ++j) preview.col(j) = reference.at(m0.t + (j + 1) * Ts);
    controller.warm_up(m0, reference.at(m0.t), np > 0 ? &preview : nullptr);
  }
  if (n > 0) prepare_next();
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
    if (thrusters) {
      bool told = false;
      for (ThrusterFaultRecord& f : act.faults) {
        if (f.detected_at || t + 1e-9 < f.time + f.detect_after) continue;
        f.detected_at = t;
        health[f.thruster] = f.efficiency;
        allocator->set_efficiency(f.thruster, f.efficiency);
        told = true;
      }
      if (told) controller.set_thruster_health(std::span<const double>(health.data(), static_cast<std::size_t>(nt)));
    }
    const auto t0 = Clock::now();
    const StepResult res = np > 0 ? controller.step(m, r, preview) : controller.step(m, r);
    const double feedback = std::chrono::duration<double>(Clock::now() - t0).count();
    const double wall = feedback + prepare_wall;
    prepare_wall = 0.0;
    if (options.on_sample) options.on_sample(m, res, controller);
    if (usable(res.info.status) && res.command.allFinite()) command = res.command;
    if (thrusters && usable(res.info.status)) {
      const std::span<const double> own = controller.thruster_command();
      if (!own.empty()) {  // a thruster-level controller: its thrusts as they are
        const Eigen::Map<const Eigen::VectorXd> f(own.data(), static_cast<Eigen::Index>(own.size()));
        if (f.size() == nt && f.allFinite()) thrust_command = f;
      } else if (res.command.allFinite()) {  // a wrench: allocated (rate limit from the held thrusts)
        (void)allocator->set_previous(thrust_command, Ts);
        const AllocationStatus st = allocator->allocate(res.command);
        act.allocation_counts[static_cast<int>(st)]++;
        if (st != AllocationStatus::kFailed) thrust_command = allocator->thrust();
      }
    }
    out.status_counts[static_cast<int>(res.info.status)]++;
    out.relinearisations += res.info.relinearised ? 1 : 0;
    out.priority_held_samples += res.info.held_outputs != 0 ? 1 : 0;
    out.priority_failures += res.info.priority_failed ? 1 : 0;
    solve_sum += res.info.solve_time_s;
    step_sum += wall;
    feedback_sum += feedback;
    step_times.push_back(wall);
    feedback_times.push_back(feedback);
    out.feedback_time_max_s = std::max(out.feedback_time_max_s, feedback);
    out.solve_time_max_s = std::max(out.solve_time_max_s, res.info.solve_time_s);
    out.step_time_max_s = std::max(out.step_time_max_s, wall);
    out.samples.push_back({t, plant.state(), plant.delivered_thrust(), command, r, res.info, plant.roll_pitch(), faulted,
                           guidance ? guidance->leg() : -1});
    if (const Estimator* est = controller.state_estimator()) {
      // z^(k|k), the estimate this sample's command was computed from (the estimator has moved
      // on to k + 1 since).
      Vec8 e = est->previous_estimate().head<8>() - out.samples.back().x;
      e[kPsi] = wrap_angle(e[kPsi]);
      out.samples.back().estimate_error = e;
    }
    if (thrusters) {
      log_thrusters();
      plant.advance_thrusters(thrust_command, Ts);
    } else {
      plant.advance(command, Ts);
    }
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
    // After everything that looks at this sample's controller (on_sample reads its QP).
    if (k + 1 < n) prepare_next();
    if (options.progress) options.progress(plant.time(), duration);
  }
  if (!out.plant_failure) {
    const Vec4 r_end = guidance ? (out.samples.empty() ? reference.initial : out.samples.back().reference)
                                : reference.at(plant.time());
    LoggedSample last{plant.time(), plant.state(), plant.delivered_thrust(), command, r_end, {},
                      plant.roll_pitch(), 0, guidance ? guidance->leg() : -1};
    out.samples.push_back(last);
    if (thrusters) log_thrusters();
  }
  out.plant_substeps_max = plant.max_substeps();
  if (const Estimator* est = controller.state_estimator()) {
    std::array<SensorCounts, kSensorKinds> counts{};
    for (int k = 0; k < kSensorKinds; ++k) counts[static_cast<std::size_t>(k)] = est->counts(static_cast<SensorKind>(k));
    out.estimator_counts = counts;
  }
  if (steps_done > 0) {
    out.solve_time_mean_s = solve_sum / static_cast<double>(steps_done);
    out.step_time_mean_s = step_sum / static_cast<double>(steps_done);
    out.feedback_time_mean_s = feedback_sum / static_cast<double>(steps_done);
    const auto upper_median = [](std::vector<double>& v) {
      const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
      std::nth_element(v.begin(), mid, v.end());
      return *mid;
    };
    out.step_time_median_s = upper_median(step_times);
    out.feedback_time_median_s = upper_median(feedback_times);
  }
  return out;
}

}  // namespace uuvmpc
