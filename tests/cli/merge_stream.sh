# End to end: a merge holds a strip, not a frame. Row strips of a 384^2 colour map (16-bit PNG
# frames, a preview scaled with swscale slices, an sRGB KTX2 array) merge strip by strip: the
# merge's planned memory is below one frame's, and every file is the single-process bake's bytes.
# GeoTIFF frames of a DEM with holes (and a mipmapped KTX2 fed by rows): every tile part declares
# the whole map's NoData (0), also a part whose window has no hole, and the merge equals the whole
# bake, its sun-hours and irradiation maps too (NoData -9999 at the holes). A merge of only those
# maps (6 strips x 2 frame ranges, no holes) plans a strip of their sums, well below the whole
# map's, and writes the whole bake's bytes.
source "$(dirname "$0")/common.sh"
t=$(scratch merge_stream)
cd "$t"
sums() { grep -o '"checksum": *"[0-9a-f]\{32\}"' "$1" | sed 's/.*"\([0-9a-f]*\)"$/\1/'; }
same_bake() {
  [ "$(sums "$1/manifest.json")" = "$(sums "$2/manifest.json")" ] || fail "$2: merged checksums differ from the whole bake"
  local f n=0
  for f in $(cd "$1" && find . -type f ! -name manifest.json | sort); do
    cmp -s "$1/$f" "$2/$f" || fail "$2: $f differs from the single-process bake"
    n=$((n + 1))
  done
  [ "$n" -ge 3 ] || fail "$1: only $n files compared"
}
common=(--set terrain.size=384 --set sun.step=180 --set light.method=reference --set light.sun_color=1,0.9,0.8
        --set output.images=frames/f_%04d.png --set output.image_bits=16 --set output.video_size=64
        --set output.texture_array=t.ktx2 --set output.texture_format=rgba8_srgb)
"$DAYBAKE_BIN" bake "${common[@]}" --out whole --quiet
"$DAYBAKE_BIN" plan "${common[@]}" --tiles 6 --out tiles > /dev/null 2>&1
bash tiles/jobs.txt
if "$DAYBAKE_BIN" merge tiles --out small --max-image-samples 100000 2> small.txt; then fail "a 384^2 merge under a 100000-sample limit was not refused"; fi
grep -q 'more than the image size limit of 100000 (--max-image-samples' small.txt || fail "the refusal does not name the limit: $(cat small.txt)"
[ ! -e small/manifest.json ] || fail "a refused merge wrote a manifest"
"$DAYBAKE_BIN" merge tiles --out limit_ok --max-image-samples 147456 --quiet 2> ok.txt || fail "a merge at exactly its limit failed: $(cat ok.txt)"
rm -rf limit_ok
"$DAYBAKE_BIN" merge tiles 2> merge.txt || fail "merge: $(cat merge.txt)"
line=$(grep 'merge: 384 x 384 map in 6 strip(s); planned memory' merge.txt) || fail "no planned memory: $(cat merge.txt)"
echo "$line" | grep -q 'strip by strip' || fail "not merged strip by strip: $line"
planned=$(echo "$line" | sed 's/.*planned memory \([0-9.]*\) MiB.*/\1/')
frame=$(echo "$line" | sed 's/.*one frame \([0-9.]*\) MiB.*/\1/')
# 384 x 384 x 3: 1.69 MiB of float lightmap and 0.84 MiB of 16-bit PNG a frame; a strip is a sixth (with the KTX2 rows in RGBA float and 8 bits).
awk -v p="$planned" -v f="$frame" 'BEGIN { exit !(f > 2.4 && p < f / 1.5) }' || fail "planned memory $planned MiB is not well below one frame's $frame MiB"
grep -q 'merge: peak memory [0-9.]* MiB' merge.txt || fail "no peak memory: $(cat merge.txt)"
same_bake whole tiles

# 16-bit GeoTIFF frames (TIFF strips of 42 rows: the parts' 32-row strips end inside them, so the
# writer flushes complete strips and keeps the rest), holes in the south rows only: the north
# strip's window (its halo runs toward the day's suns) has none.
gdal_translate -q -srcwin 200 200 96 96 -of ENVI "$DAYBAKE_SOURCE_DIR/presets/data/alps-montblanc.tif" crop.bin
python3 - <<'PY'
import struct
d = bytearray(open('crop.bin', 'rb').read())
for y in range(90, 94):
    for x in range(10, 20):
        struct.pack_into('<i', d, 4 * (y * 96 + x), -32768)
