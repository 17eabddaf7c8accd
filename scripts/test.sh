#!/usr/bin/env bash
# Runs the whole test suite: builds the Release tree (installing missing
# packages first), then every GoogleTest and Python test through CTest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build_dir="${AUVHUNT_BUILD_DIR:-$root/build}"
"$here/setup.sh"
cd "$build_dir"
ctest --output-on-failure -j"$(nproc)" --timeout 600
