#!/usr/bin/env python3
"""Runs MPC, PID and LQR on one scenario through the uuvmpc module and plots the evaluated
outputs and the thrust of each (matplotlib, Agg backend: writes a PNG, needs no display).

    PYTHONPATH=build/default/python /usr/bin/python3 examples/python/compare.py scenarios/depth.toml \
        --out compare.png [--duration 60] [--set mpc.Np=60 ...]
"""
import argparse
import json
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import uuvmpc  # noqa: E402

OUTPUTS = ["xi", "eta", "zeta", "psi"]
THRUSTS = ["Tx", "Ty", "Tz", "Mz"]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenario", type=pathlib.Path)
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("compare.png"))
    p.add_argument("--duration", type=float, help="override the scenario's duration, s")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key (value as JSON, e.g. mpc.Q=[1,1,1,1])")
    p.add_argument("--controllers", default="mpc,pid,lqr")
    a = p.parse_args()

    overrides = {}
    for item in a.set:
        key, _, value = item.partition("=")
        overrides[key] = json.loads(value)
    if a.duration is not None:
        overrides["duration"] = a.duration

    results = [uuvmpc.run(a.scenario, c, set=overrides) for c in a.controllers.split(",")]
    evaluated = [OUTPUTS.index(o["output"]) for o in results[0].metrics["outputs"]] or [2]

    # One colour per controller in every panel (the tool's figures use the same ones).
    colours = {"mpc": "#1f77b4", "lqr": "#2ca02c", "pid": "#d62728", "fuzzy-pid": "#ff7f0e", "nmpc": "#9467bd"}
    colour = {r.controller: colours.get(r.controller, f"C{4 + k}") for k, r in enumerate(results)}
    fig, axes = plt.subplots(len(evaluated) + 1, 1, figsize=(8, 2.6 * (len(evaluated) + 1)), sharex=True)
    for ax, i in zip(axes, evaluated):
        scale = 180 / np.pi if i == 3 else 1.0
        for r in results:
            ax.plot(r.t, r.x[:, 4 + i] * scale, color=colour[r.controller], label=r.controller)
        ax.plot(results[0].t, results[0].reference[:, i] * scale, "k--", lw=0.8, label="reference")
        ax.set_ylabel(f"{OUTPUTS[i]} [{'deg' if i == 3 else 'm'}]")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax = axes[-1]
    styles = ["-", "--", ":", "-."]  # the thrust by line style, the controller by its colour
    for r in results:
        for j in range(4):
            if np.any(r.thrust[:, j] != 0):
                ax.plot(r.t, r.thrust[:, j], styles[j], color=colour[r.controller], label=f"{r.controller} {THRUSTS[j]}")
    ax.set_ylabel("thrust [N, N m]")
    ax.set_xlabel("t [s]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    fig.suptitle(f"{results[0].scenario}: " + ", ".join(r.controller for r in results))
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)

    for r in results:
        cells = [f"{o['output']}: overshoot {o['overshoot_pct']:.2f} %, settling {o['settling_time_s']} s"
                 for o in r.metrics["outputs"]]
        print(f"{r.controller:>4}  " + "; ".join(cells))
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
