#!/usr/bin/env bash
# daybake as an installed library: install the build to a temporary prefix, move the prefix, then
# build tests/lib/example.c outside the tree with pkg-config (shared library) and with
# find_package (static library), run both (one shaded frame, a two-frame bake, verified), and
# bake with the moved prefix's program. The moved prefix is not where CMake was told to install,
# so the shipped OCIO config must be found relative to the library or the program.
set -euo pipefail
source "$(dirname "$0")/../cli/common.sh"
: "${DAYBAKE_BUILD_DIR:?set by ctest}"
[ "${DAYBAKE_SANITIZED:-0}" = 0 ] || skip "a sanitizer build: its library needs the sanitizer's runtime in every program that links it (the plain build runs this test)"
t=$(scratch lib_install)
cmake --install "$DAYBAKE_BUILD_DIR" --prefix "$t/first" >/dev/null
mv "$t/first" "$t/moved"
p="$t/moved"
pc=$(find "$p" -name daybake.pc -print -quit)
[ -n "$pc" ] || fail "daybake.pc not installed"
libdir=$(cd "$(dirname "$pc")/.." && pwd)
[ -e "$libdir/libdaybake.so" ] && [ -e "$libdir/libdaybake.a" ] || fail "libraries not installed"
soname=$(objdump -p "$libdir/libdaybake.so" | awk '/SONAME/ {print $2}')
[ "$soname" = "libdaybake.so.0" ] || fail "soname is '$soname'"
# Only the public API is exported.
if nm -D --defined-only "$libdir/libdaybake.so" | awk '{print $3}' | grep -v '^daybake_' >"$t/extra_symbols"; then
  head "$t/extra_symbols" >&2
  fail "libdaybake.so exports symbols outside the API"
fi
[ "$(ls "$p/include")" = daybake ] || fail "headers other than include/daybake/ installed"
[ -e "$p/include/daybake/version.h" ] || fail "daybake/version.h not installed"

src=$(cd "$(dirname "$0")" && pwd)
# 1. pkg-config, shared library.
export PKG_CONFIG_PATH="$libdir/pkgconfig"
pkg-config --exists daybake || fail "pkg-config does not find daybake.pc"
cc -std=c11 -Wall -Werror "$src/example.c" -o "$t/example_pc" $(pkg-config --cflags --libs daybake) \
  -Wl,-rpath,"$libdir"
linked=$(ldd "$t/example_pc")
grep -q "libdaybake.so.0 => $libdir/" <<<"$linked" || fail "not linked to the installed library: $linked"
(cd "$t" && ./example_pc "$t/out_pc") | tee "$t/pc.log"
grep -q "bake: 2 frames written, 2 verified" "$t/pc.log" || fail "pkg-config consumer"

# 2. find_package, static library (PIC archive plus the dependencies its config finds).
cmake -S "$src/consumer" -B "$t/consumer" -DCMAKE_PREFIX_PATH="$p" -DDAYBAKE_LINK=daybake::daybake_static >/dev/null
cmake --build "$t/consumer" >/dev/null
linked=$(ldd "$t/consumer/example")
! grep -q libdaybake <<<"$linked" || fail "the static consumer links libdaybake.so"
(cd "$t" && DAYBAKE_DATA_DIR="$p/share/daybake" ./consumer/example "$t/out_static") | tee "$t/static.log"
grep -q "bake: 2 frames written, 2 verified" "$t/static.log" || fail "find_package consumer"

# 3. The moved prefix's program bakes (its data found beside it, not in the source tree).
# Started through PATH (glibc then names the program "daybake", found via /proc/self/exe).
(cd "$t" && PATH="$p/bin:$PATH" daybake bake --set terrain.size=64 --set sun.step=240 --set output.video= --out "$t/out_cli" >/dev/null)
"$p/bin/daybake" verify "$t/out_cli/manifest.json" >/dev/null
echo "install: prefix moved, pkg-config (shared) and find_package (static) consumers ran"

# 4. add_subdirectory from another project configures (paths are the project's own, not the
# top level's; building it compiles the whole library, which the suite leaves to the steps above).
cmake -S "$src/consumer" -B "$t/subdir" -DDAYBAKE_SOURCE="$DAYBAKE_SOURCE_DIR" >"$t/subdir.log" 2>&1 ||
  { cat "$t/subdir.log" >&2; fail "add_subdirectory(daybake) does not configure"; }
grep -q "daybake_core_obj" "$t/subdir/Makefile" "$t/subdir/build.ninja" 2>/dev/null ||
  [ -d "$t/subdir/daybake/CMakeFiles/daybake.dir" ] || fail "add_subdirectory: no daybake target"
! grep -rq "add_test" "$t/subdir/daybake/CTestTestfile.cmake" 2>/dev/null || fail "add_subdirectory added daybake's tests"
echo "install: add_subdirectory configures"
