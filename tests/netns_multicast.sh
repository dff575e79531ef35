#!/usr/bin/env bash
# Runs a test binary's norm:// multicast tests inside a fresh network namespace whose loopback
# has multicast on and a 224.0.0.0/4 route (docs/cluster.md): real multicast, nothing leaves the
# machine. Needs root or CAP_NET_ADMIN (CI has it); fails, loudly, without.
#   tests/netns_multicast.sh TEST_BINARY GTEST_FILTER
set -euo pipefail
bin=${1:?usage: netns_multicast.sh TEST_BINARY GTEST_FILTER}
filter=${2:?usage: netns_multicast.sh TEST_BINARY GTEST_FILTER}
ns="lfd-mcast-$$"
if ! ip netns add "$ns" 2>/tmp/"$ns".err; then
  echo "netns_multicast.sh: cannot create a network namespace ($(cat /tmp/"$ns".err)); run as root or with CAP_NET_ADMIN" >&2
  rm -f /tmp/"$ns".err
  exit 1
fi
rm -f /tmp/"$ns".err
trap 'ip netns del "$ns" 2>/dev/null || true' EXIT
ip netns exec "$ns" ip link set lo up multicast on
ip netns exec "$ns" ip route add 224.0.0.0/4 dev lo
# A group and port of this run's own, so concurrent runs do not hear each other.
port=$(( 20000 + $$ % 20000 ))
ip netns exec "$ns" env LFD_NORM_ENDPOINT="norm://224.1.2.3:$port" timeout 120 "$bin" --gtest_filter="$filter"
