#!/usr/bin/env bash
# Installs every Debian 12 package lfd needs to build, test and benchmark, and the browser
# test's npm package.
# Idempotent and non-interactive: safe to run again; does nothing when all is present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libgtest-dev libgmock-dev libbenchmark-dev
  libeigen3-dev
  libopencv-dev libopencv-contrib-dev
  libembree-dev libtbb-dev
  libtinygltf-dev libtinyobjloader-dev nlohmann-json3-dev
  libcli11-dev libspdlog-dev libfmt-dev
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev libx264-dev
  libzmq3-dev cppzmq-dev zlib1g-dev
  libglfw3-dev libgl-dev libopengl-dev libegl-dev libegl-mesa0 libgl1-mesa-dri xvfb xauth mesa-utils
  iproute2
  libcpp-httplib-dev libwebsocketpp-dev libasio-dev
  chromium
  clang-14 libclang-rt-14-dev libfuzzer-14-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Node and npm for the browser test: Debian's, unless the machine already has them (a Node
# distribution with its own npm conflicts with Debian's npm package).
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)

if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}" >&2
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The browser test's one npm package (playwright-core, pinned by tests/browser/package-lock.json;
# it drives Debian's Chromium and downloads no browser), into tests/browser/node_modules.
root=$(cd "$(dirname "$0")/.." && pwd)
if [ ! -f "$root/tests/browser/node_modules/playwright-core/package.json" ]; then
  echo "install-deps: npm ci in tests/browser" >&2
  (cd "$root/tests/browser" && npm ci --no-audit --no-fund --loglevel=error)
fi
