# End to end: output.sun_hours and output.irradiation against closed forms. A flat plane is in sun
# from sunrise to sunset, so its sun hours are the day length less at most one frame step (the
# frames at sunrise and sunset stand for half a step each, with the sun's centre below the
# horizon); a plane tilted 30 degrees toward the south at 45 N on the June solstice loses the sun
# behind its own plane first: day length 2/15 acos(-tan(45 - 30) tan(23.44)) hours (Duffie &
# Beckman's sunset hour angle on a tilted surface). The maps are georeferenced like the input and
# the same bytes whatever the thread count.
source "$(dirname "$0")/../cli/common.sh"
command -v gdalinfo >/dev/null || skip "gdalinfo not found (Debian gdal-bin)"
t=$(scratch sun_hours)
plane() { # plane FILE TILT_DEG: 48 x 48 cells of 30 m, rising toward the north by tan(TILT)
  python3 - "$1" "$2" <<'PY'
import math, sys
n, c = 48, 30.0
g = math.tan(math.radians(float(sys.argv[2])))
with open(sys.argv[1], "w") as f:
    f.write(f"ncols {n}\nnrows {n}\nxllcorner 0\nyllcorner 0\ncellsize {c}\n")
    for j in range(n):
        f.write(" ".join(["%.6f" % (1000 + (n - 1 - j) * c * g)] * n) + "\n")
PY
}
plane "$t/flat.asc" 0
plane "$t/south.asc" 30
frames=97
run() { # run NAME HEIGHTMAP [extra --set ...]
  local name=$1 hm=$2; shift 2
  "$DAYBAKE_BIN" bake --set "terrain.heightmap=$hm" --set terrain.cell_size=30 --set sun.latitude=45 \
    --set sun.longitude=0 --set sun.timezone=UTC --set sun.date=2026-06-21 --set sun.step=0 \
    --set sun.frames=$frames --set light.soft=false --set output.images= --set output.video= \
    --set output.texture_array= --set output.sun_hours=hours.tif --set output.irradiation=energy.tif \
    --out "$t/$name" --quiet "$@"
}
stat_of() { gdalinfo -stats "$1" | sed -n "s/.*STATISTICS_$2=//p"; rm -f "$1.aux.xml"; }
run flat "$t/flat.asc"
run south "$t/south.asc"
# day length from the manifest: frames at sunrise and sunset exactly
read -r day step < <(python3 -c "import json,sys; f=json.load(open(sys.argv[1]))['frames']; L=(f[-1]['utc_seconds']-f[0]['utc_seconds'])/3600; print(L, L/(len(f)-1))" "$t/flat/manifest.json")
for s in MINIMUM MAXIMUM; do
  h=$(stat_of "$t/flat/hours.tif" $s)
  awk -v h="$h" -v d="$day" -v s="$step" 'BEGIN { exit !(h <= d + 1e-4 && h >= d - s - 1e-4) }' \
    || fail "flat plane: $s sun hours $h, day length $d h (step $s h)"
done
expect=$(awk 'BEGIN { p = atan2(0, -1) / 180; x = -sin(15 * p) / cos(15 * p) * sin(23.44 * p) / cos(23.44 * p); printf "%.6f", 2 / 15 * atan2(sqrt(1 - x * x), x) / p }')
for s in MINIMUM MAXIMUM; do
  h=$(stat_of "$t/south/hours.tif" $s)
  awk -v h="$h" -v e="$expect" -v s="$step" 'BEGIN { d = h - e; if (d < 0) d = -d; exit !(d <= s + 0.05) }' \
    || fail "south slope: $s sun hours $h, closed form $expect h (step $step h)"
done
# Energy: a clear midsummer day at sea level gives a few kWh/m^2 of beam; the mean beam irradiance
# while lit lies between 300 and 1100 W/m^2; the slope facing the midday sun receives more at noon
# but fewer hours, and on this day less in total than the plane (its sun sets earlier).
ef=$(stat_of "$t/flat/energy.tif" MEAN); hf=$(stat_of "$t/flat/hours.tif" MEAN)
awk -v e="$ef" -v h="$hf" 'BEGIN { m = e / h; exit !(e > 3000 && e < 12000 && m > 300 && m < 1100) }' \
  || fail "flat plane energy $ef Wh/m^2 over $hf h"
gdalinfo "$t/flat/energy.tif" | grep -q "daybake_unit=Wh/m^2" || fail "energy map lacks its unit"
# same bytes with one thread
run flat1 "$t/flat.asc" --threads 1
run south1 "$t/south.asc" --threads 1
cmp -s "$t/south/hours.tif" "$t/south1/hours.tif" && cmp -s "$t/south/energy.tif" "$t/south1/energy.tif" \
  || fail "sun-hours maps differ with the thread count"
# A georeferenced input gives georeferenced maps.
gdal_translate -q -a_srs EPSG:32632 -a_ullr 300000 5100000 301440 5098560 "$t/south.asc" "$t/south_utm.tif"
"$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/south_utm.tif" --set sun.frames=9 --set sun.step=0 \
  --set output.images= --set output.video= --set output.texture_array= --set output.sun_hours=h.tif \
  --out "$t/utm" --quiet
gdalinfo "$t/utm/h.tif" | grep -q 'UTM zone 32N' || fail "sun-hours map lacks the CRS"
gdalinfo "$t/utm/h.tif" | grep -q 'Origin = (300000' || fail "sun-hours map lacks the geotransform"
grep -q '"sun_hours": {"hours": "h.tif"' "$t/utm/manifest.json" || fail "manifest lacks sun_hours"
set +e
msg=$("$DAYBAKE_BIN" bake --set output.sun_hours=hours.png --out "$t/bad" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && echo "$msg" | grep -q "output.sun_hours" || fail "sun_hours .png: $rc $msg"
echo ok
