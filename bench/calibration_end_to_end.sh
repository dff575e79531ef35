#!/usr/bin/env bash
# Display calibration end to end (docs/calibration.md): a true display perturbed from lfd72 by
# SEED, photographs of its patterns simulated, calibrated; then a scene's module images
# ray-traced for the true display (what a perfect calibration shows), for the calibrated one
# and for the design, each shown through the true display to eyes along the observer line and
# compared with the first.
#
#   bench/calibration_end_to_end.sh [BUILD_DIR] [SEED] [SCENE]
set -euo pipefail
build=${1:-build}
seed=${2:-1}
scene=${3:-default}
lfd=$(cd "$build" && pwd)/lfd
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$lfd" display perturb lfd72 --seed "$seed" --out true.json
/usr/bin/time -f "simulate-photos: %e s" "$lfd" display simulate-photos --display true.json --out photos 2>&1 | grep -v '^photographs' | tail -2
"$lfd" display calibrate --photos photos --out calibrated.json --truth true.json 2>/dev/null
for d in true calibrated lfd72; do
  display=$d; [ -f "$d.json" ] && display=$d.json
  "$lfd" scene render-display --scene "$scene" --display "$display" --out "r_$d" >/dev/null 2>&1
done
psnr() { "$lfd" compare "$1" "$2" --json | python3 -c 'import json,sys; print("%.2f" % json.load(sys.stdin)["psnr"])'; }
for x in -400 0 400; do
  for d in true calibrated lfd72; do
    "$lfd" emulate --display true.json --modules "r_$d" --any-display --eye "$x,0,2500" --out "e_${d}.png" >/dev/null 2>&1
  done
  echo "eye x = $x mm: through the true display, module images for the calibrated display $(psnr e_true.png e_calibrated.png) dB, for the design $(psnr e_true.png e_lfd72.png) dB"
done
