# End to end: daybake plan + its jobs + daybake merge give the bytes of a single-process bake
# (frames, manifest checksums, video, KTX2, atlas, sun hours), for frame ranges and for row strips x
# ranges (the exact reference method, so that tile parts are the whole bake's rows by the tile
# contract; other methods' tiles stay within their bounds, not bytes); and a merge whose parts are
# missing, incomplete, damaged or of another scene names each with its rerun command, exits 3 and
# writes nothing, then completes once that part is rerun.
source "$(dirname "$0")/common.sh"
t=$(scratch plan_merge)
cd "$t"
common=(--set terrain.size=72 --set sun.step=150 --set light.method=reference --set output.texture_array=t.ktx2,t.atlas.png
        --set output.sun_hours=sun.tif --set output.irradiation=irr.tif)
sums() { grep -o '"checksum": *"[0-9a-f]\{32\}"' "$1" | sed 's/.*"\([0-9a-f]*\)"$/\1/'; }
same_bake() { # whole merged: every file a single-process bake writes, the same bytes
  [ "$(sums "$1/manifest.json")" = "$(sums "$2/manifest.json")" ] || fail "$2: merged checksums differ from the whole bake"
  for f in $(cd "$1" && find . -type f ! -name manifest.json | sort); do
    cmp -s "$1/$f" "$2/$f" || fail "$2: $f differs from the single-process bake"
  done
  "$DAYBAKE_BIN" verify "$2/manifest.json" >/dev/null || fail "$2: the merged manifest does not verify"
}
"$DAYBAKE_BIN" bake "${common[@]}" --out whole --quiet
n=$(sums whole/manifest.json | wc -l)
[ "$n" -ge 5 ] || fail "only $n frames"

# A bad preset: an error, and no plan folder.
if "$DAYBAKE_BIN" plan "${common[@]}" --set light.method=nonsense --out bad 2>err.txt; then fail "plan took a bad preset"; fi
grep -q "light.method" err.txt || fail "plan's error does not name the key: $(cat err.txt)"
[ ! -e bad ] || fail "a refused plan left files"
if "$DAYBAKE_BIN" plan "${common[@]}" --ranges 999 --out bad 2>/dev/null; then fail "plan took more ranges than frames"; fi

# Frame ranges: the JSON, the job lines, the merge.
"$DAYBAKE_BIN" plan "${common[@]}" --ranges 3 --out ranges --json ranges.json > lines.txt 2>/dev/null
[ "$(grep -c ' bake ' ranges/jobs.txt)" = 3 ] || fail "3 ranges should be 3 jobs"
cmp -s ranges/plan.json ranges.json || fail "--json wrote another plan"
grep -q '^# when every job has finished: .* merge ' lines.txt || fail "plan does not print the merge command"
python3 - ranges/plan.json "$n" <<'EOF' || fail "plan.json fields"
import json, sys
p = json.load(open(sys.argv[1])); n = int(sys.argv[2])
assert p["day_frames"] == n and p["tiles"] == 1 and p["ranges"] == 3 and len(p["jobs"]) == 3
covered = []
for i, j in enumerate(p["jobs"]):
    assert j["index"] == i and j["tile"] == {"index": 0, "count": 1}
    assert j["argv"][1] == "bake" and "--stage" in j["argv"] and j["out"] in j["command"]
    covered += range(j["frames"]["first"], j["frames"]["last"] + 1)
assert covered == list(range(n)), covered
assert p["merge_argv"][1:] == ["merge", p["dir"]]
EOF
bash ranges/jobs.txt
"$DAYBAKE_BIN" merge ranges --quiet
same_bake whole ranges

# Row strips x ranges (4 x 2), with --frames-per-job.
half=$(((n + 1) / 2))
"$DAYBAKE_BIN" plan "${common[@]}" --tiles 4 --frames-per-job "$half" --out tiles > /dev/null 2>&1
[ "$(grep -c ' bake ' tiles/jobs.txt)" = 8 ] || fail "4 tiles x 2 ranges should be 8 jobs"
xargs -d "\n" -P 2 -I{} bash -c {} < tiles/jobs.txt  # two at a time, as parallel -j 2 would
"$DAYBAKE_BIN" merge tiles --quiet
same_bake whole tiles

