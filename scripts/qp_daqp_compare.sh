#!/usr/bin/env bash
# The active-set solver against DAQP on the same QPs (bench/qp_daqp_compare.cpp says how it
# times them). DAQP is not part of this project and is never copied into it. Either give the
# script DAQP's sources (a clone or release of github.com/darnstrom/daqp, anywhere outside this
# repository), and it builds them in its temporary folder, outside the project's build:
#
#   DAQP_SRC=/path/to/daqp scripts/qp_daqp_compare.sh [--reps N] FILE.json ...   # QP files of `uuvmpc qp`
#   DAQP_SRC=/path/to/daqp scripts/qp_daqp_compare.sh --random 100 200 10        # 10 random dense QPs
#
# or a DAQP you built and installed yourself:
#
#   DAQP_INCLUDE=/path/to/daqp/include DAQP_LIB=/path/to/libdaqpstat.a scripts/qp_daqp_compare.sh ...
#
# It builds the library's qp layer with the default preset, compiles the comparison program
# into the temporary folder (removed at exit) and runs it. Arguments go to the program.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if [ -n "${DAQP_SRC:-}" ]; then
  [ -f "$DAQP_SRC/CMakeLists.txt" ] && [ -f "$DAQP_SRC/include/api.h" ] ||
    { echo "qp_daqp_compare.sh: DAQP_SRC=$DAQP_SRC is not DAQP's source tree (CMakeLists.txt, include/api.h)" >&2; exit 2; }
  # Release (-O3 in DAQP's own flags): DAQP at its best.
  cmake -S "$DAQP_SRC" -B "$tmp/daqp-build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$tmp/daqp-build" --target daqpstat >/dev/null
  DAQP_INCLUDE="$DAQP_SRC/include"
  DAQP_LIB="$(find "$tmp/daqp-build" -name 'libdaqpstat.a' | head -n1)"
fi
: "${DAQP_INCLUDE:?set DAQP_SRC to DAQP's sources, or DAQP_INCLUDE and DAQP_LIB to a DAQP you built}"
: "${DAQP_LIB:?set DAQP_LIB to DAQP's library (libdaqpstat.a or libdaqp.so)}"
[ -f "$DAQP_INCLUDE/api.h" ] || { echo "qp_daqp_compare.sh: no api.h in $DAQP_INCLUDE" >&2; exit 2; }
[ -f "$DAQP_LIB" ] || { echo "qp_daqp_compare.sh: no file $DAQP_LIB" >&2; exit 2; }
cmake --preset default >/dev/null
cmake --build --preset default --target uuvmpc_qp uuvmpc_core >/dev/null
# The same optimisation as the default preset (-O2), assertions on as there.
c++ -std=c++20 -O2 -I src -isystem /usr/include/eigen3 -isystem "$DAQP_INCLUDE" \
  bench/qp_daqp_compare.cpp build/default/src/libuuvmpc_qp.a build/default/src/libuuvmpc_core.a \
  "$DAQP_LIB" -lfmt -lm -o "$tmp/qp_daqp_compare"
echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ), commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown), $(nproc) cores"
"$tmp/qp_daqp_compare" "$@"
