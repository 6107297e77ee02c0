# End to end: the tile halo. (1) A flat map with one tall peak far north of a tile (97 rows, ten
# times what the tile's own neighbourhood needs) casts its shadow into the tile at a keyframed sun;
# the halo from the overview of the whole map reaches it (window from the peak's overview block, not
# the whole map) and the part equals the whole bake's rows exactly. Without the overview bound the
# window would stop 2 rows beyond the tile and the shadow would be missing. (2) A real DEM crop read
# through GDAL windows (a tiled GeoTIFF), reference, low and high suns, 2 and 5 tiles: exact.
# (3) sweepfast tiled against its whole-map bake: within its documented 0.2% of samples.
source "$(dirname "$0")/common.sh"
t=$(scratch bake_tile_halo)
# same_strips WHOLE-DIR PART-DIR WIDTH ROW0 ROWS [MAX-PERCENT]: the part's frames against the rows
# of the whole bake's, exactly (or at most MAX-PERCENT of the pixels differing).
same_strips() {
  local args=() f
  for f in "$1"/frames/*; do args+=("$f" --cut "$3x$5+0+$4" "$2/frames/$(basename "$f")" --fail 0 --warn 0 --diff --pop --pop); done
  local out; out=$(oiiotool "${args[@]}" 2>&1) && return 0
  [ -n "${6:-}" ] || fail "$2: a frame is not rows $4..+$5 of the whole bake's: $out"
  local worst; worst=$(echo "$out" | sed -n 's/.*pixels (\([0-9.e+-]*\)%) over 0.*/\1/p' | sort -g | tail -1)
  awk -v w="$worst" -v m="$6" 'BEGIN { exit !(w <= m) }' || fail "$2: $worst% of a frame's pixels differ (bound $6%)"
  echo "  $2: at most $worst% of the pixels differ"
}
h_of() { grep -o '"terrain": {"width": [0-9]*, "height": [0-9]*' "$1" | grep -o '[0-9]*$'; }
w_of() { grep -o '"terrain": {"width": [0-9]*' "$1" | grep -o '[0-9]*$'; }
parts() { # parts NAME N BOUND BAKE-ARGS...
  local name=$1 n=$2 bound=$3; shift 3
  "$DAYBAKE_BIN" bake "$@" --out "$t/$name/whole" --quiet
  local h w; h=$(h_of "$t/$name/whole/manifest.json"); w=$(w_of "$t/$name/whole/manifest.json")
  for ((i = 0; i < n; i++)); do
    local r0=$((i * h / n)) r1=$(((i + 1) * h / n))
    "$DAYBAKE_BIN" bake "$@" --out "$t/$name/t$i" --tile "$i/$n" 2>"$t/$name/t$i.log" >/dev/null || { cat "$t/$name/t$i.log"; fail "$name tile $i/$n"; }
    same_strips "$t/$name/whole" "$t/$name/t$i" "$w" "$r0" $((r1 - r0)) $bound
  done
}

# (1) One 1000 m peak, 4 x 4 cells at rows 200..203, on a flat 400 x 400 map of 10 m cells; the
# sun due north at 37.6 deg casts its shadow 1300 m (130 rows) south, into tile 3/4 (rows 300..399).
oiiotool --pattern constant:color=0 400x400 1 -d float --fill:color=1000 4x4+198+200 -o "$t/peak.tif"
peak=(--set terrain.heightmap="$t/peak.tif" --set terrain.cell_size=10 --set sun.mode=keyframes
      --set "sun.keyframes=12:00 0 37.6; 12:10 0 37.6" --set sun.start=12:00 --set sun.end=12:10 --set sun.frames=2 --set light.method=reference
      --set light.soft=false --set output.video= --set output.texture_array=)
parts peak 4 "" "${peak[@]}"
grep -q "window rows 191..399 (halo 109 north" "$t/peak/t3.log" || fail "halo: $(grep window "$t/peak/t3.log")"
# the shadow is really there: the strip is not all lit
stats=$(oiiotool --stats "$t/peak/t3/frames/frame_0000.exr")
echo "$stats" | grep -q "Stats Min: 0.19" || fail "no shadow in tile 3: $stats"
# and a tile the peak cannot reach needs only the least halo
grep -q "window rows 98..201 (halo 2 north, 2 south" "$t/peak/t1.log" || fail "tile 1 halo: $(grep window "$t/peak/t1.log")"

# (2) The Mont Blanc GeoTIFF cropped to 240 x 200 and tiled in 64 x 64 blocks (a COG-like layout
# GDAL reads by window), a whole day at 90 min steps: sunrise, low and high suns.
dem="$(dirname "$0")/../../presets/data/alps-montblanc.tif"
[ -f "$dem" ] || skip "no $dem"
gdal_translate -q -srcwin 200 220 240 200 -co TILED=YES -co BLOCKXSIZE=64 -co BLOCKYSIZE=64 "$dem" "$t/crop.tif"
real=(--set terrain.heightmap="$t/crop.tif" --set sun.latitude=45.83 --set sun.longitude=6.87 --set sun.timezone=Europe/Paris
      --set sun.step=90 --set light.method=reference --set output.video= --set output.texture_array=)
parts dem2 2 "" "${real[@]}"
parts dem5 5 "" "${real[@]}" --set light.soft=true
grep -q "terrain GDAL windows of rows" "$t/dem5/t2.log" || fail "the crop was not read by GDAL windows: $(cat "$t/dem5/t2.log")"

# (3) sweepfast: its seams stay within its bound against the reference (0.2% of samples).
parts fast 3 0.2 "${real[@]}" --set light.method=sweepfast
echo "ok: halo reaches a far peak; DEM tiles exact; sweepfast tiles within bound"
