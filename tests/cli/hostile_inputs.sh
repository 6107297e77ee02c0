# End to end: hostile inputs refused before anything is written. Tiny crafted images declaring
# huge sizes (made here with python3), verify's path rules (absolute, '..', symlink out, FIFO,
# /dev/zero, a FIFO as the manifest), colliding output names, '..' in output.images, bad settings
# found before the folder exists, the frame-count limit for step and frames alike, .PNG; corrupt
# PNGs in a tiled bake and FIFOs as heightmaps.
source "$(dirname "$0")/common.sh"
t=$(scratch hostile_inputs)
py() { python3 - "$@"; }
# A PNG header (IHDR) declaring W x H, then one empty IDAT and IEND: ~70 bytes.
py "$t/huge.png" 100000 100000 <<'PY'
import struct, sys, zlib
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
w, h = int(sys.argv[2]), int(sys.argv[3])
open(sys.argv[1], "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
                              + chunk(b"IDAT", zlib.compress(b"")) + chunk(b"IEND", b""))
PY
# A little-endian TIFF declaring 30000 x 30000 8-bit samples in one strip.
py "$t/huge.tif" <<'PY'
import struct, sys
tags = [(256, 4, 1, 30000), (257, 4, 1, 30000), (258, 3, 1, 8), (259, 3, 1, 1), (262, 3, 1, 1),
        (273, 4, 1, 8), (277, 3, 1, 1), (278, 4, 1, 30000), (279, 4, 1, 900000000)]
ifd = struct.pack("<H", len(tags)) + b"".join(struct.pack("<HHII", *t) for t in tags) + struct.pack("<I", 0)
open(sys.argv[1], "wb").write(b"II*\x00" + struct.pack("<I", 8) + ifd)
PY
run() { set +e; "$@" >"$t/out.txt" 2>"$t/err.txt"; rc=$?; set -e; }
# -- declared image sizes: refused from the header, naming the limit and its flag
for f in huge.png huge.tif; do
  run /usr/bin/time -f "%M" "$DAYBAKE_BIN" shade --heightmap "$t/$f" --cell-size 30 --azimuth 90 --elevation 20 --out "$t/s.png"
  [ "$rc" != 0 ] && grep -q "max-image-samples" "$t/err.txt" || fail "$f: not refused by the size limit (rc $rc): $(cat "$t/err.txt")"
  kb=$(tail -1 "$t/err.txt"); [ "$kb" -lt 400000 ] || fail "$f: $kb KiB used to refuse it"
  run "$DAYBAKE_BIN" bake --set terrain.heightmap="$t/$f" --set terrain.cell_size=30 --out "$t/b_$f" --quiet
  [ "$rc" != 0 ] && grep -q "max-image-samples" "$t/err.txt" && [ ! -e "$t/b_$f" ] || fail "bake of $f: rc $rc, $(cat "$t/err.txt")"
done
# -- an EXR declaring 16777218 x 1 ZIP samples (found by tests/fuzz/fuzz_heightmap): OpenEXR would
# allocate its 16-line chunk buffers (~8 GiB) while opening it; refused from the header first.
exr="$(dirname "$0")/../fuzz/findings/heightmap_exr_declares_8gib.exr"
run /usr/bin/time -f "%M" "$DAYBAKE_BIN" shade --heightmap "$exr" --cell-size 30 --azimuth 90 --elevation 20 --out "$t/s.png"
[ "$rc" != 0 ] && grep -q "chunk limit.*max-image-samples" "$t/err.txt" || fail "8 GiB EXR: rc $rc, $(cat "$t/err.txt")"
kb=$(tail -1 "$t/err.txt"); [ "$kb" -lt 400000 ] || fail "8 GiB EXR: $kb KiB used to refuse it"
# the chunk limit follows --max-image-samples: a 64 x 64 ZIP EXR has 64 x 16-sample chunks
oiiotool --pattern noise 64x64 1 -d float --compression zip -o "$t/small.exr" >/dev/null
run "$DAYBAKE_BIN" bake --set terrain.heightmap="$t/small.exr" --set terrain.cell_size=30 --set sun.step=120 \
  --set output.video= --max-image-samples 8192 --out "$t/e1" --quiet
[ "$rc" != 0 ] && grep -q "chunks of 64 x 16 .*chunk limit of 512" "$t/err.txt" || fail "small EXR, low limit: rc $rc, $(cat "$t/err.txt")"
run "$DAYBAKE_BIN" bake --set terrain.heightmap="$t/small.exr" --set terrain.cell_size=30 --set sun.step=120 \
  --set output.video= --max-image-samples 16384 --out "$t/e2" --quiet
