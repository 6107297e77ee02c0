# Fault: bakes racing for one folder. Overlapping frames: one is refused with a message naming
# the other's PID, the other's manifest verifies. Disjoint --frames ranges share the folder, and
# neither sweeps the other's live temp files.
source "$(dirname "$0")/common.sh"
t=$(scratch fault_race)
o="$t/out"
slow=(--set terrain.size=64 --set sun.step=12 --set output.images=frames/f_%04d.png --set output.video=preview.mp4 --quiet)
for trial in 1 2; do
  rm -rf "$o"
  "$DAYBAKE_BIN" bake "${slow[@]}" --out "$o" 2>"$t/a.txt" & a=$!
  for _ in $(seq 1500); do [ -s "$o/manifest.json" ] && break; sleep 0.02; done
  # Stopped while it holds the folder, so the race does not depend on how fast a bake is.
  kill -STOP $a 2>/dev/null || fail "trial $trial: the first bake finished before the second started"
  set +e; "$DAYBAKE_BIN" bake "${slow[@]}" --out "$o" 2>"$t/b.txt"; rb=$?; kill -CONT $a; wait $a; ra=$?; set -e
  [ "$ra" = 0 ] || fail "trial $trial: the first bake failed: $(cat "$t/a.txt")"
  [ "$rb" != 0 ] || fail "trial $trial: the second bake into the same folder was not refused"
  grep -q "process $a" "$t/b.txt" || fail "trial $trial: the refusal does not name process $a: $(cat "$t/b.txt")"
  "$DAYBAKE_BIN" verify "$o/manifest.json" >/dev/null || fail "trial $trial: the surviving manifest does not verify"
done
# disjoint ranges at once: both succeed
rm -rf "$o"
"$DAYBAKE_BIN" bake "${slow[@]}" --out "$o" --frames 0:30 & a=$!
"$DAYBAKE_BIN" bake "${slow[@]}" --out "$o" --frames 31:60 || fail "a disjoint range was refused"
wait $a || fail "the first range failed"
for m in "$o"/manifest_*.json; do "$DAYBAKE_BIN" verify "$m" >/dev/null || fail "verify $m"; done
# a disjoint bake never sweeps the temp files of one still running (stopped while its video temp
# file is open): the stopped one completes and verifies
rm -rf "$o"
"$DAYBAKE_BIN" bake "${slow[@]}" --out "$o" --frames 0:30 2>"$t/a.txt" & a=$!
for _ in $(seq 1500); do [ -n "$(find "$o" -name '*.tmp' 2>/dev/null)" ] && break; sleep 0.02; done
kill -STOP $a 2>/dev/null || fail "the first range finished before the second started"
[ -n "$(find "$o" -name '*.tmp')" ] || { kill -CONT $a; fail "no temp file to keep"; }
set +e; "$DAYBAKE_BIN" bake "${slow[@]}" --out "$o" --frames 31:60 2>"$t/b.txt"; rb=$?; kill -CONT $a; wait $a; ra=$?; set -e
[ "$rb" = 0 ] && [ "$ra" = 0 ] || fail "disjoint bakes beside a stopped one: $rb $ra $(cat "$t/a.txt" "$t/b.txt")"
for m in "$o"/manifest_*.json; do "$DAYBAKE_BIN" verify "$m" >/dev/null || fail "verify $m after a sweep"; done
echo "ok: 2 races, one refused naming the other each time; disjoint ranges share the folder"
