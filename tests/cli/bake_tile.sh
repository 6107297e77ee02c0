# End to end: tiled bakes (--tile I/N). With the exact reference method every tile part's frames
# are, pixel for pixel, rows floor(I*H/N) .. floor((I+1)*H/N)-1 of the whole-map bake's frames, at
# every sun of the day (low and high); the part manifest says which rows it holds, defers the video
# and texture arrays to the merge and lists the float staging lightmaps they are made from. Bad
# --tile values and terrain.edge = wrap are refused before any output.
source "$(dirname "$0")/common.sh"
t=$(scratch bake_tile)
# same_strips WHOLE-DIR PART-DIR WIDTH ROW0 ROWS: every frame of the part equals rows
# [ROW0, ROW0+ROWS) of the whole bake's frame, exactly (one oiiotool run for all frames).
same_strips() {
  local args=() f
  for f in "$1"/frames/*; do
    args+=("$f" --cut "$3x$5+0+$4" "$2/frames/$(basename "$f")" --fail 0 --warn 0 --diff --pop --pop)
  done
  local out; out=$(oiiotool "${args[@]}" 2>&1) || fail "$2: a frame is not rows $4..+$5 of the whole bake's: $out"
  ! echo "$out" | grep -q FAILURE || fail "$2: $out"
}
# check_tiles NAME N BAKE-ARGS...: whole bake, N parts, every frame of every part against the whole.
check_tiles() {
  local name=$1 n=$2; shift 2
  "$DAYBAKE_BIN" bake "$@" --out "$t/$name/whole" --quiet
  local h w
  h=$(grep -o '"terrain": {"width": [0-9]*, "height": [0-9]*' "$t/$name/whole/manifest.json" | grep -o '[0-9]*$')
  w=$(grep -o '"terrain": {"width": [0-9]*' "$t/$name/whole/manifest.json" | grep -o '[0-9]*$')
  local frames; frames=$(manifest_frames "$t/$name/whole/manifest.json")
  for ((i = 0; i < n; i++)); do
    local p="$t/$name/t$i" r0=$((i * h / n)) r1=$(((i + 1) * h / n))
    "$DAYBAKE_BIN" bake "$@" --out "$p" --tile "$i/$n" --quiet
    local m; m=$(printf '%s/manifest_t%04d-of-%04d.json' "$p" "$i" "$n")
    [ -f "$m" ] || fail "$name: no part manifest $m"
    grep -q "\"tile\": {\"index\": $i, \"count\": $n, \"row0\": $r0, \"rows\": $((r1 - r0))," "$m" || fail "$name: $m: tile member"
    [ "$(manifest_frames "$m")" = "$frames" ] || fail "$name: $m lists $(manifest_frames "$m") frames, not $frames"
    "$DAYBAKE_BIN" verify "$m" >/dev/null || fail "$name: verify $m"
    same_strips "$t/$name/whole" "$p" "$w" "$r0" $((r1 - r0))
  done
}
common=(--set sun.step=120 --set light.method=reference --set output.video= --set output.texture_array=)
check_tiles gen3 3 "${common[@]}" --set terrain.size=128
check_tiles march3 3 "${common[@]}" --set terrain.size=120 --set light.method=march
check_tiles gen7 7 "${common[@]}" --set terrain.size=112 --set light.soft=true --set terrain.edge=clamp

# Deferred outputs: a part writes none of them, but one float staging lightmap per frame.
"$DAYBAKE_BIN" bake --set terrain.size=96 --set sun.step=120 --set output.texture_array=t.ktx2 --out "$t/def" --tile 1/2 --quiet
m="$t/def/manifest_t0001-of-0002.json"
grep -q '"deferred": {"video": "preview.mp4", "texture_array": "t.ktx2"}' "$m" || fail "deferred member: $(grep -o '"deferred": {[^}]*}' "$m")"
grep -q '"staging": {"pattern": "staging/lightmap_%04d.exr", "pixel_type": "float"' "$m" || fail "staging member"
[ ! -e "$t/def/preview.mp4" ] && [ ! -e "$t/def/t.ktx2" ] || fail "a part wrote a deferred output"
n=$(manifest_frames "$m")
[ "$(ls "$t/def/staging" | wc -l)" = "$n" ] || fail "staging: $(ls "$t/def/staging" | wc -l) files for $n frames"
oiiotool --info "$t/def/staging/lightmap_0006.exr" | grep -q "96 x *48, 1 channel, float openexr" || fail "staging format: $(oiiotool --info "$t/def/staging/lightmap_0006.exr")"
# --frames with --tile: the range suffix follows the tile's.
"$DAYBAKE_BIN" bake --set terrain.size=96 --set sun.step=120 --out "$t/def" --tile 0/2 --frames 2:3 --quiet
[ -f "$t/def/manifest_t0000-of-0002_0002-0003.json" ] || fail "no manifest_t0000-of-0002_0002-0003.json"

# Refused, naming the flag or key, and nothing written.
oiiotool --pattern constant:color=5 64x64 1 -d float --fill:color=nan 2x2+30+30 -o "$t/holes.tif"
refused() {
  local want=$1; shift
  local out; if out=$("$DAYBAKE_BIN" bake --set terrain.size=64 --set sun.step=120 --out "$t/bad" "$@" 2>&1); then fail "accepted: $*"; fi
  echo "$out" | grep -q -- "$want" || fail "$*: message '$out' does not name $want"
  [ ! -e "$t/bad" ] || fail "$*: left $t/bad behind"
}
refused --tile --tile 2/2
refused --tile --tile 0/0
refused --tile --tile 1/x
refused --tile --tile 0/65
refused terrain.edge --tile 0/2 --set terrain.edge=wrap
refused light.sky --tile 0/2 --set light.sky=svf
refused terrain.memory_budget --tile 0/2 --set terrain.memory_budget=0.05
refused terrain.nodata_hole --tile 0/2 --set terrain.heightmap="$t/holes.tif" --set terrain.cell_size=10
echo "ok: tile parts equal the whole-map bake's rows"
