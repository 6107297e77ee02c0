#!/usr/bin/env bash
# Tiled against whole-map bakes, in the same run (not a ctest: minutes of work). Prints a markdown
# table of wall time and peak memory (/usr/bin/time -v, maximum resident set), row by row as each
# finishes, for
#   1. a generated SIZE^2 map (default 8192) baked whole, then as a `daybake plan --tiles TILES`
#      (default 4): the plan (which makes the shared overview, one pass over the map) and its
#      jobs, run one after the other, parts only;
#   2. with SPLIT_BUDGET (MiB) set: the same map as one `daybake bake` that splits itself under
#      terrain.memory_budget = SPLIT_BUDGET (parts, then the merge, in one process);
#   3. a BIG^2 map (default 32768) streamed from a VRT of 2 x 2 GeoTIFF tiles (the Mont Blanc DEM
#      resampled, so that the VRT is a real georeferenced mosaic GDAL reads by window), planned
#      under terrain.memory_budget = BUDGET MiB (default 2048; the plan chooses the tiles, or
#      BIG_TILES when set) and baked part by part, parts only (the whole frames are the merge's).
# BIG=0 skips 3, SIZE=0 skips 1 and 2.
# Usage: tests/bench/results/tiled.sh [BUILD-DIR]   (env SIZE, TILES, SPLIT_BUDGET, BIG, BIG_TILES, BUDGET, FRAMES)
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
bin=${1:-$root/build}/daybake
SIZE=${SIZE:-8192} TILES=${TILES:-4} BIG=${BIG:-32768} BIG_TILES=${BIG_TILES:-} BUDGET=${BUDGET:-2048} FRAMES=${FRAMES:-3}
SPLIT_BUDGET=${SPLIT_BUDGET:-}
t=$(mktemp -d "${TMPDIR:-/tmp}/daybake-tiled.XXXXXX")
trap 'rm -rf "$t"' EXIT
common=(--set sun.frames="$FRAMES" --set sun.start=08:00 --set sun.end=16:00 --set output.video= --set output.texture_array=
        --set output.images=frames/frame_%04d.png)
# run ARGS...: one command under /usr/bin/time -v; prints "seconds MiB".
run() {
  /usr/bin/time -v "$@" 2>"$t/time.txt" >/dev/null || { cat "$t/time.txt" >&2; exit 1; }
  local wall rss
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$t/time.txt" | awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; print s }')
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$t/time.txt")
  echo "$wall $((rss / 1024))"
}
# jobs DIR: runs DIR/jobs.txt one line after the other (each part removed once timed); prints
# "parts seconds-summed largest-MiB".
jobs() {
  local n=0 tw=0 tm=0 w m line
  while read -r line; do
    read -r w m < <(run bash -c "$line")
    tw=$(awk -v a="$tw" -v b="$w" 'BEGIN { print a + b }'); [ "$m" -gt "$tm" ] && tm=$m
    n=$((n + 1))
    rm -rf "$1/parts"
  done < "$1/jobs.txt"
  echo "$n $tw $tm"
}
load() { awk '{ print $1 }' /proc/loadavg; }
echo "| bake (shared machine, load at start) | map | parts | wall s (sum of parts) | peak MiB (largest part) |"
echo "|---|---|---|---|---|"
if [ "$SIZE" -gt 0 ]; then
  l=$(load)
  read -r w m < <(run "$bin" bake --set terrain.size="$SIZE" "${common[@]}" --quiet --out "$t/whole")
  echo "| whole, load ~$l | generated ${SIZE}^2 | 1 | $w | $m |"
  rm -rf "$t/whole"
  l=$(load)
  read -r w m < <(run "$bin" plan --set terrain.size="$SIZE" "${common[@]}" --tiles "$TILES" --out "$t/plan")
  echo "| plan (the shared overview), load ~$l | generated ${SIZE}^2 | - | $w | $m |"
  l=$(load)
  read -r n w m < <(jobs "$t/plan")
  echo "| tiled: the plan's jobs one after the other, load ~$l | generated ${SIZE}^2 | $n | $w | $m |"
  rm -rf "$t/plan"
  if [ -n "$SPLIT_BUDGET" ]; then
    l=$(load)
    read -r w m < <(run "$bin" bake --set terrain.size="$SIZE" "${common[@]}" --set terrain.memory_budget="$SPLIT_BUDGET" --quiet --out "$t/split")
    echo "| one bake split by terrain.memory_budget = $SPLIT_BUDGET (parts + merge), load ~$l | generated ${SIZE}^2 | - | $w | $m |"
    rm -rf "$t/split"
  fi
fi
[ "$BIG" -gt 0 ] || exit 0
half=$((BIG / 2))
dem="$root/presets/data/alps-montblanc.tif"
for ty in 0 1; do for tx in 0 1; do
  ulx=$((300000 + tx * half * 30)); uly=$((5100000 - ty * half * 30))
  gdal_translate -q -outsize "$half" "$half" -r bilinear -ot Float32 -co TILED=YES -co BIGTIFF=IF_SAFER \
    -a_ullr "$ulx" "$uly" $((ulx + half * 30)) $((uly - half * 30)) "$dem" "$t/tile_${tx}_${ty}.tif"
done; done
gdalbuildvrt -q "$t/big.vrt" "$t"/tile_*.tif
big=(--set terrain.heightmap="$t/big.vrt" --set terrain.memory_budget="$BUDGET" "${common[@]}" --set sun.timezone=Europe/Paris)
l=$(load)
read -r w m < <(run "$bin" plan "${big[@]}" ${BIG_TILES:+--tiles "$BIG_TILES"} --out "$t/bigplan")
sed -i "s|--quiet|--max-image-samples $((BIG * BIG)) --quiet|" "$t/bigplan/jobs.txt"
echo "| plan under budget $BUDGET MiB (the shared overview), load ~$l | VRT of 2 x 2 GeoTIFFs, ${BIG}^2 | $(wc -l < "$t/bigplan/jobs.txt") | $w | $m |"
l=$(load)
read -r n w m < <(jobs "$t/bigplan")
echo "| tiled, budget $BUDGET MiB, the plan's jobs one after the other, load ~$l | VRT of 2 x 2 GeoTIFFs, ${BIG}^2 | $n | $w | $m |"
