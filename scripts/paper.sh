#!/usr/bin/env bash
# The README's main command: installs what is missing, builds the command line (only), reproduces
# the paper.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh --target uuvmpc
build/default/bin/uuvmpc paper --out "${1:-results/paper}"
