#!/usr/bin/env bash
# The load figure of BENCHMARKS.md: starts auvhunt-world on a free loopback
# port, runs bench/world_load against it, and prints the server's peak and
# final resident memory.
#   scripts/load.sh [world_load flags...]   (default: 16 clients x 16 envs x 2000 steps)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin="${AUVHUNT_BIN_DIR:-$(dirname "$here")/build/bin}"
out=$(mktemp)
"$bin/auvhunt-world" --listen 127.0.0.1:0 > "$out" 2>/dev/null &
server=$!
trap 'kill $server 2>/dev/null; rm -f "$out"' EXIT
for _ in $(seq 100); do grep -q "listening on" "$out" && break; sleep 0.1; done
address=$(sed -n 's/.*listening on //p' "$out")
echo "load: auvhunt-world at $address, RSS at start $(awk '/VmRSS/ {print $2/1024 " MiB"}' /proc/$server/status)"
status=0
"$bin/world_load" --server "$address" "$@" || status=$?
awk '/VmHWM/ {peak=$2/1024} /VmRSS/ {now=$2/1024} END {printf "load: server RSS peak %.0f MiB, after the clients left %.0f MiB\n", peak, now}' /proc/$server/status
exit $status
