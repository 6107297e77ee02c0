# End to end: Ctrl-C during a bake keeps every frame already written, a manifest that lists them
# ("complete": false) and verifies, and a finalised, playable video of the same frames.
source "$(dirname "$0")/common.sh"
t=$(scratch bake_interrupt)
"$DAYBAKE_BIN" bake --out "$t/out" --set sun.step=4 --set terrain.size=384 --set output.texture_array= \
  --quiet 2>"$t/stderr.txt" &
pid=$!
for _ in $(seq 1 600); do
  if [ -f "$t/out/manifest.json" ] && [ "$(manifest_frames "$t/out/manifest.json")" -ge 3 ]; then break; fi
  kill -0 $pid 2>/dev/null || break
  sleep 0.1
done
kill -INT $pid 2>/dev/null || fail "the bake ended before it could be interrupted"
set +e
wait $pid; rc=$?
set -e
[ "$rc" = 130 ] || { cat "$t/stderr.txt"; fail "exit $rc after SIGINT (expected 130)"; }
grep -qi "interrupted" "$t/stderr.txt" || fail "no message about the interrupt"
m="$t/out/manifest.json"
grep -q '"complete": false' "$m" || fail "manifest does not say it is incomplete"
n=$(manifest_frames "$m")
[ "$n" -ge 3 ] || fail "only $n frames kept"
set +e; "$DAYBAKE_BIN" verify "$m" >/dev/null; rc=$?; set -e
[ "$rc" = 3 ] || fail "verify of an incomplete manifest exits $rc (expected 3: frames match, bake unfinished)"
"$DAYBAKE_BIN" verify --allow-incomplete "$m" >/dev/null || fail "the kept frames do not verify"
nb=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$t/out/preview.mp4")
[ "$nb" = "$n" ] || fail "video has $nb frames, manifest $n"
echo "ok: interrupted after $n frames"