open('crop.bin', 'wb').write(d)
PY
gdal_translate -q crop.bin holes.tif
geo=(--set terrain.heightmap="$t/holes.tif" --set terrain.nodata_mode=hole --set sun.step=180 --set light.method=reference
     --set output.images=frames/f_%04d.tif --set output.image_bits=16 --set output.texture_array=g.ktx2 --set output.mipmaps=true
     --set output.texture_format=rgba8_srgb --set output.video= --set output.sun_hours=hours.tif
     --set output.irradiation=irr.tif)
"$DAYBAKE_BIN" bake "${geo[@]}" --out gwhole --quiet 2>/dev/null
"$DAYBAKE_BIN" plan "${geo[@]}" --tiles 3 --out gtiles > /dev/null 2>&1
bash gtiles/jobs.txt 2>/dev/null
for f in gwhole/frames/*.tif gtiles/parts/*/frames/*.tif; do
  gdalinfo "$f" | grep -q 'NoData Value=0$' || fail "$f declares no NoData 0"
done
"$DAYBAKE_BIN" merge gtiles --quiet
same_bake gwhole gtiles
for f in gtiles/hours.tif gtiles/irr.tif; do
  gdalinfo "$f" | grep -q 'NoData Value=-9999$' || fail "$f declares no NoData -9999"
done
[ "$(gdallocationinfo -valonly gtiles/hours.tif 15 91)" = "-9999" ] || fail "a hole of the map is not NoData in hours.tif"
# The holes are read from the map again: a map changed since the parts (one hole fewer, the plan's
# overview gone) is refused before anything is written.
cp -r gtiles gchanged && rm -f gchanged/overview.bin gchanged/manifest.json gchanged/hours.tif gchanged/irr.tif
python3 - <<'PY'
import struct
d = bytearray(open('crop.bin', 'rb').read())
struct.pack_into('<i', d, 4 * (90 * 96 + 10), 1000)
open('crop.bin', 'wb').write(d)
PY
gdal_translate -q crop.bin holes.tif
if "$DAYBAKE_BIN" merge gchanged 2> changed.txt; then fail "merged the parts of another map"; fi
grep -q 'terrain.heightmap: 96 x 96 samples with 39 holes, where the parts were baked from 96 x 96 with 40' changed.txt ||
  fail "the changed map is not named: $(cat changed.txt)"
[ ! -e gchanged/hours.tif ] && [ ! -e gchanged/manifest.json ] || fail "a refused merge wrote its outputs"

# Only the sun-hours maps: the merge plans a strip of their sums (the whole map's would be
# 384 x 384 x 16 bytes, 2.25 MiB).
sunonly=(--set terrain.size=384 --set sun.step=180 --set light.method=reference --set output.images=frames/f_%04d.png
         --set output.video= --set output.texture_array= --set output.sun_hours=hours.tif
         --set output.irradiation=irr.tif)
"$DAYBAKE_BIN" bake "${sunonly[@]}" --out swhole --quiet
frames=$(grep -c '"index":' swhole/manifest.json)
"$DAYBAKE_BIN" plan "${sunonly[@]}" --tiles 6 --frames-per-job $(((frames + 1) / 2)) --out stiles > /dev/null 2>&1
[ "$(grep -c -- '--tile' stiles/jobs.txt)" -ge 12 ] || fail "the plan is not 6 strips x 2 ranges: $(cat stiles/jobs.txt)"
bash stiles/jobs.txt
"$DAYBAKE_BIN" merge stiles 2> smerge.txt || fail "merge: $(cat smerge.txt)"
line=$(grep 'merge: 384 x 384 map in 6 strip(s); planned memory' smerge.txt) || fail "no planned memory: $(cat smerge.txt)"
splanned=$(echo "$line" | sed 's/.*planned memory \([0-9.]*\) MiB.*/\1/')
awk -v p="$splanned" 'BEGIN { exit !(p < 2.25 / 2) }' || fail "planned memory $splanned MiB is not well below the whole map's sums (2.25 MiB)"
same_bake swhole stiles
echo "ok: strip-by-strip merge below one frame's memory ($planned of $frame MiB), same bytes; tile GeoTIFFs declare the map's NoData; sun hours strip by strip ($splanned MiB planned)"
