#!/usr/bin/env bash
# The test command: set up, build, run every test (physics, scene, GPU render tests on lavapipe
# with validation layers, viewer under Xvfb). Extra arguments go to ctest (e.g. -R Edge).
#   tools/test.sh --sanitize [ctest args]: the same suite built with AddressSanitizer +
#   UndefinedBehaviorSanitizer (clang) in build-sanitize/; any report fails its test.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ "${1:-}" = "--sanitize" ]; then
  shift
  bash "$root/tools/setup.sh"
  # shellcheck source=sanitize/env.sh
  source "$root/tools/sanitize/env.sh"   # also for the build: make-assets runs instrumented
  cmake -S "$root" -B "$root/build-sanitize" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DSKIN_SANITIZE=ON >/dev/null
  cmake --build "$root/build-sanitize" -j"$(nproc)"
  cd "$root/build-sanitize"
  ctest --output-on-failure -j2 "$@"
  exit 0
fi
bash "$root/tools/build.sh"
cd "$root/build"
ctest --output-on-failure -j2 "$@"
