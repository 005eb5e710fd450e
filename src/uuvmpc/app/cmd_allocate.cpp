// `uuvmpc allocate`: one wrench -> thrusts of the vehicle's [[thruster]] layout.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/control/thrust_allocation.hpp"
#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/io/vehicle_file.hpp"

namespace uuvmpc::app {
namespace {

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    out.push_back(text.substr(pos, comma - pos));
    pos = comma + 1;
  }
  return out;
}

nlohmann::json wrench_json(const ThrustAllocator& a, const Eigen::VectorXd& w) {
  nlohmann::json j = nlohmann::json::object();
  for (Eigen::Index r = 0; r < a.num_rows(); ++r) j[kWrenchNames[a.rows()[static_cast<std::size_t>(r)]]] = w[r];
  return j;
}

nlohmann::json thrust_json(const ThrustAllocator& a, const Eigen::VectorXd& f) {
  nlohmann::json j = nlohmann::json::object();
  for (Eigen::Index i = 0; i < a.num_thrusters(); ++i) j[a.layout().thrusters[static_cast<std::size_t>(i)].name] = f[i];
  return j;
}

}  // namespace

void add_allocate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "allocate", "Allocate a wrench to the vehicle's thrusters (constrained QP; priorities when unreachable)");
  struct Options {
    std::string vehicle, wrench, failed, previous;
    double dt = 0.0;
    bool compare = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--vehicle", o->vehicle, "vehicle file with [[thruster]] entries")->required();
  cmd->add_option("--wrench", o->wrench,
                  "X,Y,Z,N (N, N m; the 4-DOF rows) or X,Y,Z,K,M,N (all six rows)")->required();
  cmd->add_option("--failed", o->failed, "thrusters that have failed (names, comma-separated): commanded 0");
  cmd->add_option("--previous", o->previous,
                  "previous thrusts f1,...,fn (N, file order): with --dt, each thrust stays within f_prev +- rate dt");
  cmd->add_option("--dt", o->dt, "time since --previous, s (> 0)");
  cmd->add_flag("--compare", o->compare, "also show pseudo-inverse + clipping (common practice) on the same wrench");
  cmd->callback([o] {
    const std::size_t count = std::count(o->wrench.begin(), o->wrench.end(), ',') + 1;
    if (count != 4 && count != 6) {
      throw UsageError(fmt::format("--wrench: expected 4 (X,Y,Z,N) or 6 (X,Y,Z,K,M,N) comma-separated numbers, got {}",
                                   count));
    }
    const auto w = parse_numbers(o->wrench, count, "--wrench");
    const Vehicle v = io::load_vehicle(o->vehicle);
    if (v.thruster_layout.empty()) {
      throw UsageError(fmt::format("{}: has no [[thruster]] entries (only the per-DOF box); allocate needs a layout",
                                   o->vehicle));
    }
    const std::vector<int> rows = count == 4 ? std::vector<int>(kAllocationRows4Dof.begin(), kAllocationRows4Dof.end())
                                             : std::vector<int>{0, 1, 2, 3, 4, 5};
    ThrustAllocator allocator(v.thruster_layout, rows);
    std::vector<std::string> failed;
    if (!o->failed.empty()) {
      const auto names = v.thruster_layout.names();
      for (const std::string& name : split_names(o->failed)) {
        const auto i = v.thruster_layout.index(name);
        if (!i) {
          const auto near = nearest_name(name, names);
          throw UsageError(fmt::format("--failed: no thruster '{}' in {}{} (thrusters: {})", name, o->vehicle,
                                       near ? fmt::format(" (did you mean '{}'?)", *near) : std::string(),
                                       fmt::join(names, ", ")));
        }
        allocator.set_efficiency(*i, 0.0);
        failed.push_back(name);
      }
    }
    if (!o->previous.empty()) {
      const auto prev = parse_numbers(o->previous, static_cast<std::size_t>(allocator.num_thrusters()),
                                      fmt::format("--previous ({} thrusters)", allocator.num_thrusters()));
      if (!std::isfinite(o->dt) || o->dt <= 0.0) throw UsageError("--dt: must be > 0 s (required with --previous)");
      (void)allocator.set_previous(Eigen::Map<const Eigen::VectorXd>(prev.data(), static_cast<Eigen::Index>(prev.size())),
                                   o->dt);
    } else if (o->dt != 0.0) {
      throw UsageError("--dt: needs --previous");
    }
    const Eigen::VectorXd tau = Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
    const AllocationStatus status = allocator.allocate(tau);
    if (status == AllocationStatus::kFailed) {
      throw std::runtime_error("allocation QP failed");  // a bug: reported as internal error (exit 1)
    }
    nlohmann::json j;
    j["vehicle"] = v.name;
    j["wrench"] = wrench_json(allocator, tau);
    j["thrust"] = thrust_json(allocator, allocator.thrust());
    j["achieved"] = wrench_json(allocator, allocator.achieved());
    j["error"] = wrench_json(allocator, allocator.error());
    j["status"] = to_string(status);
    j["failed"] = failed;
    j["bounds"] = {{"lower", thrust_json(allocator, allocator.lower())}, {"upper", thrust_json(allocator, allocator.upper())}};
    nlohmann::json rpm = nlohmann::json::object();
    for (Eigen::Index i = 0; i < allocator.num_thrusters(); ++i) {
      const Thruster& t = v.thruster_layout.thrusters[static_cast<std::size_t>(i)];
      if (t.has_curve()) rpm[t.name] = t.rpm_for(allocator.thrust()[i]);
    }
    if (!rpm.empty()) j["rpm"] = rpm;
    if (o->compare) {
      const Eigen::VectorXd f = pseudo_inverse_clipped(allocator, tau);
      const Eigen::VectorXd achieved = allocator.matrix() * f;
      j["pseudo_inverse_clipped"] = {{"thrust", thrust_json(allocator, f)},
                                     {"achieved", wrench_json(allocator, achieved)},
                                     {"error", wrench_json(allocator, tau - achieved)}};
    }
    j["priority"] = "heave, roll, pitch, yaw before surge, sway (levels 1 and 2) when the wrench is not attainable";
    fmt::print("{}\n", j.dump(2));
  });
}

}  // namespace uuvmpc::app
