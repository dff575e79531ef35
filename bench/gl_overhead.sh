#!/usr/bin/env bash
# The wrapper's overhead on the program (docs/gl.md "Speed"): glxgears' own frame rate on an X
# server of its own (Xvfb, Mesa llvmpipe), alone and with liblfd_glwrap.so recording every
# frame to a file, interleaved so that drift in the machine's load hits both.
#
#   bench/gl_overhead.sh [BUILD_DIR] [ROUNDS] [SECONDS]
#   bench/gl_overhead.sh BUILD_DIR ROUNDS FRAMES core MODEL.gltf [K]
#     our core-profile program instead (tests/gl_core_model_app: FRAMES frames of MODEL cut K × K)
set -euo pipefail
build=${1:-build}
rounds=${2:-3}
seconds=${3:-5}
if [ "${4:-}" = core ]; then
  app=$(cd "$build" && pwd)/tests/gl_core_model_app
  wrapper=$(cd "$build" && pwd)/liblfd_glwrap.so
  model=${5:?the core mode needs a glTF model}
  k=${6:-8}
  frames=$seconds
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  core_fps() {  # the program prints "… (F frames/s)" when it is done
    xvfb-run -a env "$@" "$app" "$model" "$k" "$frames" 2>/dev/null | sed -n 's/.*(\([0-9.]*\) frames\/s).*/\1/p'
  }
  for r in $(seq "$rounds"); do
    plain=$(core_fps LFD_NONE=1)
    recorded=$(core_fps LD_PRELOAD="$wrapper" LFD_GL_STREAM="$work/s.lfdgl" LFD_GL_FRAMES=100000000)
    size=$(du -k "$work/s.lfdgl.partial" 2>/dev/null | cut -f1)
    rm -f "$work"/s.lfdgl*
    awk -v p="$plain" -v q="$recorded" -v kb="${size:-0}" -v r="$r" -v n="$frames" \
      'BEGIN {printf "round %d: gl_core_model_app %.0f frames/s alone, %.0f recording every frame (%.1f%% slower; %d KB written for %d frames)\n", r, p, q, 100 * (1 - q / p), kb, n}'
  done
  exit 0
fi
wrapper=$(cd "$build" && pwd)/liblfd_glwrap.so
[ -f "$wrapper" ] || { echo "no $wrapper (build the lfd_glwrap target)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fps() {  # glxgears prints "N frames in 5.0 seconds = F FPS" every 5 s; the last report counts
  timeout $((seconds + 2)) xvfb-run -a env "$@" glxgears 2>/dev/null | awk '/FPS/ {f = $(NF-1)} END {print f}' || true
}
for r in $(seq "$rounds"); do
  plain=$(fps LFD_NONE=1)
  recorded=$(fps LD_PRELOAD="$wrapper" LFD_GL_STREAM="$work/s.lfdgl" LFD_GL_FRAMES=100000000)
  size=$(du -k "$work/s.lfdgl.partial" 2>/dev/null | cut -f1)
  rm -f "$work"/s.lfdgl*
  awk -v p="$plain" -v q="$recorded" -v k="${size:-0}" -v r="$r" \
    'BEGIN {printf "round %d: glxgears %.0f frames/s alone, %.0f recording every frame (%.1f%% slower; %d KB written)\n", r, p, q, 100 * (1 - q / p), k}'
done
