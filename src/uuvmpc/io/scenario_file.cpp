#include "uuvmpc/io/scenario_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <numbers>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/csv.hpp"
#include "uuvmpc/io/vehicle_file.hpp"
#include "uuvmpc/study/closed_loop.hpp"
#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// [xi eta zeta psi_deg] -> SI with radians.
Vec4 pose_from_file(Vec4 v) {
  v[3] *= kDeg;
  return v;
}

/// Applies the dotted-key overrides of load_scenario(path, overrides) to the parsed file.
void apply_overrides(toml::table& root, const toml::table& overrides, const std::string& path) {
  for (auto&& [k, value] : overrides) {
    const std::string key(k.str());
    auto bad = [&](const std::string& what) {
      return ConfigError::about(fmt::format("{}: override '{}': {}", path, key, what), path, key);
    };
    toml::table* t = &root;
    std::string done;
    std::size_t start = 0;
    for (std::size_t dot = key.find('.'); ; dot = key.find('.', start)) {
      const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      if (part.empty()) throw bad("empty key part");
      if (dot == std::string::npos) {
        value.visit([&](const auto& v) { t->insert_or_assign(part, v); });
        break;
      }
      done = join_key(done, part);
      toml::node* n = t->get(part);
      if (n == nullptr) {
        t->insert(part, toml::table{});
        n = t->get(part);
      }
      if (!n->is_table()) throw bad(fmt::format("'{}' is not a table", done));
      t = n->as_table();
      start = dot + 1;
    }
  }
}

/// The `trajectory = "file.csv"` of [reference]: columns t,xi,eta,zeta,psi_deg (a header line
/// naming them is optional; blank lines and '#' comments are skipped), times increasing; errors
/// name the file, line and column.
std::vector<ReferenceSchedule::Point> read_trajectory_csv(const std::string& file, Interpolation interpolation) {
  static const char* names[5] = {"t", "xi", "eta", "zeta", "psi_deg"};
  std::vector<ReferenceSchedule::Point> out;
  for (const CsvRecord& record : parse_csv(read_text_file(file), file, {.comments = true, .trim_fields = true})) {
    const std::vector<std::string>& cells = record.fields;
    const std::size_t line_no = record.line;
    if (out.empty() && !cells[0].empty() && std::isalpha(static_cast<unsigned char>(cells[0][0])) != 0) {  // the header
      for (std::size_t i = 0; i < 5; ++i) {
        if (i >= cells.size() || cells[i] != names[i]) {
          throw ConfigError(fmt::format("{}:{}:{}: the header must be t,xi,eta,zeta,psi_deg", file, line_no, i + 1));
        }
      }
      if (cells.size() != 5) throw ConfigError(fmt::format("{}:{}:6: the header must be t,xi,eta,zeta,psi_deg", file, line_no));
      continue;
    }
    if (cells.size() != 5) {
      throw ConfigError(fmt::format("{}:{}: expected 5 columns t,xi,eta,zeta,psi_deg (got {})", file, line_no, cells.size()));
    }
    double v[5];
    for (int i = 0; i < 5; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(cells[i].c_str(), &end);
      if (cells[i].empty() || end == nullptr || *end != '\0' || !std::isfinite(v[i])) {
        throw ConfigError(fmt::format("{}:{}:{}: column '{}': '{}' is not a finite number", file, line_no, i + 1, names[i],
                                      cells[i]));
      }
    }
    if (v[0] < 0.0 || (!out.empty() && !(v[0] > out.back().time))) {
      throw ConfigError(fmt::format("{}:{}:1: column 't': times must be >= 0 and increase (got {:g})", file, line_no, v[0]));
    }
    ReferenceSchedule::Point p;
    p.time = v[0];
    p.value = pose_from_file(Vec4(v[1], v[2], v[3], v[4]));
    p.interpolation = interpolation;
    out.push_back(p);
  }
  if (out.empty()) throw ConfigError(fmt::format("{}: no rows (columns t,xi,eta,zeta,psi_deg)", file));
  return out;
}

