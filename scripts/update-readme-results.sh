#!/usr/bin/env bash
# Regenerates README.md's results table (between the results markers) from `uuvmpc paper`, so
# that the README shows what the tool prints today (tests/app/paper_test.cpp checks it).
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(mktemp -d)
build/default/bin/uuvmpc paper --no-plots --out "$out" >/dev/null
awk -v tables="$out/tables.md" '
  /<!-- results:begin -->/ { print; while ((getline line < tables) > 0) print line; skip = 1; next }
  /<!-- results:end -->/ { skip = 0 }
  !skip { print }
' README.md > "$out/README.md"
mv "$out/README.md" README.md
rm -rf "$out"
echo "README.md results table updated"
