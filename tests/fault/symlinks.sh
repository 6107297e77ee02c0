# Fault: symlinks planted in the output folder, at every final name and at every temp name the
# writers ever used (NAME.tmp, NAME.part, NAME.levelN.tmp, NAME.frames.tmp), all pointing at a
# file outside it. The bake must never write through them: the outside file stays as it was,
# the links are replaced by the real files, and the manifest verifies.
source "$(dirname "$0")/common.sh"
t=$(scratch fault_symlinks)
echo "do not touch" > "$t/victim"
before=$(sha256sum < "$t/victim")
o="$t/out"
mkdir -p "$o/frames"
names=(manifest.json preview.mp4 t.ktx2 t.exr t.atlas.png)
for i in $(seq 0 80); do names+=("frames/$(printf 'f_%04d.png' "$i")"); done
for n in "${names[@]}"; do
  for s in "" .tmp .part .frames.tmp; do ln -s "$t/victim" "$o/$n$s"; done
done
for l in $(seq 0 12); do ln -s "$t/victim" "$o/t.ktx2.level$l.tmp"; done
ln -s "$t/victim" "$o/.daybake.lock.tmp"
"$DAYBAKE_BIN" bake "${small[@]}" --out "$o" || fail "bake with planted symlinks failed"
[ "$(sha256sum < "$t/victim")" = "$before" ] || fail "the file outside the folder was written through a symlink"
for n in manifest.json preview.mp4 t.ktx2 t.exr t.atlas.png frames/f_0000.png; do
  [ -f "$o/$n" ] && [ ! -L "$o/$n" ] || fail "$n is not a regular file after the bake"
done
"$DAYBAKE_BIN" verify "$o/manifest.json" >/dev/null || fail "verify after the bake"
# The lock file itself planted as a symlink: refused, victim untouched.
o2="$t/out2"; mkdir -p "$o2"; ln -s "$t/victim" "$o2/.daybake.lock"
set +e; "$DAYBAKE_BIN" bake "${small[@]}" --out "$o2" 2>"$t/err.txt"; rc=$?; set -e
[ "$rc" != 0 ] && grep -q "daybake.lock" "$t/err.txt" || fail "a symlinked lock file was not refused (rc $rc): $(cat "$t/err.txt")"
[ "$(sha256sum < "$t/victim")" = "$before" ] || fail "the lock file symlink was followed"
echo "ok: ${#names[@]} names planted x 4 suffixes; nothing written through them"
