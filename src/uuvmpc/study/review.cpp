#include "uuvmpc/study/review.hpp"

#include <cmath>
#include <complex>
#include <memory>

#include <fmt/format.h>

#include "uuvmpc/control/default_tuning.hpp"
#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/control/thruster_mpc.hpp"
#include "uuvmpc/study/controller_factory.hpp"

namespace uuvmpc {

namespace {

constexpr const char* kDofNames[4] = {"surge", "sway", "heave", "yaw"};

/// Thresholds of the plain-word warnings (docs/estimation.md, "uuvmpc review").
constexpr double kNoiseWarnFraction = 0.10;   ///< thrust noise std over the DOF's range
constexpr double kSlowPole = 0.999;           ///< |z| of a pole that takes thousands of samples
constexpr double kGainMarginDb = 6.0;
constexpr double kPhaseMarginDeg = 30.0;
constexpr double kConditionWarn = 1e8;
constexpr double kWeightDropWarn = 100.0;     ///< the noise budget lowered a weight by more

/// The pose the scenario holds the vehicle at: its reference at the end (the initial pose on a
/// waypoint path), at rest.
Vec8 operating_point(const Scenario& sc) {
  Vec8 x = Vec8::Zero();
  x.tail<4>() = sc.reference.has_waypoints() ? Vec4(sc.initial_state.tail<4>()) : sc.reference.at(sc.duration);
  return x;
}

void mpc_part(const IncrementalMpc& core, const VehicleModel& model, const Scenario& sc, const Vec8& x,
              ReviewResult& r) {
  // The controller as built (its Q after the noise budget), at x.
  const IncrementalMpc& probe = core;
  const ActuatedModel prediction = discretise_actuated(model, x, sc.sample_time, probe.models_lag());
  const LinearLoop L = mpc_loop(probe, prediction, loop_plant(model, x, sc.sample_time), x, *probe.settings().Q);
  r.loop = analyse_loop(L, sc.sample_time, true);
  r.sensors = L.noise_names;
  r.hessian_condition = L.hessian_condition;
  const MpcSettings& ps = probe.settings();
  // With the thrust ramp the MPC's rate limit allows (the rule the default horizon follows).
  r.braking_time_s = braking_times(model, mpc_thrust_rate(model.vehicle().thrusters, ps.rate_limit, ps.rate_full_range_s));
  r.horizon_samples = probe.settings().Np;
  r.horizon_s = probe.settings().Np * sc.sample_time;
  r.output_weight = *probe.settings().Q;
  r.rule_output_weight = *sc.mpc.resolved(model, sc.sample_time).Q;
  r.noise_budget = sc.mpc.Q ? 0.0 : probe.settings().noise_budget;
  r.reference_time_s = ps.reference_time.value_or(Vec4::Zero());
  r.preview_time_s = ps.preview ? ps.preview_time.value_or(Vec4::Constant(r.horizon_s)) : Vec4::Zero();
}

void add_warnings(ReviewResult& r) {
  auto& w = r.warnings;
  const LoopAnalysis& a = r.loop;
  if (!a.stable) {
    w.push_back(fmt::format("the closed loop of controller and estimator is unstable at the operating point "
                            "(largest pole |z| = {:.4f}): the vehicle will not hold it",
                            a.max_pole_magnitude));
    return;
  }
  if (a.max_pole_magnitude > kSlowPole) {
    w.push_back(fmt::format("a closed-loop pole at |z| = {:.5f}: disturbances die out over about {:.0f} samples; "
                            "the loop is barely stable there",
                            a.max_pole_magnitude, -1.0 / std::log(a.max_pole_magnitude)));
  }
  for (int i = 0; i < 4; ++i) {
    const double f = a.thrust_std[i] / r.thrust_range[i];
    if (f > kNoiseWarnFraction) {
      w.push_back(fmt::format("the sensor noise makes {} ({}) vary by {:.3g} {} (1 sigma, {:.0f} % of its range): "
                              "expect chatter and the thruster at its limits; the MPC's default Q follows the declared "
                              "noise (mpc.noise_budget), so check [sensors] or lower the weights",
                              kThrustNames[i], kDofNames[i], a.thrust_std[i], i == kYaw ? "N m" : "N", 100.0 * f));
    }
    const LoopMargins& m = a.margins[static_cast<std::size_t>(i)];
    if (m.gain_margin_db < kGainMarginDb) {
      w.push_back(fmt::format("small gain margin in {}: {:.1f} dB (below {:g} dB): a plant that responds that much "
                              "more strongly (lighter, less damped) oscillates",
                              kDofNames[i], m.gain_margin_db, kGainMarginDb));
    }
    if (m.phase_margin_deg < kPhaseMarginDeg) {
      w.push_back(fmt::format("small phase margin in {}: {:.0f} deg (below {:g} deg); the loop tolerates {:.2f} s of "
                              "extra delay (thruster lag, a late sensor)",
                              kDofNames[i], m.phase_margin_deg, kPhaseMarginDeg, m.delay_margin_s));
    }
  }
  if (std::isfinite(r.hessian_condition) && r.hessian_condition > kConditionWarn) {
    w.push_back(fmt::format("the QP's Hessian has condition number {:.2g}: Q and R span too many orders of "
                            "magnitude for Hildreth's iterations; rescale them",
                            r.hessian_condition));
  }
  if (r.horizon_samples > 0) {
    for (int i = 0; i < 4; ++i) {
      if (r.horizon_s < r.braking_time_s[i]) {
        w.push_back(fmt::format("the horizon Np Ts = {:g} s is shorter than the {} braking time ({:.1f} s): the plan "
                                "cannot see the vehicle stop; raise mpc.Np (0 takes it from the braking time)",
                                r.horizon_s, kDofNames[i], r.braking_time_s[i]));
      }
    }
    for (int i = 0; i < 4; ++i) {
      const double allowed = r.noise_budget * r.thrust_limit[i];
      if (r.noise_budget > 0.0 && r.loop.command_std[i] > 1.01 * allowed) {
        w.push_back(fmt::format("the noise budget ({:g} % of the limit) is not met on {}: its command varies by {:.3g} "
                                "{} at the lowest weight the loop allows; better sensors (or a DVL) would help",
                                100.0 * r.noise_budget, kThrustNames[i], r.loop.command_std[i],
                                i == kYaw ? "N m" : "N"));
      }
      if (r.noise_budget > 0.0 && r.output_weight[i] * kWeightDropWarn < r.rule_output_weight[i]) {
        w.push_back(fmt::format("the noise budget lowered the weight on {} by {:.0f}x to keep its thrust noise within "
                                "{:g} % of the limit: the sensors limit how tightly {} can be held",
                                kOutputNames[i], r.rule_output_weight[i] / r.output_weight[i], 100.0 * r.noise_budget,
                                kOutputNames[i]));
      }
    }
  }
}

}  // namespace

ReviewResult review_controller(const Scenario& sc, const std::string& name) {
  if (name == "pid" || name == "fuzzy-pid") {
    throw SettingError("controller", fmt::format("review looks at a model-based controller and its estimator; \"{}\" "
                                                 "has neither (use \"mpc\" or \"lqr\")",
                                                 name));
  }
  const auto model = std::make_shared<const VehicleModel>(sc.vehicle);
  const std::unique_ptr<Controller> c = make_controller(name, sc, model);
  ReviewResult r;
  r.scenario = sc.name;
  r.controller = name;
  r.operating_point = operating_point(sc);
  const ThrusterLimits& lim = sc.vehicle.thrusters;
  r.thrust_range = lim.max - lim.min;
  r.thrust_limit = lim.smaller();
  r.braking_time_s = braking_times(*model);
  if (const auto* mpc = dynamic_cast<const MpcController*>(c.get())) {
    mpc_part(mpc->core(), *model, sc, r.operating_point, r);
  } else if (const auto* tmpc = dynamic_cast<const ThrusterMpcController*>(c.get())) {
    mpc_part(tmpc->core(), tmpc->model(), sc, r.operating_point, r);
  } else if (const auto* lqr = dynamic_cast<const LqrController*>(c.get())) {
    const LinearLoop L = lqr_loop(*lqr, r.operating_point);
    r.loop = analyse_loop(L, sc.sample_time, true);
    r.sensors = L.noise_names;
  }
  add_warnings(r);
  return r;
}

}  // namespace uuvmpc
