#!/usr/bin/env bash
# Runs the whole test suite: builds the Release tree (installing missing
# packages first), then every GoogleTest and Python test through CTest, then
# the geometry, sim and planning suites under ASan + UBSan (scripts/sanitize.sh)
# and 30 s of each libFuzzer harness (scripts/fuzz.sh).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build_dir="${AUVHUNT_BUILD_DIR:-$root/build}"
"$here/setup.sh"
# OpenBLAS picks its kernels by CPU (AVX-512 machines get SkylakeX's), and
# torch's results then differ in the last bits, enough to change a learned
# run or an episode of a learned predictor. The recorded figures and golden
# episodes were made with the Haswell (AVX2) kernels: the suite uses those
# wherever the CPU has AVX2 (docs/learner.md, "Reproducibility").
if [ -z "${OPENBLAS_CORETYPE:-}" ] && grep -qw avx2 /proc/cpuinfo; then
  export OPENBLAS_CORETYPE=Haswell
fi
cd "$build_dir"
ctest --output-on-failure -j"$(nproc)" --timeout 600
"$here/sanitize.sh"
for target in layout_fuzz config_fuzz step_fuzz; do "$here/fuzz.sh" "$target" 30; done
