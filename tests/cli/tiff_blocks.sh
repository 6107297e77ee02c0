# End to end: TIFF heightmaps whose strips or tiles cannot hold what they declare are refused by
# `daybake shade` and `daybake bake` (whole map and a --tile part, whose terrain is read in GDAL
# windows) with a message naming the file, a non-zero exit and no output: the fuzz corpus's 509-byte
# TIFF declaring 64772 x 4100 samples, and GeoTIFF / plain TIFF corners of the shipped DEM cut short.
# The uncut files still bake. Then TIFF frames: `daybake verify` and `daybake merge` refuse, naming
# the file, a frame of a .tif image sequence replaced by the corpus TIFF or by one declaring 1 GiB of
# float samples in deflate strips that all share one ~1 KB stream (which OpenImageIO would decode
# whole), as the only or the second subimage, or by one of 20000 pages; merge then writes nothing.
# (The library side, every layout: tests/terrain/test_tiff_blocks.c.)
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
# -- TIFF frames: verify and merge
py() { python3 - "$@"; }
# A float32 TIFF of 16384 x 16384 samples (the default image size limit) in 1024 deflate strips of
# 16 rows, all at one stream of 1 MiB of zeros: 1 GiB to decode from ~10 KB. "two": the same as
# the second subimage of a valid 4 x 4 TIFF.
for mode in one two; do py "$t/shared_$mode.tif" "$mode" <<'PY'; done
import struct, sys, zlib
def ifd(entries, at, next_ifd):  # (tag, type 3/4, values); values over 4 bytes follow the IFD
    out, extra, extra_at = b"", b"", at + 2 + 12 * len(entries) + 4
    for tag, typ, vals in sorted(entries):
        data = b"".join(struct.pack("<H" if typ == 3 else "<I", v) for v in vals)
        if len(data) <= 4: field = data.ljust(4, b"\0")
        else: field, extra = struct.pack("<I", extra_at + len(extra)), extra + data
        out += struct.pack("<HHI", tag, typ, len(vals)) + field
    return struct.pack("<H", len(entries)) + out + struct.pack("<I", next_ifd) + extra
def page(w, h, rps, comp, offsets, counts):
    return [(256, 4, [w]), (257, 4, [h]), (258, 3, [32]), (259, 3, [comp]), (262, 3, [1]), (273, 4, offsets),
            (277, 3, [1]), (278, 4, [rps]), (279, 4, counts), (284, 3, [1]), (339, 3, [3])]
buf = bytearray(b"II*\0\0\0\0\0")
def add(b):
    at = len(buf); buf.extend(b + b"\0" * (len(b) % 2)); return at
blob = zlib.compress(bytes(16384 * 4 * 16), 9)
hostile = page(16384, 16384, 16, 8, [add(blob)] * 1024, [len(blob)] * 1024)
first = len(buf)
if sys.argv[2] == "two":
    small = page(4, 4, 4, 1, [0], [64])
    small[5] = (273, 4, [add(bytes(64))])
    first = len(buf)
    second = first + len(ifd(small, first, 0))
    buf += ifd(small, first, second) + ifd(hostile, second, 0)
else:
    buf += ifd(hostile, first, 0)
buf[4:8] = struct.pack("<I", first)
open(sys.argv[1], "wb").write(buf)
PY
seq=(--set terrain.size=32 --set sun.step=150 --set output.images=frames/f_%02d.tif --set output.video=
     --set output.texture_array=)
"$DAYBAKE_BIN" bake "${seq[@]}" --quiet --out "$t/v"
"$DAYBAKE_BIN" verify "$t/v/manifest.json" >/dev/null || fail "a TIFF image sequence does not verify"
for f in "$corpus" "$t/shared_one.tif" "$t/shared_two.tif"; do
  case $f in "$corpus") why="maximum expansion of 1032:1" ;; *) why="blocks sharing their bytes" ;; esac
  cp "$t/v/frames/f_01.tif" "$t/good.tif"; cp "$f" "$t/v/frames/f_01.tif"
  run timeout 30 "$DAYBAKE_BIN" verify "$t/v/manifest.json"
  [ "$rc" = 1 ] && grep -qF "'$t/v/frames/f_01.tif'" "$t/out.txt" && grep -q "$why" "$t/out.txt" ||
    fail "verify of a hostile TIFF frame ($f): rc $rc, $(cat "$t/out.txt" "$t/err.txt")"
  cp "$t/good.tif" "$t/v/frames/f_01.tif"
done
grep -q "subimage 1 of image" "$t/out.txt" || fail "the second subimage is not named: $(cat "$t/out.txt")"
# 20000 one-sample pages (2 MB): each page is found by walking the directory chain from the start,
# so reading them all took minutes (4000 pages: 94 s); past 64 pages the frame is refused.
py "$t/pages.tif" <<'PY'
import struct, sys
n, size = 20000, 2 + 8 * 12 + 4
buf = bytearray(b"II*\0" + struct.pack("<I", 16) + b"\x80" * 8)
for i in range(n):
    at = 16 + i * size
    tags = [(256, 3, 1), (257, 3, 1), (258, 3, 8), (259, 3, 1), (262, 3, 1), (273, 4, 8), (278, 3, 1), (279, 4, 1)]
    buf += struct.pack("<H", len(tags)) + b"".join(struct.pack("<HHII", t, ty, 1, v) for t, ty, v in tags)
    buf += struct.pack("<I", at + size if i + 1 < n else 0)
open(sys.argv[1], "wb").write(buf)
PY
cp "$t/pages.tif" "$t/v/frames/f_01.tif"
run timeout 30 "$DAYBAKE_BIN" verify "$t/v/manifest.json"
[ "$rc" = 1 ] && grep -qF "$t/v/frames/f_01.tif" "$t/out.txt" && grep -q "more than 64 subimages" "$t/out.txt" ||
  fail "verify of a TIFF frame of 20000 pages: rc $rc, $(cat "$t/out.txt" "$t/err.txt")"
cp "$t/good.tif" "$t/v/frames/f_01.tif"
"$DAYBAKE_BIN" plan "${seq[@]}" --ranges 2 --out "$t/m" >/dev/null 2>&1
bash "$t/m/jobs.txt"
part=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["jobs"][1]["out"])' "$t/m/plan.json")
frame=$(ls "$part"/frames/*.tif | head -1)
cp "$t/shared_one.tif" "$frame"
run timeout 30 "$DAYBAKE_BIN" merge "$t/m"
[ "$rc" = 3 ] && grep -qF "'$frame'" "$t/err.txt" && grep -q "blocks sharing their bytes" "$t/err.txt" ||
  fail "merge of a part with a hostile TIFF frame: rc $rc, $(cat "$t/err.txt")"
[ ! -e "$t/m/manifest.json" ] && [ ! -e "$t/m/frames" ] || fail "a refused merge wrote $(ls "$t/m")"
echo "ok: the corpus TIFF and cut TIFFs refused by shade and bake (whole and tiled), the uncut ones baked;"\
  "hostile TIFF frames (blocks, 20000 pages) refused by verify and merge"
