# End to end: the shipped real-place presets bake (a shortened day) from their shipped GeoTIFFs with
# nothing but the file (no path outside the repository), take the place from it (Mont Blanc's
# first frame is its real sunrise), verify, and equal a bake of the shared PNG given the same
# values by hand.
source "$(dirname "$0")/common.sh"
t=$(scratch presets_real)
"$DAYBAKE_BIN" bake "$DAYBAKE_SOURCE_DIR/presets/montblanc.ini" --out "$t/mb" --set sun.step=120 --quiet
m="$t/mb/manifest.json"
grep -q '"width": 647' "$m" || fail "Mont Blanc is not 647 wide"
"$DAYBAKE_BIN" verify "$m" >/dev/null || fail "verify montblanc"
grep -q '"curvature": {"used": true' "$m" || fail "a 60 km DEM should use curvature"
# sunrise at 45.83 N 6.87 E on 2026-09-23 is 05:20:3x UTC (at 45 N 0 E it would be 05:48)
grep -q '"utc": "2026-09-23T05:20:3[0-9]Z"' "$m" || fail "first frame is not Mont Blanc's sunrise: $(grep -m1 '"utc"' "$m")"
grep -q '"dx": 92.736, "dy": 92.736' "$m" || fail "Mont Blanc cells are not 92.736 m"
taken() { python3 -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['georef']['taken'][sys.argv[2]]))" "$1" "$2"; }
if [ -f "$DAYBAKE_SHARED_DATA/alps-montblanc.png" ]; then
  "$DAYBAKE_BIN" bake "$DAYBAKE_SOURCE_DIR/presets/montblanc.ini" --out "$t/png" --set sun.step=120 --quiet \
    --set "terrain.heightmap=$DAYBAKE_SHARED_DATA/alps-montblanc.png" --set terrain.cell_size=92.736 \
    --set terrain.height_scale=0.066468299382 --set terrain.height_offset=454 \
    --set "sun.latitude=$(taken "$m" latitude)" --set "sun.longitude=$(taken "$m" longitude)" \
    --set "terrain.north_offset=$(taken "$m" north_offset)"
  sums() { grep -o '"checksum": *"[0-9a-f]*"' "$1"; }
  [ "$(sums "$t/png/manifest.json")" = "$(sums "$m")" ] || fail "the GeoTIFF bake differs from the PNG given the same values"
fi
"$DAYBAKE_BIN" bake "$DAYBAKE_SOURCE_DIR/presets/jacksboro.ini" --out "$t/jb" --set sun.frames=4 --quiet
grep -q '"width": 403, "height": 344' "$t/jb/manifest.json" || fail "Jacksboro is not 403 x 344"
grep -q '"dx": 74.5[0-9]*, "dy": 92.4[0-9]*' "$t/jb/manifest.json" || fail "Jacksboro cells: $(grep -o '"dx[^}]*' "$t/jb/manifest.json")"
"$DAYBAKE_BIN" verify "$t/jb/manifest.json" >/dev/null || fail "verify jacksboro"
echo ok
