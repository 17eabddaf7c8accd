#!/usr/bin/env bash
# The learner service's figures of BENCHMARKS.md: the same training run
# in-process (`auvhunt train`), through auvhunt-learner on embedded worlds,
# and through it on one and on two local auvhunt-world servers (transitions/s
# from each run's metrics.csv); the time from StartRun to the first finished
# episode; GetRun / WatchRun cost on a long run's metrics; and Evaluate
# against `auvhunt eval` on the same checkpoint.
#   scripts/learner_service_bench.sh [EPISODES]   (default 24)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
bin="${AUVHUNT_BIN_DIR:-$root/build/bin}"
episodes="${1:-24}"
work=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; sleep 1; rm -rf "$work"' EXIT
flags=(--scenario training --episodes "$episodes" --warmup 1000 --eval-every 0 --seed 1)

# Starts server binary $2 on a free port and sets variable $1 to its address.
serve() {
  local log="$work/$2.$RANDOM.out"
  "$bin/$2" --listen 127.0.0.1:0 "${@:3}" > "$log" 2>/dev/null &
  pids+=($!)
  for _ in $(seq 100); do grep -q "listening on" "$log" && break; sleep 0.1; done
  printf -v "$1" '%s' "$(sed -n 's/.*listening on //p' "$log")"
}

# transitions/s of a run folder: its last metrics row's env_steps / wall_s.
rate() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
           { steps = $col["env_steps"]; wall = $col["wall_s"] }
           END { printf "%.1f transitions/s (%d transitions in %.1f s)", steps / wall, steps, wall }' \
    "$1/metrics.csv"
}

# Starts a run on the service at $1 and waits for its end; prints its folder.
service_run() {
  local runs="$2"
  local id
  id=$("$bin/auvhunt" jobs start --learner "$1" "${flags[@]}" | awk '{print $1}')
  "$bin/auvhunt" jobs watch "$id" --learner "$1" --interval 5 2> /dev/null
  echo "$runs/runs/$id"
}

"$bin/auvhunt" train "${flags[@]}" -q --out "$work/inproc" > /dev/null 2>&1
echo "in-process auvhunt train:          $(rate "$work/inproc")"

serve learner auvhunt-learner --runs "$work/embedded"
echo "service, embedded worlds:          $(rate "$(service_run "$learner" "$work/embedded")")"

serve world_a auvhunt-world
serve learner_a auvhunt-learner --runs "$work/one" --world "$world_a"
echo "service, one world server:         $(rate "$(service_run "$learner_a" "$work/one")")"

serve world_b auvhunt-world
serve learner_ab auvhunt-learner --runs "$work/two" --world "$world_a,$world_b"
echo "service, two world servers:        $(rate "$(service_run "$learner_ab" "$work/two")")"

# StartRun (the setup check included) and the first finished episode.
start=$(date +%s.%N)
id=$("$bin/auvhunt" jobs start --learner "$learner" "${flags[@]}" | awk '{print $1}')
answered=$(date +%s.%N)
until [ "$( (wc -l < "$work/embedded/runs/$id/metrics.csv") 2>/dev/null || echo 0)" -ge 2 ]; do sleep 0.05; done
first=$(date +%s.%N)
"$bin/auvhunt" jobs stop "$id" --learner "$learner" > /dev/null
list_start=$(date +%s.%N)
"$bin/auvhunt" jobs list --learner "$learner" > /dev/null
echo "auvhunt jobs list (the command):   $(echo "$(date +%s.%N) - $list_start" | bc) s (most of it loading the CLI)"
echo "StartRun answered after            $(echo "$answered - $start" | bc) s; first episode finished after $(echo "$first - $start" | bc) s"

# GetRun on a run whose metrics.csv has 4000 rows (WatchRun reads the same per message).
fake="$work/embedded/runs/$id"
head -1 "$root/results/dagger-v2-training-s1/metrics.csv" > "$fake/metrics.csv.new"
for _ in 1 2 3 4 5; do tail -n +2 "$root/results/dagger-v2-training-s1/metrics.csv"; done | awk 'NR <= 4000' >> "$fake/metrics.csv.new"
mv "$fake/metrics.csv.new" "$fake/metrics.csv"
AUVHUNT_PYTHON_STUBS="${AUVHUNT_PYTHON_STUBS:-$(dirname "$bin")/python}" PYTHONPATH="$root/clients/python" \
  /usr/bin/python3 - "$learner" "$id" <<'PY'
import sys, time
from auvhunt import LearnerClient
with LearnerClient(sys.argv[1]) as learner:
    learner.get_run(sys.argv[2])
    start = time.perf_counter()
    for _ in range(50):
        learner.get_run(sys.argv[2])
    print("GetRun (a 4000-episode run):       %.1f ms per call" % ((time.perf_counter() - start) / 50 * 1e3))
    learner.list_runs()
    start = time.perf_counter()
    for _ in range(50):
        learner.list_runs()
    print("ListRuns (%d runs):                %.1f ms per call" % (len(learner.list_runs()), (time.perf_counter() - start) / 50 * 1e3))
PY

# Evaluate against auvhunt eval, 200 frozen episodes on the in-process run's checkpoint.
ckpt="$work/inproc"
start=$(date +%s.%N)
"$bin/auvhunt" eval --checkpoint "$ckpt" --scenario training --episodes 200 > "$work/eval.txt" 2> /dev/null
mid=$(date +%s.%N)
"$bin/auvhunt" jobs eval --actors "$ckpt/checkpoints/$(cat "$ckpt/latest")" --learner "$learner" \
  --scenario training --episodes 200 > "$work/jobs-eval.txt" 2> /dev/null
end=$(date +%s.%N)
same=$(diff <(sed -n '/^episodes/,/mean reward/p' "$work/eval.txt") \
            <(sed -n '/^episodes/,/mean reward/p' "$work/jobs-eval.txt") > /dev/null && echo same || echo DIFFERENT)
echo "auvhunt eval, 200 episodes:        $(echo "$mid - $start" | bc) s; jobs eval (uploaded actors): $(echo "$end - $mid" | bc) s; summaries $same"
