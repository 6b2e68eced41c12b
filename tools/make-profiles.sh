#!/usr/bin/env bash
# Regenerates the shipped transport-fitted profiles (assets/profiles/*.json): each is a K = 6 fit to
# the project's Monte Carlo (sss-fit fit --model mc), with the exit-direction table from the same
# run. Seeds are fixed, so the files are reproducible bit for bit on one machine.
# Usage: tools/make-profiles.sh [build/bin/sss-fit]   (a few minutes on 2 cores)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$root/build/bin/sss-fit}
P=$root/assets/profiles
$B fit --material skin1 --model mc --samples 2000000 --seed 11 --gaussians 6 --out $P/skin1.json
$B fit --material skin2 --model mc --samples 2000000 --seed 12 --gaussians 6 --out $P/skin2.json
$B fit --preset skin3 --model mc --samples 1000000 --seed 13 --gaussians 6 --out $P/skin-3layer.json
$B fit --material marble --eta 1.5 --model mc --samples 400000 --seed 14 --gaussians 6 --out $P/marble.json
$B fit --material wholemilk --model mc --samples 400000 --seed 15 --gaussians 6 --out $P/wholemilk.json
$B fit --material ketchup --model mc --samples 1000000 --seed 16 --gaussians 6 --out $P/ketchup.json
# The hand-typed GPU Gems 3 profile has no medium; the others get their transmittance table from
# `fit` itself. Files kept from before the table existed can be given one without refitting:
#   $B transmittance --profile $P/NAME.json --out $P/NAME.json
