# End to end: georeferenced rasters through GDAL. GeoTIFFs are made here with gdal_translate /
# gdalwarp / gdalbuildvrt from the shipped presets/data/alps-montblanc.tif (UTM 32N, 92.736 m),
# and the values a bake takes from them (cell size, place, grid convergence, NoData, heights) are
# checked against the file, against a bake given the same values by hand (same checksums), and
# the outputs' georeferencing against gdaldem hillshade's.
source "$(dirname "$0")/../cli/common.sh"
for tool in gdal_translate gdalwarp gdalbuildvrt gdaldem gdalinfo gdalsrsinfo; do
  command -v $tool >/dev/null || skip "$tool not found (Debian gdal-bin)"
done
t=$(scratch georef)
dem="$DAYBAKE_SOURCE_DIR/presets/data/alps-montblanc.tif"
# A 160 x 160 corner (15 km) keeps the bakes quick; Float32 metres like most GIS DEMs.
gdal_translate -q -srcwin 240 240 160 160 -ot Float32 -unscale "$dem" "$t/utm.tif"
quick=(--set sun.date=2026-09-23 --set sun.timezone=Europe/Paris --set sun.frames=5 --set sun.step=0
       --set output.video= --set output.texture_array= --set output.images=frames/f_%02d.tif)
