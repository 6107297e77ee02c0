# Fault: SIGKILL at random frames, then a rerun. After each kill, every frame the manifest lists
# verifies (nothing already written is lost or wrong); the rerun completes and verifies.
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
"$DAYBAKE_BIN" bake "${small[@]}" --set sun.step=5 --out "$o" || fail "the rerun after SIGKILL failed"
"$DAYBAKE_BIN" verify "$o/manifest.json" >/dev/null || fail "the rerun's manifest does not verify"
echo "ok: 4 kills at random moments, kept frames verified each time; the rerun completes"