[ "$rc" = 0 ] || fail "small EXR within the limit: rc $rc, $(cat "$t/err.txt")"
# -- corrupt and truncated PNGs: refused through daybake's message only, libpng prints nothing
py "$t/badzip.png" "$t/cut.png" "$t/ico.png" <<'PY'
import struct, sys, zlib
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
z = bytearray(zlib.compress(b"".join(b"\x00" + bytes(16) for _ in range(16))))
z[-1] ^= 0xff  # a wrong Adler-32 in a chunk whose CRC is right
head = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 16, 16, 8, 0, 0, 0, 0))
open(sys.argv[1], "wb").write(head + chunk(b"IDAT", bytes(z)) + chunk(b"IEND", b""))
good = head + chunk(b"IDAT", zlib.compress(b"".join(b"\x00" + bytes([7] * 16) for _ in range(16)))) + chunk(b"IEND", b"")
open(sys.argv[2], "wb").write(good[:60])
# the corrupt PNG inside an ICO under a .png name: OIIO would hand it to its ICO reader
ico = struct.pack("<HHH", 0, 1, 1) + struct.pack("<BBBBHHII", 16, 16, 0, 0, 1, 32, len(open(sys.argv[1], "rb").read()), 22)
open(sys.argv[3], "wb").write(ico + open(sys.argv[1], "rb").read())
PY
for f in badzip.png cut.png ico.png; do
  run "$DAYBAKE_BIN" shade --heightmap "$t/$f" --cell-size 30 --azimuth 90 --elevation 20 --out "$t/s.png"
  [ "$rc" != 0 ] && grep -q "$f.*\(corrupt PNG\|Not a PNG\)" "$t/err.txt" || fail "$f: rc $rc, $(cat "$t/err.txt")"
  ! grep -q "libpng" "$t/err.txt" || fail "$f: libpng printed to stderr: $(cat "$t/err.txt")"
  [ "$(grep -c . "$t/err.txt")" = 1 ] || fail "$f: more than the one error line: $(cat "$t/err.txt")"
done
# -- the same in a tiled bake, whose terrain is read by windows (the libpng pass there too; OIIO
# alone read a cut PNG as zeros), and a FIFO as the heightmap: refused, not waited on
for f in badzip.png cut.png; do
  run "$DAYBAKE_BIN" bake --set terrain.heightmap="$t/$f" --set terrain.cell_size=30 --set sun.step=120 --set output.video= \
    --out "$t/tile_$f" --tile 0/2 --quiet
  [ "$rc" != 0 ] && grep -q "$f.*corrupt PNG" "$t/err.txt" && [ ! -e "$t/tile_$f" ] || fail "--tile, $f: rc $rc, $(cat "$t/err.txt")"
  ! grep -q "libpng" "$t/err.txt" || fail "--tile, $f: libpng printed to stderr: $(cat "$t/err.txt")"
done
mkfifo "$t/fifo.png" "$t/fifo.tif"
for f in fifo.png fifo.tif; do
  run timeout 20 "$DAYBAKE_BIN" shade --heightmap "$t/$f" --cell-size 30 --azimuth 90 --elevation 20 --out "$t/s.png"
  [ "$rc" != 0 ] && [ "$rc" != 124 ] && grep -q "$f.*not a regular file" "$t/err.txt" || fail "FIFO $f: rc $rc, $(cat "$t/err.txt")"
  run timeout 20 "$DAYBAKE_BIN" bake --set terrain.heightmap="$t/$f" --set terrain.cell_size=30 --out "$t/fifo_b" --tile 0/2 --quiet
  [ "$rc" != 0 ] && [ "$rc" != 124 ] && grep -q "$f.*not a regular file" "$t/err.txt" && [ ! -e "$t/fifo_b" ] ||
    fail "FIFO $f, --tile: rc $rc, $(cat "$t/err.txt")"
done
# -- verify's path rules and the image limit
"$DAYBAKE_BIN" bake --set terrain.size=32 --set sun.step=120 --set output.images=f_%02d.png --set output.video= --quiet --out "$t/v"
echo secret > "$t/outside.png"; mkfifo "$t/v/fifo.png"; ln -s /dev/zero "$t/v/zero.png"; ln -s "$t/outside.png" "$t/v/link.png"
cp "$t/huge.png" "$t/v/huge.png"
py "$t/v/manifest.json" "$t/v/evil.json" "$t/outside.png" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
for fr, name in zip(m["frames"], [sys.argv[3], "../outside.png", "fifo.png", "zero.png", "link.png", "huge.png"]):
    fr["file"] = name
json.dump(m, open(sys.argv[2], "w"))
PY
run timeout 60 "$DAYBAKE_BIN" verify "$t/v/evil.json"
[ "$rc" = 1 ] || fail "verify of a hostile manifest exits $rc (expected 1): $(cat "$t/err.txt")"
for why in "absolute path" "'..'" "fifo.png: not a regular file" "zero.png: is a symbolic link\|zero.png.*outside" "link.png.*outside" "max-image-samples"; do
  grep -q "$why" "$t/out.txt" || fail "verify did not refuse ($why): $(cat "$t/out.txt")"
