# Fault: a read-only output folder (a tmpfs remounted read-only; root ignores file modes). A
# bake into it fails with a message naming the folder and leaves the previous bake verifying.
source "$(dirname "$0")/common.sh"
t=$(scratch fault_read_only)
d="$t/mnt"
mount_tmpfs "$d" 16m
trap 'umount "$d" 2>/dev/null || true' EXIT
"$DAYBAKE_BIN" bake "${small[@]}" --out "$d/out" || fail "the first bake failed"
mount -o remount,ro "$d" || skip "cannot remount read-only"
set +e; "$DAYBAKE_BIN" bake "${small[@]}" --out "$d/out" 2>"$t/err.txt"; rc=$?; set -e
[ "$rc" != 0 ] || fail "a bake into a read-only folder succeeded"
grep -q "$d/out" "$t/err.txt" || fail "the error does not name the folder: $(cat "$t/err.txt")"
"$DAYBAKE_BIN" verify "$d/out/manifest.json" >/dev/null || fail "the previous bake no longer verifies"
set +e; "$DAYBAKE_BIN" bake "${small[@]}" --out "$d/new" 2>"$t/err2.txt"; rc=$?; set -e
[ "$rc" != 0 ] && [ ! -e "$d/new" ] || fail "a new folder on a read-only disk: rc $rc"
echo "ok: read-only folder refused with a message; the previous bake still verifies"
