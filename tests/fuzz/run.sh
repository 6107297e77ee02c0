#!/usr/bin/env bash
# Runs every libFuzzer target of a DAYBAKE_FUZZ=ON build for a bounded time each.
# usage: tests/fuzz/run.sh BUILD_DIR [SECONDS_PER_TARGET (60)] [TARGET...]
# New inputs go to a scratch folder (the seed corpus in tests/fuzz/corpus/ is read, never
# written); a crash leaves its input as BUILD_DIR/fuzz/crash-* and makes the script fail.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:?usage: run.sh BUILD_DIR [SECONDS] [TARGET...]}
secs=${2:-60}
shift $(( $# >= 2 ? 2 : 1 ))
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(json scene timezone tzif heightmap)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
status=0
for t in "${targets[@]}"; do
  mkdir -p "$work/$t"
  echo "fuzz_$t: ${secs}s"
  # -rss_limit_mb also bounds any one allocation: a header that declares a huge image must be
  # refused before it is allocated.
  if ! (cd "$build/fuzz" && TMPDIR="$work" ./"fuzz_$t" -max_total_time="$secs" -timeout=30 -rss_limit_mb=2048 \
          -max_len=4096 -print_final_stats=1 "$work/$t" "$here/corpus/$t" >"$work/$t.log" 2>&1); then
    echo "FAIL: fuzz_$t"; tail -n 60 "$work/$t.log"; status=1
  else
    grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb)" "$work/$t.log" | tr '\n' ' '; echo
  fi
done
exit $status
