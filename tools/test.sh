#!/usr/bin/env bash
# The test command: set up, build, run every test (physics, scene, GPU render tests on lavapipe
# with validation layers, viewer under Xvfb). Extra arguments go to ctest (e.g. -R Edge).
#   tools/test.sh --sanitize [ctest args]: the same suite built with AddressSanitizer +
#   UndefinedBehaviorSanitizer (clang) in build-sanitize/; any report fails its test.
#   SANITIZE_TARGETS="sss_tests scene_tests sss-fit" limits what is built (and so run): CI's subset.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ "${1:-}" = "--sanitize" ]; then
  shift
  bash "$root/tools/setup.sh"
  # shellcheck source=sanitize/env.sh
  source "$root/tools/sanitize/env.sh"   # also for the build: make-assets runs instrumented
  cmake -S "$root" -B "$root/build-sanitize" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DSKIN_SANITIZE=ON >/dev/null
  read -r -a targets <<<"${SANITIZE_TARGETS:-all}"
  cmake --build "$root/build-sanitize" -j"$(nproc)" --target "${targets[@]}" skin_keep_loaded
  cd "$root/build-sanitize"
  # The Vulkan loader unloads the driver and the layers at vkDestroyInstance, before LeakSanitizer
  # looks; libskin_keep_loaded.so keeps lavapipe and the validation layer mapped, so their own
  # leaks are named (and suppressed by lsan.supp) instead of showing as "<unknown module>".
  # NOT_BUILT: tests of binaries left out by SANITIZE_TARGETS.
  LD_PRELOAD="$root/build-sanitize/lib/libskin_keep_loaded.so" ctest --output-on-failure -j2 -E NOT_BUILT "$@"
  exit 0
fi
bash "$root/tools/build.sh"
cd "$root/build"
ctest --output-on-failure -j2 "$@"
