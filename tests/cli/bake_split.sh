# End to end: a plain `daybake bake` whose whole map plans more than terrain.memory_budget splits
# itself into tile parts, bakes them in one process with one shared overview and merges them:
# every output file (frames, video, KTX2, sun hours) and the manifest's checksums are the whole-map
# bake's bytes for the exact methods (reference, march), the chosen tiles (>= 3 here) and the peak
# memory are printed, and the staging is gone. A budget the whole map fits bakes it whole; a frame
# range that would need a split is refused; an interrupted split keeps its parts.
source "$(dirname "$0")/common.sh"
t=$(scratch bake_split)
cd "$t"
sums() { grep -o '"checksum": *"[0-9a-f]\{32\}"' "$1" | sed 's/.*"\([0-9a-f]*\)"$/\1/'; }
same_bake() {
  [ "$(sums "$1/manifest.json")" = "$(sums "$2/manifest.json")" ] || fail "$2: checksums differ from the whole bake"
  for f in $(cd "$1" && find . -type f ! -name manifest.json | sort); do
    cmp -s "$1/$f" "$2/$f" || fail "$2: $f differs from the whole bake"
  done
  "$DAYBAKE_BIN" verify "$2/manifest.json" >/dev/null || fail "$2: the manifest does not verify"
}
# The whole map's planned memory, from the refusal of a budget nothing fits.
whole_mib() {
  local out; out=$("$DAYBAKE_BIN" bake "$@" --set terrain.memory_budget=0.001 --out nothing 2>&1) && fail "a budget of 1 KiB was accepted"
  echo "$out" | grep -q "terrain.memory_budget: .*no split into row strips fits" || fail "refusal: $out"
  [ ! -e nothing ] || fail "a refused bake left files"
  echo "$out" | sed -n 's/.*map plans \([0-9.]*\) MiB.*/\1/p'
}
check_split() {
  local name=$1; shift
  "$DAYBAKE_BIN" bake "$@" --out "$name/whole" --quiet
  local w; w=$(whole_mib "$@")
  local budget; budget=$(awk -v w="$w" 'BEGIN { print w * 0.5 }')
  "$DAYBAKE_BIN" bake "$@" --set terrain.memory_budget="$budget" --out "$name/split" 2>"$name.err" || { cat "$name.err"; fail "$name: split bake failed"; }
  local n; n=$(sed -n 's/.*baked as \([0-9]*\) tiles.*/\1/p' "$name.err")
  [ -n "$n" ] && [ "$n" -ge 3 ] || fail "$name: a budget of 0.5 x the whole map's $w MiB gave '${n:-no}' tiles: $(grep memory_budget "$name.err")"
  grep -q "tiled bake: $n tiles merged into .*; peak memory [0-9.]* MiB" "$name.err" || fail "$name: no peak memory line"
  [ "$(grep -c "overview shared by the bake" "$name.err")" = "$n" ] || fail "$name: not every part took the shared overview"
  [ ! -e "$name/split/tiled_staging" ] || fail "$name: the staging was left behind"
  same_bake "$name/whole" "$name/split"
  # a budget the whole map fits: baked whole, the same bytes
  "$DAYBAKE_BIN" bake "$@" --set terrain.memory_budget=$(awk -v w="$w" 'BEGIN { print w * 2 }') --out "$name/fits" 2>"$name.fits.err"
  grep -q "within the budget .*: baked whole" "$name.fits.err" || fail "$name: no 'baked whole' notice"
  same_bake "$name/whole" "$name/fits"
}
common=(--threads 2 --set sun.step=120 --set terrain.height_scale=150 --set output.texture_array=t.ktx2 --set output.sun_hours=sun.tif)
check_split ref "${common[@]}" --set light.method=reference --set terrain.size=120
check_split march "${common[@]}" --set light.method=march --set terrain.size=104 --set light.soft=true --set terrain.edge=clamp

# A frame range that needs a split: refused, nothing written.
if "$DAYBAKE_BIN" bake "${common[@]}" --set terrain.size=120 --set terrain.memory_budget=0.5 --frames 2:4 --out range 2>err.txt; then
  fail "a frame range over the budget was baked"
fi
grep -q "terrain.memory_budget: .*only for the whole day" err.txt || fail "range refusal: $(cat err.txt)"
[ ! -e range ] || fail "the refused range left files"

# Ctrl-C during the second part: exit 130, the first part kept complete in the staging, no
# manifest.json in the output folder.
big=(--threads 1 --set terrain.size=256 --set terrain.height_scale=150 --set sun.step=4 --set light.method=reference --set output.video=
     --set output.texture_array= --set terrain.memory_budget=1.5)
"$DAYBAKE_BIN" bake "${big[@]}" --out int 2>int.err &
pid=$!
for _ in $(seq 1 600); do
  grep -q "tile 1/" int.err 2>/dev/null && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.1
done
kill -INT $pid 2>/dev/null || fail "the split bake ended before it could be interrupted: $(cat int.err)"
rc=0; wait $pid || rc=$?
[ "$rc" = 130 ] || fail "exit $rc after SIGINT (expected 130): $(tail -3 int.err)"
grep -q "kept in .*int/tiled_staging" int.err || fail "no word of the kept parts: $(tail -3 int.err)"
m0=$(ls int/tiled_staging/parts/t0000_*/manifest_t0000-of-*.json)
grep -q '"complete": true' "$m0" || fail "$m0: the finished first part is not complete"
[ ! -e int/manifest.json ] || fail "an interrupted split wrote manifest.json"
echo "ok: a bake over its memory budget splits itself and gives the whole bake's bytes"
