#!/usr/bin/env bash
# End to end: bake a small scene, `daybake verify` passes (exit 0), then fails naming the frame
# whose pixel changed, whose file is corrupt or missing (exit 1); malformed manifest exits 2.
set -u
BIN=${DAYBAKE_BIN:-}
[ -x "$BIN" ] || { echo "SKIP: daybake not built ($BIN)"; exit 77; }
command -v oiiotool >/dev/null || { echo "SKIP: oiiotool not installed"; exit 77; }
T="${DAYBAKE_TEST_TMP:-/tmp}/encode_cli_verify"
rm -rf "$T" && mkdir -p "$T"
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; fi; }

"$BIN" bake --quiet --out "$T/bake" --set terrain.size=48 --set sun.step=180 \
  --set output.video= --set output.texture_array= --set output.images=frames/f_%03d.exr \
  >"$T/bake.log" 2>&1 || { echo "FAIL: bake"; cat "$T/bake.log"; exit 1; }
M=$(ls "$T"/bake/*.json 2>/dev/null | head -1)
check "manifest written" '[ -f "$M" ]'
"$BIN" verify "$M" >"$T/out" 2>&1; rc=$?
check "verify of a fresh bake exits 0 (got $rc)" '[ $rc -eq 0 ]'
check "verify says all match" 'grep -q "all [0-9]* frame files match" "$T/out"'
out=$("$BIN" verify --quiet "$M" 2>&1); rc=$?
check "--quiet prints nothing on success" '[ $rc -eq 0 ] && [ -z "$out" ]'

F1=$(ls "$T"/bake/frames/*.exr | sed -n 2p)
F1_REL=frames/$(basename "$F1")
cp "$F1" "$T/saved.exr"
# one pixel set to 1.0, the file otherwise a valid half EXR
oiiotool "$F1" --fill:color=1,1,1 1x1+3+4 -d half -o "$F1" >/dev/null 2>&1
"$BIN" verify "$M" >"$T/out" 2>&1; rc=$?
check "changed pixel exits 1 (got $rc)" '[ $rc -eq 1 ]'
check "changed frame named" 'grep -q "^[0-9]* $F1_REL: checksum differs$" "$T/out"'
check "only that frame listed" '[ $(grep -c ": checksum differs\|: missing" "$T/out") -eq 1 ]'
cp "$T/saved.exr" "$F1"
"$BIN" verify "$M" >/dev/null 2>&1; rc=$?
check "restored file verifies again (got $rc)" '[ $rc -eq 0 ]'

F2=$(ls "$T"/bake/frames/*.exr | sed -n 3p)
F2_REL=frames/$(basename "$F2")
size=$(stat -c %s "$F2")
printf 'garbage-garbage-garbage' | dd of="$F2" bs=1 seek=$((size / 2)) conv=notrunc 2>/dev/null
F0=$(ls "$T"/bake/frames/*.exr | sed -n 1p)
F0_REL=frames/$(basename "$F0")
rm -f "$F0"
"$BIN" verify "$M" >"$T/out" 2>&1; rc=$?
check "corrupt + missing exits 1 (got $rc)" '[ $rc -eq 1 ]'
check "corrupt frame named" 'grep -q "^[0-9]* $F2_REL: missing or unreadable" "$T/out"'
check "missing frame named" 'grep -q "^[0-9]* $F0_REL: missing or unreadable" "$T/out"'

# a frame of 5 channels: refused from the EXR header (it would be decoded whole); 4 are decoded
cp "$T/saved.exr" "$F1"
oiiotool --pattern constant:color=0.5,0.5,0.5,0.5,0.5 48x48 5 -d half -o "$F1" >/dev/null 2>&1
"$BIN" verify "$M" >"$T/out" 2>&1; rc=$?
check "5-channel frame exits 1 (got $rc)" '[ $rc -eq 1 ]'
check "5-channel frame refused naming its channels" 'grep -q "^[0-9]* $F1_REL: missing or unreadable.*declares 5 channels, more than the 4" "$T/out"'
oiiotool --pattern constant:color=0.5,0.5,0.5,0.5 48x48 4 -d half -o "$F1" >/dev/null 2>&1
"$BIN" verify "$M" >"$T/out" 2>&1; rc=$?
check "4-channel frame decoded, its checksum differs (got $rc)" '[ $rc -eq 1 ] && grep -q "^[0-9]* $F1_REL: checksum differs$" "$T/out"'
cp "$T/saved.exr" "$F1"

printf '{"frames": [ {"index": 1,, } ]}' >"$T/bad.json"
"$BIN" verify "$T/bad.json" >"$T/out" 2>&1; rc=$?
check "malformed manifest exits 2 (got $rc)" '[ $rc -eq 2 ]'
check "message names the file and byte" 'grep -q "bad.json: malformed JSON at byte 25" "$T/out"'
# an index far outside int: converting it was undefined behaviour (clang's UBSan)
printf '{"frames": [ {"index": 1e300, "file": "a.exr"} ]}' >"$T/huge.json"
"$BIN" verify "$T/huge.json" >"$T/out" 2>&1; rc=$?
check "out-of-range index exits 2 (got $rc)" '[ $rc -eq 2 ] && grep -q "frames\[0\].*index" "$T/out"'
printf '{"frames": [], "frames": [ {"index": 0} ]}' >"$T/dup.json"
"$BIN" verify "$T/dup.json" >"$T/out" 2>&1; rc=$?
check "duplicate frames exits 2 (got $rc)" '[ $rc -eq 2 ] && grep -q "duplicate member name \"frames\"" "$T/out"'
"$BIN" verify "$T/none.json" >/dev/null 2>&1; rc=$?
check "missing manifest exits 2" '[ $rc -eq 2 ]'
"$BIN" verify >/dev/null 2>&1; rc=$?
check "no argument exits 2" '[ $rc -eq 2 ]'
"$BIN" verify --help | grep -q "exit status" || { echo "FAIL: --help"; fail=1; }
exit $fail
