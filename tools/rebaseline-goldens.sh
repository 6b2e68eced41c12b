#!/usr/bin/env bash
# Re-renders every golden image of tests/golden/cases.txt with the current build and replaces the
# committed PNGs. Look at the new images (and at git diff --stat) before committing them.
#   tools/rebaseline-goldens.sh [build-dir]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
capture=$build/bin/skin-capture
[ -x "$capture" ] || { echo "rebaseline: $capture not built (run tools/test.sh or cmake --build first)" >&2; exit 1; }
grep -v '^\s*#' "$root/tests/golden/cases.txt" | while read -r name args; do
  [ -n "$name" ] || continue
  # shellcheck disable=SC2086
  "$capture" --validation $args --out "$root/tests/golden/$name.png" >/dev/null
  echo "rebaseline: wrote tests/golden/$name.png"
done
