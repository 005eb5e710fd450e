#!/usr/bin/env python3
"""The nonlinear MPC's speed against the LPV MPC's, measured in pairs (docs/benchmarks.md, "Nonlinear
MPC step"): each pair runs the LPV benchmark and the RTI benchmark of one window back to back (their
order alternating from pair to pair), so that a machine whose speed drifts over a minute slows both
alike, and takes the ratio of the pair. Prints a markdown table: per row the medians over the pairs
of the mean sample (prepare() + step()) and of the mean step() of each, and the ratio's median and
range.

  scripts/bench_pairs.py [--pairs N] [--min-time S] [--bench build/default/bench/mpc_bench]

Builds nothing: run scripts/bench.sh (or build the default preset) first."""
import argparse
import json
import statistics
import subprocess
import sys

# (row label, LPV benchmark, RTI benchmark): the hover windows of bench/mpc_bench.cpp.
ROWS = [
    ("Hildreth, transient", "BM_MpcStep/solver:0/phase:0", "BM_RtiMpcStep/solver:0/phase:0"),
    ("Hildreth, settled", "BM_MpcStep/solver:0/phase:1", "BM_RtiMpcStep/solver:0/phase:1"),
    ("Hildreth, whole hover", "BM_MpcStep/solver:0/phase:2", "BM_RtiMpcStep/solver:0/phase:2"),
    ("active set, transient", "BM_MpcStep/solver:1/phase:0", "BM_RtiMpcStep/solver:1/phase:0"),
    ("active set, settled", "BM_MpcStep/solver:1/phase:1", "BM_RtiMpcStep/solver:1/phase:1"),
    ("active set, whole hover", "BM_MpcStep/solver:1/phase:2", "BM_RtiMpcStep/solver:1/phase:2"),
    ("thruster MPC (Nc 3), Hildreth, whole", "BM_ThrusterMpcStep/solver:0/phase:2/Nc:3",
     "BM_RtiThrusterMpcStep/solver:0/phase:2/Nc:3"),
    ("thruster MPC (Nc 3), active set, whole", "BM_ThrusterMpcStep/solver:1/phase:2/Nc:3",
     "BM_RtiThrusterMpcStep/solver:1/phase:2/Nc:3"),
]


def run(bench, name, min_time):
    """(sample mean, step mean) in µs of one benchmark, run alone."""
    out = subprocess.run([bench, f"--benchmark_filter=^{name}$", f"--benchmark_min_time={min_time}",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True).stdout
    found = json.loads(out)["benchmarks"]
    if len(found) != 1:
        sys.exit(f"bench_pairs: {name} matched {len(found)} benchmarks in {bench}")
    return found[0]["sample_mean_us"], found[0]["step_mean_us"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=4)
    ap.add_argument("--min-time", type=float, default=0.5)
    ap.add_argument("--bench", default="build/default/bench/mpc_bench")
    args = ap.parse_args()
    print("| phase | LPV sample | RTI sample | **ratio** (range) | LPV step() | RTI step() | **ratio** (range) |")
    print("|---|---|---|---|---|---|---|")
    for label, lpv, rti in ROWS:
        pairs = []
        for i in range(args.pairs):
            first, second = (lpv, rti) if i % 2 == 0 else (rti, lpv)
            got = {first: run(args.bench, first, args.min_time)}
            got[second] = run(args.bench, second, args.min_time)
            pairs.append((got[lpv], got[rti]))
        med = statistics.median
        sample = [r[0] / l[0] for l, r in pairs]
        step = [r[1] / l[1] for l, r in pairs]
        print(f"| {label} | {med(l[0] for l, _ in pairs):.1f} µs | {med(r[0] for _, r in pairs):.1f} µs "
              f"| {med(sample):.2f}× ({min(sample):.2f}–{max(sample):.2f}) "
              f"| {med(l[1] for l, _ in pairs):.1f} µs | {med(r[1] for _, r in pairs):.1f} µs "
              f"| {med(step):.2f}× ({min(step):.2f}–{max(step):.2f}) |", flush=True)


if __name__ == "__main__":
    main()
