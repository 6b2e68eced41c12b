#!/usr/bin/env bash
# The test command: set up, build, run every test (physics, scene, GPU render tests on lavapipe
# with validation layers, viewer under Xvfb). Extra arguments go to ctest (e.g. -R Edge).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/tools/build.sh"
cd "$root/build"
ctest --output-on-failure -j2 "$@"
