"""The Python module over the C++ core: vehicle model, plant, controllers, runs, QP, errors."""
import csv
import json
import subprocess
import sys

import numpy as np
import pytest

import uuvmpc


def test_model_is_the_exact_quasi_lpv_form(jiaolong):
    rng = np.random.default_rng(3)
    for _ in range(5):
        x = rng.normal(size=8) * np.array([1, 0.3, 0.3, 0.1, 5, 5, 5, 1])
        u = rng.normal(size=4) * 1000
        xdot, A, B = jiaolong.model(x, u)
        assert xdot.shape == (8,) and A.shape == (8, 8) and B.shape == (8, 4)
        np.testing.assert_allclose(xdot, A @ x + B @ u + jiaolong.d, rtol=1e-12, atol=1e-12)
    assert jiaolong.d.shape == (8,)


def test_model_matches_the_cli(jiaolong, root, cli):
    out = subprocess.run([cli, "model", "--vehicle", root / "vehicles/jiaolong.toml", "--state",
                          "1,0.2,0.1,0.05,0,0,0,0.3", "--thrust", "1000,0,0,0"],
                         check=True, capture_output=True, text=True).stdout
    j = json.loads(out)
    xdot, A, B = jiaolong.model([1, 0.2, 0.1, 0.05, 0, 0, 0, 0.3], [1000, 0, 0, 0])
    np.testing.assert_allclose(xdot, j["xdot"], rtol=1e-15)
    np.testing.assert_allclose(A, j["A"], rtol=1e-15)
    np.testing.assert_allclose(B, j["B"], rtol=1e-15)
    np.testing.assert_allclose(jiaolong.d, j["d"], rtol=1e-15)


def test_plant_step_and_advance_agree(jiaolong):
    a = uuvmpc.Plant(jiaolong, dt=0.01)
    b = uuvmpc.Plant(jiaolong, dt=0.01)
    for _ in range(100):
        a.step([0, 0, 1000, 0])
    b.advance([0, 0, 1000, 0], 1.0)
    np.testing.assert_allclose(a.state, b.state, rtol=1e-12, atol=1e-15)
    assert a.time == pytest.approx(1.0)
    assert a.state[6] > 0  # heave thrust pushes down (zeta positive down)
    assert a.thrust[2] > 0


def test_plant_free_surface_floats_a_buoyant_rov(root):
    # The small ROV (3 N buoyant, body.height 0.40 m) from 2 m with no thrust: at rest partly
    # emerged, f* = (B - W) / B (sim/free_surface.hpp); without the surface it rises into the air.
    rov = uuvmpc.load_vehicle(root / "vehicles/small-rov.toml")
    W = 30.0 * 9.80665
    B = W + 3.0
    f_star = (B - W) / B
    start = [0, 0, 0, 0, 0, 0, 2.0, 0]
    p = uuvmpc.Plant(rov, state=start)
    p.advance([0, 0, 0, 0], 200.0)
    assert p.state[6] == pytest.approx(0.40 * (0.5 - f_star), abs=1e-5)
    assert p.emerged_fraction == pytest.approx(f_star, abs=1e-4)
    air = uuvmpc.Plant(rov, state=start, free_surface=False)
    air.advance([0, 0, 0, 0], 60.0)
    assert air.state[6] < -2.0
    assert air.emerged_fraction == 0.0


def test_builtin_controllers_step(jiaolong):
    for c in (uuvmpc.Mpc(jiaolong, 0.5, Np=30, Nc=3, Q=[100, 100, 100, 1000], solver="active-set"),
              uuvmpc.Pid(jiaolong, 0.5, kp=[1000, 1000, 1000, 1000]),
              uuvmpc.Lqr(jiaolong, 0.5),
              uuvmpc.FuzzyPid(jiaolong, 0.5)):
        c.reset(np.zeros(8), np.zeros(4))
        command, info = c.step([0, 0, 0, 0], [0, 0, 1, 0])
        assert command.shape == (4,)
        assert info["status"] == "ok", c.name
        assert command[2] > 0, c.name
        keys = {"status", "qp_iterations", "active_constraints", "solve_time_s", "qp_max_violation"}
        assert set(info) == (keys | {"plan"} if c.name == "mpc" else keys)
    assert uuvmpc.Mpc(jiaolong, 0.5).name == "mpc"