Interpolation read_interpolation(TableReader& t, Interpolation fallback) {
  std::vector<std::string> names;
  for (const auto& n : kInterpolationNames) names.emplace_back(n.name);
  const std::string s = t.choice_or("interpolation", choice_name(kInterpolationNames, fallback), names);
  for (const auto& n : kInterpolationNames) {
    if (s == n.name) return n.value;
  }
  return fallback;
}

}  // namespace

class ScenarioSource::Files {
 public:
  /// keep: read each file once (a ScenarioSource); else every call reads it (load_scenario).
  explicit Files(bool keep) : keep_(keep) {}

  Vehicle vehicle(const std::string& file) {
    if (keep_) {
      std::lock_guard lock(mutex_);
      if (const auto it = vehicles_.find(file); it != vehicles_.end()) return it->second;
    }
    Vehicle v = load_vehicle(file);  // outside the lock: a slow or bad file holds up no other run
    if (keep_) {
      std::lock_guard lock(mutex_);
      vehicles_.emplace(file, v);
    }
    return v;
  }

  std::vector<ReferenceSchedule::Point> trajectory(const std::string& file, Interpolation interpolation) {
    std::vector<ReferenceSchedule::Point> points;
    bool found = false;
    if (keep_) {
      std::lock_guard lock(mutex_);
      if (const auto it = trajectories_.find(file); it != trajectories_.end()) {
        points = it->second;
        found = true;
      }
    }
    if (!found) {
      points = read_trajectory_csv(file, Interpolation::kLinear);
      if (keep_) {
        std::lock_guard lock(mutex_);
        trajectories_.emplace(file, points);
      }
    }
    for (ReferenceSchedule::Point& p : points) p.interpolation = interpolation;
    return points;
  }

 private:
  bool keep_;
  std::mutex mutex_;
  std::map<std::string, Vehicle, std::less<>> vehicles_;
  std::map<std::string, std::vector<ReferenceSchedule::Point>, std::less<>> trajectories_;
};

namespace {

/// The [reference] table: initial, and one of step / point / trajectory / waypoint.
void read_reference(TableReader& t, Scenario& sc, const std::filesystem::path& dir, ScenarioSource::Files& files) {
  ReferenceSchedule& ref = sc.reference;
  t.declare({"initial", "step", "point", "trajectory", "waypoint", "interpolation", "guidance"});
  ref.initial = t.has_declared("initial") ? pose_from_file(t.vec4("initial", Range::any()))
                                          : Vec4(sc.initial_state.tail<4>());
  const int kinds = int(t.has("step")) + int(t.has("point")) + int(t.has("trajectory")) + int(t.has("waypoint"));
  if (kinds > 1) t.fail("step", "give one kind of reference: [[reference.step]], [[reference.point]], trajectory or [[reference.waypoint]]");
  const Interpolation interpolation = read_interpolation(t, Interpolation::kLinear);
  double last = -1.0;
  for (TableReader& st : t.tables("step")) {
    ReferenceSchedule::Step step;
    st.declare({"time", "value"});
    step.time = st.number("time", {0.0, sc.duration, false, false});
    if (step.time < last) st.fail("time", "steps must be in time order");
    last = step.time;
    step.value = pose_from_file(st.vec4("value", Range::any()));
    ref.steps.push_back(step);
    st.finish();
  }
  Vec4 prev = ref.initial;
  for (TableReader& pt : t.tables("point")) {
    ReferenceSchedule::Point p;
    pt.declare({"time", "xi", "eta", "zeta", "psi_deg", "interpolation"});
    p.time = pt.number("time", {0.0, sc.duration, false, false});
    if (!(p.time > last)) pt.fail("time", "points must be in increasing time order");
    last = p.time;
    p.value = prev;  // what a point does not give, it keeps from the point before
    static const char* keys[4] = {"xi", "eta", "zeta", "psi_deg"};
    bool any = false;
    for (int i = 0; i < 4; ++i) {
      if (pt.has_declared(keys[i])) {
        p.value[i] = pt.number(keys[i], Range::any()) * (i == 3 ? kDeg : 1.0);
        any = true;
      }
    }
    if (!any) pt.fail("xi", "a point needs at least one of xi, eta, zeta, psi_deg");
    p.interpolation = read_interpolation(pt, interpolation);
    prev = p.value;
    ref.points.push_back(p);
    pt.finish();
  }
  if (t.has_declared("trajectory")) {
    const std::string file = t.string("trajectory");
    const auto resolved = (std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : dir / file)
                              .lexically_normal()
                              .string();
    try {
      ref.points = files.trajectory(resolved, interpolation);
    } catch (const ConfigError& e) {
      t.fail("trajectory", e.what());
    }
  }
  for (TableReader& wt : t.tables("waypoint")) {
    Waypoint w;
    // Every key of the table declared first, so that a missing one is reported as missing and
    // not as a typo of a neighbour not read yet; then read in order (not as unordered arguments).
    wt.declare({"xi", "eta", "zeta", "speed", "hold"});
    const double xi = wt.number("xi", Range::any());
    const double eta = wt.number("eta", Range::any());
    const double zeta = wt.number("zeta", Range::any());
    w.position = Vec3(xi, eta, zeta);
    w.speed = -1.0;  // the guidance's default, set below
    if (wt.has_declared("speed")) w.speed = wt.number("speed", Range::left_open(0.0, 100.0));
    w.hold = wt.number_or("hold", 0.0, Range::closed(0.0, 1e6));
    ref.waypoints.push_back(w);
    wt.finish();
  }
  if (auto g = t.table_if("guidance")) {
    if (ref.waypoints.empty()) g->fail("lookahead", "guidance settings need [[reference.waypoint]]s");
    read_settings(*g, ref.guidance);
  }
  for (Waypoint& w : ref.waypoints) {
    if (w.speed < 0.0) w.speed = ref.guidance.speed;
  }
}

/// A word that is no TOML value but is meant as a string (a choice such as `active-set`).
bool bare_word(const std::string& v) {
  if (v.empty() || !std::isalpha(static_cast<unsigned char>(v[0]))) return false;
  if (v == "true" || v == "false" || v == "inf" || v == "nan") return false;
  return std::all_of(v.begin(), v.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' || c == '/';
  });
}

}  // namespace

