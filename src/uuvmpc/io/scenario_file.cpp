#include "uuvmpc/io/scenario_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/vehicle_file.hpp"

namespace uuvmpc::io {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// [xi eta zeta psi_deg] -> SI with radians.
Vec4 pose_from_file(Vec4 v) {
  v[3] *= kDeg;
  return v;
}

void read_mpc(TableReader& t, MpcSettings& s) {
  s.Np = t.integer_or("Np", s.Np, 1, 400);
  s.Nc = t.integer_or("Nc", s.Nc, 1, 50);
  if (s.Nc > s.Np) t.fail("Nc", fmt::format("must be <= Np = {}", s.Np));
  s.Q = t.vec4_or("Q", s.Q, Range::non_negative());
  if (s.Q.maxCoeff() <= 0.0) t.fail("Q", "at least one output weight must be > 0");
  s.R = t.vec4_or("R", s.R, Range::positive());
  s.thrust_margin = t.number_or("thrust_margin", s.thrust_margin, {0.0, 1.0, true, false});
  s.rate_limit = t.vec4_or("rate_limit", s.rate_limit, Range::non_negative());
  s.rate_full_range_s = t.number_or("rate_full_range_s", s.rate_full_range_s, Range::positive());
  const std::string solver = t.choice_or("solver", s.solver == QpSolverChoice::kHildreth ? "hildreth" : "active-set",
                                         {"hildreth", "active-set"});
  s.solver = solver == "hildreth" ? QpSolverChoice::kHildreth : QpSolverChoice::kActiveSet;
  const std::string rule = t.choice_or("hildreth_rule", "kkt", {"kkt", "textbook"});
  if (rule == "textbook") s.hildreth = qp::HildrethSettings::textbook();
  s.hildreth.max_sweeps = t.integer_or("hildreth_max_sweeps", s.hildreth.max_sweeps, 1, 1000000);
  const std::string policy = t.choice_or("on_unconverged", "fallback", {"fallback", "apply", "hold"});
  s.on_unconverged = policy == "fallback" ? UnconvergedPolicy::kFallbackExact
                     : policy == "apply"  ? UnconvergedPolicy::kApply
                                          : UnconvergedPolicy::kHold;
  const std::string lin = t.choice_or("linearisation", "time-variant", {"time-variant", "fixed"});
  s.linearisation = lin == "fixed" ? Linearisation::kFixed : Linearisation::kTimeVariant;
  if (auto ob = t.table_if("observer")) {
    s.observer.measurement_weight = ob->vec4_or("measurement_weight", s.observer.measurement_weight, Range::positive());
    if (ob->has("process_weight")) {
      const auto w = ob->numbers("process_weight", Range::positive(), 8);
      if (w.size() != 8) ob->fail("process_weight", "must be an array of 8 numbers > 0");
      s.observer.process_weight = Eigen::Map<const Vec8>(w.data());
    }
    const std::string g = ob->choice_or("gain_update", "riccati-step", {"riccati-step", "steady-state"});
    s.observer.gain_update = g == "steady-state" ? GainUpdate::kSteadyState : GainUpdate::kRiccatiStep;
    ob->finish();
  }
  t.finish();
}

void read_pid(TableReader& t, PidSettings& s) {
  s.gains.kp = t.vec4_or("kp", s.gains.kp, Range::non_negative());
  s.gains.ki = t.vec4_or("ki", s.gains.ki, Range::non_negative());
  s.gains.kd = t.vec4_or("kd", s.gains.kd, Range::non_negative());
  s.derivative_filter_time = t.vec4_or("derivative_filter_time", s.derivative_filter_time, Range::non_negative());
  s.reference_filter_time = t.vec4_or("reference_filter_time", s.reference_filter_time, Range::non_negative());
  s.tracking_time = t.vec4_or("tracking_time", s.tracking_time, Range::positive());
}

}  // namespace

