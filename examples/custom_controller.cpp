// A controller written outside the library: a PD on depth (heave thrust only), derived from
// uuvmpc::Controller and run through the library's closed loop on the nonlinear plant.
// Checks that it reaches a 1 m depth step within 2 cm in 120 s.
//
//   custom_controller [vehicle.toml]   (default: the installed vehicles/jiaolong.toml)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <string_view>

#include <uuvmpc/uuvmpc.hpp>

namespace {

// Tz = kp (r - zeta) - kd zeta', the rate taken from the measurement (no kick on a reference
// step), clipped to the thruster limits; the other DOFs get no thrust. Like every controller it
// is built from the model, the sample time and its own settings; the base class refuses
// non-finite input and holds the last command when a step fails, so compute() sees finite data.
class DepthPd final : public uuvmpc::Controller {
 public:
  DepthPd(std::shared_ptr<const uuvmpc::VehicleModel> model, double Ts, double kp, double kd)
      : Controller(std::move(model), Ts), kp_(kp), kd_(kd) {}

  [[nodiscard]] std::string_view name() const noexcept override { return "depth-pd"; }

 private:
  uuvmpc::Vec4 on_reset(const uuvmpc::Vec8& x0, const uuvmpc::Vec4& u0) override {
    last_depth_ = x0(uuvmpc::kZeta);
    return u0;
  }
  [[nodiscard]] uuvmpc::StepResult compute(const uuvmpc::Measurement& m, const uuvmpc::Vec4& reference) noexcept override {
    uuvmpc::StepResult result;  // status kOk, command zero
    const double depth = m.y(uuvmpc::kHeave);  // y = [xi eta zeta psi]
    const double rate = (depth - last_depth_) / sample_time();
    last_depth_ = depth;
    const double tz = kp_ * (reference(uuvmpc::kHeave) - depth) - kd_ * rate;
    const uuvmpc::ThrusterLimits& limits = model().vehicle().thrusters;
    result.command(uuvmpc::kHeave) = std::clamp(tz, limits.min(uuvmpc::kHeave), limits.max(uuvmpc::kHeave));
    return result;
  }

  double kp_, kd_;
  double last_depth_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) try {
  const std::string vehicle_file =
      argc > 1 ? argv[1] : std::string(UUVMPC_EXAMPLES_DATA_DIR) + "/vehicles/jiaolong.toml";
  const auto model = std::make_shared<const uuvmpc::VehicleModel>(uuvmpc::io::load_vehicle(vehicle_file));

  // Gains from the heave mass (rigid body + added mass): natural frequency 0.25 rad/s, damping 1.
  const double heave_mass = model->mass_matrix()(uuvmpc::kHeave, uuvmpc::kHeave);
  const double omega = 0.25;
  DepthPd pd(model, 0.5, heave_mass * omega * omega, 2.0 * omega * heave_mass);
  const uuvmpc::Vec8 x0 = uuvmpc::Vec8::Zero();
  pd.reset(x0, uuvmpc::Vec4::Zero());
  uuvmpc::PlantSettings plant_settings;
  plant_settings.free_surface = false;  // zeta = 0 is a depth in open water, not the sea surface
  uuvmpc::Plant plant(model, plant_settings, x0);

  const double target = 1.0;  // m
  uuvmpc::ReferenceSchedule reference;
  reference.steps.push_back({0.0, uuvmpc::Vec4(0.0, 0.0, target, 0.0)});
  const uuvmpc::ClosedLoopResult result = uuvmpc::run_closed_loop(plant, pd, reference, 120.0);

  double max_depth = 0.0;
  for (const uuvmpc::LoggedSample& s : result.samples) max_depth = std::max(max_depth, s.x(uuvmpc::kZeta));
  const double depth = result.samples.back().x(uuvmpc::kZeta);
  std::printf("controller:   %s (kp %.0f N/m, kd %.0f N s/m)\n", std::string(pd.name()).c_str(),
              heave_mass * omega * omega, 2.0 * omega * heave_mass);
  std::printf("final depth:  %.4f m at t = %.1f s (target %.2f m)\n", depth, result.samples.back().t, target);
  std::printf("overshoot:    %.1f %%\n", 100.0 * std::max(0.0, max_depth - target) / target);
  if (std::abs(depth - target) > 0.02) {
    std::fprintf(stderr, "FAILED: final depth %.4f m is not within 2 cm of %.2f m\n", depth, target);
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 2;
}
