# End to end: TIFF heightmaps whose strips or tiles cannot hold what they declare are refused by
# `daybake shade` and `daybake bake` (whole map and a --tile part, whose terrain is read in GDAL
# windows) with a message naming the file, a non-zero exit and no output: the fuzz corpus's 509-byte
# TIFF declaring 64772 x 4100 samples, and GeoTIFF / plain TIFF corners of the shipped DEM cut short.
# The uncut files still bake. (The library side, every layout: tests/terrain/test_tiff_blocks.c.)
source "$(dirname "$0")/common.sh"
command -v gdal_translate >/dev/null || skip "gdal_translate not found (Debian gdal-bin)"
t=$(scratch tiff_blocks)
dem="$DAYBAKE_SOURCE_DIR/presets/data/alps-montblanc.tif"
g=(gdal_translate -q -srcwin 0 0 160 120 -ot Float32 -unscale)
"${g[@]}" "$dem" "$t/geo.tif"
"${g[@]}" -co TILED=YES -co BLOCKXSIZE=32 -co BLOCKYSIZE=32 -co COMPRESS=DEFLATE "$dem" "$t/geo_deflate.tif"
"${g[@]}" -co PROFILE=BASELINE "$dem" "$t/plain.tif"
rm -f "$t"/*.aux.xml
for f in geo geo_deflate plain; do head -c $(($(stat -c %s "$t/$f.tif") / 2)) "$t/$f.tif" > "$t/cut_$f.tif"; done
corpus="$DAYBAKE_SOURCE_DIR/tests/fuzz/corpus/heightmap/heightmap_tiff_declares_265m_samples.tif"
run() { set +e; "$@" >"$t/out.txt" 2>"$t/err.txt"; rc=$?; set -e; }
quick=(--set sun.step=0 --set sun.frames=2 --set output.video= --set output.texture_array= --quiet)
n=0
for f in "$corpus" "$t/cut_geo.tif" "$t/cut_geo_deflate.tif" "$t/cut_plain.tif"; do
  n=$((n + 1))
  case $f in "$corpus") why="maximum expansion of 1032:1" ;; *) why="past the end of the" ;; esac
  run /usr/bin/time -f "%M" "$DAYBAKE_BIN" shade --heightmap "$f" --cell-size 30 --azimuth 90 --elevation 20 --out "$t/s$n.png"
  [ "$rc" != 0 ] && grep -qF "'$f'" "$t/err.txt" && grep -q "$why" "$t/err.txt" && [ ! -e "$t/s$n.png" ] ||
    fail "shade $f: rc $rc, $(ls "$t/s$n.png" 2>/dev/null) $(cat "$t/err.txt")"
  kb=$(tail -1 "$t/err.txt"); [ "$kb" -lt 400000 ] || fail "shade $f: $kb KiB used to refuse it"
  for tile in "" "--tile 0/2"; do
    # shellcheck disable=SC2086
    run "$DAYBAKE_BIN" bake "${quick[@]}" --set "terrain.heightmap=$f" --set terrain.cell_size=30 --out "$t/b$n" $tile
    [ "$rc" != 0 ] && grep -qF "'$f'" "$t/err.txt" && grep -q "$why" "$t/err.txt" && [ ! -e "$t/b$n" ] ||
      fail "bake $tile $f: rc $rc, $(ls "$t/b$n" 2>/dev/null | head -3) $(cat "$t/err.txt")"
  done
done
# the uncut files bake, whole and as a tile part
for f in geo geo_deflate plain; do
  "$DAYBAKE_BIN" shade --heightmap "$t/$f.tif" --cell-size 30 --azimuth 90 --elevation 20 --out "$t/ok_$f.png" ||
    fail "shade of the valid $f.tif"
  "$DAYBAKE_BIN" bake "${quick[@]}" --set "terrain.heightmap=$t/$f.tif" --set terrain.cell_size=30 --out "$t/ok_$f" ||
    fail "bake of the valid $f.tif"
  "$DAYBAKE_BIN" bake "${quick[@]}" --set "terrain.heightmap=$t/$f.tif" --set terrain.cell_size=30 --out "$t/okt_$f" --tile 1/2 ||
    fail "tile bake of the valid $f.tif"
done
echo "ok: the corpus TIFF and cut TIFFs refused by shade and bake (whole and tiled), the uncut ones baked"
