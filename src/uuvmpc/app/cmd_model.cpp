// `uuvmpc vehicle`, `uuvmpc model` and `uuvmpc simulate`: the vehicle model and the open-loop plant.
#include <charconv>
#include <cmath>
#include <filesystem>
#include <memory>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/io/output_files.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/model/dynamics.hpp"
#include "uuvmpc/sim/plant.hpp"
#include "uuvmpc/study/closed_loop.hpp"

namespace uuvmpc::app {

std::vector<double> parse_numbers(const std::string& text, std::size_t n, const std::string& what) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    double x = 0.0;
    std::size_t used = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) throw UsageError(fmt::format("{}: '{}' is not a number", what, item));
    if (!std::isfinite(x)) throw UsageError(fmt::format("{}: values must be finite (got '{}')", what, item));
    out.push_back(x);
    pos = comma + 1;
  }
  if (out.size() != n) {
    throw UsageError(fmt::format("{}: expected {} comma-separated numbers, got {}", what, n, out.size()));
  }
  return out;
}

Vec4 parse_vec4(const std::string& text, const std::string& what) {
  const auto v = parse_numbers(text, 4, what);
  return Vec4(v[0], v[1], v[2], v[3]);
}

namespace {

nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < m.cols(); ++k) row.push_back(m(i, k));
    j.push_back(row);
  }
  return j;
}

nlohmann::json vector_json(const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

}  // namespace

void add_vehicle_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("vehicle", "Print a vehicle file's resolved dimensional parameters as JSON");
  auto file = std::make_shared<std::string>();
  auto primed = std::make_shared<bool>(false);
  cmd->add_option("FILE", *file, "vehicle file (TOML), e.g. vehicles/jiaolong.toml")->required();
  cmd->add_flag("--primed", *primed, "also print every coefficient in the paper's primed (nondimensional) form");
  auto attainable = std::make_shared<bool>(false);
  auto out = std::make_shared<std::string>();
  auto directions = std::make_shared<int>(360);
  cmd->add_flag("--attainable", *attainable,
                "draw the X-N, Y-N, Z-N slices of the [[thruster]] layout's attainable wrench set (needs --out)");
  cmd->add_option("--out", *out, "output directory of --attainable (CSV, PNG, attainable.json)");
  cmd->add_option("--directions", *directions, "boundary points per slice of --attainable")
      ->check(CLI::Range(8, 100000))->capture_default_str();
  cmd->callback([file, primed, attainable, out, directions] {
    if (*attainable) {
      if (out->empty()) throw UsageError("--attainable: needs --out DIR");
      run_attainable(*file, *out, *directions);
      return;
    }
    if (!out->empty()) throw UsageError("--out: only with --attainable");
    const Vehicle v = io::load_vehicle(*file);
    fmt::print("{}\n", io::vehicle_to_json(v, *primed).dump(2));
  });
}

void add_model_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("model", "Evaluate the nonlinear model and its quasi-LPV form (eq. 5) at a state");
  struct Options {
    std::string vehicle, state, thrust = "0,0,0,0";
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--vehicle", o->vehicle, "vehicle file (TOML)")->required();
  cmd->add_option("--state", o->state, "u,v,w,r,xi,eta,zeta,psi (m/s, rad/s, m, rad)")->required();
  cmd->add_option("--thrust", o->thrust, "Tx,Ty,Tz,Mz (N, N*m)")->capture_default_str();
  cmd->callback([o] {
    const auto xs = parse_numbers(o->state, 8, "--state");
    const Vec4 tau = parse_vec4(o->thrust, "--thrust");
    const VehicleModel model(io::load_vehicle(o->vehicle));
    const Vec8 x = Eigen::Map<const Vec8>(xs.data());
    LpvModel lpv;
    model.lpv(x, lpv);
    nlohmann::json j;
    j["state"] = vector_json(x);
    j["thrust"] = vector_json(tau);
    j["xdot"] = vector_json(model.derivative(x, tau));
    j["A"] = matrix_json(lpv.A);
    j["B"] = matrix_json(lpv.B);
    j["d"] = vector_json(lpv.d);
    j["note"] = "xdot = A x + B thrust + d (quasi-LPV form of eq. 5, exact; d is the net-buoyancy term)";
    fmt::print("{}\n", j.dump(2));
  });
}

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
