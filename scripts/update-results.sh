#!/usr/bin/env bash
# Regenerates the paper's results table of docs/results.md (between the results markers) from
# `uuvmpc paper`, so that the docs show what the tool prints today (tests/app/paper_test.cpp
# checks it). Needs the default build: `cmake --build --preset default --target uuvmpc`.
set -euo pipefail
cd "$(dirname "$0")/.."
doc=docs/results.md
out=$(mktemp -d)
build/default/bin/uuvmpc paper --no-plots --out "$out" >/dev/null
awk -v tables="$out/tables.md" '
  /<!-- results:begin -->/ { print; while ((getline line < tables) > 0) print line; skip = 1; next }
  /<!-- results:end -->/ { skip = 0 }
  !skip { print }
' "$doc" > "$out/results.md"
mv "$out/results.md" "$doc"
rm -rf "$out"
echo "$doc results table updated"
