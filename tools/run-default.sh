#!/usr/bin/env bash
# The main job: set up, build, render the embedded default scene headless (lavapipe when there is
# no GPU) to out/default.png and out/default.exr, print the frame plan and per-pass GPU timings.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/tools/build.sh"
mkdir -p "$root/out"
"$root/build/bin/skin-capture" --explain --bench 3 --size 1280x720 \
  --out "$root/out/default.png" --exr "$root/out/default.exr" "$@"
echo "wrote out/default.png and out/default.exr"
