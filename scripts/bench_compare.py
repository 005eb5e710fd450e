#!/usr/bin/env python3
"""Ratio table of scripts/bench.sh --baseline: OUT/base and OUT/head hold, per round k,
hover-k/metrics.json, mpc_bench-k.json and qp_bench-k.json. Prints markdown: the hover means
(median over the rounds), then the median over every repetition of every round of each benchmark's
CPU time and of its step counters, with the ratio this tree / baseline ("n/a" where a benchmark
exists in one build only). A benchmark of this tree named ...Prepared/... (qp_bench: the recorded QPs
solved with the constraint matrix prepared once, as this tree's MPC solves them) that the baseline
lacks is compared with the baseline's benchmark of the same name without "Prepared" (the same QPs,
the matrix passed with every solve, as the baseline's MPC solves them)."""
import glob
import json
import os
import statistics
import sys


def hover(side_dir):
    step, solver, step_max, step_median = [], [], [], []
    for path in sorted(glob.glob(os.path.join(side_dir, "hover-*", "metrics.json"))):
        with open(path) as f:
            m = json.load(f)
        step.append(m["step_time_s"]["mean"])
        step_max.append(m["step_time_s"]["max"])
        if "median" in m["step_time_s"]:  # since 68815c9
            step_median.append(m["step_time_s"]["median"])
        solver.append(m["solver_time_s"]["mean"])
    return step, solver, step_max, step_median


def benchmarks(side_dir):
    """name -> {"cpu": [...], "unit": str, counters: [...]} over the repetitions of all rounds."""
    runs = {}
    for path in sorted(glob.glob(os.path.join(side_dir, "*_bench-*.json"))):
        program = os.path.basename(path).split("_bench-")[0]
        with open(path) as f:
            data = json.load(f)
        for b in data.get("benchmarks", []):
            if b.get("run_type", "iteration") != "iteration" or b.get("error_occurred"):
                continue
            name = b.get("run_name", b["name"])
            entry = runs.setdefault(name, {"program": program, "unit": b.get("time_unit", "ns"), "cpu": [],
                                           "step_median_us": [], "step_max_us": [], "qp_us": []})
            entry["cpu"].append(b["cpu_time"])
            for c in ("step_median_us", "step_max_us", "qp_us"):
                if c in b:
                    entry[c].append(b[c])
    return runs


def med(values):
    return statistics.median(values) if values else None


def fmt(v, digits=3):
    return "n/a" if v is None else f"{v:.{digits}g}"


def ratio(new, old):
    return "n/a" if new is None or old is None or old == 0 else f"**{new / old:.2f}x**"


def main():
    out, rev = sys.argv[1], sys.argv[2]
    base_dir, head_dir = os.path.join(out, "base"), os.path.join(out, "head")
    bs, bq, bmax, bmed = hover(base_dir)
    hs, hq, hmax, hmed = hover(head_dir)
    print(f"## This tree against {rev} (ratio = this / {rev}; < 1 is faster)\n")
    print(f"Hover (`uuvmpc run scenarios/hover.toml`, no figures), median over {len(hs)} / {len(bs)} rounds:\n")
    print(f"| metrics.json | {rev} | this tree | ratio |")
    print("|---|---|---|---|")
    to_us = lambda v: None if v is None else 1e6 * v
    print(f"| step_time_s mean (us) | {fmt(to_us(med(bs)))} | {fmt(to_us(med(hs)))} | {ratio(med(hs), med(bs))} |")
    print(f"| solver_time_s mean (us) | {fmt(to_us(med(bq)))} | {fmt(to_us(med(hq)))} | {ratio(med(hq), med(bq))} |")
    print(f"| step_time_s median (us) | {fmt(to_us(med(bmed)))} | {fmt(to_us(med(hmed)))} | {ratio(med(hmed), med(bmed))} |")
    print(f"| step_time_s max (us) | {fmt(to_us(med(bmax)))} | {fmt(to_us(med(hmax)))} | {ratio(med(hmax), med(bmax))} |")
    worst = lambda mx, md: [a / b for a, b in zip(mx, md)] if md and len(md) == len(mx) else []
    print(f"| step_time_s max / median (one run) | {fmt(med(worst(bmax, bmed)))} | {fmt(med(worst(hmax, hmed)))} | |")
    b, h = benchmarks(base_dir), benchmarks(head_dir)
    print("\nBenchmarks, median CPU time over every repetition of every round "
          "(step median / max: the benchmark's own single-step counters, us):\n")
    print(f"| benchmark | unit | {rev} | this tree | ratio | step median {rev} / this | step max / median, this |")
    print("|---|---|---|---|---|---|---|")
    for name in sorted(set(b) | set(h), key=lambda n: ((b.get(n) or h.get(n))["program"], n)):
        old, new = b.get(name), h.get(name)
        label = name
        if old is None and "Prepared" in name and name.replace("Prepared", "") in b:
            old = b[name.replace("Prepared", "")]
            label = f"{name} (against {rev}'s {name.replace('Prepared', '')})"
        unit = (old or new)["unit"]
        o = med(old["cpu"]) if old else None
        n = med(new["cpu"]) if new else None
        steps = ""
        worst = ""
        if (old and old["step_median_us"]) or (new and new["step_median_us"]):
            om = med(old["step_median_us"]) if old else None
            nm = med(new["step_median_us"]) if new else None
            steps = f"{fmt(om)} / {fmt(nm)}"
            if new and new["step_max_us"] and nm:
                worst = f"{med(new['step_max_us']) / nm:.1f}"
        print(f"| {label} | {unit} | {fmt(o)} | {fmt(n)} | {ratio(n, o)} | {steps} | {worst} |")


if __name__ == "__main__":
    main()
