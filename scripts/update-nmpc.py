#!/usr/bin/env python3
"""Regenerates every results table of docs/nmpc.md (LPV MPC against the nonlinear MPC) from the
uuvmpc of the default build. Each table sits between

    <!-- nmpc-table: ARGS -->   and   <!-- nmpc-table:end -->

where ARGS is the uuvmpc command that makes it (`compare SCENARIO --controllers mpc,nmpc` or
`campaign CAMPAIGN [--shard I/N]`); this script runs it with `--no-plots --out TMP` and writes:
  compare:  the summary table of comparison.md, then its step-legs table if there is one;
  campaign: the overview table of summary.md, then one table of the metric rows STEP_ROWS and the
            IAE and effort rows of every controller's section ("| mpc | zeta.iae | n | p5 ...").
tests/app/nmpc_doc_test.cpp rebuilds the tables the same way and compares them with the doc (all
columns but compare's two time columns, in us). The line after <!-- nmpc-machine --> is replaced
by the machine and its load when the tables were made. Usage: scripts/update-nmpc.py [UUVMPC] (default
build/default/bin/uuvmpc); scripts/update-nmpc.sh builds it first."""
import datetime
import os
import platform
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOC = os.path.join(ROOT, "docs", "nmpc.md")
BEGIN = re.compile(r"^<!-- nmpc-table: (.+) -->$")
END = "<!-- nmpc-table:end -->"
MACHINE = "<!-- nmpc-machine -->"
STEP_ROWS = ("steps", "status.ok")


def table_after(lines, start):
    """The first block of '|' lines at or after index start."""
    i = start
    while i < len(lines) and not lines[i].startswith("|"):
        i += 1
    out = []
    while i < len(lines) and lines[i].startswith("|"):
        out.append(lines[i])
        i += 1
    return out


def compare_table(out_dir):
    lines = open(os.path.join(out_dir, "comparison.md")).read().split("\n")
    tables = [table_after(lines, 0)]
    if "## Step legs" in lines:
        tables.append(table_after(lines, lines.index("## Step legs")))
    return tables


def campaign_table(out_dir):
    lines = open(os.path.join(out_dir, "summary.md")).read().split("\n")
    overview = table_after(lines, lines.index("## Overview"))
    rows = ["| controller | metric | n | p5 | p50 | p95 | max |", "|---|---|---|---|---|---|---|"]
    for row in overview[2:]:
        controller = row.split("|")[1].strip()
        for line in table_after(lines, lines.index("## " + controller))[2:]:
            metric = line.split("|")[1].strip()
            if metric in STEP_ROWS or metric.endswith(".iae") or metric.endswith(".effort"):
                rows.append("| " + controller + " " + line)
    return [overview, rows]


def make_table(uuvmpc, args):
    with tempfile.TemporaryDirectory() as tmp:
        command = [uuvmpc] + args.split() + ["--no-plots", "--out", tmp]
        if args.startswith("campaign "):
            command += ["--jobs", "2"]
        subprocess.run(command, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        tables = compare_table(tmp) if args.startswith("compare ") else campaign_table(tmp)
    return "\n\n".join("\n".join(t) for t in tables)


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_line():
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    return (f"Times measured {datetime.date.today().isoformat()} on {cpu_model()}, {os.cpu_count()} cores, "
            f"load average {load} (1, 5, 15 min) when the script started.")


def main():
    uuvmpc = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "default", "bin", "uuvmpc")
    text = open(DOC).read().split("\n")
    out, i, count = [], 0, 0
    while i < len(text):
        m = BEGIN.match(text[i])
        out.append(text[i])
        i += 1
        if text[i - 1] == MACHINE and i < len(text):
            out.append(machine_line())
            i += 1
            continue
        if not m:
            continue
        while i < len(text) and text[i] != END:
            i += 1
        if i == len(text):
            sys.exit(f"{DOC}: '{m.group(0)}' has no '{END}'")
        print(f"uuvmpc {m.group(1)}", file=sys.stderr)
        out.append(make_table(uuvmpc, m.group(1)))
        count += 1
    with open(DOC, "w") as f:
        f.write("\n".join(out))
    print(f"{DOC}: {count} tables updated", file=sys.stderr)


if __name__ == "__main__":
    main()
