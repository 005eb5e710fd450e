#!/usr/bin/env bash
# Regenerates every table of docs/nmpc.md (the LPV MPC against the nonlinear MPC: the paper's
# experiments, the large manoeuvres, the robustness and navigation campaigns) from the default
# build, which it brings up to date first (tests/app/nmpc_doc_test.cpp checks the tables; the
# step times are measured anew, on whatever machine runs this). About 3 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --build --preset default --target uuvmpc >/dev/null
python3 scripts/update-nmpc.py build/default/bin/uuvmpc
