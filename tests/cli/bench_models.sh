# End to end: `daybake bench --models` measures every optional model on the shipped Mont Blanc DEM, and
# the effects have the expected signs: curvature and refraction move shadows at a low sun, not at
# noon; the sky-view factor changes the lightmap without moving any shadow.
source "$(dirname "$0")/common.sh"
# the preset's shipped GeoTIFF (presets/data/), so nothing outside the repository is needed
out=$("$DAYBAKE_BIN" bench --models)
echo "$out"
row() { echo "$out" | awk -v m="$1" -v w="$2" 'index($0, m) == 1 && index($0, w) { print $(NF - 1), $NF }'; }
for m in refraction curvature "sun disk" atmosphere "sky-view"; do
  for w in sunrise+30min noon sunset-30min; do [ -n "$(row "$m" "$w")" ] || fail "no row for $m at $w"; done
done
read -r _ flips_low <<<"$(row curvature sunrise+30min)"
read -r _ flips_noon <<<"$(row curvature noon)"
awk -v a="$flips_low" -v b="$flips_noon" 'BEGIN { exit !(a > 0.01 && b < a) }' || fail "curvature: $flips_low% at sunrise, $flips_noon% at noon"
read -r _ flips_low <<<"$(row refraction sunrise+30min)"
awk -v a="$flips_low" 'BEGIN { exit !(a > 0.05) }' || fail "refraction moves no shadow at a low sun ($flips_low%)"
read -r mad flips <<<"$(row sky-view noon)"
awk -v m="$mad" -v f="$flips" 'BEGIN { exit !(m > 0.001 && f == 0) }' || fail "sky-view: $mad / $flips%"
echo ok
