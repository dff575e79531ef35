#!/usr/bin/env bash
# The live cluster's soak (docs/cluster.md "Soak"): a front end and N render nodes as separate
# processes on this machine, over ipc:// (or the endpoint given), for a stated time at a stated
# rate; every frame accounted for on every node, and each process's resident memory at start
# (after SETTLE seconds) and at the end, to show it is flat. Each node presents to a
# shared-memory ring of its own (/dev/shm/lfd-soak-PID-K, as for a display driver) unless
# PRESENT=none. Prints one JSON object.
#
#   [NODE_OPTIONS="--threads 1"] bench/cluster_soak.sh CAPTURE [SECONDS=300] [FPS=10] [NODES=4] [DISPLAY=lfd72] [extra frontend options…]
set -euo pipefail
LFD=${LFD:-build/lfd}
capture=$1; seconds=${2:-300}; fps=${3:-10}; nodes=${4:-4}; display=${5:-lfd72}; shift $(( $# < 5 ? $# : 5 ))
settle=10
work=$(mktemp -d /tmp/lfd-soak.XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
data="ipc://$work/data"; control="ipc://$work/control"
count=$(( seconds * fps ))
rss() { awk '/^VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }

pids=()
for ((k = 0; k < nodes; k++)); do
  present=()
  [ "${PRESENT:-shm}" = shm ] && present=(--shm "lfd-soak-$$-$k")
  "$LFD" ${NODE_OPTIONS:-} node --node "$k" ${NODE_FLAGS:---all-frames} "${present[@]}" --control "$control" --endpoint "$data" --idle-ms 5000 --json >"$work/node$k.json" 2>"$work/node$k.err" &
  pids+=($!)
done
"$LFD" frontend --capture "$capture" --display "$display" --endpoint "$data" --control "$control" \
  --nodes "$nodes" --wait-nodes "$nodes" --reduce node --codec h264 --preload --count "$count" --fps "$fps" --json "$@" \
  >"$work/front.json" 2>"$work/front.err" &
front=$!
sleep "$settle"
declare -A start_rss end_rss
start_rss[front]=$(rss $front)
for ((k = 0; k < nodes; k++)); do start_rss[$k]=$(rss ${pids[$k]}); done
sleep $(( seconds - 2 * settle > 0 ? seconds - 2 * settle : 1 ))
end_rss[front]=$(rss $front)
for ((k = 0; k < nodes; k++)); do end_rss[$k]=$(rss ${pids[$k]}); done
wait $front || { cat "$work/front.err" >&2; exit 1; }
for ((k = 0; k < nodes; k++)); do wait "${pids[$k]}" || { cat "$work/node$k.err" >&2; exit 1; }; done

python3 - "$work" "$nodes" "$seconds" "$fps" "${start_rss[front]}" "${end_rss[front]}" \
  $(for ((k = 0; k < nodes; k++)); do echo "${start_rss[$k]} ${end_rss[$k]}"; done) <<'PY'
import json, sys
work, nodes, seconds, fps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
rss = [int(x) for x in sys.argv[5:]]
front = json.load(open(f"{work}/front.json"))
out = {"seconds": seconds, "fps": fps, "nodes": nodes,
       "front_end": {k: front[k] for k in ("sent", "dropped", "fps", "bytes_per_frame", "bytes_per_frame_total", "mbps", "code")},
       "front_end_rss_kb": {"start": rss[0], "end": rss[1]}, "node": []}
lost = 0
for k in range(nodes):
    n = json.load(open(f"{work}/node{k}.json"))
    n_lost = front["sent"] - n["rendered"] - n["failed"]
    lost += n_lost
    out["node"].append({"node": k, "received": n["received"], "rendered": n["rendered"], "skipped": n["skipped"],
                        "rejected": n["rejected"], "failed": n["failed"], "late": n["late"],
                        "waiting_for_keyframe": n["waiting_for_keyframe"], "lost": n_lost,
                        "latency": n["latency"], "receive": n["receive"], "decode": n["decode"],
                        "convert": n["convert"], "present": n["present"],
                        "rss_kb": {"start": rss[2 + 2 * k], "end": rss[3 + 2 * k]}})
out["lost"] = lost
print(json.dumps(out, indent=1))
PY
