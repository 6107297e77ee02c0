# Shared by the fault-injection scripts (ctest label "fault"): small scenes, and the one check
# every fault ends with: the manifest lists only frames whose files verify.
source "$(dirname "$0")/../cli/common.sh"
small=(--set terrain.size=48 --set sun.step=20 --set output.images=frames/f_%04d.png
       --set output.video=preview.mp4 --set output.texture_array=t.ktx2,t.exr,t.atlas.png --quiet)
# verify_kept MANIFEST: every listed frame file matches (an unfinished bake allowed).
verify_kept() {
  "$DAYBAKE_BIN" verify --allow-incomplete "$1" >/dev/null || fail "$1 lists frames that do not verify: $("$DAYBAKE_BIN" verify "$1" 2>&1 | head -5)"
}
# mount_tmpfs DIR SIZE [ro]: a private tmpfs, or skip where this process cannot mount.
mount_tmpfs() {
  mkdir -p "$1"
  mount -t tmpfs -o "size=$2" tmpfs "$1" 2>/dev/null || skip "cannot mount a tmpfs here (needs root and CAP_SYS_ADMIN)"
}
