#!/usr/bin/env bash
# The README's test command: installs what is missing, builds everything, runs every test
# (including install.find_package_examples: install into a temporary prefix, build examples/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
ctest --preset default
