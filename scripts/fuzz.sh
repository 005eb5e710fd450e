#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`: clang, -fsanitize=fuzzer,address,undefined) and
# runs each one on a copy of its seed corpus (fuzz/corpus/<target>/), one after the other.
#   scripts/fuzz.sh [RUNS] [TARGET...]      RUNS default 1000000; TARGETs: vehicle scenario qp
#                                          campaign trajectory runs (default: all)
# New crash reproducers land in build/fuzz/findings/<target>/ (crash-*, leak-*, timeout-*): copy
# each into fuzz/corpus/<target>/ once it is fixed, so that fuzz.replay.<target> keeps it.
# One process per target (no -jobs/-workers: libFuzzer would then log to fuzz-N.log). The log of each run (with libFuzzer's final cov/ft figures) is build/fuzz/logs/<target>.log.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-1000000}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(vehicle scenario qp campaign trajectory runs)
# clang and libFuzzer are needed for this path only: the default build and tests use g++.
UUVMPC_EXTRA_PACKAGES="clang libclang-rt-14-dev libfuzzer-14-dev" scripts/bootstrap.sh
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target "${targets[@]/#/uuvmpc_fuzz_}"
for t in "${targets[@]}"; do
  work=build/fuzz/corpus/$t
  mkdir -p "$work" "build/fuzz/findings/$t" build/fuzz/logs
  cp -n fuzz/corpus/"$t"/* "$work"/ 2>/dev/null || true
  echo "fuzz: $t, $runs runs"
  TMPDIR=${TMPDIR:-/dev/shm} nice -n 10 build/fuzz/fuzz/uuvmpc_fuzz_"$t" -runs="$runs" -max_len=65536 -timeout=10 \
    -rss_limit_mb=2048 -artifact_prefix="build/fuzz/findings/$t/" -print_final_stats=1 "$work" \
    2>&1 | tee "build/fuzz/logs/$t.log" | grep -E "^#[0-9]+ +(INITED|DONE)|^(stat::|==|SUMMARY)" || true
done