def fine_roll_out(jiaolong, plan, Ts):
    # The plan's thrusts through the nonlinear model with the thrusters' lag, the slow force held
    # (earth-frame north and east turned into the body), by RK4 at Ts / 100.
    tau = jiaolong.to_dict()["thrusters"]["time_constant"]
    x, T, d = plan["x0"].copy(), plan["delivered_thrust"].copy(), plan["slow_force"]

    def rhs(x, T, u):
        c, s = np.cos(x[7]), np.sin(x[7])
        force = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2], d[3]])
        return jiaolong.model(x, T + force)[0], (u - T) / tau

    h, out = Ts / 100, []
    for u in plan["thrust"]:
        for _ in range(100):
            k1 = rhs(x, T, u)
            k2 = rhs(x + h / 2 * k1[0], T + h / 2 * k1[1], u)
            k3 = rhs(x + h / 2 * k2[0], T + h / 2 * k2[1], u)
            k4 = rhs(x + h * k3[0], T + h * k3[1], u)
            x = x + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            T = T + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        out.append(x[4:8].copy())
    return np.array(out)


def test_mpc_plan_of_both_formulations(jiaolong):
    # The plan of step(): shapes, the first thrust is the command, and SQP's outputs are its
    # thrusts through the nonlinear model (1 mm); the LPV plan's are off by much more.
    errors = {}
    for name, kw in (("lpv", {}), ("rti", {"formulation": "rti"}),
                     ("sqp", {"formulation": "rti", "rti": {"max_iterations": 20, "tolerance": 1e-10}})):
        c = uuvmpc.Mpc(jiaolong, 0.5, **kw)
        c.reset(np.zeros(8))
        command, info = c.step([0, 0, 0, 0], [0, 0, 5, 0])
        for k in range(1, 6):
            command, info = c.step([0, 0, 0.05 * k * k, 0], [0, 0, 5, 0], t=0.5 * k)
        plan = info["plan"]
        Np = plan["thrust"].shape[0]
        assert plan["thrust"].shape == (Np, 4) and plan["outputs"].shape == (Np, 4) and plan["x0"].shape == (8,)
        assert np.allclose(plan["thrust"][0], command, rtol=1e-12, atol=1e-9), name
        errors[name] = np.abs(fine_roll_out(jiaolong, plan, 0.5)[:, :3] - plan["outputs"][:, :3]).max()
    assert errors["sqp"] <= 1e-3, errors
    assert errors["lpv"] > 10 * errors["sqp"], errors
    with pytest.raises(ValueError, match="formulation"):
        uuvmpc.Mpc(jiaolong, 0.5, formulation="nonlinear")
    with pytest.raises(ValueError, match="max_iterations"):
        uuvmpc.Mpc(jiaolong, 0.5, formulation="rti", rti={"max_iterations": 0})


