#!/usr/bin/env bash
# Bootstrap, configure and build the default preset.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
cmake --preset default >/dev/null
cmake --build --preset default
