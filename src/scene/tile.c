/* Tile parts of a bake: full-width row strips (rows [floor(I*H/N), floor((I+1)*H/N))), so that a
 * strip's pixels are contiguous in raster order and a merge stitches frames by appending rows.
 * The manifest members a merge reads ("tile", "staging", "deferred") are written here. */
#include <stdio.h>
#include <string.h>

#include "core/internal.h"
#include "scene/tile.h"

daybake_status tile_part_init(int index, int count, int width, int height, tile_part *t, daybake_error *err) {
  memset(t, 0, sizeof *t);
  t->width = width;
  t->height = height;
  t->rows = height;
  if (count == 0 && index == 0) return DAYBAKE_OK;
  if (count < 1) return db_fail(err, DAYBAKE_E_INVALID, "--tile %d/%d: the tile count must be at least 1", index, count);
  if (index < 0 || index >= count)
    return db_fail(err, DAYBAKE_E_INVALID, "--tile %d/%d: the tile index must be 0 to %d", index, count, count - 1);
  if (count > height)
    return db_fail(err, DAYBAKE_E_INVALID, "--tile %d/%d: the map has only %d rows, fewer than %d tiles", index, count,
                   height, count);
  if (count == 1) return DAYBAKE_OK;
  t->index = index;
  t->count = count;
  t->row0 = (int)((long long)index * height / count);
  t->rows = (int)((long long)(index + 1) * height / count) - t->row0;
  return DAYBAKE_OK;
}

daybake_status tile_check_scene(const daybake_scene *sc, const tile_part *t, daybake_error *err) {
  if (!t->count) return DAYBAKE_OK;
  if (sc->terrain.edge == DAYBAKE_EDGE_WRAP)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "--tile %d/%d: terrain.edge = wrap repeats the whole map, which a tile cannot see; bake it whole "
                   "(open and clamp edges can be tiled)", t->index, t->count);
  if (sc->light.sky == DAYBAKE_SKY_SVF)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "--tile %d/%d: light.sky = svf needs every sample's horizon in all directions, over the whole map; "
                   "bake it whole or use light.sky = constant", t->index, t->count);
  return DAYBAKE_OK;
}

void tile_manifest_suffix(char *dst, size_t size, const tile_part *t, const char *range_suffix) {
  snprintf(dst, size, "_t%04d-of-%04d%s", t->index, t->count, range_suffix);
}

void tile_json(char *dst, size_t size, const tile_part *t) {
  snprintf(dst, size, "{\"index\": %d, \"count\": %d, \"row0\": %d, \"rows\": %d, \"width\": %d, \"height\": %d}",
           t->index, t->count, t->row0, t->rows, t->width, t->height);
}

char *tile_deferred_json(const daybake_scene *sc, int *failed) {
  const struct { const char *name, *value; } outs[] = {
    {"video", sc->output.video}, {"texture_array", sc->output.texture_array},
    {"sun_hours", sc->output.sun_hours}, {"irradiation", sc->output.irradiation},
  };
  db_buf b = {0};
  int n = 0;
  db_buf_puts(&b, "{");
  for (size_t i = 0; i < sizeof outs / sizeof outs[0]; i++) {
    if (!outs[i].value[0]) continue;
    db_buf_printf(&b, "%s\"%s\": ", n++ ? ", " : "", outs[i].name);
    db_buf_json_string(&b, outs[i].value);
  }
  db_buf_puts(&b, "}");
  *failed = b.failed;
  if (b.failed || n == 0) { db_buf_free(&b); return NULL; }
  return b.data;
}

char *tile_staging_json(const tile_part *t, int channels, int first, int last, int *failed) {
  db_buf b = {0};
  db_buf_printf(&b, "{\"pattern\": \"%s\", \"pixel_type\": \"float\", \"channels\": %d, \"width\": %d, \"rows\": %d, "
                    "\"files\": [", TILE_STAGING_PATTERN, channels, t->width, t->rows);
  for (int f = first; f <= last; f++) {
    db_buf_puts(&b, f > first ? ", \"" : "\"");
    db_buf_printf(&b, TILE_STAGING_PATTERN, f);
    db_buf_puts(&b, "\"");
  }
  db_buf_puts(&b, "]}");
  *failed = b.failed;
  if (b.failed) { db_buf_free(&b); return NULL; }
  return b.data;
}
