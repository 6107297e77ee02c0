#!/usr/bin/env bash
# The README's "Library API" program compiles on the public headers alone, links against the
# built libdaybake and runs (one frame through the frame path, then the bake), so the example a
# user copies cannot drift from the API.
set -euo pipefail
source "$(dirname "$0")/../cli/common.sh"
: "${DAYBAKE_BUILD_DIR:?set by ctest}" "${DAYBAKE_SOURCE_DIR:?set by ctest}"
[ "${DAYBAKE_SANITIZED:-0}" = 0 ] || skip "a sanitizer build: its library needs the sanitizer's runtime in every program that links it"
t=$(scratch lib_readme_example)
awk '/^## Library API/ { in_api = 1 } /^## / && !/Library API/ { in_api = 0 }
     in_api && /^```c$/ { code = 1; next } code && /^```$/ { exit } code { print }' \
  "$DAYBAKE_SOURCE_DIR/README.md" >"$t/readme.c"
grep -q "daybake_frame_render" "$t/readme.c" || fail "no C program in the README's Library API section"
cc -std=c11 -Wall -Wextra -Werror "$t/readme.c" -o "$t/readme" -I"$DAYBAKE_SOURCE_DIR/include" \
  -I"$DAYBAKE_BUILD_DIR/include" -L"$DAYBAKE_BUILD_DIR" -ldaybake -Wl,-rpath,"$DAYBAKE_BUILD_DIR" \
  || fail "the README's program does not compile"
(cd "$t" && ./readme) || fail "the README's program failed"
[ -n "$(find "$t/output/default" -name 'manifest.json')" ] || fail "the README's program baked no manifest"
echo ok
