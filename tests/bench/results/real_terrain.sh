#!/usr/bin/env bash
# Regenerates the real-terrain rows of the README: the shared DEMs (../shared/data, conversions in
# its README) resampled to 4096^2 and 8192^2, reference on 128 rows, seed and sweepfast, each row
# also as a multiple of the run's memory floor. SETTINGS="--elevations ... --azimuths ..." picks
# the settings (default: 10,20,45 x 135,290; empty for every default setting); REPEAT=N times each
# setting N times and keeps the median (default 1).
# Usage: real_terrain.sh [DAYBAKE_BINARY] [SHARED_DATA_DIR] [SIZES]  (minutes; not a ctest script)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=${1:-$here/../../../build/daybake}
data=${2:-$here/../../../../shared/data}
alps=(--heightmap "$data/alps-montblanc.png" --cell-size 92.736 --height-scale 0.066468299 --height-offset 454)
jack=(--heightmap "$data/jacksboro_fault_dem.png" --cell-size 74.48 --cell-size-y 92.48)
sizes=${3:-4096 8192}
read -r -a settings <<< "${SETTINGS---elevations 10,20,45 --azimuths 135,290}"
common=(--methods reference,seed,sweepfast --repeat "${REPEAT:-1}" "${settings[@]}")
run() { local name=$1; shift; "$bin" bench "$@" --json "$here/$name.json" > "$here/$name.txt.tmp"; mv "$here/$name.txt.tmp" "$here/$name.txt"; cat "$here/$name.txt"; }
for n in $sizes; do
  run "alps$n" "${alps[@]}" --resample "$n" "${common[@]}"
  run "jack$n" "${jack[@]}" --resample "$n" "${common[@]}"
done
