#!/usr/bin/env bash
# daybake bench --bake end to end on a small scene: every stage has a line, the outputs' stages are
# named, the whole bake reports frames/s and peak memory, --alone compares with the slowest stage,
# and --load N runs (and stops) its busy threads; no temporary folder is left behind.
set -euo pipefail
: "${DAYBAKE_BIN:?}" "${DAYBAKE_TEST_TMP:?}"
out="$DAYBAKE_TEST_TMP/bench_bake"
rm -rf "$out" && mkdir -p "$out/tmp"
export TMPDIR="$out/tmp"
sets=(--set terrain.size=128 --set sun.step=60 --set output.images=frames/f_%04d.exr)
"$DAYBAKE_BIN" bench --bake "${sets[@]}" --threads 2 --alone > "$out/quiet.txt"
cat "$out/quiet.txt"
for stage in "load" "trace" "slope + compose" "colour" "output images" "output video" "output texture_array" "manifest" "whole bake"; do
  grep -q "^  $stage" "$out/quiet.txt" || { echo "no '$stage' line"; exit 1; }
done
grep -q "frames/s, peak RSS [0-9.]* MiB" "$out/quiet.txt" || { echo "no frames/s and peak memory"; exit 1; }
grep -q "x the slowest stage" "$out/quiet.txt" || { echo "--alone gave no comparison"; exit 1; }
grep -Eq "^CPU bound: the whole bake used [0-9.]+ CPU-s .* on [0-9]+ CPU\(s\): >= [0-9.]+ s of wall" "$out/quiet.txt" || { echo "--alone gave no CPU bound"; exit 1; }
"$DAYBAKE_BIN" bench --bake "${sets[@]}" --threads 1 --load 2 > "$out/load.txt"
grep -q "competing load 2 busy thread" "$out/load.txt" || { echo "--load not reported"; exit 1; }
[ -z "$(ls -A "$out/tmp")" ] || { echo "bench left files in TMPDIR: $(ls "$out/tmp")"; exit 1; }
set +e
msg=$("$DAYBAKE_BIN" bench --bake --load 1000 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && echo "$msg" | grep -q -- "--load" || { echo "bad --load: $rc $msg"; exit 1; }
echo ok
