#!/usr/bin/env bash
# The main job: list the scenarios, run the scripted hunters on `training`
# under the frozen protocol, and plot one episode (out/training_episode0.png).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${AUVHUNT_BUILD_DIR:-$root/build}/bin"
out="$root/out"
mkdir -p "$out"
"$bin/auvhunt" scenarios
"$bin/auvhunt" run --scenario training --policy scripted --protocol frozen --episodes 200 \
  --trajectory-out "$out/training_episode0.json"
"$bin/auvhunt" plot "$out/training_episode0.json" --out "$out/training_episode0.png"
