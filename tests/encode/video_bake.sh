# End to end: the overlay burns into the preview video only (the lightmaps' checksums do not change),
# the video carries the colour tags of its colour space, and $OCIO is honoured (a missing file named).
source "$DAYBAKE_SOURCE_DIR/tests/cli/common.sh"
command -v ffprobe >/dev/null || skip "ffprobe not installed"
t=$(scratch video_bake)
common=(--set terrain.size=128 --set sun.step=90 --set output.texture_array= --set output.images=frames/f_%04d.png --quiet)
for ov in false true; do
  "$DAYBAKE_BIN" bake --out "$t/$ov" "${common[@]}" --set output.video=preview.mkv --set output.overlay=$ov \
    2>"$t/stderr_$ov.txt" || { cat "$t/stderr_$ov.txt"; fail "bake with overlay=$ov failed"; }
done
sums() { grep -o '"checksum": *"[0-9a-f]\{32\}"' "$1/manifest.json"; }
n=$(sums "$t/false" | wc -l)
[ "$n" -ge 3 ] || fail "only $n frames"
[ "$(sums "$t/false")" = "$(sums "$t/true")" ] || fail "overlay changed the lightmap checksums"
cmp -s "$t/false/preview.mkv" "$t/true/preview.mkv" && fail "overlay=true gave the same video as overlay=false"
nb=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$t/true/preview.mkv")
[ "$nb" = "$n" ] || fail "video has $nb frames, manifest $n"
tags=$(ffprobe -v error -select_streams v:0 -show_entries stream=color_primaries,color_transfer -of csv=p=0 "$t/true/preview.mkv")
[ "$tags" = "bt709,bt709" ] || fail "rec709_video tagged '$tags'"

# sRGB-encoded video: transfer tag follows the colour space.
"$DAYBAKE_BIN" bake --out "$t/srgb" "${common[@]}" --set output.images= --set output.video=preview.mp4 \
  --set output.video_colorspace=srgb_texture --set output.video_preset=ultrafast 2>"$t/stderr_srgb.txt" \
  || { cat "$t/stderr_srgb.txt"; fail "bake with srgb_texture video failed"; }
tags=$(ffprobe -v error -select_streams v:0 -show_entries stream=color_transfer,color_range -of csv=p=0 "$t/srgb/preview.mp4")
[ "$tags" = "tv,iec61966-2-1" ] || [ "$tags" = "iec61966-2-1,tv" ] || fail "srgb_texture video tagged '$tags'"

# $OCIO wins over output.ocio_config; a missing file is an error naming it, and nothing is written.
set +e
OCIO="$t/nowhere.ocio" "$DAYBAKE_BIN" bake --out "$t/env" "${common[@]}" --set output.video=preview.mp4 2>"$t/stderr_env.txt"
rc=$?
set -e
[ "$rc" != 0 ] || fail "bake succeeded with \$OCIO pointing at a missing file"
grep -q "nowhere.ocio" "$t/stderr_env.txt" || fail "error does not name \$OCIO's file: $(cat "$t/stderr_env.txt")"
[ ! -e "$t/env/preview.mp4" ] && ! ls "$t"/env/preview.mp4.*.tmp >/dev/null 2>&1 || fail "a failed bake left a video behind"
echo "ok: $n frames; overlay only in the video; tags follow the colour space; \$OCIO honoured"
