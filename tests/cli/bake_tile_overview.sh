# End to end: `daybake plan` with tiles writes the whole map's overview once (DIR/overview.bin) and
# every job line passes it (--overview), so a part reads only its window; a part given an
# overview that is damaged, truncated, not one, or made from another map or terrain settings (a
# changed key, a rewritten heightmap file) is refused naming the file, and writes nothing. Plans
# without --tiles split by terrain.tile, else by terrain.memory_budget; whole-frame plans have none.
source "$(dirname "$0")/common.sh"
t=$(scratch bake_tile_overview)
cd "$t"
common=(--set sun.step=120 --set light.method=reference --set output.video= --set output.texture_array=)
gdal_translate -q -of GTiff -ot Float32 -srcwin 0 0 96 90 "$DAYBAKE_SOURCE_DIR/presets/data/alps-montblanc.tif" dem.tif
"$DAYBAKE_BIN" plan "${common[@]}" --set terrain.heightmap="$t/dem.tif" --tiles 3 --out pl >/dev/null 2>&1
[ -f pl/overview.bin ] || fail "no pl/overview.bin"
head -c 16 pl/overview.bin | grep -q DAYBAKE-OVERVIEW || fail "overview.bin has no header"
[ "$(grep -c -- "--overview $t/pl/overview.bin" pl/jobs.txt)" = 3 ] || fail "not every job passes the overview: $(cat pl/jobs.txt)"
grep -q "\"overview\": \"$t/pl/overview.bin\"" pl/plan.json || fail "plan.json has no overview member"
# Each job, run with its notices: the part takes the plan's overview.
while read -r line; do
  bash -c "${line% --quiet}" 2>job.err || { cat job.err; fail "a job failed"; }
  grep -q "overview from $t/pl/overview.bin" job.err || fail "the part did not take the plan's overview: $(grep 'tile ' job.err)"
done < pl/jobs.txt
"$DAYBAKE_BIN" merge pl --quiet || fail "merge"
"$DAYBAKE_BIN" bake "${common[@]}" --set terrain.heightmap="$t/dem.tif" --out whole --quiet
sums() { grep -o '"checksum": *"[0-9a-f]\{32\}"' "$1" | sed 's/.*"\([0-9a-f]*\)"$/\1/'; }
[ "$(sums whole/manifest.json)" = "$(sums pl/manifest.json)" ] || fail "the merged parts differ from the whole bake"

# refused OVERVIEW WANT ARGS...: the part refuses the overview, naming it, and writes nothing.
job=(bake "${common[@]}" --set terrain.heightmap="$t/dem.tif" --tile 1/3 --stage)
refused() {
  local ov=$1 want=$2; shift 2
  local out; if out=$("$DAYBAKE_BIN" "${job[@]}" "$@" --overview "$ov" --out bad 2>&1); then fail "accepted $ov ($want)"; fi
  echo "$out" | grep -q -- "--overview $ov: .*$want" || fail "$ov: message '$out' does not say $want"
  [ ! -e bad ] || fail "$ov: a refused part left files"
}
cp pl/overview.bin flipped.bin
printf '\x7f' | dd of=flipped.bin bs=1 seek=$(($(stat -c %s flipped.bin) - 20)) conv=notrunc 2>/dev/null
refused flipped.bin "damaged"
head -c 150 pl/overview.bin > short.bin
refused short.bin "too short"
head -c $(($(stat -c %s pl/overview.bin) - 4)) pl/overview.bin > cut.bin
refused cut.bin "its size is not what its header says"
cp pl/overview.bin huge.bin   # nbx = 2^31 - 1: refused from the header, before any allocation
printf '\xff\xff\xff\x7f' | dd of=huge.bin bs=1 seek=36 conv=notrunc 2>/dev/null
refused huge.bin "its map and block sizes do not agree"
cp pl/plan.json notone.bin
refused notone.bin "not a daybake overview"
refused pl/overview.bin "made for another map or terrain settings (it says 'scale " --set terrain.height_scale=2
refused missing.bin "" 
sleep 1.1; cp dem.tif dem2.tif; mv dem2.tif dem.tif   # the same samples, another file
refused pl/overview.bin "made for another map or terrain settings"
# Without --overview the part makes its own.
"$DAYBAKE_BIN" "${job[@]}" --out own 2>own.err
grep -q "overview made in one pass" own.err || fail "a part without --overview: $(grep 'tile ' own.err)"

# Plans that choose their tiles: terrain.tile rows a tile, or the budget; whole frames: no overview.
"$DAYBAKE_BIN" plan "${common[@]}" --set terrain.size=96 --set terrain.tile=32 --out rows >/dev/null 2>&1
[ "$(grep -c -- '--tile [0-2]/3 --overview' rows/jobs.txt)" = 3 ] || fail "terrain.tile=32 of 96 rows: $(cat rows/jobs.txt)"
"$DAYBAKE_BIN" plan "${common[@]}" --set terrain.size=96 --set terrain.memory_budget=0.3 --threads 2 --out budget >/dev/null 2>&1
n=$(grep -c -- '--overview' budget/jobs.txt)
[ "$n" -ge 2 ] || fail "terrain.memory_budget=0.3 planned $n tiles: $(cat budget/jobs.txt)"
"$DAYBAKE_BIN" plan "${common[@]}" --set terrain.size=96 --ranges 2 --out ranges >/dev/null 2>&1
[ ! -e ranges/overview.bin ] && ! grep -q -- --overview ranges/jobs.txt || fail "a plan without tiles has an overview"
echo "ok: a plan's parts share its overview; a stale or damaged one is refused"