def test_prepare_between_samples_changes_no_command(jiaolong):
    # Controller.prepare() moves the MPC's measurement-free work (model, prediction, QP factor)
    # between the samples; the commands stay the same bit for bit.
    prepared, plain = uuvmpc.Mpc(jiaolong, 0.5), uuvmpc.Mpc(jiaolong, 0.5)
    for c in (prepared, plain):
        c.reset(np.zeros(8))
    prepared.prepare()
    for k in range(12):
        y = [0.02 * k * k, 0.01 * k * k, 0.01 * k * k, 0.002 * k * k]
        a, _ = prepared.step(y, [2, 1, 1, 0.17], t=0.5 * k)
        b, _ = plain.step(y, [2, 1, 1, 0.17], t=0.5 * k)
        assert np.array_equal(a, b), k
        prepared.prepare()
    uuvmpc.Pid(jiaolong, 0.5).prepare()  # nothing to prepare: a no-op


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_run_gives_the_cli_numbers(root, cli, tmp_path):
    scenario = root / "scenarios/hover.toml"
    for controller in ("mpc", "lqr"):
        out = tmp_path / controller
        subprocess.run([cli, "run", scenario, "--controller", controller, "--no-plots", "--out", out],
                       check=True, capture_output=True)
        r = uuvmpc.run(scenario, controller)
        header, rows = read_csv(out / "trajectory.csv")
        assert header[:13] == ["t", "u", "v", "w", "r", "xi", "eta", "zeta", "psi", "Tx", "Ty", "Tz", "Mz"]
        assert len(rows) == len(r.t) and r.x.shape == (len(r.t), 8)
        assert header[17] == "sensor_fault" and all(row[17] == "0" for row in rows)  # no faults scripted
        assert header[18:22] == ["p", "q", "phi", "theta"]
        assert header[22:] == ["est_err_" + s for s in ("u", "v", "w", "r", "xi", "eta", "zeta", "psi")]
        rows = [row[:17] + row[18:22] for row in rows]
        cli_data = np.array(rows, dtype=float)
        mine = np.column_stack([r.t, r.x, r.thrust, r.reference, r.roll_pitch])
        # The CSV has 9 significant digits: the module's numbers written the same way are the same text.
        for k in range(0, len(rows), 7):
            assert rows[k][1:] == ["%.9g" % v for v in mine[k, 1:]], (controller, k)
        scale = np.maximum(np.abs(cli_data), 1e-6)
        rel = np.max(np.abs(mine - cli_data) / scale)
        print(f"{controller}: max relative difference to trajectory.csv {rel:.2e}")
        assert rel < 1e-8
        with open(out / "metrics.json") as f:
            metrics = json.load(f)
        for timing in ("solver_time_s", "step_time_s", "feedback_time_s"):  # wall-clock times differ from run to run
            metrics.pop(timing)
            r.metrics.pop(timing)
        assert r.metrics == metrics


def test_run_with_overrides_and_loaded_scenarios(root):
    sc = uuvmpc.load_scenario(root / "scenarios/depth.toml", set={"duration": 40, "mpc.Np": 30})
    assert sc.duration == 40 and sc.name == "depth"
    r = uuvmpc.run(sc, "mpc")
    assert r.t[-1] == pytest.approx(40.0) and len(r.t) == 81
    r2 = uuvmpc.run(sc, "mpc", set={"duration": 20})  # added to the scenario's own overrides
    assert r2.t[-1] == pytest.approx(20.0)
    np.testing.assert_array_equal(r2.x, r.x[:41])  # the same Np=30 run, cut short
    r3 = uuvmpc.run(root / "scenarios/depth.toml", "pid", set={"duration": 20})
    assert r3.controller == "pid" and r3.metrics["controller"] == "pid"
    # A built-in controller object runs as it is.
    c = uuvmpc.Mpc(sc.vehicle, sc.sample_time, Np=30, reference_time=[0, 0, 0, 0])  # as depth.toml's [mpc]
    r4 = uuvmpc.run(sc, c)
    np.testing.assert_array_equal(r4.x, r.x)


class DepthPd:
    """A user's own law: PD on depth, hold the rest at zero thrust."""

    def __init__(self, kp=800.0, kd=12000.0, ts=0.5):
        self.kp, self.kd, self.ts = kp, kd, ts
        self.prev = None
        self.resets = 0

    def reset(self, x0, u0):
        self.resets += 1
        self.prev = None

    def step(self, y, reference):
        z = y[2]
        rate = 0.0 if self.prev is None else (z - self.prev) / self.ts
        self.prev = z
        return [0.0, 0.0, self.kp * (reference[2] - z) - self.kd * rate, 0.0]


