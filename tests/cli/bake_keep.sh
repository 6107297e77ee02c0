# A failed bake loses nothing: a re-bake that fails before its first frame leaves the previous
# bake's manifest (and so its frames, video and KTX2) as they were; on a full disk the preview
# video is finalised with the frames it has, or stderr says why it could not be.
source "$(dirname "$0")/common.sh"
t=$(scratch bake_keep)
small=(--set terrain.size=64 --set sun.step=90 --set output.images=frames/f_%04d.png
       --set output.video=preview.mp4 --set output.texture_array=lm.ktx2 --threads 1 --quiet)
"$DAYBAKE_BIN" bake "${small[@]}" --out "$t/out" 2>"$t/first.err" || { cat "$t/first.err"; fail "first bake failed"; }
cp "$t/out/manifest.json" "$t/manifest.before"
# The re-bake's image folder is a file: it fails at (or before) frame 0.
: > "$t/out/blocked"
set +e
"$DAYBAKE_BIN" bake "${small[@]}" --out "$t/out" --set output.images=blocked/f_%04d.png 2>"$t/second.err"; rc=$?
set -e
[ "$rc" != 0 ] || fail "the re-bake into a blocked folder succeeded"
[ -f "$t/out/manifest.json" ] || { cat "$t/second.err"; fail "a re-bake that failed before its first frame deleted the previous manifest"; }
cmp -s "$t/out/manifest.json" "$t/manifest.before" || fail "the previous manifest was changed by a bake that wrote no frame"
"$DAYBAKE_BIN" verify "$t/out/manifest.json" >/dev/null || fail "the previous bake no longer verifies"
[ -f "$t/out/preview.mp4" ] && [ -f "$t/out/lm.ktx2" ] || fail "the previous video or KTX2 is gone"
echo "ok: previous bake kept after a failed re-bake"

# Full disk: a small tmpfs in a private mount namespace (skipped where it cannot be mounted).
if ! command -v unshare >/dev/null || ! unshare -rm true 2>/dev/null; then
  skip "full-disk case: cannot create a mount namespace here (unshare -rm)"
fi
mkdir -p "$t/disk"
set +e
unshare -rm bash -c '
  mount -t tmpfs -o size=1200k daybake_full "$1" || exit 77
  shift
  "$@" 2>"$(dirname "$0")/full.err"; rc=$?
  cp -r "$(dirname "$0")/disk/out" "$(dirname "$0")/full_out" 2>/dev/null
  exit $rc' "$t/x" "$t/disk" "$DAYBAKE_BIN" bake --set terrain.size=256 --set sun.step=20 \
  --set output.images=frames/f_%04d.png --set output.video=preview.mp4 --set output.texture_array=lm.ktx2 \
  --threads 2 --quiet --out "$t/disk/out"
rc=$?
set -e
[ "$rc" = 77 ] && skip "full-disk case: cannot mount a tmpfs"
[ "$rc" != 0 ] || fail "the bake did not fill the 1.2 MB disk (make the test's disk smaller)"
cat "$t/full.err" >&2
grep -qi "no space\|space left\|full" "$t/full.err" || fail "stderr does not say the disk is full"
m="$t/full_out/manifest.json"
[ -f "$m" ] || fail "no manifest after the disk filled"
grep -q '"complete": false' "$m" || fail "manifest does not say incomplete"
n=$(manifest_frames "$m")
if [ -f "$t/full_out/preview.mp4" ]; then
  nb=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$t/full_out/preview.mp4")
  [ "$nb" -ge 1 ] || fail "the kept video does not play"
  echo "ok: full disk: $n frames listed, video finalised with $nb frames"
else
  grep -q "could not finalise the video" "$t/full.err" || fail "the video was removed and stderr does not say so"
  echo "ok: full disk: $n frames listed, the video could not be finalised and stderr says why"
fi
