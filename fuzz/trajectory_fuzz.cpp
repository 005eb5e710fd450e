// libFuzzer target: a reference trajectory file (`[reference] trajectory = "file.csv"`, columns
// t,xi,eta,zeta,psi_deg) as `uuvmpc run` reads it through a fixed depth scenario, then the
// reference evaluated across and beyond its time span. Accepts success and bad-input errors only
// (fuzz_common.hpp); a non-finite reference from an accepted file is a bug, too.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_common.hpp"
#include "uuvmpc/io/scenario_file.hpp"

namespace {
constexpr const char* kScenario = R"(name = "trajectory-fuzz"
vehicle = "vehicle.toml"
duration = 60.0
sample_time = 0.5
[reference]
trajectory = "reference.csv"
)";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace uuvmpc;
  fuzz::write_source_vehicle();
  (void)fuzz::write_scratch("reference.csv", std::string_view(reinterpret_cast<const char*>(data), size));
  static const std::string path = fuzz::write_scratch("scenario.toml", kScenario);
  fuzz::run_guarded("trajectory", [&] {
    const Scenario sc = io::load_scenario(path);
    for (double t = -1.0; t <= sc.duration + 1.0; t += 0.25) {
      if (!sc.reference.at(t).allFinite()) {
        std::fprintf(stderr, "fuzz trajectory: non-finite reference at t = %g\n", t);
        std::abort();
      }
    }
  });
  return 0;
}