def test_run_metrics_carry_the_scenarios_settling_band(root):
    # 0.2 m position fixes: xi never settles in +-2 % of its 2 m step, but does in metrics.band.
    noisy = {"disturbance.noise_std": [0.2, 0.2, 0.015, 0.5], "duration": 200.0}
    hover = root / "scenarios/hover.toml"
    relative = {o["output"]: o for o in uuvmpc.run(hover, "lqr", set=noisy).metrics["outputs"]}
    assert relative["xi"]["settling_time_s"] is None
    assert relative["xi"]["settling_band"] == pytest.approx(0.04)
    r = uuvmpc.run(hover, "lqr", set={**noisy, "metrics.band.xi": 0.5})
    banded = {o["output"]: o for o in r.metrics["outputs"]}
    assert banded["xi"]["settling_time_s"] is not None and banded["xi"]["settling_band"] == 0.5
    assert banded["eta"]["settling_band"] == pytest.approx(0.02)  # not named: 2 % of its 1 m step
    assert r.metrics["settling_band"]["absolute"] == {"xi": 0.5, "eta": None, "zeta": None, "psi": None}
    assert "metrics.band: xi +-0.5 m; eta, zeta, psi: +-2 % of |step|" in r.metrics["definitions"][3]


def test_python_controller_reaches_the_depth(root):
    law = DepthPd()
    r = uuvmpc.run(root / "scenarios/depth.toml", law, set={"duration": 200})
    assert law.resets == 1
    assert r.controller == "DepthPd"
    assert abs(r.x[-1, 6] - 1.0) < 0.02
    assert set(r.status) == {"ok"}


class Failing:
    def __init__(self, after):
        self.after, self.n = after, 0

    def step(self, y, reference):
        self.n += 1
        if self.n > self.after:
            raise ZeroDivisionError("my law broke")
        return [0, 0, 100, 0]


def test_python_controller_errors_stop_the_run(root):
    law = Failing(after=3)
    with pytest.raises(RuntimeError, match=r"controller Failing failed at t = 1\.5 s") as e:
        uuvmpc.run(root / "scenarios/depth.toml", law)
    assert isinstance(e.value.__cause__, ZeroDivisionError)
    assert law.n == 4  # no further step after the failure

    class WrongSize:
        def step(self, y, reference):
            return [1, 2]

    with pytest.raises(RuntimeError, match="WrongSize failed at t = 0 s") as e:
        uuvmpc.run(root / "scenarios/depth.toml", WrongSize())
    assert isinstance(e.value.__cause__, ValueError)
    assert "must be a sequence of 4 numbers" in str(e.value.__cause__)


def test_solve_qp_known_answer():
    # min 1/2 |x|^2 - x0 - x1  s.t.  x0 + x1 <= 1  ->  x = (0.5, 0.5), lambda = 0.5
    for solver in ("active-set", "hildreth"):
        r = uuvmpc.solve_qp(np.eye(2), [-1, -1], [[1, 1]], [1], solver=solver)
        assert r["status"] == "solved", solver
        np.testing.assert_allclose(r["x"], [0.5, 0.5], atol=1e-9)
        np.testing.assert_allclose(r["lambda"], [0.5], atol=1e-9)
        assert r["objective"] == pytest.approx(-0.75)
        assert r["active_constraints"] == 1
    free = uuvmpc.solve_qp([[2.0, 0], [0, 4.0]], [-2, -4])
    np.testing.assert_allclose(free["x"], [1, 1])


def test_solve_qp_matches_the_cli(cli, tmp_path):
    problem = {"H": [[4, 1], [1, 2]], "f": [1, 1], "A": [[-1, 0], [0, -1], [1, 1]], "b": [0, 0, 0.5]}
    (tmp_path / "p.json").write_text(json.dumps(problem))
    for solver in ("active-set", "hildreth"):
        printed = json.loads(subprocess.run([cli, "qp", tmp_path / "p.json", "--solver", solver],
                                            check=True, capture_output=True, text=True).stdout)
        mine = uuvmpc.solve_qp(problem["H"], problem["f"], problem["A"], problem["b"], solver=solver)
        assert set(mine) == set(printed)
        for k, v in printed.items():
            if isinstance(v, list):
                np.testing.assert_allclose(mine[k], v, rtol=1e-15, atol=1e-300)
            else:
                assert mine[k] == v, k


