# End to end: the built-in default scene bakes the expected frames into images, a video and a
# KTX2 array; its manifest verifies; one changed pixel or byte makes verify fail naming the frame.
source "$(dirname "$0")/common.sh"
out=$(scratch bake_default)
"$DAYBAKE_BIN" bake --out "$out" --quiet 2>"$out/stderr.txt" || { cat "$out/stderr.txt"; fail "bake failed"; }
m="$out/manifest.json"
[ -f "$m" ] || fail "no manifest.json"
grep -q '"complete": true' "$m" || fail "manifest not complete"

# The frame count is what the sun path gives for the default scene's span.
expected=$("$DAYBAKE_BIN" sun --lat 46.02 --lon 7.75 --site-elevation 1600 --date 2026-06-21 \
  --tz Europe/Zurich --start sunrise --end sunset --step 30 --format csv | tail -n +2 | wc -l)
n=$(manifest_frames "$m")
[ "$n" -gt 20 ] || fail "only $n frames"
[ "$n" = "$expected" ] || fail "manifest has $n frames, the sun path $expected"
images=$(ls "$out"/frames/frame_*.exr | wc -l)
[ "$images" = "$n" ] || fail "$images images for $n frames"

# Video: every frame encoded; texture array: one layer per frame.
nb=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$out/preview.mp4")
[ "$nb" = "$n" ] || fail "preview.mp4 has $nb frames, expected $n"
layers=$(od -An -t u4 -j 32 -N 4 "$out/lightmaps.ktx2" | tr -d ' ')
[ "$layers" = "$n" ] || fail "lightmaps.ktx2 has $layers layers, expected $n"
# The models the bake chose are recorded.
grep -q '"models"' "$m" || fail "manifest lists no models"

"$DAYBAKE_BIN" verify "$m" >/dev/null || fail "verify rejected a fresh bake"

# One changed pixel of frame 3: verify exits 1 and names that frame and only it.
f3=$(ls "$out"/frames/frame_*.exr | sed -n 4p)
cp "$f3" "$out/orig.exr"
oiiotool "$f3" --fill:color=0.123 1x1+5+5 -d half -o "$f3"
set +e
msg=$("$DAYBAKE_BIN" verify "$m" 2>&1); rc=$?
set -e
[ "$rc" = 1 ] || fail "verify exit $rc after a changed pixel (expected 1): $msg"
echo "$msg" | grep -q "$(basename "$f3")" || fail "verify did not name $(basename "$f3"): $msg"
other=$(ls "$out"/frames/frame_*.exr | sed -n 5p)
if echo "$msg" | grep -q "$(basename "$other")"; then fail "verify named an unchanged frame: $msg"; fi
cp "$out/orig.exr" "$f3"
"$DAYBAKE_BIN" verify "$m" >/dev/null || fail "verify rejected the restored frame"

# One flipped byte in the middle of the file (unreadable or different): also named.
size=$(stat -c %s "$f3")
printf '\x5a' | dd of="$f3" bs=1 seek=$((size / 2)) conv=notrunc status=none
set +e
msg=$("$DAYBAKE_BIN" verify "$m" 2>&1); rc=$?
set -e
[ "$rc" = 1 ] || fail "verify exit $rc after a flipped byte (expected 1): $msg"
echo "$msg" | grep -q "$(basename "$f3")" || fail "verify did not name the corrupted frame: $msg"
# Started by a relative path, as the README's first command does (`./build/daybake bake`): the
# shipped OCIO config is still found.
rel_out=$(scratch bake_default_relative)
(cd "$(dirname "$DAYBAKE_BIN")" && ./"$(basename "$DAYBAKE_BIN")" bake --set terrain.size=32 --set sun.step=240 \
  --set output.video= --set output.texture_array= --quiet --out "$rel_out") || fail "a bake started as ./daybake failed"
echo "ok: $n frames, video $nb frames, KTX2 $layers layers; a relative start finds the shipped data"
