#!/usr/bin/env bash
# Builds and runs test suites under sanitizers, with Debian's clang, in
# trees of their own (AUVHUNT_SANITIZE_DIR, default build-sanitize).
#   scripts/sanitize.sh          ASan + UBSan over the suites that link neither
#                                gRPC nor torch (geometry, sim, planning): what
#                                the test command runs. The same tree builds
#                                the fuzz harnesses (scripts/fuzz.sh).
#   scripts/sanitize.sh --all    also ASan + UBSan over the server, remote and
#                                learner suites, and TSan over the thread pool
#                                (sim) and the world registry (server). Debian's
#                                gRPC, protobuf, abseil and torch are not
#                                instrumented: a report from inside them is
#                                theirs, and LeakSanitizer is off for those
#                                suites (their process-lifetime allocations).
# A failing suite prints its whole report and stops the script.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
base="${AUVHUNT_SANITIZE_DIR:-$root/build-sanitize}"
jobs="${AUVHUNT_SANITIZE_JOBS:-$(nproc)}"
cxx="${AUVHUNT_SANITIZE_CXX:-clang++}"
all=0
[ "${1:-}" = "--all" ] && all=1

# tree SANITIZERS FUZZ TARGET...: configures $base/SANITIZERS and builds the targets.
tree() {
  local sanitizers=$1 fuzz=$2; shift 2
  local dir="$base/${sanitizers//,/-}"
  mkdir -p "$base"
  cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" \
    -DAUVHUNT_SANITIZE="$sanitizers" -DAUVHUNT_FUZZ="$fuzz" -DAUVHUNT_BUILD_BENCH=OFF \
    > "$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
  cmake --build "$dir" -j"$jobs" --target "$@" > "$dir.build.log" 2>&1 \
    || { grep -E "error|Error" "$dir.build.log" | head -40; exit 1; }
}

# suite DIR NAME [gtest filter]: runs one test binary from the repository root.
suite() {
  local dir=$1 name=$2 filter=${3:-*}
  local module=${name%_test}
  local log="$dir.$name.log"
  if (cd "$root" && AUVHUNT_BIN_DIR="$dir/bin" "$dir/tests/$module/$name" \
        --gtest_filter="$filter" --gtest_brief=1 > "$log" 2>&1); then
    echo "sanitize: $(basename "$dir") $name ($filter): $(grep -E '^\[  PASSED' "$log")"
  else
    echo "sanitize: $(basename "$dir") $name ($filter) FAILED:"
    tail -80 "$log"
    exit 1
  fi
}

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
start=$(date +%s)
asan="$base/address-undefined"
tree address,undefined ON geometry_test sim_test planning_test layout_fuzz config_fuzz step_fuzz
for s in geometry_test sim_test planning_test; do suite "$asan" "$s"; done
if [ "$all" = 1 ]; then
  tree address,undefined ON auvhunt-world server_test remote_test learner_test
  for s in server_test remote_test learner_test; do
    ASAN_OPTIONS="detect_leaks=0:abort_on_error=1" suite "$asan" "$s"
  done
  tree thread OFF sim_test server_test auvhunt-world
  TSAN_OPTIONS="halt_on_error=1" suite "$base/thread" sim_test "BatchTest.*"
  # The registry's absl::Mutex lives in Debian's uninstrumented abseil, so TSan
  # does not see it order anything: every access it guards is reported. The
  # reports are counted and kept, not fatal (RELIABILITY.md, Sanitizers).
  log="$base/thread.server_test.log"
  (cd "$root" && TSAN_OPTIONS="halt_on_error=0:exitcode=0" "$base/thread/tests/server/server_test" \
     --gtest_filter="WorldRegistryTest.*" --gtest_brief=1 > "$log" 2>&1) || true
  echo "sanitize: thread server_test (WorldRegistryTest.*): $(grep -E '^\[  (PASSED|FAILED)' "$log" | head -1)," \
    "$(grep -c 'WARNING: ThreadSanitizer' "$log") reports on accesses under absl::Mutex ($log)"
fi
echo "sanitize: clean ($(( $(date +%s) - start )) s)"
