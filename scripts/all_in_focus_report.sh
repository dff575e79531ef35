#!/usr/bin/env bash
# Regenerates docs/all-in-focus.md and its pictures from one run of
# `lfd study all-in-focus` (issue 10). Usage: scripts/all_in_focus_report.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=out/all-in-focus-study
"$build/lfd" study all-in-focus --out "$out" --data ../shared/data
cp "$out/all-in-focus.md" docs/all-in-focus.md
for f in "$out"/*.png "$out"/*.jpg; do cp "$f" "docs/images/aif_$(basename "$f")"; done
echo "wrote docs/all-in-focus.md and docs/images/aif_*.png"