# A missing part: named with its command, exit 3, nothing written; rerunning it completes.
"$DAYBAKE_BIN" plan "${common[@]}" --ranges 3 --out broken > /dev/null 2>&1
sed -n '1p;3p' broken/jobs.txt | bash
set +e; "$DAYBAKE_BIN" merge broken 2>err.txt; rc=$?; set -e
[ "$rc" = 3 ] || fail "merge with a missing part exited $rc, not 3"
job2=$(sed -n 2p broken/jobs.txt)
folder2=$(python3 -c 'import json,sys; print(json.load(open("broken/plan.json"))["jobs"][1]["out"])')
grep -q "$folder2 (frames .*): no manifest" err.txt || fail "the missing part is not named: $(cat err.txt)"
grep -qF "rerun: $job2" err.txt || fail "the missing part's command is not given: $(cat err.txt)"
[ ! -e broken/manifest.json ] && [ ! -e broken/t.ktx2 ] && [ ! -e broken/frames ] || fail "a refused merge wrote files"

# Incomplete (a job stopped half way) and from another scene: each named.
bash -c "$job2"
m2=$(ls "$folder2"/manifest_*.json)
cp "$m2" saved.json
sed -i 's/"complete": true/"complete": false/' "$m2"
set +e; "$DAYBAKE_BIN" merge broken 2>err.txt; rc=$?; set -e
[ "$rc" = 3 ] && grep -q "$folder2 .*incomplete" err.txt || fail "an incomplete part is not named (rc $rc): $(cat err.txt)"
[ ! -e broken/manifest.json ] || fail "a refused merge wrote a manifest"
bash -c "${job2/--set sun.step=150/--set sun.step=150 --set light.ambient=0.31}"
set +e; "$DAYBAKE_BIN" merge broken 2>err.txt; rc=$?; set -e
[ "$rc" = 3 ] && grep -q "$folder2 .*another scene (light.ambient" err.txt || fail "a part of another scene is not refused (rc $rc): $(cat err.txt)"
# A damaged frame file.
bash -c "$job2"
f=$(ls "$folder2"/frames/* | head -1)
python3 -c 'import sys; p=sys.argv[1]; b=bytearray(open(p,"rb").read()); b[-40]^=0xff; open(p,"wb").write(b)' "$f"
set +e; "$DAYBAKE_BIN" merge broken 2>err.txt; rc=$?; set -e
[ "$rc" = 3 ] && grep -q "$folder2 .*frame" err.txt || fail "a damaged frame is not named (rc $rc): $(cat err.txt)"
[ ! -e broken/manifest.json ] || fail "a refused merge wrote a manifest"
# Rerun only that part: the merge completes, the same bytes as the whole bake.
bash -c "$job2"
"$DAYBAKE_BIN" merge broken --quiet --remove-staging
same_bake whole broken
[ -z "$(find broken/parts -path '*staging*' -type f)" ] || fail "--remove-staging left staged files"

# Parts baked by hand into one folder, no plan: merged with --preset (the built-in default here).
preset="$DAYBAKE_SOURCE_DIR/presets/default.ini"
"$DAYBAKE_BIN" bake "$preset" "${common[@]}" --frames 0:1 --stage --out hand --quiet
"$DAYBAKE_BIN" bake "$preset" "${common[@]}" --frames 2:$((n - 1)) --stage --out hand --quiet
if "$DAYBAKE_BIN" merge hand 2>/dev/null; then fail "merge without a plan or --preset"; fi
"$DAYBAKE_BIN" merge hand --preset "$preset" "${common[@]/#/}" --quiet
same_bake whole hand
echo "ok: plan + merge of $n frames (3 ranges; 4 tiles x 2 ranges) equal a single-process bake; bad parts named"