done
grep -q "6 missing or unreadable" "$t/out.txt" || fail "$(cat "$t/out.txt")"
mkfifo "$t/v/m.json"
run timeout 20 "$DAYBAKE_BIN" verify "$t/v/m.json"
[ "$rc" = 2 ] && grep -q "not a regular file" "$t/err.txt" || fail "a FIFO as the manifest: rc $rc $(cat "$t/err.txt")"
# -- nothing written for bad settings, nested --out included
base=(--set terrain.size=32 --set sun.step=120 --set output.video= --quiet)
bad() {
  local name=$1; shift
  run "$DAYBAKE_BIN" bake "${base[@]}" --out "$t/new/$name/deeper" "$@"
  [ "$rc" != 0 ] || fail "$name: bake succeeded"
  [ ! -e "$t/new" ] || fail "$name: left $(find "$t/new" | head -3)"
  [ -n "$2" ] && grep -q -- "${BADKEY:-output}" "$t/err.txt" || fail "$name: the error names no key: $(cat "$t/err.txt")"
}
bad texture_ext --set output.texture_array=t.dds
bad video_ext --set output.video=p.avi
bad colorspace --set output.image_colorspace=no_such_space
bad collision --set output.texture_array=frames/frame_0000.exr
grep -q "output.texture_array 'frames/frame_0000.exr' is also output.images" "$t/err.txt" || fail "collision message: $(cat "$t/err.txt")"
bad collision2 --set output.texture_array=./t.ktx2,t.ktx2
grep -q "same file" "$t/err.txt" || fail "collision2 message: $(cat "$t/err.txt")"
bad dotdot --set output.images=../../escape_%d.png
grep -q "'..'" "$t/err.txt" || fail "dotdot message: $(cat "$t/err.txt")"
[ -z "$(ls "$t"/escape_* 2>/dev/null)" ] || fail "wrote outside the folder"
bad atlas --set terrain.size=1024 --set output.images= --set output.texture_array=a.atlas.png --set sun.step=2
grep -q "max-image-samples" "$t/err.txt" || fail "atlas limit: $(cat "$t/err.txt")"
# -- an encoder that refuses the first frame (65536 x 2 for H.264, at the full size) does so before any frame file
py "$t/wide.png" <<'PY'
import struct, sys, zlib
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
w, h = 65536, 2
raw = b"".join(b"\x00" + bytes((x // 256) % 256 for x in range(w)) for _ in range(h))
open(sys.argv[1], "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
                              + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
PY
run "$DAYBAKE_BIN" bake "${base[@]}" --set terrain.heightmap="$t/wide.png" --set terrain.cell_size=30 --set output.video=p.mp4 --set output.video_size=full --out "$t/new/x"
[ "$rc" != 0 ] && grep -q "p.mp4" "$t/err.txt" && [ ! -e "$t/new" ] || fail "65536-wide MP4: rc $rc, $(ls -R "$t/new" 2>&1 | head -3) $(cat "$t/err.txt")"
# -- one frame-count limit for sun.step and sun.frames, named in the message
run "$DAYBAKE_BIN" bake "${base[@]}" --set sun.step=0.001 --out "$t/new/x"
[ "$rc" != 0 ] && grep -q "max-frames" "$t/err.txt" && [ ! -e "$t/new" ] || fail "tiny step: $(cat "$t/err.txt")"
run "$DAYBAKE_BIN" bake "${base[@]}" --set sun.step=0 --set sun.frames=200000 --out "$t/new/x"
[ "$rc" != 0 ] && grep -q "max-frames" "$t/err.txt" || fail "sun.frames over the limit: $(cat "$t/err.txt")"
run "$DAYBAKE_BIN" bake "${base[@]}" --set sun.step=60 --out "$t/new/x" --max-frames 5
[ "$rc" != 0 ] && grep -q "limit of 5" "$t/err.txt" || fail "--max-frames 5: $(cat "$t/err.txt")"
# -- extensions are case-insensitive everywhere
"$DAYBAKE_BIN" bake "${base[@]}" --set output.images=F_%02d.PNG --set output.texture_array=A.ATLAS.PNG --out "$t/upper"
"$DAYBAKE_BIN" verify "$t/upper/manifest.json" >/dev/null || fail ".PNG bake does not verify"
[ -f "$t/upper/A.ATLAS.PNG" ] || fail "no A.ATLAS.PNG"
# -- the manifest stays valid JSON (UTF-8) whatever bytes a preset value holds
"$DAYBAKE_BIN" bake "${base[@]}" --set output.dir=$'odd\xff\xc0name' --out "$t/utf8"
python3 -c 'import json,sys; json.load(open(sys.argv[1], encoding="utf-8"))' "$t/utf8/manifest.json" ||
  fail "a non-UTF-8 preset value made manifest.json invalid"
run "$DAYBAKE_BIN" bake "${base[@]}" --set output.images=$'f\xff_%02d.png' --out "$t/new/x"
[ "$rc" != 0 ] && grep -q "not UTF-8" "$t/err.txt" && [ ! -e "$t/new" ] || fail "non-UTF-8 output.images: $(cat "$t/err.txt")"
echo "ok: crafted sizes, verify's path rules, collisions, '..', settings and frame limits all refused up front"
