# Fault: the disk fills up during a bake (a small tmpfs this test mounts and unmounts). The bake
# fails with a message, and the manifest lists only frames whose files verify. A previous
# complete bake in the folder keeps verifying when a rebake there runs out of space.
source "$(dirname "$0")/common.sh"
t=$(scratch fault_full_disk)
d="$t/mnt"
mount_tmpfs "$d" 3m
trap 'umount "$d" 2>/dev/null || true' EXIT
set +e; "$DAYBAKE_BIN" bake "${small[@]}" --set terrain.size=128 --set sun.step=5 --set output.image_bits=16 --out "$d/out" 2>"$t/err.txt"; rc=$?; set -e
[ "$rc" != 0 ] || fail "a bake larger than the disk succeeded"
grep -qi "space\|write\|fail" "$t/err.txt" || fail "no message about the full disk: $(cat "$t/err.txt")"
[ -f "$d/out/manifest.json" ] && verify_kept "$d/out/manifest.json"
umount "$d"; mount_tmpfs "$d" 3m
"$DAYBAKE_BIN" bake "${small[@]}" --set output.video= --set output.texture_array= --out "$d/out" || fail "a small bake failed"
"$DAYBAKE_BIN" verify "$d/out/manifest.json" >/dev/null || fail "the small bake does not verify"
cat /dev/zero > "$d/filler" 2>/dev/null || true # every last block
set +e; "$DAYBAKE_BIN" bake "${small[@]}" --set output.video= --set output.texture_array= --set output.image_bits=16 --out "$d/out" 2>"$t/err2.txt"; rc=$?; set -e
[ "$rc" != 0 ] || fail "the rebake on a full disk succeeded"
verify_kept "$d/out/manifest.json"
echo "ok: a full disk fails the bake with a message; the manifest matches the files"
