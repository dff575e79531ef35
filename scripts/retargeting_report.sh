#!/usr/bin/env bash
# Regenerates docs/retargeting.md and its pictures from one run of
# `lfd study retargeting` (issue 11). Usage: scripts/retargeting_report.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=out/retargeting-study
"$build/lfd" study retargeting --out "$out"
cp "$out/retargeting.md" docs/retargeting.md
for f in "$out"/*.png "$out"/*.jpg; do cp "$f" "docs/images/retarget_$(basename "$f")"; done
echo "wrote docs/retargeting.md and docs/images/retarget_*"
