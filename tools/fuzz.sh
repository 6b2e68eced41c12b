#!/usr/bin/env bash
# Fuzzing (libFuzzer, clang-14, ASan + UBSan): builds the targets of tests/fuzz into build-fuzz/,
# writes the project's seed corpora (build-fuzz/seeds/, made by build-fuzz/bin/fuzz-seeds) and
# runs each target for SECONDS (default 600) on its growing corpus (build-fuzz/corpus/TARGET).
#   tools/fuzz.sh [SECONDS] [TARGET...]     TARGET: scene profile layers gltf (default: all)
#   FUZZ_JOBS=2 tools/fuzz.sh 600           two targets at a time
# Exit status 1 when any target found a crash, hang (> 10 s per input), leak or sanitizer report;
# the input is in build-fuzz/artifacts/TARGET/ (make it a regression test). Each run's last lines
# (executions per second) are printed and kept in build-fuzz/logs/TARGET.log.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-600}
[ $# -gt 0 ] && shift
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(scene profile layers gltf)
jobs=${FUZZ_JOBS:-1}
bash "$root/tools/setup.sh"
# shellcheck source=sanitize/env.sh
source "$root/tools/sanitize/env.sh"
b="$root/build-fuzz"
cmake -S "$root" -B "$b" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DSKIN_FUZZ=ON >/dev/null
cmake --build "$b" -j"$(nproc)" --target fuzz-seeds "${targets[@]/#/fuzz_}"
rm -rf "$b/seeds"
"$b/bin/fuzz-seeds" "$b/seeds"
mkdir -p "$b/logs"
run_one() {
  local t=$1
  mkdir -p "$b/corpus/$t" "$b/artifacts/$t"
  # FUZZ_SEED: libFuzzer's random seed (0, the default, picks one); CI fixes it so that its
  # 60-second runs are reproducible, longer local runs explore with fresh seeds.
  if "$b/bin/fuzz_$t" -seed="${FUZZ_SEED:-0}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
       -artifact_prefix="$b/artifacts/$t/" "$b/corpus/$t" "$b/seeds/$t" >"$b/logs/$t.log" 2>&1; then
    local runs
    runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$b/logs/$t.log" | awk '{print $2}')
    echo "fuzz: $t: ok, $runs inputs in ${seconds} s ($((runs / seconds)) exec/s), corpus $(ls "$b/corpus/$t" | wc -l) files"
  else
    echo "fuzz: $t: FAILED (see $b/logs/$t.log; input in $b/artifacts/$t/)"
    tail -n 40 "$b/logs/$t.log"
    return 1
  fi
}
status=0
pids=()
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
exit $status
