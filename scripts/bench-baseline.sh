#!/usr/bin/env bash
# scripts/bench.sh --baseline [REV] [--rounds N]: this tree against revision REV, side by side.
# See scripts/bench.sh for what it does; docs/benchmarks.md ("Against the baseline") for the results.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
rev=93a4b8b
rounds=3
min_time="${MIN_TIME:-0.2}"
while (($#)); do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --rounds=*) rounds="${1#*=}"; shift ;;
    -h | --help) sed -n '2,30p' scripts/bench.sh; exit 0 ;;
    -*) echo "bench.sh --baseline: unknown option $1" >&2; exit 2 ;;
    *) rev="$1"; shift ;;
  esac
done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "bench.sh --baseline: --rounds needs a positive integer" >&2; exit 2; }
rev_hash=$(git rev-parse --verify --quiet "$rev^{commit}") || { echo "bench.sh --baseline: unknown revision $rev" >&2; exit 2; }
short=$(git rev-parse --short "$rev_hash")
base="${UUVMPC_BASELINE_DIR:-${TMPDIR:-/tmp}/uuvmpc-baseline-$short}"
out=build/bench-compare
targets=(uuvmpc mpc_bench qp_bench)

if command -v ccache >/dev/null; then
  export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}"
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-/work}"
fi
scripts/bootstrap.sh

echo "== build this tree ($(git rev-parse --short HEAD)$(git diff --quiet HEAD -- 2>/dev/null || echo ', work tree differs'))"
cmake --preset default >/dev/null
head_targets=("${targets[@]}")
[ -f bench/run_bench.cpp ] && head_targets+=(run_bench)
cmake --build --preset default --target "${head_targets[@]}"

echo "== build the baseline $short in $base"
if [ ! -f "$base/src/.uuvmpc-rev" ] || [ "$(cat "$base/src/.uuvmpc-rev")" != "$rev_hash" ]; then
  rm -rf "$base/src"
  mkdir -p "$base/src"
  git archive "$rev_hash" | tar -x -C "$base/src"
  echo "$rev_hash" > "$base/src/.uuvmpc-rev"
fi
(cd "$base/src" && cmake --preset default -DUUVMPC_BUILD_TESTS=OFF >/dev/null &&
  cmake --build --preset default --target "${targets[@]}")

A="$base/src"  # baseline tree
B="$root"      # this tree
rm -rf "$out"
mkdir -p "$out/base" "$out/head"
{
  echo "date:     $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "this:     $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- 2>/dev/null || echo ' (work tree differs)')"
  echo "baseline: $short ($(git log -1 --format=%cs "$rev_hash"))"
  echo "rounds:   $rounds (alternating order)"
  echo "cores:    $(nproc)"
  echo "cpu:      $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
  echo "compiler: $(c++ --version | head -n1)"
  echo "load:     $(cut -d' ' -f1-3 /proc/loadavg) (1, 5, 15 min) at the start"
} | tee "$out/machine.txt"

# The command line: build/default/bin/uuvmpc (older trees: build/default/src/uuvmpc).
cli_of() {
  local c
  for c in build/default/bin/uuvmpc build/default/src/uuvmpc; do
    if [ -x "$1/$c" ]; then echo "$1/$c"; return; fi
  done
  echo "bench.sh --baseline: no uuvmpc binary in $1/build/default" >&2
  exit 1
}
cli_A=$(cli_of "$A")
cli_B=$(cli_of "$B")
# Figures off: --no-figures where the build has it, --no-plots in older ones.
no_figures_flag() {
  if "$1" run --help 2>&1 | grep -q -- --no-figures; then echo --no-figures; else echo --no-plots; fi
}
flag_A=$(no_figures_flag "$cli_A")
flag_B=$(no_figures_flag "$cli_B")

echo "== record the QPs (this tree's qp-study --qp-files)"
"$cli_B" qp-study --out "$out/qp-study" --qp-files > "$out/qp-study.txt"

run_side() {  # side(base|head) tree cli flag round
  local side=$1 tree=$2 cli=$3 flag=$4 k=$5
  (cd "$tree" && "$cli" run scenarios/hover.toml "$flag" --out "$root/$out/$side/hover-$k" >/dev/null)
  "$tree/build/default/bench/mpc_bench" --benchmark_min_time="$min_time" --benchmark_repetitions=3 \
    --benchmark_out="$out/$side/mpc_bench-$k.json" --benchmark_out_format=json >/dev/null
  UUVMPC_QP_BENCH_DIR="$out/qp-study" "$tree/build/default/bench/qp_bench" \
    --benchmark_filter=Recorded --benchmark_min_time="$min_time" --benchmark_repetitions=3 \
    --benchmark_out="$out/$side/qp_bench-$k.json" --benchmark_out_format=json >/dev/null
  if [ -x "$tree/build/default/bench/run_bench" ]; then  # whole runs (not in older trees)
    "$tree/build/default/bench/run_bench" --benchmark_min_time="$min_time" --benchmark_repetitions=3 \
      --benchmark_out="$out/$side/run_bench-$k.json" --benchmark_out_format=json >/dev/null
  fi
}
for ((k = 1; k <= rounds; ++k)); do
  if ((k % 2)); then order=(base head); else order=(head base); fi
  for side in "${order[@]}"; do
    echo "== round $k/$rounds: $side"
    if [ "$side" = base ]; then run_side base "$A" "$cli_A" "$flag_A" "$k"; else run_side head "$B" "$cli_B" "$flag_B" "$k"; fi
  done
done
echo "load:     $(cut -d' ' -f1-3 /proc/loadavg) (1, 5, 15 min) at the end" | tee -a "$out/machine.txt"

python3 scripts/bench_compare.py "$out" "$short" | tee "$out/ratios.md"
echo "== results in $out/ (machine.txt, ratios.md, base/ and head/: metrics.json per round, *_bench-<round>.json)"
