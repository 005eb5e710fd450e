#!/usr/bin/env bash
# Builds the default preset, runs the QP study (recording the closed-loop QPs) and the benchmark
# programs, and prints what the numbers were measured on. Results go to build/bench-results/.
#
#   scripts/bench.sh                 # everything
#   MIN_TIME=0.5 scripts/bench.sh    # longer runs per benchmark (default 0.2 s; shared machines)
#   scripts/bench.sh --baseline [REV] [--rounds N]
#                                    # this tree against revision REV (default 93a4b8b), side by side
#
# --baseline: builds REV (git archive into ${UUVMPC_BASELINE_DIR:-/tmp/uuvmpc-baseline-REV}, its
# own build/default, preset default, only the targets uuvmpc, mpc_bench and qp_bench; with ccache
# when it is installed, so rebuilding an unchanged REV costs seconds) and this tree's same
# targets; records the QPs once with this tree's `uuvmpc qp-study --qp-files` (both builds then
# solve the same QPs); then N rounds (default 3), alternating which build goes first (A B, B A,
# ...) so that load from other processes hits both alike, of: `uuvmpc run scenarios/hover.toml`
# without figures (each build with its own tree's scenario and vehicle files), mpc_bench and
# qp_bench. Prints a ratio table (this tree / REV): the hover mean step_time_s and solver_time_s
# of metrics.json (median over the rounds), and the median of every benchmark that exists in
# both builds ("n/a" for one that exists in only one). Results in build/bench-compare/.
#
# The default preset is RelWithDebInfo (-O2 -g) with assertions on (no NDEBUG): Eigen's allocation
# guard, which the tests rely on, is an eigen_assert. The times include those checks.
set -euo pipefail
cd "$(dirname "$0")/.."
min_time="${MIN_TIME:-0.2}"
if [ "${1:-}" = "--baseline" ]; then
  shift
  exec scripts/bench-baseline.sh "$@"
fi
results=build/bench-results

scripts/bootstrap.sh
cmake --preset default >/dev/null
cmake --build --preset default

mkdir -p "$results"
echo "== machine"
{
  echo "date:     $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "commit:   $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet HEAD -- 2>/dev/null || echo ' (work tree differs)')"
  echo "cores:    $(nproc)"
  echo "cpu:      $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
  echo "compiler: $(c++ --version | head -n1)"
  echo "load:     $(cut -d' ' -f1-3 /proc/loadavg) (1, 5, 15 min)"
  echo "build:    preset default (RelWithDebInfo, -O2 -g, assertions on)"
} | tee "$results/machine.txt"

echo "== qp-study"
build/default/bin/uuvmpc qp-study --out build/qp-study --qp-files | tee "$results/qp-study.txt"

common=(--benchmark_min_time="$min_time" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true)
echo "== mpc_bench"
build/default/bench/mpc_bench "${common[@]}" --benchmark_out="$results/mpc_bench.json" --benchmark_out_format=json
echo "== qp_bench (generated QPs and the recorded ones of build/qp-study)"
UUVMPC_QP_BENCH_DIR=build/qp-study build/default/bench/qp_bench "${common[@]}" \
  --benchmark_out="$results/qp_bench.json" --benchmark_out_format=json
for b in build/default/bench/*_bench; do
  case "$(basename "$b")" in mpc_bench | qp_bench) continue ;; esac
  echo "== $(basename "$b")"
  "$b" "${common[@]}" --benchmark_out="$results/$(basename "$b").json" --benchmark_out_format=json
done
echo "== results in $results/ (machine.txt, qp-study.txt, *_bench.json) and build/qp-study/"
