# Fault: SIGKILL at random frames, then a rerun. After each kill, every frame the manifest lists
# verifies (nothing already written is lost or wrong); the rerun completes and verifies, and sweeps
# the killed bakes' temp files.
source "$(dirname "$0")/common.sh"
t=$(scratch fault_kill)
o="$t/out"
for trial in 1 2 3 4; do
  "$DAYBAKE_BIN" bake "${small[@]}" --set sun.step=5 --out "$o" & p=$!
  sleep "0.$((RANDOM % 9 + 1))"
  kill -9 $p 2>/dev/null || true
  wait $p 2>/dev/null || true
  [ -f "$o/manifest.json" ] && verify_kept "$o/manifest.json"
done
# The rerun, alone in the folder, removes the temp files killed bakes left (NAME.xxxxxxxx.tmp
# anywhere under it) and nothing else: not other .tmp names, not a symlink with a temp name, not
# what such a symlink points to.
mkdir -p "$o/frames"
echo stale > "$o/frames/f_0001.png.zz00zz00.tmp"
echo mine > "$o/notes.tmp"; echo mine > "$o/frames/f.png.UPPER123.tmp"
echo outside > "$t/outside.txt"; ln -sf "$t/outside.txt" "$o/link.abcdefgh.tmp"
"$DAYBAKE_BIN" bake "${small[@]}" --set sun.step=5 --out "$o" || fail "the rerun after SIGKILL failed"
left=$(find "$o" -type f -name '*.????????.tmp' ! -name 'f.png.UPPER123.tmp')
[ -z "$left" ] || fail "stale temp files left after the rerun: $left"
[ -f "$o/notes.tmp" ] && [ -f "$o/frames/f.png.UPPER123.tmp" ] && [ -L "$o/link.abcdefgh.tmp" ] &&
  grep -q outside "$t/outside.txt" || fail "the temp sweep removed something else"
"$DAYBAKE_BIN" verify "$o/manifest.json" >/dev/null || fail "the rerun's manifest does not verify"
echo "ok: 4 kills at random moments, kept frames verified each time; the rerun completes and removes the stale temp files"
