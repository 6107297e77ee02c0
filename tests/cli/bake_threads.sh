# The bake's bytes do not depend on its thread count or on a competing CPU load: a small scene with
# every kind of output baked with --threads 1, 2 and 3, and with 2 threads beside two busy
# processes, gives identical files (frames, manifest, video, KTX2, EXR stack) in identical order.
source "$(dirname "$0")/common.sh"
root=$(scratch bake_threads)
sets=(--set terrain.size=96 --set sun.step=60 --set output.images=frames/f_%04d.png
      --set output.video=preview.mp4 --set output.texture_array=lm.ktx2,stack.exr --set light.sky=svf)
for t in 1 2 3; do
  "$DAYBAKE_BIN" bake "${sets[@]}" --threads $t --out "$root/t$t" --quiet 2>"$root/t$t.err" \
    || { cat "$root/t$t.err"; fail "bake --threads $t failed"; }
done
busy=()
cleanup() { for p in "${busy[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT
for i in 1 2; do (while :; do :; done) & busy+=($!); done
"$DAYBAKE_BIN" bake "${sets[@]}" --threads 2 --out "$root/load" --quiet 2>"$root/load.err" \
  || { cat "$root/load.err"; fail "bake under load failed"; }
cleanup
n=$(manifest_frames "$root/t1/manifest.json")
[ "$n" -gt 5 ] || fail "only $n frames"
grep -q '"complete": true' "$root/t1/manifest.json" || fail "manifest not complete"
# Frames listed in order.
grep -o '"index": [0-9]*' "$root/t1/manifest.json" | awk '{ if ($2 != NR - 1) { print "frame " $2 " listed at " NR; exit 1 } }' \
  || fail "manifest frames out of order"
for d in t2 t3 load; do
  diff -r "$root/t1" "$root/$d" >/dev/null || { diff -rq "$root/t1" "$root/$d" >&2; fail "$d differs from --threads 1"; }
done
"$DAYBAKE_BIN" verify "$root/t3/manifest.json" >/dev/null || fail "verify rejected the 3-thread bake"
echo "identical outputs for --threads 1, 2, 3 and 2 under load ($n frames)"