def test_solve_qp_equalities_bounds_and_zero_rows(cli, tmp_path):
    # min 1/2 |x|^2 - x0 - x1 - x2  s.t.  x0 + x1 = 1 (Aeq), x2 <= 0.25 (ub), 0 <= -7e-18 (a zero
    # row whose b is round-off: it holds)  ->  x = (0.5, 0.5, 0.25)
    problem = {"H": np.eye(3).tolist(), "f": [-1, -1, -1], "A": [[0, 0, 0]], "b": [-7e-18],
               "Aeq": [[1, 1, 0]], "beq": [1], "lb": [None, None, None], "ub": [None, None, 0.25]}
    (tmp_path / "p.json").write_text(json.dumps(problem))
    inf = float("inf")
    for solver in ("active-set", "hildreth"):
        r = uuvmpc.solve_qp(problem["H"], problem["f"], problem["A"], problem["b"], solver=solver,
                            Aeq=problem["Aeq"], beq=problem["beq"], lb=[-inf] * 3, ub=[inf, inf, 0.25])
        assert r["status"] == "solved", solver
        np.testing.assert_allclose(r["x"], [0.5, 0.5, 0.25], atol=1e-9)
        np.testing.assert_allclose(r["lambda_eq"], [0.5], atol=1e-8)
        np.testing.assert_allclose(r["lambda_bounds"], [0, 0, 0.75], atol=1e-8)
        assert r["degenerate_rows"] == 1
        printed = json.loads(subprocess.run([cli, "qp", tmp_path / "p.json", "--solver", solver],
                                            check=True, capture_output=True, text=True).stdout)
        assert set(printed) == set(r)
        np.testing.assert_allclose(printed["x"], r["x"], rtol=1e-15, atol=1e-300)
    # A zero row with b = -1e-3 proves the QP infeasible.
    r = uuvmpc.solve_qp(np.eye(2), [1, 1], [[0, 0]], [-1e-3])
    assert r["status"] == "infeasible"
    # A positive semidefinite H: the active set's proximal iteration; Hildreth refuses it.
    r = uuvmpc.solve_qp([[1.0, 0], [0, 0]], [-1, -1], ub=[inf, 2.0])
    assert r["status"] == "solved"
    np.testing.assert_allclose(r["x"], [1, 2], atol=1e-9)
    with pytest.raises(ValueError, match=r"^solve_qp: key 'H': not_positive_definite \(Hildreth needs"):
        uuvmpc.solve_qp([[1.0, 0], [0, 0]], [-1, -1], ub=[inf, 2.0], solver="hildreth")
    with pytest.raises(ValueError, match=r"^solve_qp: key 'H': not_positive_semidefinite"):
        uuvmpc.solve_qp([[1.0, 0], [0, -1.0]], [-1, -1])
    with pytest.raises(ValueError, match=r"^solve_qp: key 'lb\[1\]': must be finite or -inf \(no bound\)$"):
        uuvmpc.solve_qp(np.eye(2), [1, 1], lb=[0, inf])
    with pytest.raises(ValueError, match=r"^solve_qp: key 'ub': must have 2 elements to match f \(got 3\)$"):
        uuvmpc.solve_qp(np.eye(2), [1, 1], ub=[0, 1, 2])
    with pytest.raises(ValueError, match=r"^solve_qp: keys 'Aeq' and 'beq' go together$"):
        uuvmpc.solve_qp(np.eye(2), [1, 1], Aeq=[[1, 1]])


