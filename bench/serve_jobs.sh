#!/usr/bin/env bash
# The viewer's speed (docs/api.md "Speed"): starts `lfd serve` on a free port with a fresh work
# folder, runs one job of each kind on a display and scene (default lfd72, default), and prints
# each job's stage times, the emulated view's latency from three eyes (X-Lfd-View-Ms) and the
# central eye's metrics against the truth.
#   bench/serve_jobs.sh [LFD_BINARY] [DISPLAY] [SCENE]
set -euo pipefail
lfd=${1:-build/lfd}
display=${2:-lfd72}
scene=${3:-default}
work=$(mktemp -d /tmp/lfd-serve-bench-XXXXXX)
log="$work.log"
"$lfd" serve --port 0 --work "$work/serve" >"$log" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null; wait "$server" 2>/dev/null; rm -rf "$work" "$log"' EXIT
for _ in $(seq 100); do
  url=$(grep -o 'http://127.0.0.1:[0-9]*/' "$log" || true)
  [ -n "$url" ] && break
  sleep 0.2
done
[ -n "$url" ] || { echo "lfd serve did not start:"; cat "$log"; exit 1; }
field() { python3 -c "import json,sys; d=json.load(sys.stdin); print($1)"; }
run() {
  local job
  job=$(curl -sf -d '' "${url}api/jobs?display=$display&$1" | field 'd["job"]')
  while curl -sf "${url}api/jobs/$job" | grep -q '"state":"running"'; do sleep 0.5; done
  echo "$1: $(curl -sf "${url}api/jobs/$job" | field 'd["state"], {k: round(v, 2) for k, v in d["seconds"].items()}, d.get("error", "")')"
  for x in -300 0 300; do
    echo "  view x=$x: $(curl -s -o /dev/null -D - "${url}api/jobs/$job/view.png?x=$x" | tr -d '\r' | sed -n 's/^X-Lfd-View-Ms: //Ip') ms"
  done
  echo "  central eye vs truth: $(curl -s "${url}api/jobs/$job/metrics")"
}
run "scene=$scene"
run "scene=$scene&retarget=adaptive"
run "scene=$scene&method=plain"
start=$(date +%s.%N)
curl -sf -o /dev/null "${url}api/jobs/3/masks/0.png"
echo "  usage masks on first request: $(python3 -c "print(round($(date +%s.%N) - $start, 2))") s"
run "scene=$scene&method=all-in-focus"
run "scene=$scene&method=all-in-focus&retarget=adaptive"
run "capture=job_003/capture&method=plain"
