#!/usr/bin/env bash
# Physics benchmarks (not tests): fit time for a three-channel K = 6 profile, Monte Carlo photons
# per second, and Monte Carlo time to 1 % standard error on total reflectance at albedo 0.99.
# usage: tools/benchmarks/sss_bench.sh [path/to/sss-fit]     (default: build/bin/sss-fit)
set -euo pipefail
EXE=${1:-build/bin/sss-fit}
[ -x "$EXE" ] || { echo "sss_bench: $EXE not found (build target sss-fit first)" >&2; exit 1; }
TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
echo "machine: $(nproc) cores, $(uname -m)"
echo "== fit time, three channels, K = 6 (median of 5 runs, time reported by the tool) =="
for m in skin1 marble wholemilk; do
  for i in 1 2 3 4 5; do "$EXE" fit --material "$m" --gaussians 6 --out "$TMP/p.json" | sed -E 's/.*fit ([0-9.e-]+) s/\1/'; done \
    | sort -g | sed -n 3p | xargs printf "  %-10s dipole      K=6: %.3f s\n" "$m"
done
for i in 1 2 3 4 5; do "$EXE" fit --preset skin3 --gaussians 6 --out "$TMP/p.json" | sed -E 's/.*fit ([0-9.e-]+) s/\1/'; done \
  | sort -g | sed -n 3p | xargs printf "  %-10s 3-layer     K=6: %.3f s (fit only; the inverse Hankel transform is extra)\n" skin3
/usr/bin/time -f "  skin3 end to end (profile + fit + JSON): %e s wall" "$EXE" fit --preset skin3 --gaussians 6 --out "$TMP/p.json" >/dev/null
echo "== Monte Carlo photons per second (half-space, eta 1, mu0 1, g 0) =="
for a in 0.5 0.9 0.99 0.999; do
  "$EXE" mc --albedo $a --samples 400000 --seed 1 --json | "${PYTHON:-/usr/bin/python3}" -c "import json,sys; j=json.load(sys.stdin); print('  albedo %-6s %9.3g photons/s  (%.1f scattering events per photon)' % ('$a', j['samples_per_second'], j['mean_scattering_events']))"
done
echo "== Monte Carlo time to 1 % standard error at albedo 0.99 =="
N=500
while :; do
  out=$("$EXE" mc --albedo 0.99 --samples $N --seed 1 --json)
  done_=$(echo "$out" | "${PYTHON:-/usr/bin/python3}" -c "import json,sys; j=json.load(sys.stdin); r=j['standard_error']/j['total_reflectance']; print('yes %.4f %.4f %.4f %g' % (r, j['total_reflectance'], j['seconds'], j['samples']) if r<=0.01 else 'no')")
  if [[ $done_ == yes* ]]; then
    read -r _ rel R secs n <<<"$done_"
    echo "  reached se/R = $rel (R = $R) with $n photons in $secs s"
    break
  fi
  N=$((N * 3 / 2))
done