taken() { python3 -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['georef']['taken'].get(sys.argv[2])))" "$1" "$2"; }
sums() { grep -o '"checksum": *"[0-9a-f]*"' "$1"; }
near() { awk -v a="$1" -v b="$2" -v e="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= e) }' || fail "$4: $1, expected $2 +- $3"; }

# 1. UTM: cell size from the geotransform, centre and convergence from the CRS, no notice missing.
"$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/utm.tif" "${quick[@]}" --out "$t/utm" 2>"$t/utm.log"
m="$t/utm/manifest.json"
near "$(taken $m cell_size)" 92.736 1e-9 "UTM cell size"
near "$(taken $m cell_size_y)" 92.736 1e-9 "UTM cell size y"
# the centre of this corner, from gdalinfo
read -r clon clat < <(gdalinfo -json "$t/utm.tif" | python3 -c "import json,sys; c=json.load(sys.stdin)['wgs84Extent']['coordinates'][0]; print(sum(p[0] for p in c[:4])/4, sum(p[1] for p in c[:4])/4)")
near "$(taken $m latitude)" "$clat" 2e-3 "UTM centre latitude"
near "$(taken $m longitude)" "$clon" 2e-3 "UTM centre longitude"
# grid convergence of UTM: gamma = atan(tan(lon - 9) sin(lat)) (west of 9 E: grid-up west of north)
gamma=$(awk -v lon="$clon" -v lat="$clat" 'BEGIN { p = atan2(0, -1) / 180; printf "%.12g\n", atan2(sin((lon - 9) * p) / cos((lon - 9) * p) * sin(lat * p), 1) / p }')
near "$(taken $m north_offset)" "$gamma" 0.01 "UTM grid convergence"
for key in cell_size latitude longitude north_offset; do
  [ "$(grep -c "^daybake: $key from heightmap" "$t/utm.log")" = 1 ] || fail "no single notice for $key: $(cat "$t/utm.log")"
done
# the scene in the manifest is the one baked
grep -q '"north_offset": -1\.' "$m" || fail "manifest scene lacks the convergence"

# 2. The same bake with every value given by hand on a copy without georeferencing: same bytes.
gdal_translate -q -of GTiff "$t/utm.tif" "$t/plain.tif"
gdal_edit.py -unsetgt -a_srs "" "$t/plain.tif" 2>/dev/null || gdal_edit.py -unsetgt "$t/plain.tif"
hand=()
for key in cell_size cell_size_y; do hand+=(--set "terrain.$key=$(taken $m $key)"); done
for key in latitude longitude; do hand+=(--set "sun.$key=$(taken $m $key)"); done
hand+=(--set "terrain.north_offset=$(taken $m north_offset)")
"$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/plain.tif" "${quick[@]}" --quiet "${hand[@]}" --out "$t/hand"
[ "$(sums "$t/hand/manifest.json")" = "$(sums $m)" ] || fail "georeferenced bake differs from the one given the same values"
# ... and without them the plain file is an error naming terrain.cell_size, leaving nothing behind.
set +e
msg=$("$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/plain.tif" "${quick[@]}" --quiet --out "$t/nocell" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && echo "$msg" | grep -q "terrain.cell_size" || fail "no cell size: $rc $msg"
[ ! -e "$t/nocell" ] || fail "a failed bake left $t/nocell"

# 3. Outputs carry the input's CRS and geotransform, as gdaldem hillshade's do.
gdaldem hillshade -q "$t/utm.tif" "$t/hs.tif"
"$DAYBAKE_BIN" shade --heightmap "$t/utm.tif" --azimuth 135 --elevation 25 --out "$t/shade.tif" 2>/dev/null
gt() { gdalinfo -json "$1" | python3 -c "import json,sys; print(json.load(sys.stdin)['geoTransform'])"; }
srs() { gdalsrsinfo -o wkt2 "$1"; }
for out in "$t/shade.tif" "$t/utm/frames/f_02.tif"; do
  [ "$(gt "$out")" = "$(gt "$t/hs.tif")" ] || fail "$out geotransform $(gt "$out") != gdaldem's $(gt "$t/hs.tif")"
  [ "$(srs "$out")" = "$(srs "$t/hs.tif")" ] || fail "$out CRS differs from gdaldem's"
done
gdalinfo "$t/utm/frames/f_02.tif" | grep -q "daybake_sun_azimuth=" || fail "TIFF frame lacks daybake metadata"
"$DAYBAKE_BIN" verify "$m" >/dev/null || fail "verify GeoTIFF frames"

# 4. EPSG:4326: metres per degree at the centre latitude, dx != dy, with a notice.
gdalwarp -q -t_srs EPSG:4326 -r bilinear -dstnodata -9999 "$t/utm.tif" "$t/geo.tif"
"$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/geo.tif" "${quick[@]}" --out "$t/geo" 2>"$t/geo.log"
grep -q "geographic CRS" "$t/geo.log" || fail "no geographic notice: $(cat "$t/geo.log")"
read -r rx ry clat2 < <(gdalinfo -json "$t/geo.tif" | python3 -c "import json,sys; j=json.load(sys.stdin); g=j['geoTransform']; print(g[1], -g[5], g[3] + g[5] * j['size'][1] / 2)")
ex=$(awk -v r="$rx" -v lat="$clat2" 'BEGIN { p = atan2(0, -1) / 180; a = 6378137; e2 = 0.00669437999014; s = sin(lat * p); printf "%.12g\n", r * p * a * cos(lat * p) / sqrt(1 - e2 * s * s) }')
ey=$(awk -v r="$ry" -v lat="$clat2" 'BEGIN { p = atan2(0, -1) / 180; a = 6378137; e2 = 0.00669437999014; s = sin(lat * p); w = sqrt(1 - e2 * s * s); printf "%.12g\n", r * p * a * (1 - e2) / (w * w * w) }')
near "$(taken "$t/geo/manifest.json" cell_size)" "$ex" 1e-6 "EPSG:4326 cell width"
near "$(taken "$t/geo/manifest.json" cell_size_y)" "$ey" 1e-6 "EPSG:4326 cell height"
near "$(taken "$t/geo/manifest.json" north_offset)" 0 1e-9 "EPSG:4326 convergence"
near "$(taken "$t/geo/manifest.json" nodata)" -9999 0 "band NoData"
# the warped corners are NoData (-9999): filled from their neighbours, so the lowest height stays ~920 m
grep -q '"base_m": 9[0-9][0-9]\.' "$t/geo/manifest.json" || fail "the warped map's NoData corners became heights: $(grep '"base_m"' "$t/geo/manifest.json")"

# a geographic grid's degrees given as metres is used (the user set it) but warned about
"$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/geo.tif" --set terrain.cell_size=0.0012 "${quick[@]}" --quiet \
  --out "$t/geo_deg" 2>"$t/geo_deg.log"
grep -q "warning: .*terrain.cell_size 0.0012 m is far from" "$t/geo_deg.log" || fail "no warning for degrees as metres: $(cat "$t/geo_deg.log")"

# 5. NoData from the band equals --set terrain.nodata by hand.
gdal_translate -q -a_nodata 1500 -ot Int16 "$t/utm.tif" "$t/nd.tif"
"$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/nd.tif" "${quick[@]}" --quiet --out "$t/nd"
near "$(taken "$t/nd/manifest.json" nodata)" 1500 0 "NoData 1500"
gdal_translate -q -of GTiff "$t/nd.tif" "$t/nd_plain.tif"
gdal_edit.py -unsetnodata "$t/nd_plain.tif"
"$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/nd_plain.tif" "${quick[@]}" --quiet --set terrain.nodata=1500 --out "$t/nd_hand"
[ "$(sums "$t/nd_hand/manifest.json")" = "$(sums "$t/nd/manifest.json")" ] || fail "band NoData differs from terrain.nodata"

# 6. COG and a VRT mosaic of two tiles bake as the GeoTIFF they came from.
gdal_translate -q -of COG "$t/utm.tif" "$t/utm_cog.tif"
gdal_translate -q -srcwin 0 0 80 160 "$t/utm.tif" "$t/west.tif"
gdal_translate -q -srcwin 80 0 80 160 "$t/utm.tif" "$t/east.tif"
gdalbuildvrt -q "$t/mosaic.vrt" "$t/west.tif" "$t/east.tif"
for src in utm_cog.tif mosaic.vrt; do
  "$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/$src" "${quick[@]}" --quiet --out "$t/$src.out"
  [ "$(sums "$t/$src.out/manifest.json")" = "$(sums $m)" ] || fail "$src bakes differently from the GeoTIFF"
done
grep -q '"driver": "VRT"' "$t/mosaic.vrt.out/manifest.json" || fail "VRT not read by GDAL's VRT driver"

# 7. Band choice, and a rotated geotransform is refused with a message.
gdal_translate -q -b 1 -b 1 "$t/nd.tif" "$t/two.tif"
"$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/two.tif" --set terrain.band=2 "${quick[@]}" --quiet --out "$t/band2"
[ "$(sums "$t/band2/manifest.json")" = "$(sums "$t/nd/manifest.json")" ] || fail "band 2 (a copy of band 1) bakes differently"
set +e
msg=$("$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/two.tif" --set terrain.band=3 "${quick[@]}" --quiet --out "$t/band3" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && echo "$msg" | grep -q "terrain.band" || fail "band 3 of 2: $rc $msg"
gdal_translate -q -of VRT "$t/utm.tif" "$t/rot.vrt"
sed -i 's|<GeoTransform>\([^,]*\),\([^,]*\), *0\.0*e*[+-]*0*,|<GeoTransform>\1,\2, 5.0,|' "$t/rot.vrt"
grep -q '5.0,' "$t/rot.vrt" || fail "could not rotate the VRT's geotransform: $(grep GeoTransform "$t/rot.vrt")"
set +e
msg=$("$DAYBAKE_BIN" bake --set "terrain.heightmap=$t/rot.vrt" "${quick[@]}" --quiet --out "$t/rot" 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && echo "$msg" | grep -q "rotated or sheared" || fail "rotated geotransform: $rc $msg"
echo ok
