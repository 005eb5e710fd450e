// Closed-loop MPC: a 1 m depth step of the Jiao-long vehicle on the nonlinear plant (thrust
// saturation, thruster lag), 60 s. Checks that the final depth is within 2 cm of the target.
//
//   closed_loop_mpc [vehicle.toml]     (default: the installed vehicles/jiaolong.toml)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include <uuvmpc/uuvmpc.hpp>

int main(int argc, char** argv) try {
  const std::string vehicle_file =
      argc > 1 ? argv[1] : std::string(UUVMPC_EXAMPLES_DATA_DIR) + "/vehicles/jiaolong.toml";
  // One model, shared by the controller and the plant (neither can outlive it by mistake).
  const auto model = std::make_shared<const uuvmpc::VehicleModel>(uuvmpc::io::load_vehicle(vehicle_file));
  const double Ts = 0.5;  // s, the sample time: the controller's only copy of it

  uuvmpc::MpcSettings settings;  // the defaults: Np = 40, Nc = 5, tuned Q and R
  uuvmpc::MpcController mpc(model, Ts, settings);
  const uuvmpc::Vec8 x0 = uuvmpc::Vec8::Zero();  // at rest at zeta = 0 ...
  mpc.reset(x0, uuvmpc::Vec4::Zero());
  uuvmpc::PlantSettings plant_settings;
  plant_settings.free_surface = false;  // ... a depth in open water: no sea surface at zeta = 0
  uuvmpc::Plant plant(model, plant_settings, x0);

  const double target = 1.0;  // m (zeta is positive down)
  uuvmpc::ReferenceSchedule reference;  // [xi eta zeta psi]: hold position and heading, dive 1 m
  reference.steps.push_back({0.0, uuvmpc::Vec4(0.0, 0.0, target, 0.0)});
  const uuvmpc::ClosedLoopResult result = uuvmpc::run_closed_loop(plant, mpc, reference, 60.0);

  const uuvmpc::LoggedSample& last = result.samples.back();
  const double depth = last.x(uuvmpc::kZeta);
  double peak_tz = 0.0;
  for (const uuvmpc::LoggedSample& s : result.samples) peak_tz = std::max(peak_tz, std::abs(s.thrust(uuvmpc::kHeave)));
  std::printf("vehicle:      %s\n", model->vehicle().name.c_str());
  std::printf("final depth:  %.4f m at t = %.1f s (target %.2f m)\n", depth, last.t, target);
  std::printf("peak |Tz|:    %.0f N (limit %.0f N)\n", peak_tz, model->vehicle().thrusters.max(uuvmpc::kHeave));
  std::printf("steps ok:     %d of %zu\n", result.count(uuvmpc::StepStatus::kOk), result.samples.size() - 1);
  if (std::abs(depth - target) > 0.02) {
    std::fprintf(stderr, "FAILED: final depth %.4f m is not within 2 cm of %.2f m\n", depth, target);
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 2;
}