@pytest.mark.parametrize("change, message", [
    ({"Aeq": [[1, 1]]}, "keys 'Aeq' and 'beq' go together"),
    ({"Aeq": [[1, 1], [1, 0]], "beq": [1]}, "key 'Aeq': has 2 rows but 'beq' has 1 elements"),
    ({"Aeq": [[1]], "beq": [1]}, "key 'Aeq': row 0 must be an array of 2 numbers"),
    ({"lb": [0]}, "key 'lb': must have 2 elements to match f (got 1)"),
    ({"ub": [0, "x"]}, "key 'ub[1]': must be a number or null"),
    ({"beq": [1], "Aeq": [[1, 1e999]]}, "number out of range"),
    ({"lbx": [0, 0]}, "unknown key 'lbx'"),
])
def test_qp_file_new_keys_bad_input(cli, tmp_path, change, message):
    problem = {"H": [[1, 0], [0, 1]], "f": [1, 1]}
    problem.update(change)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(problem).replace("Infinity", "1e999"))
    p = subprocess.run([cli, "qp", path], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    assert message in p.stderr
    assert str(path) in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def cli_error(cli, *args):
    p = subprocess.run([cli, *args], capture_output=True, text=True)
    assert p.returncode == 2
    return p.stderr.strip().removeprefix("uuvmpc: error: ")


def test_bad_input_raises_value_error_with_the_cli_message(root, cli, tmp_path):
    missing = str(tmp_path / "nope.toml")
    with pytest.raises(ValueError) as e:
        uuvmpc.load_vehicle(missing)
    assert str(e.value) == cli_error(cli, "vehicle", missing) == f"{missing}: no such file"

    bad = tmp_path / "bad.toml"
    bad.write_text((root / "scenarios/depth.toml").read_text().replace('vehicle = "../vehicles/',
                                                                         f'vehicle = "{root}/vehicles/')
                   .replace("\n[mpc]\n", "\n[mpc]\nNp = 401\n"))
    with pytest.raises(ValueError) as e:
        uuvmpc.load_scenario(bad)
    assert str(e.value) == cli_error(cli, "run", str(bad), "--no-plots", "--out", str(tmp_path / "o"))
    assert str(e.value) == f"{bad}: key 'mpc.Np': must be an integer in [0, 400] (got 401)"

    # The same through set=, and an unknown key.
    depth = str(root / "scenarios/depth.toml")
    with pytest.raises(ValueError, match=r"key 'mpc\.Np': must be an integer in \[0, 400\] \(got 401\)"):
        uuvmpc.run(depth, "mpc", set={"mpc.Np": 401})
    with pytest.raises(ValueError, match=r"depth\.toml: unknown key 'mpc\.Npp' \(did you mean 'Np'\?\)$"):
        uuvmpc.load_scenario(depth, set={"mpc.Npp": 3})
    # A setting the controller rejects, reported against the file as `uuvmpc run` does.
    with pytest.raises(ValueError, match=r"depth\.toml: key 'mpc\.Nc'"):
        uuvmpc.run(depth, "mpc", set={"mpc.Nc": 50, "mpc.Np": 10})


def test_bad_settings_raise_value_error(jiaolong):
    with pytest.raises(ValueError, match=r"^uuvmpc\.Mpc: unknown key 'Npp' \(did you mean 'Np'\?\)$"):
        uuvmpc.Mpc(jiaolong, 0.5, Npp=3)
    with pytest.raises(ValueError, match=r"^uuvmpc\.Mpc: key 'Np': must be an integer in \[0, 400\] \(got 401\)$"):
        uuvmpc.Mpc(jiaolong, 0.5, Np=401)
    with pytest.raises(ValueError, match=r"uuvmpc\.Mpc: key 'solver'"):
        uuvmpc.Mpc(jiaolong, 0.5, solver="simplex")
    with pytest.raises(ValueError, match=r"uuvmpc\.Pid: key 'kp'"):
        uuvmpc.Pid(jiaolong, 0.5, kp=[1, 2, 3])
    with pytest.raises(ValueError, match="sample_time"):
        uuvmpc.Lqr(jiaolong, -1.0)
    with pytest.raises(ValueError, match=r"^state: must be a sequence of 8 numbers$"):
        jiaolong.model([1, 2], [0, 0, 0, 0])
    with pytest.raises(ValueError, match="run: controller 'nope'"):
        uuvmpc.run(uuvmpc.load_scenario(jiaolong.file.replace("vehicles/jiaolong.toml", "scenarios/depth.toml")), "nope")
    with pytest.raises(ValueError, match=r"^solve_qp: key 'H': must be 2 x 2 to match f$"):
        uuvmpc.solve_qp([[1.0, 0.0]], [1, 2])


def test_compare_example_writes_a_figure(root, tmp_path):
    png = tmp_path / "compare.png"
    subprocess.run([sys.executable, root / "examples/python/compare.py", root / "scenarios/depth.toml",
                    "--duration", "20", "--out", png], check=True, capture_output=True)
    assert png.stat().st_size > 1000


def test_model_based_controllers_take_sensors_and_estimator(jiaolong):
    """sensors= (as a scenario's [sensors]) and estimator= (as [estimator]) reach the one estimator:
    noisier declared fixes make the MPC fit lower output weights (its noise budget) and both the
    MPC and the LQR trust a fix less, so the same first error moves less thrust."""
    noisy = {"position": {"noise_std": 0.5, "rate": 1.0, "latency": 1.0}, "heading": {"noise_std": 2.0}}

    def first_surge(c, y=(0, 0, 0, 0)):
        c.reset(np.zeros(8), np.zeros(4))
        command, info = c.step(list(y), [0.05, 0, 0, 0])  # small: within the rate limit
        assert info["status"] == "ok"
        return command[0]

    # The MPC fits lower output weights to noisier fixes: less thrust for the same error.
    clean = first_surge(uuvmpc.Mpc(jiaolong, 0.5))
    assert 0 < first_surge(uuvmpc.Mpc(jiaolong, 0.5, sensors=noisy)) < clean
    # Both filters trust a noisier fix less: a first fix 2 cm off the start moves the estimate,
    # and so the command, differently (the LQR's gains do not depend on the sensors).
    off = (0.02, 0, 0, 0)
    for make in (uuvmpc.Mpc, uuvmpc.Lqr):
        a = first_surge(make(jiaolong, 0.5), off)
        for kw in ({"sensors": noisy}, {"estimator": {"position_std": 0.5}}):
            b = first_surge(make(jiaolong, 0.5, **kw), off)
            assert abs(a - b) > 0.01 * abs(a), (make.__name__, kw)
    with pytest.raises(ValueError, match=r"sensors\.position.*noise_std"):
        uuvmpc.Mpc(jiaolong, 0.5, sensors={"position": {"noise_std": -1.0}})
    with pytest.raises(ValueError, match=r"estimator.*gate_sigma"):
        uuvmpc.Lqr(jiaolong, 0.5, estimator={"gate_sigma": 0.0})
    # The PIDs read the same filter as their navigation solution when a sensor is declared.
    with pytest.raises(ValueError, match=r"estimator.*gate_sigma"):
        uuvmpc.Pid(jiaolong, 0.5, sensors=noisy, estimator={"gate_sigma": 0.0})
    with pytest.raises(ValueError, match=r"navigation.*auto, raw, filter"):
        uuvmpc.FuzzyPid(jiaolong, 0.5, pid={"navigation": "kalman"})
    with pytest.raises(ValueError, match="expected a dict"):
        uuvmpc.Mpc(jiaolong, 0.5, sensors=0.2)
    # Reading the raw fixes, the PID's default bandwidth allows for the age of a 1 Hz fix that is
    # 1 s late; reading the filter (the default with a declared sensor) it need not.
    raw = first_surge(uuvmpc.Pid(jiaolong, 0.5, sensors=noisy, navigation="raw"))
    assert 0 < raw < first_surge(uuvmpc.Pid(jiaolong, 0.5))
    assert first_surge(uuvmpc.Pid(jiaolong, 0.5, sensors=noisy)) == pytest.approx(first_surge(uuvmpc.Pid(jiaolong, 0.5)))
