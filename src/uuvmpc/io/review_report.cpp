#include "uuvmpc/io/review_report.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/io/report.hpp"

namespace uuvmpc::io {

namespace {
/// A number for JSON: null when not finite (an infinite margin: no crossing).
nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
constexpr const char* kDofKeys[4] = {"surge", "sway", "heave", "yaw"};
}  // namespace

nlohmann::json review_to_json(const ReviewResult& r) {
  using nlohmann::json;
  json j;
  j["scenario"] = r.scenario;
  j["controller"] = r.controller;
  j["operating_point"] = {{"xi", r.operating_point[kXi]},
                          {"eta", r.operating_point[kEta]},
                          {"zeta", r.operating_point[kZeta]},
                          {"psi_deg", r.operating_point[kPsi] * 180.0 / std::numbers::pi}};
  json poles = json::array();
  for (const auto& p : r.loop.poles) poles.push_back({p.real(), p.imag()});
  j["closed_loop"] = {{"max_pole_magnitude", r.loop.max_pole_magnitude}, {"stable", r.loop.stable}, {"poles", poles}};
  json noise = json::object(), frac = json::object(), outs = json::object(), margins = json::object();
  for (int i = 0; i < 4; ++i) {
    noise[kThrustNames[i]] = finite_or_null(r.loop.thrust_std[i]);
    frac[kThrustNames[i]] = finite_or_null(r.loop.thrust_std[i] / r.thrust_range[i]);
    outs[kOutputNames[i]] = finite_or_null(r.loop.output_std[i]);
    const LoopMargins& m = r.loop.margins[static_cast<std::size_t>(i)];
    margins[kDofKeys[i]] = {{"gain_margin_db", finite_or_null(m.gain_margin_db)},
                            {"phase_margin_deg", finite_or_null(m.phase_margin_deg)},
                            {"crossover_rad_s", m.crossover_rad_s},
                            {"delay_margin_s", finite_or_null(m.delay_margin_s)}};
  }
  j["thrust_noise_std"] = noise;
  j["thrust_noise_fraction_of_range"] = frac;
  j["output_noise_std"] = outs;
  j["margins"] = margins;
  j["sensors"] = r.sensors;
  j["units"] = "thrust_noise_std: N (Tx Ty Tz), N m (Mz); output_noise_std: m, rad; range = max - min";
  if (r.horizon_samples > 0) {
    json mpc;
    mpc["hessian_condition"] = finite_or_null(r.hessian_condition);
    mpc["Np"] = r.horizon_samples;
    mpc["horizon_s"] = r.horizon_s;
    mpc["braking_time_s"] = {r.braking_time_s[0], r.braking_time_s[1], r.braking_time_s[2], r.braking_time_s[3]};
    mpc["Q"] = {r.output_weight[0], r.output_weight[1], r.output_weight[2], r.output_weight[3]};
    mpc["Q_rule"] = {r.rule_output_weight[0], r.rule_output_weight[1], r.rule_output_weight[2], r.rule_output_weight[3]};
    mpc["noise_budget"] = r.noise_budget;
    mpc["reference_time_s"] = {r.reference_time_s[0], r.reference_time_s[1], r.reference_time_s[2], r.reference_time_s[3]};
    mpc["preview_time_s"] = {r.preview_time_s[0], r.preview_time_s[1], r.preview_time_s[2], r.preview_time_s[3]};
    j["mpc"] = mpc;
  }
  j["warnings"] = r.warnings;
  return j;
}

std::string format_review(const ReviewResult& r) {
  std::string s = fmt::format("review of {} with {}, linearised at rest at ({:g} m, {:g} m, {:g} m, {:g} deg)\n",
                              r.scenario, r.controller, r.operating_point[kXi], r.operating_point[kEta],
                              r.operating_point[kZeta], r.operating_point[kPsi] * 180.0 / std::numbers::pi);
  s += fmt::format("  closed loop: {} poles, largest |z| = {:.5f} ({})\n", r.loop.poles.size(),
                   r.loop.max_pole_magnitude, r.loop.stable ? "stable" : "UNSTABLE");
  s += "  thrust noise from the declared sensor noise (1 sigma):\n";
  for (int i = 0; i < 4; ++i) {
    s += fmt::format("    {:<3} {:10.4g} {:<4} {:6.2f} % of its range {:g}\n", kThrustNames[i], r.loop.thrust_std[i],
                     i == kYaw ? "N m" : "N", 100.0 * r.loop.thrust_std[i] / r.thrust_range[i], r.thrust_range[i]);
  }
  s += "  output noise (1 sigma): ";
  for (int i = 0; i < 4; ++i) {
    s += fmt::format("{} {:.3g} {}{}", kOutputNames[i], display_value(i, r.loop.output_std[i]), display_unit(i),
                     i < 3 ? ", " : "\n");
  }
  s += "  margins (one loop at a time, at the plant input):\n";
  for (int i = 0; i < 4; ++i) {
    const LoopMargins& m = r.loop.margins[static_cast<std::size_t>(i)];
    s += fmt::format("    {:<6} gain {:>7} dB   phase {:>6} deg at {:.3g} rad/s   delay {:>6} s\n", kDofKeys[i],
                     std::isfinite(m.gain_margin_db) ? fmt::format("{:.1f}", m.gain_margin_db) : "inf",
                     std::isfinite(m.phase_margin_deg) ? fmt::format("{:.0f}", m.phase_margin_deg) : "inf",
                     m.crossover_rad_s,
                     std::isfinite(m.delay_margin_s) ? fmt::format("{:.2f}", m.delay_margin_s) : "inf");
  }
  if (r.horizon_samples > 0) {
    s += fmt::format("  MPC: Np = {} ({:g} s) against braking times {:.1f} / {:.1f} / {:.1f} / {:.1f} s; QP Hessian "
                     "condition number {:.3g}\n",
                     r.horizon_samples, r.horizon_s, r.braking_time_s[0], r.braking_time_s[1], r.braking_time_s[2],
                     r.braking_time_s[3], r.hessian_condition);
    s += fmt::format("  MPC: Q = [{:.4g}, {:.4g}, {:.4g}, {:.4g}]", r.output_weight[0], r.output_weight[1],
                     r.output_weight[2], r.output_weight[3]);
    if (r.noise_budget > 0.0) {
      s += fmt::format(" (the vehicle's rule [{:.4g}, {:.4g}, {:.4g}, {:.4g}] within the noise budget {:g} %)",
                       r.rule_output_weight[0], r.rule_output_weight[1], r.rule_output_weight[2],
                       r.rule_output_weight[3], 100.0 * r.noise_budget);
    }
    s += "\n";
    s += fmt::format("  MPC: reference trajectory {:g} / {:g} / {:g} / {:g} s; preview {:g} / {:g} / {:g} / {:g} s ahead\n",
                     r.reference_time_s[0], r.reference_time_s[1], r.reference_time_s[2], r.reference_time_s[3],
                     r.preview_time_s[0], r.preview_time_s[1], r.preview_time_s[2], r.preview_time_s[3]);
  }
  if (r.warnings.empty()) s += "  no warnings\n";
  for (const std::string& w : r.warnings) s += fmt::format("WARNING: {}\n", w);
  return s;
}


}  // namespace uuvmpc::io