Scenario load_scenario(const std::string& path) {
  const toml::table root_table = parse_toml_file(path);
  TableReader root(root_table, path, "");
  Scenario sc;
  sc.file = path;
  sc.name = root.string("name");
  sc.description = root.string_or("description", "");
  const std::string vehicle = root.string("vehicle");
  const auto dir = std::filesystem::path(path).parent_path();
  sc.vehicle_file = (std::filesystem::path(vehicle).is_absolute() ? std::filesystem::path(vehicle) : dir / vehicle)
                        .lexically_normal()
                        .string();
  try {
    sc.vehicle = load_vehicle(sc.vehicle_file);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: key 'vehicle': {}", path, e.what()));
  }
  sc.duration = root.number("duration", {0.0, 1e6, true, false});
  sc.sample_time = root.number_or("sample_time", sc.sample_time, {0.0, 60.0, true, false});
  if (sc.sample_time > sc.duration) root.fail("sample_time", "must not exceed duration");
  sc.controller = root.choice_or("controller", "mpc", kControllerNames);

  if (auto t = root.table_if("initial")) {
    sc.initial_state.tail<4>() = pose_from_file(t->vec4_or("position", Vec4::Zero(), Range::any()));
    Vec4 vel = t->vec4_or("velocity", Vec4::Zero(), Range::any());
    vel[3] *= kDeg;
    sc.initial_state.head<4>() = vel;
    t->finish();
  }
  {
    auto t = root.table("reference");
    sc.reference.initial = t.has("initial") ? pose_from_file(t.vec4("initial", Range::any()))
                                            : Vec4(sc.initial_state.tail<4>());
    double last = -1.0;
    for (TableReader& st : t.tables("step")) {
      ReferenceSchedule::Step step;
      step.time = st.number("time", {0.0, sc.duration, false, false});
      if (step.time < last) st.fail("time", "steps must be in time order");
      last = step.time;
      step.value = pose_from_file(st.vec4("value", Range::any()));
      sc.reference.steps.push_back(step);
      st.finish();
    }
    t.finish();
  }
  if (auto t = root.table_if("plant")) {
    sc.plant.dt = t->number_or("dt", sc.plant.dt, {0.0, 1.0, true, false});
    sc.plant.thruster_lag = t->boolean_or("thruster_lag", true);
    sc.plant.saturate = t->boolean_or("saturate", true);
    t->finish();
  }
  if (sc.plant.dt > sc.sample_time) root.fail("plant.dt", "must not exceed sample_time");
  if (auto t = root.table_if("disturbance")) {
    const Vec4 zero = Vec4::Zero();
    auto vec3 = [&](const char* key, const Current& fallback) -> Current {
      if (!t->has(key)) return fallback;
      const auto v = t->numbers(key, Range::any(), 3);
      if (v.size() != 3) t->fail(key, "must be an array of 3 numbers (earth-frame m/s)");
      return Current(v[0], v[1], v[2]);
    };
    sc.plant.current.before = vec3("current", Current::Zero());
    sc.plant.current.after = vec3("current_after", sc.plant.current.before);
    sc.plant.current.step_time = t->number_or("current_step_time", std::numeric_limits<double>::infinity(),
                                              Range::non_negative());
    if (t->has("current_after") && !t->has("current_step_time")) t->fail("current_step_time", "is required with current_after");
    Vec4 noise = t->vec4_or("noise_std", zero, Range::non_negative());
    noise[3] *= kDeg;
    sc.plant.noise_std = noise;
    sc.plant.seed = static_cast<std::uint64_t>(t->integer_or("seed", 1, 0, 2147483647));
    if (auto f = t->table_if("fault")) {
      const std::string dof = f->choice_or("dof", "heave", {"surge", "sway", "heave", "yaw"});
      sc.plant.fault.dof = dof == "surge" ? 0 : dof == "sway" ? 1 : dof == "heave" ? 2 : 3;
      sc.plant.fault.time = f->number("time", Range::non_negative());
      sc.plant.fault.efficiency = f->number("efficiency", Range::closed(0.0, 1.0));
      f->finish();
    }
    t->finish();
  }
  if (auto t = root.table_if("metrics")) {
    if (t->has("outputs")) {
      const std::vector<std::string> allowed(std::begin(kOutputNames), std::end(kOutputNames));
      for (const std::string& o : t->strings("outputs", allowed)) {
        sc.evaluated_outputs.push_back(
            static_cast<int>(std::find(allowed.begin(), allowed.end(), o) - allowed.begin()));
      }
    }
    if (t->has("final_window")) sc.final_window_s = t->number("final_window", {0.0, sc.duration, true, false});
    t->finish();
  }
  if (sc.evaluated_outputs.empty()) {
    const Vec4 last = sc.reference.at(sc.duration);
    for (int i = 0; i < 4; ++i) {
      if (std::abs(last[i] - sc.reference.initial[i]) > 0.0 || std::abs(last[i] - sc.initial_state[4 + i]) > 0.0) {
        sc.evaluated_outputs.push_back(i);
      }
    }
  }
  sc.mpc.Ts = sc.sample_time;
  if (auto t = root.table_if("mpc")) read_mpc(*t, sc.mpc);
  if (auto t = root.table_if("pid")) {
    read_pid(*t, sc.pid);
    t->finish();
  }
  sc.fuzzy_pid.pid = sc.pid;
  if (auto t = root.table_if("fuzzy_pid")) {
    if (auto base = t->table_if("pid")) {
      read_pid(*base, sc.fuzzy_pid.pid);
      base->finish();
    }
    FuzzyPidSettings& f = sc.fuzzy_pid;
    f.error_scale = t->vec4_or("error_scale", f.error_scale, Range::positive());
    f.error_rate_scale = t->vec4_or("error_rate_scale", f.error_rate_scale, Range::positive());
    f.kp_scale_fraction = t->number_or("kp_scale_fraction", f.kp_scale_fraction, Range::closed(0, 1));
    f.ki_scale_fraction = t->number_or("ki_scale_fraction", f.ki_scale_fraction, Range::closed(0, 1));
    f.kd_scale_fraction = t->number_or("kd_scale_fraction", f.kd_scale_fraction, Range::closed(0, 1));
    const std::string c = t->choice_or("conjunction", "min", {"min", "product"});
    f.conjunction = c == "min" ? FuzzyAnd::kMin : FuzzyAnd::kProduct;
    t->finish();
  }
  if (auto t = root.table_if("lqr")) {
    LqrSettings& l = sc.lqr;
    if (t->has("state_weight")) {
      const auto w = t->numbers("state_weight", Range::non_negative(), 8);
      if (w.size() != 8) t->fail("state_weight", "must be an array of 8 numbers >= 0");
      l.state_weight = Eigen::Map<const Vec8>(w.data());
    }
    l.integral_weight = t->vec4_or("integral_weight", l.integral_weight, Range::positive());
    l.input_weight = t->vec4_or("input_weight", l.input_weight, Range::positive());
    t->finish();
  }
  root.finish();
  return sc;
}

std::unique_ptr<Controller> make_controller(const std::string& name, const Scenario& sc, const VehicleModel& model) {
  std::unique_ptr<Controller> c;
  try {
    if (name == "mpc") {
      c = std::make_unique<MpcController>(model, sc.mpc);
    } else if (name == "pid") {
      c = std::make_unique<PidController>(model.vehicle(), sc.sample_time, sc.pid);
    } else if (name == "fuzzy-pid") {
      c = std::make_unique<FuzzyPidController>(model.vehicle(), sc.sample_time, sc.fuzzy_pid);
    } else if (name == "lqr") {
      c = std::make_unique<LqrController>(model, sc.sample_time, sc.lqr);
    } else {
      throw ConfigError(fmt::format("unknown controller '{}' (allowed: {})", name, fmt::join(kControllerNames, ", ")));
    }
    c->reset(sc.initial_state, Vec4::Zero());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{}: controller '{}': {}", sc.file, name, e.what()));
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const ConfigError*>(&e)) throw;
    throw ConfigError(fmt::format("{}: controller '{}': {}", sc.file, name, e.what()));
  }
  return c;
}

}  // namespace uuvmpc::io
