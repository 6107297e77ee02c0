#!/usr/bin/env bash
# Regenerates plan_merge.txt, the README's "Beyond one machine" figures: a whole bake against the
# same scene as a 2 strips x 2 ranges plan whose jobs run one after another, then its merge, each
# with wall time and peak memory (GNU time), interleaved for ROUNDS rounds on the same machine; the
# merged outputs are compared with the whole bake's (the default sweepfast's tiles are within its
# bound, not bytes: the frames where they differ are listed). Usage: plan_merge.sh [DAYBAKE_BINARY] [ROUNDS]
# [SIZE] (not a ctest script: it takes minutes).
set -euo pipefail
bin=$(realpath "${1:-$(dirname "$0")/../../../build/daybake}")
rounds=${2:-3}
size=${3:-1024}
out=$(cd "$(dirname "$0")" && pwd)/plan_merge.txt
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
scene=(--set terrain.size="$size" --set sun.step=60 --set output.sun_hours=sun.tif)
{
  echo "# $("$bin" --version), $(nproc) cores, $(date -u +%FT%TZ), load average $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "# generated ${size}^2, sun.step=60, default outputs + sun hours; seconds and peak KiB"
  echo "# round step seconds peak_kib"
  for r in $(seq "$rounds"); do
    rm -rf whole p
    /usr/bin/time -f "$r whole %e %M" "$bin" bake "${scene[@]}" --out whole --quiet 2>&1 | tail -1
    "$bin" plan "${scene[@]}" --tiles 2 --ranges 2 --out p >/dev/null 2>&1
    /usr/bin/time -f "$r jobs_one_after_another %e %M" bash p/jobs.txt 2>&1 | tail -1
    /usr/bin/time -f "$r merge %e %M" "$bin" merge p --quiet 2>&1 | tail -1
    for f in $(cd whole && find . -type f ! -name manifest.json); do cmp -s "whole/$f" "p/$f" || echo "# $f DIFFERS"; done
    echo "# round $r: parts $(du -sm p/parts | cut -f1) MiB on disk"
  done
} | tee "$out"
