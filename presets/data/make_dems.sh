#!/usr/bin/env bash
# Makes the two sample DEMs shipped here from the shared PNGs (../shared/data/, provenance in
# README.md beside this script), georeferenced with the extents that folder's README gives:
#   alps-montblanc.tif       UTM 32N (EPSG:32632), 92.736 m cells, centred at 45.83 N 6.87 E
#                            (334566 E, 5077366 N); stored values as in the PNG with the band scale
#                            4356/65535 and offset 454 (h = 454 + v * 4356 / 65535 m); Int32, so
#                            NoData -32768 lies outside the 0..65535 the PNG uses.
#   jacksboro_fault_dem.tif  EPSG:4326, 3 arc-second cells, longitude -84.41375..-84.07792,
#                            latitude 36.73292 (north edge)..36.44625 (cells of exactly 1/1200
#                            degree, which those rounded bounds give); stored value = metres; Int16,
#                            NoData -32768 (as SRTM).
# Usage: bash presets/data/make_dems.sh [FOLDER_WITH_THE_PNGS]   (needs gdal-bin)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=${1:-$here/../../../shared/data}
common=(-q -of GTiff -co COMPRESS=DEFLATE -co ZLEVEL=9 -co PREDICTOR=2 -a_nodata -32768 -mo "daybake:source=see README.md")
# 647 cells of 92.736 m = 60000.192 m, centred on (334566, 5077366).
gdal_translate "${common[@]}" -ot Int32 -a_srs EPSG:32632 \
  -a_ullr 304565.904 5107366.096 364566.096 5047365.904 \
  -a_scale 0.066468299382 -a_offset 454 \
  "$src/alps-montblanc.png" "$here/alps-montblanc.tif.tmp"
gdal_translate "${common[@]}" -ot Int16 -a_srs EPSG:4326 \
  -a_ullr -84.41375 36.73292 -84.07792 36.44625 \
  "$src/jacksboro_fault_dem.png" "$here/jacksboro_fault_dem.tif.tmp"
# -a_ullr alone leaves the cell size a rounding off (92.736000000000061): set it exactly.
gdal_edit.py -tr 92.736 -92.736 "$here/alps-montblanc.tif.tmp"
gdal_edit.py -tr 0.000833333333333333333 -0.000833333333333333333 "$here/jacksboro_fault_dem.tif.tmp"
for f in alps-montblanc jacksboro_fault_dem; do
  gdal_edit.py -units m "$here/$f.tif.tmp"
  mv "$here/$f.tif.tmp" "$here/$f.tif"
done
