#!/usr/bin/env bash
# Tiled against whole-map bakes, in the same run (not a ctest: minutes of work). Prints a markdown
# table of wall time and peak memory (/usr/bin/time -v, maximum resident set) for
#   1. a generated SIZE^2 map (default 8192) baked whole, then as TILES parts (default 4) one
#      after the other, same preset;
#   2. a BIG^2 map (default 32768) streamed from a VRT of 2 x 2 GeoTIFF tiles (the Mont Blanc
#      DEM resampled, so that the VRT is a real georeferenced mosaic GDAL reads by window) baked
#      tile by tile under terrain.memory_budget = BUDGET MiB (default 2048), parts only (the whole
#      frames are daybake merge's).
# Usage: tests/bench/results/tiled.sh [BUILD-DIR]   (env SIZE, TILES, BIG, BIG_TILES, BUDGET, FRAMES)
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
bin=${1:-$root/build}/daybake
SIZE=${SIZE:-8192} TILES=${TILES:-4} BIG=${BIG:-32768} BIG_TILES=${BIG_TILES:-16} BUDGET=${BUDGET:-2048} FRAMES=${FRAMES:-3}
t=$(mktemp -d "${TMPDIR:-/tmp}/daybake-tiled.XXXXXX")
trap 'rm -rf "$t"' EXIT
common=(--set sun.frames="$FRAMES" --set sun.start=08:00 --set sun.end=16:00 --set output.video= --set output.texture_array=
        --set output.images=frames/frame_%04d.png --quiet)
# run LABEL ARGS...: one bake under /usr/bin/time -v; prints "seconds MiB".
run() {
  local label=$1; shift
  /usr/bin/time -v "$bin" bake "$@" 2>"$t/time.txt" >/dev/null || { cat "$t/time.txt" >&2; exit 1; }
  local wall rss
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$t/time.txt" | awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; print s }')
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$t/time.txt")
  echo "$wall $((rss / 1024))"
}
echo "| bake | map | parts | wall s (sum of parts) | peak MiB (largest part) |"
echo "|---|---|---|---|---|"
read -r w m < <(run whole --set terrain.size="$SIZE" "${common[@]}" --out "$t/whole")
echo "| whole | generated ${SIZE}^2 | 1 | $w | $m |"
tw=0 tm=0
for ((i = 0; i < TILES; i++)); do
  read -r w m < <(run tile --set terrain.size="$SIZE" "${common[@]}" --out "$t/tiles/t$i" --tile "$i/$TILES")
  tw=$(awk -v a="$tw" -v b="$w" 'BEGIN { print a + b }'); [ "$m" -gt "$tm" ] && tm=$m
done
echo "| tiled | generated ${SIZE}^2 | $TILES | $tw | $tm |"
rm -rf "$t/whole" "$t/tiles"

half=$((BIG / 2))
dem="$root/presets/data/alps-montblanc.tif"
for ty in 0 1; do for tx in 0 1; do
  ulx=$((300000 + tx * half * 30)); uly=$((5100000 - ty * half * 30))
  gdal_translate -q -outsize "$half" "$half" -r bilinear -ot Float32 -co TILED=YES -co BIGTIFF=IF_SAFER \
    -a_ullr "$ulx" "$uly" $((ulx + half * 30)) $((uly - half * 30)) "$dem" "$t/tile_${tx}_${ty}.tif"
done; done
gdalbuildvrt -q "$t/big.vrt" "$t"/tile_*.tif
tw=0 tm=0
for ((i = 0; i < BIG_TILES; i++)); do
  read -r w m < <(run tile --set terrain.heightmap="$t/big.vrt" --set terrain.memory_budget="$BUDGET" "${common[@]}" \
                  --set sun.timezone=Europe/Paris --max-image-samples $((BIG * BIG)) --out "$t/big/t$i" --tile "$i/$BIG_TILES")
  tw=$(awk -v a="$tw" -v b="$w" 'BEGIN { print a + b }'); [ "$m" -gt "$tm" ] && tm=$m
  rm -rf "$t/big/t$i"
done
echo "| tiled, budget $BUDGET MiB | VRT of 2 x 2 GeoTIFFs, ${BIG}^2 | $BIG_TILES | $tw | $tm |"
