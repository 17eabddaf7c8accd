#!/usr/bin/env bash
# Runs one libFuzzer harness (fuzz/TARGET.cc) for SECONDS, from the seeds in
# fuzz/corpus/TARGET (copied: the repository's corpus is never changed), in
# the ASan + UBSan tree scripts/sanitize.sh builds (built here if missing).
#   scripts/fuzz.sh layout_fuzz|config_fuzz|step_fuzz SECONDS
# Prints the executions run; a crash leaves its input in
# build-sanitize/fuzz-TARGET/crash-* and fails.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
base="${AUVHUNT_SANITIZE_DIR:-$root/build-sanitize}"
target="${1:?usage: scripts/fuzz.sh TARGET SECONDS}"
seconds="${2:?usage: scripts/fuzz.sh TARGET SECONDS}"
case "$target" in
  layout_fuzz|config_fuzz|step_fuzz) ;;
  *) echo "fuzz: unknown target $target (layout_fuzz, config_fuzz, step_fuzz)" >&2; exit 2 ;;
esac
dir="$base/address-undefined"
if [ ! -x "$dir/fuzz/$target" ]; then
  cmake --build "$dir" -j"$(nproc)" --target "$target" > "$dir.fuzz-build.log" 2>&1 \
    || { echo "fuzz: build the tree first: scripts/sanitize.sh" >&2; exit 1; }
fi
work="$base/fuzz-$target"
rm -rf "$work"; mkdir -p "$work/corpus"
cp "$root/fuzz/corpus/$target/"* "$work/corpus/"
cd "$work"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
if ! "$dir/fuzz/$target" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=2048 \
    -max_len=65536 "$work/corpus" > "$work/log" 2>&1; then
  tail -60 "$work/log"
  echo "fuzz: $target FAILED (input in $work)" >&2
  exit 1
fi
execs=$(grep -m1 "stat::number_of_executed_units" "$work/log" | awk '{print $2}')
echo "fuzz: $target: $execs executions in $seconds s, no crash"
