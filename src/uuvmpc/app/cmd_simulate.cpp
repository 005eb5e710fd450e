// `uuvmpc simulate`: the open-loop plant under constant commanded thrust.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/sim/plant.hpp"
#include "uuvmpc/study/closed_loop.hpp"

namespace uuvmpc::app {

void add_simulate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Open-loop simulation with constant commanded thrust");
  struct Options {
    std::string vehicle, thrust, state = "0,0,0,0,0,0,0,0", out;
    double duration = 0.0, dt = 0.01, sample = 0.0;
    bool no_lag = false, open_water = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--vehicle", o->vehicle, "vehicle file (TOML)")->required();
  cmd->add_option("--thrust", o->thrust, "commanded Tx,Ty,Tz,Mz (N, N*m); saturated to the vehicle's limits")->required();
  cmd->add_option("--duration", o->duration, "simulated time, s")->required();
  cmd->add_option("--dt", o->dt, "RK4 step of the plant, s")->capture_default_str();
  cmd->add_option("--sample", o->sample, "interval between logged rows, s (default: every step)");
  cmd->add_option("--state", o->state, "initial u,v,w,r,xi,eta,zeta,psi")->capture_default_str();
  cmd->add_flag("--ideal-thrusters", o->no_lag, "no first-order thruster lag");
  cmd->add_flag("--open-water", o->open_water, "no free surface at zeta = 0 (default: a hull above it loses buoyancy)");
  cmd->add_option("--out", o->out, "output directory (gets trajectory.csv)")->required();
  cmd->callback([o] {
    if (!std::isfinite(o->duration) || o->duration <= 0.0) throw UsageError("--duration: must be > 0 s");
    if (!std::isfinite(o->dt) || o->dt <= 0.0) throw UsageError("--dt: time step must be > 0 s");
    if (o->dt > o->duration) throw UsageError("--dt: must not exceed --duration");
    if (!std::isfinite(o->sample) || o->sample < 0.0) throw UsageError("--sample: must be >= 0 s");
    const double sample = o->sample > 0.0 ? std::max(o->sample, o->dt) : o->dt;
    try {
      check_run_size(o->duration, sample, o->dt);  // before any memory is asked for
    } catch (const SettingError& e) {
      throw UsageError(fmt::format("--duration / --sample / --dt: {}", e.problem()));
    }
    const Vec4 tau = parse_vec4(o->thrust, "--thrust");
    const auto xs = parse_numbers(o->state, 8, "--state");
    const auto model = std::make_shared<const VehicleModel>(io::load_vehicle(o->vehicle));
    PlantSettings ps;
    ps.dt = o->dt;
    ps.thruster_lag = !o->no_lag;
    ps.free_surface = !o->open_water;
    try {
      check_integrable(model->vehicle(), ps);
    } catch (const SettingError& e) {
      throw UsageError(fmt::format("--dt: {}", e.problem()));
    }
    Plant plant(model, ps, Eigen::Map<const Vec8>(xs.data()));
    std::vector<io::TrajectorySample> log;
    const auto n = static_cast<long>(std::llround(o->duration / sample));
    log.reserve(static_cast<std::size_t>(n) + 1);
    log.push_back({plant.time(), plant.state(), plant.delivered_thrust(), Vec4::Zero(), plant.roll_pitch()});
    for (long k = 1; k <= n; ++k) {
      plant.advance(tau, k * sample - plant.time());
      log.push_back({plant.time(), plant.state(), plant.delivered_thrust(), Vec4::Zero(), plant.roll_pitch()});
      if (plant.failed()) throw UsageError(fmt::format("{}: {}", o->vehicle, plant.failure_reason()));
      if (!plant.state().allFinite()) {
        throw UsageError(fmt::format("{}: the plant's state stopped being finite at t = {:g} s (the vehicle's "
                                     "dynamics are too stiff for --dt = {:g} s, or a coefficient is extreme)",
                                     o->vehicle, plant.time(), o->dt));
      }
    }
    io::ensure_directory(o->out);
    const std::string path = (std::filesystem::path(o->out) / "trajectory.csv").string();
    io::write_trajectory_csv(path, log, false);
    const Vec8& x = plant.state();
    fmt::print("simulated {:.2f} s of {} at dt = {} s: final u,v,w,r = {:.4f}, {:.4f}, {:.4f}, {:.4f}; "
               "xi,eta,zeta,psi = {:.3f}, {:.3f}, {:.3f}, {:.4f}\nwrote {}\n",
               plant.time(), model->vehicle().name, o->dt, x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], path);
  });
}

}  // namespace uuvmpc::app
