#!/usr/bin/env bash
# Bootstrap, configure and build the default preset: everything, or what the arguments name
# (they go to `cmake --build`, e.g. `scripts/build.sh --target uuvmpc`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
cmake --preset default >/dev/null
cmake --build --preset default "$@"
