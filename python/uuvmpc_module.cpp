// The Python module `uuvmpc` (pybind11): the same core as the command line, nothing re-implemented.
//
//   load_vehicle(path) -> Vehicle            .model(state, thrust) -> (xdot, A, B), .d
//   load_scenario(path, set={...}) -> Scenario
//   Plant(vehicle, dt=0.01, ...)             .step(thrust), .advance(thrust, duration), .state,
//                                            .emerged_fraction (free_surface=True by default)
//   Mpc / Pid / FuzzyPid / Lqr(vehicle, Ts, **settings)   .reset(x0, u0), .step(y, reference)
//   run(scenario, controller="mpc", set={...}) -> RunResult (t, x, thrust, command, reference, metrics)
//   solve_qp(H, f, A=None, b=None, solver="active-set", Aeq=None, beq=None, lb=None, ub=None)
//                                            -> dict (what `uuvmpc qp` prints)
//
// Bad input raises ValueError with the command line's one-line messages (io::ConfigError,
// SettingError and std::invalid_argument all become ValueError).
#include <pybind11/pybind11.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "conversions.hpp"
#include "qp_binding.hpp"
#include "uuvmpc/uuvmpc.hpp"

namespace py = pybind11;
using namespace uuvmpc;

namespace {

using python::to_numpy;
using python::to_vec;

// ---- conversions (python/conversions.hpp) ------------------------------------------------

std::string path_string(const py::object& p) { return py::str(py::module_::import("os").attr("fspath")(p)); }

py::object json_to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

toml::table to_table(const py::dict& d, const std::string& where, const std::string& prefix);
toml::array to_array(py::handle v, const std::string& where, const std::string& key);

/// Python value -> TOML value (bool, int, float, str, dict -> table, sequence/array -> array).
template <class Sink>
void with_toml(py::handle v, const std::string& where, const std::string& key, Sink&& sink) {
  if (py::isinstance<py::bool_>(v)) {
    sink(v.cast<bool>());
  } else if (py::isinstance<py::str>(v)) {
    sink(v.cast<std::string>());
  } else if (py::isinstance<py::dict>(v)) {
    sink(to_table(v.cast<py::dict>(), where, key));
  } else if (py::isinstance<py::float_>(v)) {
    sink(v.cast<double>());
  } else if (py::isinstance<py::int_>(v) || py::hasattr(v, "__index__")) {
    sink(static_cast<std::int64_t>(py::int_(py::reinterpret_borrow<py::object>(v)).cast<long long>()));
  } else if (py::isinstance<py::array>(v) || py::isinstance<py::sequence>(v)) {
    sink(to_array(v, where, key));  // not recursive in the template: one instantiation per sink
  } else if (py::hasattr(v, "__float__")) {
    sink(py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>());
  } else {
    throw py::value_error(fmt::format("{}: key '{}': unsupported value of type {}", where, key,
                                      py::str(py::type::of(v).attr("__name__")).cast<std::string>()));
  }
}

toml::array to_array(py::handle v, const std::string& where, const std::string& key) {
  toml::array a;
  for (py::handle item : py::reinterpret_borrow<py::iterable>(v)) {
    with_toml(item, where, key, [&](auto&& x) { a.push_back(std::forward<decltype(x)>(x)); });
  }
  return a;
}

toml::table to_table(const py::dict& d, const std::string& where, const std::string& prefix) {
  toml::table t;
  for (auto [k, v] : d) {
    const std::string key = py::str(k);
    with_toml(v, where, join_key(prefix, key), [&](auto&& x) { t.insert_or_assign(key, std::forward<decltype(x)>(x)); });
  }
  return t;
}

/// Reads settings struct S from keyword arguments with the file reader's rules (unknown keys,
/// types, ranges); errors name `where` ("uuvmpc.Mpc") and the key.
template <class S>
S settings_from_kwargs(const py::kwargs& kw, const std::string& where) {
  S s{};
  const toml::table t = to_table(kw, where, "");
  io::TableReader reader(t, where, "");
  io::read_settings(reader, s);
  return s;
}

// ---- vehicle, scenario ----------------------------------------------------------------------

struct PyVehicle {
  std::shared_ptr<const VehicleModel> model;
  std::string file;
};

PyVehicle load_vehicle(const py::object& path) {
  const std::string p = path_string(path);
  return {std::make_shared<const VehicleModel>(io::load_vehicle(p)), p};
}

py::tuple vehicle_model(const PyVehicle& v, const py::object& state, const py::object& thrust) {
  const Vec8 x = to_vec<8>(state, "state");
  const Vec4 u = to_vec<4>(thrust, "thrust");
  LpvModel lpv;
  v.model->lpv(x, lpv);
  return py::make_tuple(to_numpy(v.model->derivative(x, u)), to_numpy(lpv.A), to_numpy(lpv.B));
}

struct PyScenario {
  Scenario sc;
  toml::table overrides;  ///< what `set` gave (so that run(..., set=) can add to it)
  /// The file read once: run(..., set=) sets its keys on the scenario's tree, no file read again.
  std::shared_ptr<const io::ScenarioSource> source;
};

PyScenario load_scenario(const py::object& path, const std::optional<py::dict>& set) {
  PyScenario s;
  const std::string p = path_string(path);
  if (set) s.overrides = to_table(*set, p, "");
  s.source = std::make_shared<const io::ScenarioSource>(p);
  s.sc = s.source->load(s.overrides);
  return s;
}

PyScenario with_overrides(const PyScenario& base, const py::dict& set) {
  if (!base.source) throw py::value_error("run: set= needs a scenario loaded from a file");
  PyScenario s;
  s.overrides = base.overrides;
  s.source = base.source;
  for (auto&& [k, v] : to_table(set, base.sc.file, "")) {
    v.visit([&, key = std::string(k.str())](const auto& value) { s.overrides.insert_or_assign(key, value); });
  }
  s.sc = s.source->load(s.overrides);
  return s;
}

// ---- controllers ----------------------------------------------------------------------------

py::dict info_dict(const StepInfo& i) {
  py::dict d;
  d["status"] = to_string(i.status);
  d["qp_iterations"] = i.qp_iterations;
  d["active_constraints"] = i.active_constraints;
  d["solve_time_s"] = i.solve_time_s;
  d["qp_max_violation"] = i.qp_max_violation;
  return d;
}

/// The MPC's plan of its last step (MpcPlan), for the wrench and the thruster-level MPC, either
/// formulation; None for other controllers and for a step that applied no plan.
py::object plan_of(const Controller& c) {
  const IncrementalMpc* core = nullptr;
  if (const auto* mpc = dynamic_cast<const MpcController*>(&c)) core = &mpc->core();
  if (const auto* tmpc = dynamic_cast<const ThrusterMpcController*>(&c)) core = &tmpc->core();
  if (core == nullptr) return py::none();
  const MpcPlan p = core->plan();
  if (!p.valid) return py::none();
  py::dict d;
  d["x0"] = to_numpy(Vec8(p.start.head<8>()));
  d["delivered_thrust"] = to_numpy(Vec4(p.start.segment<4>(8)));
  d["slow_force"] = to_numpy(Vec4(p.start.tail<4>()));
  d["thrust"] = to_numpy(p.thrust);
  d["outputs"] = to_numpy(p.outputs);
  return d;
}

/// A built-in controller (the Python classes Mpc, Pid, FuzzyPid, Lqr share this base).
struct PyController {
  std::unique_ptr<Controller> c;
};

/// The controller's own settings: the keyword arguments other than sensors= and estimator=.
py::kwargs own_kwargs(const py::kwargs& kw) {
  py::kwargs own;
  for (auto [k, v] : kw) {
    const std::string key = py::str(k);
    if (key != "sensors" && key != "estimator") own[k] = v;
  }
  return own;
}

py::dict dict_kwarg(const py::kwargs& kw, const char* key, const std::string& where) {
  if (!kw.contains(key)) return {};
  const py::object v = kw[key];
  if (!py::isinstance<py::dict>(v)) {
    throw py::value_error(fmt::format("{}: key '{}': expected a dict (as the scenario's [{}] table)", where, key, key));
  }
  return v.cast<py::dict>();
}

/// sensors=: the vehicle file's [sensors], overridden key by key as a scenario's [sensors] table
/// does (heading in degrees), e.g. sensors={"position": {"noise_std": 0.2, "rate": 1.0}}.
SensorSuite sensors_from_kwargs(const PyVehicle& v, const py::kwargs& kw, const std::string& where) {
  SensorSuite s = v.model->vehicle().sensors;
  const py::dict d = dict_kwarg(kw, "sensors", where);
  if (d.empty()) return s;
  const toml::table t = to_table(d, where, "sensors");
  io::TableReader reader(t, where, "sensors");
  io::read_settings(reader, s);
  return s;
}

/// estimator=: a scenario's [estimator] table, told of the sensors above (model-based controllers).
EstimatorSettings estimator_from_kwargs(const SensorSuite& sensors, const py::kwargs& kw, const std::string& where) {
  EstimatorSettings e;
  const py::dict d = dict_kwarg(kw, "estimator", where);
  if (!d.empty()) {
    const toml::table t = to_table(d, where, "estimator");
    io::TableReader reader(t, where, "estimator");
    io::read_settings(reader, e);
  }
  e.sensors = with_shorthand(sensors, Vec4::Zero());
  return e;
}

template <class C, class S>
PyController make_builtin(const PyVehicle& v, double Ts, const py::kwargs& kw, const char* where) {
  S s = settings_from_kwargs<S>(own_kwargs(kw), where);
  const SensorSuite sensors = sensors_from_kwargs(v, kw, where);
  // The PIDs' navigation filter (navigation "auto": with a declared sensor) is the estimator the
  // model-based controllers get from the same keywords.
  if constexpr (std::is_same_v<S, PidSettings>) {
    s = with_navigation(s, sensors, estimator_from_kwargs(sensors, kw, where), Ts);
  } else if constexpr (std::is_same_v<S, FuzzyPidSettings>) {
    s.pid = with_navigation(s.pid, sensors, estimator_from_kwargs(sensors, kw, where), Ts);
  } else {
    s.estimator = estimator_from_kwargs(sensors, kw, where);
  }
  return {std::make_unique<C>(v.model, Ts, s)};
}

/// A Python object with step(y, reference) -> 4 numbers, as a Controller in the closed loop.
/// compute() is noexcept: a Python exception (or a bad return value) is recorded, the step holds
/// the last command (status numerical_error), and the caller stops the run and raises.
class PythonController final : public Controller {
 public:
  PythonController(std::shared_ptr<const VehicleModel> model, double Ts, py::object obj)
      : Controller(std::move(model), Ts), obj_(std::move(obj)) {
    name_ = py::str(py::type::of(obj_).attr("__name__")).cast<std::string>();
  }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }
  [[nodiscard]] const std::optional<py::error_already_set>& error() const noexcept { return error_; }
  [[nodiscard]] double error_time() const noexcept { return error_time_; }

