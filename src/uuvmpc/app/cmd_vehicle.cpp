// `uuvmpc vehicle FILE`: a vehicle file's resolved parameters, and with --attainable the slices
// of its thruster layout's attainable wrench set.
#include <memory>
#include <string>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/io/attainable_output.hpp"
#include "uuvmpc/io/vehicle_file.hpp"

namespace uuvmpc::app {
namespace {

/// `vehicle FILE --attainable --out DIR`: the attainable-set slices of the [[thruster]] layout.
void run_attainable(const std::string& vehicle_file, const std::string& out_dir, int directions) {
  const Vehicle v = io::load_vehicle(vehicle_file);
  if (v.thruster_layout.empty()) {
    throw UsageError(fmt::format("{}: has no [[thruster]] entries (only the per-DOF box): no attainable set to draw",
                                 vehicle_file));
  }
  const io::AttainableOutput out = io::write_attainable_set(v, out_dir, directions);
  fmt::print("{}\n", out.summary.dump(2));
  if (!out.figures) fmt::print(stderr, "note: gnuplot not found or failed: figures skipped (CSV written)\n");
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

}  // namespace uuvmpc::app
