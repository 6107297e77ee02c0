# End to end: `daybake shade` writes each layer in each format, with the values the layers define.
source "$(dirname "$0")/common.sh"
t=$(scratch shade)
for layer in shadow slope lightmap; do
  for ext in png tif exr; do
    "$DAYBAKE_BIN" shade --size 96 --seed 3 --cell-size 20 --height-scale 600 --azimuth 123.4 \
      --elevation 12 --layer $layer --out "$t/$layer.$ext" || fail "shade $layer $ext"
    [ -s "$t/$layer.$ext" ] || fail "no $layer.$ext"
  done
done
# Shadow layer: 8-bit, only 0 and 255, some of each at a low sun.
info=$(oiiotool -stats "$t/shadow.png")
echo "$info" | grep -q "uint8" || fail "shadow PNG is not 8-bit: $info"
echo "$info" | grep -q "Stats Min: 0 " || fail "no shadowed sample: $info"
echo "$info" | grep -q "Stats Max: 255 " || fail "no lit sample: $info"
# The slope layer is the traced frame's slope term, without the trace: with ambient 0 and hard
# shadows the lightmap is exactly slope x visibility.
g=(--size 96 --seed 3 --cell-size 20 --height-scale 600 --azimuth 123.4 --elevation 12 --ambient 0 --verbose)
"$DAYBAKE_BIN" shade "${g[@]}" --layer slope --out "$t/s0.exr" 2>"$t/s0.log" || fail "shade slope"
"$DAYBAKE_BIN" shade "${g[@]}" --layer shadow --out "$t/v0.exr" 2>"$t/v0.log" || fail "shade shadow"
"$DAYBAKE_BIN" shade "${g[@]}" --layer lightmap --out "$t/l0.exr" 2>"$t/l0.log" || fail "shade lightmap"
grep -q "not traced (layer slope)" "$t/s0.log" || fail "the slope layer: $(cat "$t/s0.log")"
grep -q "traced (sweepfast)" "$t/v0.log" && ! grep -q "not traced" "$t/v0.log" || fail "the shadow layer: $(cat "$t/v0.log")"
oiiotool "$t/s0.exr" "$t/v0.exr" --mul "$t/l0.exr" --fail 0 --diff >"$t/diff.log" \
  || fail "slope x visibility is not the lightmap: $(cat "$t/diff.log")"
# A flat map at 45 deg: nothing cast, slope = sin(45) everywhere, lightmap = 0.2 + 0.8 sin 45.
oiiotool --pattern constant:color=0.5 32x24 1 -d uint16 -o "$t/flat.png"
"$DAYBAKE_BIN" shade --heightmap "$t/flat.png" --cell-size 10 --azimuth 200 --elevation 45 --layer shadow --out "$t/fs.png"
fs=$(oiiotool -stats "$t/fs.png"); echo "$fs" | grep -q "Stats Min: 255 " || fail "a flat map cast a shadow"
"$DAYBAKE_BIN" shade --heightmap "$t/flat.png" --cell-size 10 --azimuth 200 --elevation 45 --layer lightmap --out "$t/fl.exr"
avg=$(oiiotool -stats "$t/fl.exr" | sed -n 's/.*Stats Avg: \([0-9.]*\).*/\1/p')
awk -v a="$avg" 'BEGIN { e = 0.2 + 0.8 * sin(3.14159265358979 / 4); exit !(a > e - 1e-4 && a < e + 1e-4) }' \
  || fail "flat lightmap mean $avg, expected 0.2 + 0.8 sin(45)"
# Errors name what is wrong.
set +e
msg=$("$DAYBAKE_BIN" shade --size 8 --azimuth 0 --elevation 10 --out "$t/x.jpg" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && echo "$msg" | grep -q "x.jpg" || fail "bad extension: $rc $msg"
set +e
msg=$("$DAYBAKE_BIN" shade --heightmap "$t/none.png" --cell-size 5 --azimuth 0 --elevation 10 --out "$t/x.png" 2>&1); rc=$?
set -e
[ "$rc" != 0 ] && echo "$msg" | grep -q "none.png" || fail "missing heightmap: $rc $msg"
[ ! -e "$t/x.png" ] || fail "a failed shade left x.png"
# --max-image-samples bounds the heightmap, a file's from its header and generated terrain's from
# --size, as bake's does.
set +e
msg=$("$DAYBAKE_BIN" shade --heightmap "$t/flat.png" --cell-size 10 --azimuth 200 --elevation 45 --max-image-samples 767 \
  --out "$t/x.png" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && echo "$msg" | grep -q "flat.png.*32 x 24.*767" && [ ! -e "$t/x.png" ] || fail "file over the limit: $rc $msg"
"$DAYBAKE_BIN" shade --heightmap "$t/flat.png" --cell-size 10 --azimuth 200 --elevation 45 --max-image-samples 768 \
  --out "$t/x.png" || fail "a file at the limit"
set +e
msg=$("$DAYBAKE_BIN" shade --size 64 --azimuth 0 --elevation 10 --max-image-samples 4095 --out "$t/y.png" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && echo "$msg" | grep -q "64 x 64.*4095.*max-image-samples" && [ ! -e "$t/y.png" ] || fail "generated over the limit: $rc $msg"
"$DAYBAKE_BIN" shade --size 64 --azimuth 0 --elevation 10 --max-image-samples 4096 --out "$t/y.png" || fail "generated at the limit"
set +e
msg=$("$DAYBAKE_BIN" shade --size 8 --azimuth 0 --elevation 10 --max-image-samples 0 --out "$t/z.png" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && echo "$msg" | grep -q "max-image-samples" || fail "--max-image-samples 0: $rc $msg"
echo ok