 private:
  Vec4 on_reset(const Vec8& x0, const Vec4& u0) override {
    if (py::hasattr(obj_, "reset")) obj_.attr("reset")(to_numpy(x0), to_numpy(u0));
    return u0;
  }
  [[nodiscard]] StepResult compute(const Measurement& m, const Vec4& reference) noexcept override {
    StepResult r;
    r.command = last_command();
    r.info.status = StepStatus::kNumericalError;
    if (error_) return r;
    try {
      py::gil_scoped_acquire gil;
      try {
        const py::object out = obj_.attr("step")(to_numpy(m.y), to_numpy(reference));
        r.command = to_vec<4>(out, name_ + ".step() result");
        r.info.status = StepStatus::kOk;
      } catch (py::error_already_set& e) {
        record(e, m.t);
      } catch (py::builtin_exception& e) {
        e.set_error();
        py::error_already_set fetched;
        record(fetched, m.t);
      } catch (const std::exception& e) {
        PyErr_SetString(PyExc_RuntimeError, e.what());
        py::error_already_set fetched;
        record(fetched, m.t);
      }
    } catch (...) {
      // Nothing may leave a noexcept step; the run is stopped by the missing command's status.
      error_time_ = m.t;
    }
    return r;
  }
  void record(py::error_already_set& e, double t) {
    error_ = std::move(e);
    error_time_ = t;
  }

