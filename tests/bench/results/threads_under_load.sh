#!/usr/bin/env bash
# Regenerates threads_under_load.txt: sweepfast per frame with 1 and 2 threads, on a quiet machine
# and with 1 and 2 competing busy threads (bench --load), each pair in the same loop so that the
# ratio is taken under the same conditions. Usage: threads_under_load.sh [DAYBAKE_BINARY] [ROUNDS]
# (run it from anywhere; not a ctest script: it takes minutes).
set -euo pipefail
bin=${1:-$(dirname "$0")/../../../build/daybake}
rounds=${2:-1}
out=$(dirname "$0")/threads_under_load.txt
{
  echo "# $("$bin" --version 2>/dev/null || echo daybake), $(nproc) cores, $(date -u +%FT%TZ), load average $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "# round load threads azimuth elevation ms/frame"
  for r in $(seq 1 "$rounds"); do
    for load in 0 1 2; do
      for t in 1 2; do
        "$bin" bench --size 2048 --methods sweepfast --elevations 10,30 --azimuths 100,180 --repeat 3 \
          --threads "$t" --load "$load" | awk -v r="$r" -v l="$load" -v t="$t" '/^sweepfast /{print r, l, t, $3, $4, $5}'
      done
    done
  done
} > "$out.tmp"
mv "$out.tmp" "$out"
cat "$out"
