#!/usr/bin/env bash
# Regenerates the measured part of docs/all-in-focus.md (from "# Measured" on) and its pictures
# from one run of `lfd study all-in-focus` (issues 10, 27); the hand-written method before it
# stays as it is. Usage: scripts/all_in_focus_report.sh [BUILD_DIR] [study options…]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
out=out/all-in-focus-study
"$build/lfd" study all-in-focus --out "$out" --data ../shared/data "$@"
head=$(mktemp)
trap 'rm -f "$head"' EXIT
sed '/^# Measured$/,$d' docs/all-in-focus.md >"$head"
cat "$head" "$out/all-in-focus.md" >docs/all-in-focus.md.tmp
mv docs/all-in-focus.md.tmp docs/all-in-focus.md
for f in "$out"/*.png "$out"/*.jpg; do cp "$f" "docs/images/aif_$(basename "$f")"; done
echo "wrote docs/all-in-focus.md's measured part and docs/images/aif_*.png"