  py::object obj_;
  std::string name_;
  std::optional<py::error_already_set> error_;
  double error_time_ = -1.0;
};

// ---- run ------------------------------------------------------------------------------------

struct RunResult {
  std::string scenario, controller;
  py::array_t<double> t, x, thrust, command, reference, roll_pitch;
  py::list status;
  py::object metrics;
};

/// The logged samples as numpy arrays, each filled once from the samples.
RunResult make_result(const ExperimentResult& r) {
  const auto& S = r.loop.samples;
  const auto n = static_cast<py::ssize_t>(S.size());
  RunResult out;
  out.scenario = r.scenario;
  out.controller = r.controller;
  out.t = py::array_t<double>(n);
  out.x = py::array_t<double>({n, py::ssize_t{8}});
  out.thrust = py::array_t<double>({n, py::ssize_t{4}});
  out.command = py::array_t<double>({n, py::ssize_t{4}});
  out.reference = py::array_t<double>({n, py::ssize_t{4}});
  out.roll_pitch = py::array_t<double>({n, py::ssize_t{4}});
  auto t = out.t.mutable_unchecked<1>();
  auto x = out.x.mutable_unchecked<2>();
  auto th = out.thrust.mutable_unchecked<2>();
  auto cm = out.command.mutable_unchecked<2>();
  auto rf = out.reference.mutable_unchecked<2>();
  auto rp = out.roll_pitch.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const LoggedSample& s = S[static_cast<std::size_t>(k)];
    t(k) = s.t;
    for (int i = 0; i < 8; ++i) x(k, i) = s.x[i];
    for (int i = 0; i < 4; ++i) {
      th(k, i) = s.thrust[i];
      cm(k, i) = s.command[i];
      rf(k, i) = s.reference[i];
      rp(k, i) = s.roll_pitch[i];
    }
    out.status.append(to_string(s.info.status));
  }
  out.metrics = json_to_python(io::experiment_to_json(r));
  return out;
}

