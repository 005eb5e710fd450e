#!/usr/bin/env bash
# The sanitizer suite: preset `debug` (AddressSanitizer and UBSan).
#   scripts/sanitize.sh         every test but the Python module and the install test (labels
#                               python, install: they test packaging, not the code the sanitizers
#                               watch, and would double the build time)
#   scripts/sanitize.sh --ci    the subset .ci/run runs after the test command, chosen for a
#                               30-minute CI on a 2-core machine: the library, the model, QP and
#                               plant tests (labels model, qp, sim) and the replay of every fuzz
#                               corpus (label fuzz: each parser, the controllers on every seed
#                               scenario, both QP solvers); docs/reliability.md has the timing
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
start=$(date +%s)
cmake --preset debug -DUUVMPC_BUILD_PYTHON=OFF >/dev/null
if [[ "${1:-}" == "--ci" ]]; then
  replays=$(sed -n 's/^set(UUVMPC_FUZZ_TARGETS \(.*\))$/\1/p' fuzz/CMakeLists.txt)
  cmake --build --preset debug --target uuvmpc_model_tests uuvmpc_qp_tests uuvmpc_sim_tests \
    $(for t in $replays; do echo "uuvmpc_replay_$t"; done)
  ctest --preset debug -L '^(model|qp|sim|fuzz)$'
else
  cmake --build --preset debug
  ctest --preset debug -LE 'python|install'
fi
echo "sanitize: build and tests took $(( $(date +%s) - start )) s"
