#!/usr/bin/env bash
# The main job: validate every shipped scenario.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${AUVHUNT_BUILD_DIR:-$root/build}/bin"
"$bin/auvhunt" scenarios
for s in training test-a test-b test-a-current; do "$bin/auvhunt" validate "$s"; done