struct NoMoreSamples {};

RunResult run(const py::object& scenario, const py::object& controller, const std::optional<py::dict>& set) {
  PyScenario ps;
  if (py::isinstance<PyScenario>(scenario)) {
    ps = set && !set->empty() ? with_overrides(scenario.cast<const PyScenario&>(), *set)
                              : scenario.cast<const PyScenario&>();
  } else {
    ps = load_scenario(scenario, set);
  }
  const Scenario& sc = ps.sc;
  ExperimentResult r;
  if (py::isinstance<py::str>(controller)) {
    const std::string name = controller.cast<std::string>();
    if (std::find(kControllerNames.begin(), kControllerNames.end(), name) == kControllerNames.end()) {
      throw py::value_error(fmt::format("run: controller '{}': must be one of {} or an object with step(y, reference)",
                                        name, fmt::join(kControllerNames, ", ")));
    }
    try {
      py::gil_scoped_release release;
      r = run_experiment(sc, name);
    } catch (const SettingError& e) {
      throw io::ConfigError(fmt::format("{}: {}", sc.file, e.what()));  // as `uuvmpc run` says it
    }
  } else if (py::isinstance<PyController>(controller)) {
    Controller& c = *controller.cast<PyController&>().c;
    py::gil_scoped_release release;
    r = run_experiment(sc, c);
  } else if (py::hasattr(controller, "step")) {
    PythonController c(std::make_shared<const VehicleModel>(sc.vehicle), sc.sample_time, controller);
    c.reset(sc.initial_state, Vec4::Zero());
    ClosedLoopOptions options;
    options.progress = [&c](double, double) {
      if (c.error() || c.error_time() >= 0.0) throw NoMoreSamples{};
    };
    try {
      r = run_experiment(sc, c, options);
    } catch (const NoMoreSamples&) {
      const std::string what =
          fmt::format("run: controller {} failed at t = {:g} s; the run was stopped", c.name(), c.error_time());
      if (c.error()) {
        py::error_already_set e = *c.error();
        py::raise_from(e, PyExc_RuntimeError, what.c_str());
        throw py::error_already_set();
      }
      throw std::runtime_error(what);
    }
  } else {
    throw py::value_error(fmt::format("run: controller must be a name ({}), a uuvmpc controller or an object with "
                                      "step(y, reference)", fmt::join(kControllerNames, ", ")));
  }
  return make_result(r);
}

}  // namespace

