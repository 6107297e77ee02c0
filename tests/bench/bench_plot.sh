#!/usr/bin/env bash
# daybake bench --plot FILE.png end to end (cmd_bench.c dispatches on the extension, by
# bench_report_plot): an 860x560 8-bit RGB PNG with the legend's method colours in it, and any other
# extension refused as usage (exit 2) before anything runs.
set -euo pipefail
: "${DAYBAKE_BIN:?}" "${DAYBAKE_TEST_TMP:?}"
command -v oiiotool >/dev/null || { echo "oiiotool not installed"; exit 77; }
out="$DAYBAKE_TEST_TMP/bench_plot"
rm -rf "$out" && mkdir -p "$out"
"$DAYBAKE_BIN" bench --size 64 --methods sweep,sweepfast,reference --elevations 10 --azimuths 90 \
  --repeat 1 --threads 2 --plot "$out/b.png" > "$out/table.txt"
info=$(oiiotool --info "$out/b.png")
echo "$info"
grep -q '860 x  560, 3 channel, uint8 png' <<<"$info" || { echo "unexpected PNG: $info"; exit 1; }
! ls "$out"/b.png*.tmp >/dev/null 2>&1 || { echo "temporary left behind"; exit 1; }
# the legend's reference marker (#444444) and the plot's white background
legend=$(oiiotool "$out/b.png" --cut 1x1+680+54 --printstats 2>&1 | grep -m1 'Stats Avg')
grep -q '0.266667 0.266667 0.266667' <<<"$legend" || { echo "legend marker: $legend"; exit 1; }
corner=$(oiiotool "$out/b.png" --cut 1x1+859+559 --printstats 2>&1 | grep -m1 'Stats Avg')
grep -q '1.000000 1.000000 1.000000' <<<"$corner" || { echo "corner: $corner"; exit 1; }
set +e
"$DAYBAKE_BIN" bench --size 64 --methods sweep --elevations 10 --azimuths 90 --repeat 1 \
  --plot "$out/b.jpg" > "$out/jpg.txt" 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "--plot b.jpg: exit $rc, expected 2"; exit 1; }
grep -q "b.jpg" "$out/jpg.txt" || { echo "the error does not name the file"; cat "$out/jpg.txt"; exit 1; }
[ ! -e "$out/b.jpg" ] || { echo "b.jpg was written"; exit 1; }
echo "bench png plot ok"
