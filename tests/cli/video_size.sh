# output.video_size: the preview video comes out at the asked longest side (even for 4:2:0, never
# scaled up, `full` = the map size) while the lightmap frames and their checksums do not change.
source "$(dirname "$0")/common.sh"
t=$(scratch video_size)
common=(--set terrain.size=200 --set sun.step=120 --set output.texture_array= --set output.images=frames/f_%04d.png --quiet)
dims() { ffprobe -v error -select_streams v:0 -show_entries stream=width,height -of csv=p=0:s=x "$1"; }
for case in "64 64x64" "101 100x100" "full 200x200" "0 200x200" "4000 200x200" "50:mkv 50x50"; do
  set -- $case
  size=${1%%:*}; ext=mp4; [ "$1" != "${1#*:}" ] && ext=${1#*:}
  "$DAYBAKE_BIN" bake --out "$t/$1" "${common[@]}" --set output.video=preview.$ext --set output.video_size=$size \
    2>"$t/err" || { cat "$t/err"; fail "bake with video_size=$size failed"; }
  got=$(dims "$t/$1/preview.$ext")
  [ "$got" = "$2" ] || fail "video_size=$size ($ext): video is $got, expected $2"
  nb=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$t/$1/preview.$ext")
  [ "$nb" = "$(manifest_frames "$t/$1/manifest.json")" ] || fail "video_size=$size: $nb video frames"
  diff -r "$t/full/frames" "$t/$1/frames" >/dev/null 2>&1 || [ ! -d "$t/full" ] || fail "video_size=$size changed the frames"
  grep -o '"checksum": *"[0-9a-f]*"' "$t/$1/manifest.json" > "$t/$1.sums"
done
for s in 64 101 0 4000 50:mkv; do cmp -s "$t/full.sums" "$t/$s.sums" || fail "video_size=$s changed the frame checksums"; done
# Default: maps up to 1024 are not scaled.
"$DAYBAKE_BIN" bake --out "$t/default" "${common[@]}" --set output.video=preview.mp4 2>"$t/err" || { cat "$t/err"; fail "default bake"; }
[ "$(dims "$t/default/preview.mp4")" = "200x200" ] || fail "the default scaled a 200x200 map"
set +e
msg=$("$DAYBAKE_BIN" bake --out "$t/bad" "${common[@]}" --set output.video=preview.mp4 --set output.video_size=big 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && echo "$msg" | grep -q "output.video_size" || fail "video_size=big: exit $rc, $msg"
echo ok