void add_override(toml::table& overrides, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) {
    throw ConfigError(fmt::format("--set '{}': expected key=value (e.g. mpc.Np=60)", assignment));
  }
  const std::string key = trim(assignment.substr(0, eq)), value = trim(assignment.substr(eq + 1));
  if (key.empty()) throw ConfigError(fmt::format("--set '{}': the key is empty", assignment));
  if (value.empty()) throw ConfigError(fmt::format("--set '{}': the value is empty", key));
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error& e) {
    if (!bare_word(value)) {
      throw ConfigError(fmt::format("--set '{}': '{}' is not a TOML value ({})", key, value, e.description()));
    }
    parsed.insert("v", value);
  }
  const toml::node* v = parsed.get("v");
  if (v == nullptr || parsed.size() != 1) {
    throw ConfigError(fmt::format("--set '{}': '{}' is not one TOML value", key, value));
  }
  v->visit([&](const auto& x) { overrides.insert_or_assign(key, x); });
}

toml::table parse_overrides(const std::vector<std::string>& assignments) {
  toml::table t;
  for (const std::string& a : assignments) add_override(t, a);
  return t;
}

namespace {

/// The scenario of a parsed file (its overrides applied); the files it names come from `files`.
Scenario read_scenario(const toml::table& root_table, const std::string& path, ScenarioSource::Files& files) {
  TableReader root(root_table, path, "");
  // Every key declared before any is read: a missing required key is reported as missing, not as
  // a typo of an allowed neighbour read later.
  root.declare({"name", "description", "vehicle", "duration", "sample_time", "controller", "initial", "reference",
                "plant", "actuation", "disturbance", "sensors", "estimator", "metrics", "plots", "mpc", "pid",
                "fuzzy_pid", "lqr"});
  Scenario sc;
  sc.file = path;
  sc.name = root.string("name");
  sc.description = root.string_or("description", "");
  const auto dir = std::filesystem::path(path).parent_path();
  auto resolve = [&](const std::string& file) {
    return (std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : dir / file)
        .lexically_normal()
        .string();
  };
  auto vehicle_at = [&](const std::string& file, const char* key) {
    try {
      return files.vehicle(file);
    } catch (const ConfigError& e) {
      throw ConfigError(path, key, e.what());
    }
  };
  sc.vehicle_file = resolve(root.string("vehicle"));
  sc.vehicle = vehicle_at(sc.vehicle_file, "vehicle");
  sc.duration = root.number("duration", Range::left_open(0.0, 1e6));
  sc.sample_time = root.number_or("sample_time", sc.sample_time, kSampleTimeRange);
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
    read_reference(t, sc, std::filesystem::path(path).parent_path(), files);
    t.finish();
  }
  if (auto t = root.table_if("plant")) {
    if (t->has("vehicle")) {
      sc.plant_vehicle_file = resolve(t->string("vehicle"));
      sc.plant_vehicle = vehicle_at(sc.plant_vehicle_file, "plant.vehicle");
    } else {
      (void)t->has_declared("vehicle");
    }
    read_settings(*t, sc.plant);
    try {
      const Vehicle plant_vehicle = scaled_vehicle(sc.plant_base_vehicle(), sc.plant.scale);
      (void)VehicleModel(plant_vehicle);
      if (sc.plant.model == PlantModel::k6Dof) (void)SixDofModel(plant_vehicle);
    } catch (const SettingError& e) {
      t->fail("model", fmt::format("\"6dof\" needs key '{}' of the plant's vehicle file {}: {}", e.key(),
                                   sc.plant_base_vehicle_file(), e.problem()));
    } catch (const std::invalid_argument& e) {
      t->fail("scale", fmt::format("gives a plant the model refuses: {}", e.what()));
    }
    if (sc.plant.dt > sc.sample_time && t->has("dt")) {
      t->fail("dt", fmt::format("must not exceed sample_time = {:g} s", sc.sample_time));
    }
  }
  // A [plant] table without dt (e.g. only free_surface) keeps the default step: name sample_time.
  if (sc.plant.dt > sc.sample_time) {
    root.fail("sample_time", fmt::format("must be >= plant.dt = {:g} s (the plant's default integration step)",
                                         sc.plant.dt));
  }
  if (auto t = root.table_if("actuation")) read_settings(*t, sc.actuation);
  sc.plant.thruster_level = sc.actuation.thruster_level();
  if (sc.actuation.thruster_level()) {
    // Both the controllers' vehicle (the allocator's layout) and the plant's need the thrusters.
    const auto names = sc.vehicle.thruster_layout.names();
    if (sc.vehicle.thruster_layout.empty() || sc.plant_base_vehicle().thruster_layout.empty()) {
      const std::string& file = sc.vehicle.thruster_layout.empty() ? sc.vehicle_file : sc.plant_base_vehicle_file();
      root.fail("actuation.mode", fmt::format("\"{}\" needs [[thruster]] entries in the vehicle file {} (it has only "
                                              "the per-DOF box); use \"wrench-box\"",
                                              choice_name(kActuationModeNames, sc.actuation.mode), file));
    }
    if (sc.plant_base_vehicle().thruster_layout.names() != names) {
      root.fail("plant.vehicle", fmt::format("its thrusters ({}) must be the controllers' vehicle's ({}) with [actuation] "
                                             "mode = \"{}\"",
                                             fmt::join(sc.plant_base_vehicle().thruster_layout.names(), ", "),
                                             fmt::join(names, ", "), choice_name(kActuationModeNames, sc.actuation.mode)));
    }
  }
  if (auto t = root.table_if("disturbance")) {
    Disturbances& d = sc.plant.disturbance;
    t->declare({"current", "current_after", "current_step_time", "sensor_fault", "thruster_fault"});
    declare_fields(*t, d);
    auto vec3 = [&](const char* key, const Current& fallback) -> Current {
      if (!t->has_declared(key)) return fallback;
      const auto v = t->numbers(key, Range::any(), 3, 3);
      return Current(v[0], v[1], v[2]);
    };
    if (t->has_tables("current")) {
      if (t->has("current_after") || t->has("current_step_time")) {
        t->fail("current", "a [[disturbance.current]] series excludes current_after and current_step_time");
      }
      double last = -1.0;
      for (TableReader& pt : t->tables("current")) {
        CurrentProfile::Point p;
        pt.declare({"time", "value"});
        p.time = pt.number("time", {0.0, 1e6, false, false});
        if (!(p.time > last)) pt.fail("time", "points must be in increasing time order");
        last = p.time;
        // Each element in the range of a constant current (Disturbances::validate), named here.
        const auto v = pt.numbers("value", Range::closed(-Disturbances::kMaxCurrent, Disturbances::kMaxCurrent), 3, 3);
        p.value = Current(v[0], v[1], v[2]);
        d.current.series.push_back(p);
        pt.finish();
      }
    } else {
      d.current.before = vec3("current", Current::Zero());
    }
    if (d.current.series.empty()) d.current.after = vec3("current_after", d.current.before);
    d.current.step_time = t->number_or("current_step_time", std::numeric_limits<double>::infinity(),
                                       Range::non_negative());
    if (t->has("current_after") && !t->has("current_step_time")) t->fail("current_step_time", "is required with current_after (a number >= 0, s)");
    if (t->has("fault")) d.fault.dof = kHeave;  // the default DOF of a fault table
    for (TableReader& ft : t->tables("sensor_fault")) {
      SensorFault f;
      read_settings(ft, f);
      if (f.time >= sc.duration) ft.fail("time", fmt::format("must be < duration = {:g} s", sc.duration));
      d.sensor_faults.push_back(f);
    }
    for (TableReader& ft : t->tables("thruster_fault")) {
      if (!sc.actuation.thruster_level()) {
        ft.fail("name", "a thruster fault needs thruster-level actuation: [actuation] mode = \"allocated\" or "
                        "\"thruster-mpc\" (with \"wrench-box\" use [disturbance.fault] on a DOF)");
      }
      ThrusterFaultEvent f;
      const ThrusterLayout& layout = sc.plant_base_vehicle().thruster_layout;
      std::vector<std::string> allowed = layout.names();
      if (!ft.has("name")) ft.fail("name", fmt::format("is required (a thruster of the plant's vehicle: {})", fmt::join(allowed, ", ")));
      f.name = ft.choice_or("name", "", allowed);  // refused unless a thruster of the plant's layout
      f.detect_after = sc.actuation.detect_after;
      read_settings(ft, f);
      if (f.time >= sc.duration) ft.fail("time", fmt::format("must be < duration = {:g} s", sc.duration));
      d.thruster_faults.push_back(f);
    }
    read_settings(*t, d);
  }
  // The vehicle's usual sensors, overridden key by key by the scenario's.
  sc.plant.sensors = sc.vehicle.sensors;
  if (auto t = root.table_if("sensors")) read_settings(*t, sc.plant.sensors);
  try {
    sc.plant.validate();  // a declared sensor and the shorthand on the same output
  } catch (const SettingError& e) {
    root.fail(e.key(), e.problem());
  }
  {
    const int most = sc.plant.sensors.max_readings_per_sample(sc.sample_time);
    if (most > Measurement::kMaxReadings) {
      int worst = 0;
      for (int k = 1; k < kSensorKinds; ++k) {
        if (sc.plant.sensors.max_readings_per_sample(static_cast<SensorKind>(k), sc.sample_time) >
            sc.plant.sensors.max_readings_per_sample(static_cast<SensorKind>(worst), sc.sample_time)) {
          worst = k;
        }
      }
      root.fail(fmt::format("sensors.{}.rate", kSensorNames[static_cast<std::size_t>(worst)]),
                fmt::format("the sensors would deliver up to {} readings in one sample of sample_time = {:g} s; at "
                            "most {} are allowed (lower the rates or the sample time)",
                            most, sc.sample_time, Measurement::kMaxReadings));
    }
  }
  if (auto t = root.table_if("estimator")) read_settings(*t, sc.estimator);
  try {
    check_integrable(sc.vehicle, sc.plant);
  } catch (const SettingError& e) {
    root.fail("plant.dt", e.problem());
  }
  try {
    check_run_size(sc.duration, sc.sample_time, sc.plant.dt);  // before any memory is asked for
  } catch (const SettingError& e) {
    root.fail(e.key(), e.problem());
  }
  if (auto t = root.table_if("metrics")) {
    t->declare({"outputs", "final_window", "band"});  // named in "allowed here" and "did you mean"
    if (t->has("outputs")) {
      const std::vector<std::string> allowed(std::begin(kOutputNames), std::end(kOutputNames));
      for (const std::string& o : t->strings("outputs", allowed)) {
        sc.evaluated_outputs.push_back(
            static_cast<int>(std::find(allowed.begin(), allowed.end(), o) - allowed.begin()));
      }
    }
    if (t->has("final_window")) sc.final_window_s = t->number("final_window", {0.0, sc.duration, true, false});
    // band = {xi = 0.1, eta = 0.1, zeta = 0.03, psi_deg = 0.5}: absolute half-widths (m, deg).
    if (auto band = t->table_if("band")) {
      static constexpr const char* kBandKeys[kDof] = {"xi", "eta", "zeta", "psi_deg"};
      for (int i = 0; i < kDof; ++i) {
        if (!band->has_declared(kBandKeys[i])) continue;
        sc.settling_band[static_cast<std::size_t>(i)] =
            band->number(kBandKeys[i], Range::positive()) * (i == 3 ? kDeg : 1.0);
      }
      band->finish();
    }
    t->finish();
  }
  if (auto t = root.table_if("plots")) {
    if (t->has_declared("window")) {
      // Numbers first (a non-number or NaN is named by its element), then the window as a whole.
      const std::vector<double> w = t->numbers("window", Range::any(), 2, 2);
      if (const std::string p = figure_window_problem(w[0], w[1], sc.duration); !p.empty()) {
        t->fail("window", fmt::format("[T0, T1] (s) {}", p));
      }
      sc.plot_window = std::array<double, 2>{w[0], w[1]};
    }
    t->finish();
  }
  if (sc.evaluated_outputs.empty()) {
    // The outputs whose reference moves (at any time) or differs from the initial pose.
    Vec4 moved = Vec4::Zero();
    auto note = [&](const Vec4& v) {
      moved = moved.cwiseMax((v - sc.reference.initial).cwiseAbs()).cwiseMax((v - sc.initial_state.tail<4>()).cwiseAbs());
    };
    note(sc.reference.at(sc.duration));
    for (const auto& s : sc.reference.steps) note(s.value);
    for (const auto& p : sc.reference.points) note(p.value);
    for (const auto& w : sc.reference.waypoints) note(Vec4(w.position[0], w.position[1], w.position[2], sc.reference.initial[3]));
    if (sc.reference.has_waypoints()) moved[3] = 1.0;  // the guidance steers the heading
    for (int i = 0; i < 4; ++i) {
      if (moved[i] > 0.0) sc.evaluated_outputs.push_back(i);
    }
  }
  if (auto t = root.table_if("mpc")) read_settings(*t, sc.mpc);
  if (auto t = root.table_if("pid")) read_settings(*t, sc.pid);
  sc.fuzzy_pid.pid = sc.pid;  // the fuzzy PID's base is the PID's unless [fuzzy_pid.pid] says otherwise
  if (auto t = root.table_if("fuzzy_pid")) read_settings(*t, sc.fuzzy_pid);
  if (auto t = root.table_if("lqr")) read_settings(*t, sc.lqr);
  root.finish();
  return sc;
}

}  // namespace

Scenario load_scenario(const std::string& path) { return load_scenario(path, toml::table{}); }

Scenario load_scenario(const std::string& path, const toml::table& overrides) {
  toml::table root_table = parse_toml_file(path);
  apply_overrides(root_table, overrides, path);
  ScenarioSource::Files read_now(false);
  return read_scenario(root_table, path, read_now);
}

ScenarioSource::ScenarioSource(std::string path)
    : path_(std::move(path)), table_(parse_toml_file(path_)), files_(std::make_shared<Files>(true)) {}

Scenario ScenarioSource::load(const toml::table& overrides) const {
  toml::table root_table = table_;  // a copy of the parsed tree, not a parse of the text
  apply_overrides(root_table, overrides, path_);
  return read_scenario(root_table, path_, *files_);
}

}  // namespace uuvmpc::io