PYBIND11_MODULE(uuvmpc, m) {
  m.doc() = "Model predictive control of underwater vehicles: the uuvmpc C++ core from Python";
  m.attr("controller_names") = kControllerNames;

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::ConfigError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<PyVehicle>(m, "Vehicle", "A vehicle model (from load_vehicle)")
      .def_property_readonly("name", [](const PyVehicle& v) { return v.model->vehicle().name; })
      .def_readonly("file", &PyVehicle::file)
      .def("model", &vehicle_model, py::arg("state"), py::arg("thrust"),
           "(xdot, A, B) at a state and thrust: xdot = A state + B thrust + d exactly (eq. 5)")
      .def_property_readonly(
          "d",
          [](const PyVehicle& v) {
            LpvModel lpv;
            v.model->lpv(Vec8::Zero(), lpv);
            return to_numpy(lpv.d);
          },
          "the constant term of eq. 5 (net buoyancy), length 8")
      .def_property_readonly("thrust_min", [](const PyVehicle& v) { return to_numpy(v.model->vehicle().thrusters.min); })
      .def_property_readonly("thrust_max", [](const PyVehicle& v) { return to_numpy(v.model->vehicle().thrusters.max); })
      .def("to_dict", [](const PyVehicle& v, bool primed) { return json_to_python(io::vehicle_to_json(v.model->vehicle(), primed)); },
           py::arg("primed") = false, "resolved parameters, as `uuvmpc vehicle` prints them")
      .def("__repr__", [](const PyVehicle& v) { return fmt::format("<uuvmpc.Vehicle '{}' from {}>", v.model->vehicle().name, v.file); });

  m.def("load_vehicle", &load_vehicle, py::arg("path"), "Loads and validates a vehicle file (TOML)");

  py::class_<PyScenario>(m, "Scenario", "A scenario (from load_scenario)")
      .def_property_readonly("name", [](const PyScenario& s) { return s.sc.name; })
      .def_property_readonly("description", [](const PyScenario& s) { return s.sc.description; })
      .def_property_readonly("file", [](const PyScenario& s) { return s.sc.file; })
      .def_property_readonly("duration", [](const PyScenario& s) { return s.sc.duration; })
      .def_property_readonly("sample_time", [](const PyScenario& s) { return s.sc.sample_time; })
      .def_property_readonly("controller", [](const PyScenario& s) { return s.sc.controller; })
      .def_property_readonly("initial_state", [](const PyScenario& s) { return to_numpy(s.sc.initial_state); })
      .def_property_readonly("vehicle", [](const PyScenario& s) {
        return PyVehicle{std::make_shared<const VehicleModel>(s.sc.vehicle), s.sc.vehicle_file};
      })
      .def("__repr__", [](const PyScenario& s) { return fmt::format("<uuvmpc.Scenario '{}' from {}>", s.sc.name, s.sc.file); });

  m.def("load_scenario", &load_scenario, py::arg("path"), py::kw_only(), py::arg("set") = py::none(),
        "Loads a scenario file; set={dotted key: value} overrides keys of the file (its units) first");

  py::class_<Plant>(m, "Plant", "The nonlinear plant (RK4, thrust saturation, thruster lag)")
      .def(py::init([](const PyVehicle& v, double dt, const py::object& state, const py::object& thrust, bool saturate,
                       bool thruster_lag, bool free_surface) {
             PlantSettings s;
             s.dt = dt;
             s.saturate = saturate;
             s.thruster_lag = thruster_lag;
             s.free_surface = free_surface;
             const Vec8 x0 = state.is_none() ? Vec8::Zero() : to_vec<8>(state, "state");
             const Vec4 u0 = thrust.is_none() ? Vec4::Zero() : to_vec<4>(thrust, "thrust");
             return std::make_unique<Plant>(v.model, s, x0, u0);
           }),
           py::arg("vehicle"), py::arg("dt") = 0.01, py::arg("state") = py::none(), py::arg("thrust") = py::none(),
           py::arg("saturate") = true, py::arg("thruster_lag") = true, py::arg("free_surface") = true)
      .def("step", [](Plant& p, const py::object& thrust) {
             p.step(to_vec<4>(thrust, "thrust"), p.settings().dt);
             return to_numpy(p.state());
           }, py::arg("thrust"), "one step dt holding the thrust; returns the new state")
      .def("advance", [](Plant& p, const py::object& thrust, double duration) {
             if (!(duration >= 0.0) || !std::isfinite(duration)) throw py::value_error("duration: must be >= 0");
             p.advance(to_vec<4>(thrust, "thrust"), duration);
             return to_numpy(p.state());
           }, py::arg("thrust"), py::arg("duration"), "advance by duration holding the thrust; returns the new state")
      .def("measure", [](Plant& p) { return to_numpy(p.measure().y); }, "[xi eta zeta psi] (with the plant's noise)")
      .def_property_readonly("state", [](const Plant& p) { return to_numpy(p.state()); })
      .def_property_readonly("time", &Plant::time)
      .def_property_readonly("emerged_fraction", &Plant::emerged_fraction,
                             "fraction of the hull above the free surface (0 when submerged)")
      .def_property_readonly("thrust", [](const Plant& p) { return to_numpy(p.delivered_thrust()); },
                             "delivered thrust (after saturation and lag)");

  py::class_<PyController>(m, "Controller", "A built-in controller (Mpc, Pid, FuzzyPid, Lqr)")
      .def_property_readonly("name", [](const PyController& c) { return std::string(c.c->name()); })
      .def_property_readonly("sample_time", [](const PyController& c) { return c.c->sample_time(); })
      .def_property_readonly("last_command", [](const PyController& c) { return to_numpy(c.c->last_command()); })
      .def("reset", [](PyController& c, const py::object& x0, const py::object& u0) {
             c.c->reset(to_vec<8>(x0, "x0"), u0.is_none() ? Vec4::Zero() : to_vec<4>(u0, "u0"));
           }, py::arg("x0"), py::arg("u0") = py::none())
      .def("step", [](PyController& c, const py::object& y, const py::object& reference, double t) {
             Measurement meas;
             meas.t = t;
             meas.y = to_vec<4>(y, "y");
             const Vec4 r = to_vec<4>(reference, "reference");
             StepResult res;
             {
               py::gil_scoped_release release;
               res = c.c->step(meas, r);
             }
             py::dict info = info_dict(res.info);
             if (py::object plan = plan_of(*c.c); !plan.is_none()) info["plan"] = plan;
             return py::make_tuple(to_numpy(res.command), info);
           }, py::arg("y"), py::arg("reference"), py::arg("t") = 0.0,
           "one sample: y = [xi eta zeta psi], reference likewise -> (command [Tx Ty Tz Mz], info); "
           "an MPC's info has its plan: x0 (the estimated state it starts from), delivered_thrust, "
           "slow_force (the estimator's), thrust (Np x 4, commanded over the horizon) and outputs "
           "(Np x 4, the predicted xi eta zeta psi at k+1..k+Np)")
      .def("prepare", [](PyController& c) {
             py::gil_scoped_release release;
             c.c->prepare();
           },
           "between samples: the next step's work that needs no measurement (the MPC's model, "
           "prediction and QP factor); optional, the next step answers the same either way")
      .def("__repr__", [](const PyController& c) {
        return fmt::format("<uuvmpc.Controller {} Ts={:g}>", c.c->name(), c.c->sample_time());
      });

  struct Mpc : PyController {};
  struct Pid : PyController {};
  struct FuzzyPid : PyController {};
  struct Lqr : PyController {};
  py::class_<Mpc, PyController>(m, "Mpc", "MPC; keyword settings as a scenario's [mpc] table (Np, Nc, Q, R, solver, ...), plus "
                                  "sensors= (dict as [sensors]; default the vehicle file's) and estimator= (dict as "
                                  "[estimator])")
      .def(py::init([](const PyVehicle& v, double Ts, const py::kwargs& kw) {
             return Mpc{make_builtin<MpcController, MpcSettings>(v, Ts, kw, "uuvmpc.Mpc")};
           }), py::arg("vehicle"), py::arg("Ts"));
  py::class_<Pid, PyController>(m, "Pid", "PID; keyword settings as a scenario's [pid] table (kp, ki, kd, navigation, ...), plus "
                                  "sensors= and estimator= as Mpc (with a declared sensor the PID reads that filter; "
                                  "navigation=\"raw\": the readings, their age setting the default bandwidth)")
      .def(py::init([](const PyVehicle& v, double Ts, const py::kwargs& kw) {
             return Pid{make_builtin<PidController, PidSettings>(v, Ts, kw, "uuvmpc.Pid")};
           }), py::arg("vehicle"), py::arg("Ts"));
  py::class_<FuzzyPid, PyController>(m, "FuzzyPid", "Self-tuning fuzzy PID; keyword settings as [fuzzy_pid]")
      .def(py::init([](const PyVehicle& v, double Ts, const py::kwargs& kw) {
             return FuzzyPid{make_builtin<FuzzyPidController, FuzzyPidSettings>(v, Ts, kw, "uuvmpc.FuzzyPid")};
           }), py::arg("vehicle"), py::arg("Ts"));
  py::class_<Lqr, PyController>(m, "Lqr", "Adaptive LQR; keyword settings as [lqr] (state_weight, input_weight, ...), plus sensors= "
                                  "and estimator= as Mpc")
      .def(py::init([](const PyVehicle& v, double Ts, const py::kwargs& kw) {
             return Lqr{make_builtin<LqrController, LqrSettings>(v, Ts, kw, "uuvmpc.Lqr")};
           }), py::arg("vehicle"), py::arg("Ts"));

  py::class_<RunResult>(m, "RunResult", "One closed-loop run: logged samples (numpy) and metrics")
      .def_readonly("scenario", &RunResult::scenario)
      .def_readonly("controller", &RunResult::controller)
      .def_readonly("t", &RunResult::t)
      .def_readonly("x", &RunResult::x, "true state, N x 8 [u v w r xi eta zeta psi]")
      .def_readonly("thrust", &RunResult::thrust, "delivered thrust, N x 4")
      .def_readonly("command", &RunResult::command, "commanded thrust, N x 4")
      .def_readonly("reference", &RunResult::reference, "N x 4 [xi eta zeta psi]")
      .def_readonly("roll_pitch", &RunResult::roll_pitch, "N x 4 [p q phi theta] (zero for the 4-DOF plant)")
      .def_readonly("status", &RunResult::status, "step status per sample")
      .def_readonly("metrics", &RunResult::metrics, "what metrics.json holds")
      .def("__repr__", [](const RunResult& r) {
        return fmt::format("<uuvmpc.RunResult {} / {}: {} samples>", r.scenario, r.controller, r.t.size());
      });

  m.def("run", &run, py::arg("scenario"), py::arg("controller") = "mpc", py::kw_only(), py::arg("set") = py::none(),
        "Runs a scenario (path or Scenario) with a controller: a name, a uuvmpc controller, or an object with "
        "step(y, reference) -> 4 numbers (and optionally reset(x0, u0))");
  m.def("solve_qp", &python::solve_qp, py::arg("H"), py::arg("f"), py::arg("A") = py::none(), py::arg("b") = py::none(),
        py::kw_only(), py::arg("solver") = "active-set", py::arg("max_sweeps") = 0, py::arg("textbook") = false,
        py::arg("Aeq") = py::none(), py::arg("beq") = py::none(), py::arg("lb") = py::none(), py::arg("ub") = py::none(),
        "min 1/2 x'Hx + f'x s.t. Ax <= b, Aeq x = beq, lb <= x <= ub (lb, ub: -inf / +inf for no bound); "
        "the dict `uuvmpc qp` prints");
}
