/* Tile parts of a bake: full-width row strips (rows [floor(I*H/N), floor((I+1)*H/N))), so that a
 * strip's pixels are contiguous in raster order and a merge stitches frames by appending rows.
 * The manifest members a merge reads ("tile", "staging", "deferred") are written here. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "core/internal.h"
#include "scene/bake_internal.h"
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

daybake_status tile_overview_make(const daybake_scene *sc, const char *file, const terrain_overview *shared,
                                  terrain_source *src, terrain_overview *ov, daybake_error *err) {
  memset(src, 0, sizeof *src);
  scene_terrain_options(sc, &src->opt);
  src->path = sc->terrain.heightmap;
  src->size = sc->terrain.size;
  src->seed = sc->terrain.seed;
  daybake_status s;
  if (shared) {
    s = tile_overview_copy(shared, ov, err);
  } else if (file && *file) {
    char *id = NULL;
    s = tile_overview_identity(src, &id, err);
    if (s == DAYBAKE_OK) s = tile_overview_load(file, id, ov, err);
    free(id);
    if (s != DAYBAKE_OK) return s;
  } else {
    s = terrain_overview_build(src, ov, err);
  }
  if (s != DAYBAKE_OK) return db_fail_prefix(err, s, src->path[0] ? "terrain.heightmap: " : "terrain (generated): ");
  return DAYBAKE_OK;
}

void tile_overview_figures(const terrain_overview *ov, daybake_heightmap *stats) {
  memset(stats, 0, sizeof *stats);
  stats->width = ov->width;
  stats->height = ov->height;
  stats->dx = ov->dx;
  stats->dy = ov->dy;
  stats->base = ov->base;
  stats->hmax = ov->hmax;
  stats->holes = ov->missing;
}

daybake_status tile_overview(const daybake_scene *sc, const char *file, const terrain_overview *shared,
                             terrain_source *src, terrain_overview *ov, daybake_heightmap *stats, daybake_error *err) {
  daybake_status s = tile_overview_make(sc, file, shared, src, ov, err);
  if (s != DAYBAKE_OK) return s;
  if (ov->missing && !sc->terrain.nodata_hole) {
    s = db_fail(err, DAYBAKE_E_INVALID,
                "--tile: the map has %zu NaN or nodata samples, and filling them (terrain.nodata_hole = false) takes "
                "the nearest finite samples along whole rows, columns and diagonals of the map; a tile cannot: set "
                "terrain.nodata_hole = true or bake the map whole", ov->missing);
    terrain_overview_free(ov);
    return s;
  }
  tile_overview_figures(ov, stats);
  return DAYBAKE_OK;
}

/* Rows beyond the strip (toward the sun) that one frame's rays can meet terrain able to shadow the
 * strip in: a block of the overview counts when its maximum exceeds the strip's lowest sample
 * plus the horizontal distance to it times the lowest ray's slope. */
static int frame_halo(const terrain_overview *ov, const tile_part *t, const float *rowmax, float strip_min, double az,
                      double el_lo, int *north, int *south) {
  double sz = -cos(db_rad(az));
  if (fabs(sz) < 1e-12) sz = 0; /* as surf_snap_axis: a ray along a row stays in it */
  *north = *south = 0;
  if (sz == 0) return 0;
  int B = ov->block, H = ov->height, r0 = t->row0, r1 = t->row0 + t->rows;
  int need = 0;
  double tan_lo = el_lo >= 90 ? INFINITY : tan(db_rad(el_lo));
  for (int bz = 0; bz < ov->nbz; bz++) {
    int b0 = bz * B, b1 = b0 + B < H ? b0 + B : H; /* rows b0 .. b1-1 */
    long rows_away;   /* rows between the strip's edge and the block's nearest row */
    int beyond;       /* rows of the block beyond the strip, counted from the strip's edge */
    if (sz > 0) { if (b1 <= r1) continue; rows_away = b0 > r1 - 1 ? b0 - (r1 - 1) : 0; beyond = b1 - r1; }
    else { if (b0 >= r0) continue; rows_away = b1 - 1 < r0 ? r0 - (b1 - 1) : 0; beyond = r0 - b0; }
    double d = (double)rows_away * ov->dy / fabs(sz);
    if (el_lo <= 0 || (double)rowmax[bz] > (double)strip_min + d * tan_lo) {
      if (beyond > need) need = beyond;
    }
  }
  /* the next sample row beyond a counted block is the far corner of its last cells */
  need += 1;
  if (sz > 0) *south = need; else *north = need;
  return need;
}

daybake_status tile_block_rows(const terrain_overview *ov, float **rowmax, float **rowmin, daybake_error *err) {
  *rowmax = db_alloc((size_t)ov->nbz, sizeof(float), err);
  *rowmin = *rowmax ? db_alloc((size_t)ov->nbz, sizeof(float), err) : NULL;
  if (!*rowmin) { free(*rowmax); *rowmax = NULL; return DAYBAKE_E_NOMEM; }
  for (int bz = 0; bz < ov->nbz; bz++) {
    (*rowmax)[bz] = -INFINITY;
    (*rowmin)[bz] = INFINITY;
    for (int bx = 0; bx < ov->nbx; bx++) {
      size_t k = (size_t)bz * (size_t)ov->nbx + (size_t)bx;
      if (ov->bmax[k] > (*rowmax)[bz]) (*rowmax)[bz] = ov->bmax[k];
      if (ov->bmin[k] < (*rowmin)[bz]) (*rowmin)[bz] = ov->bmin[k];
    }
  }
  return DAYBAKE_OK;
}

daybake_status tile_window_rows(const daybake_scene *sc, const terrain_overview *ov, const tile_part *t, int soft,
                                const daybake_sun_frame *frames, int first, int last, int *w0, int *w1,
                                int *worst_frame, int *worst_rows, daybake_error *err) {
  float *rowmax, *rowmin;
  daybake_status s = tile_block_rows(ov, &rowmax, &rowmin, err);
  if (s != DAYBAKE_OK) return s;
  tile_window_rows_of(sc, ov, rowmax, rowmin, t, soft, frames, first, last, w0, w1, worst_frame, worst_rows);
  free(rowmax);
  free(rowmin);
  return DAYBAKE_OK;
}

void tile_window_rows_of(const daybake_scene *sc, const terrain_overview *ov, const float *rowmax, const float *rowmin,
                         const tile_part *t, int soft, const daybake_sun_frame *frames, int first, int last, int *w0,
                         int *w1, int *worst_frame, int *worst_rows) {
  float strip_min = INFINITY;
  for (int bz = 0; bz < ov->nbz; bz++) {
    int b0 = bz * ov->block, b1 = b0 + ov->block;
    if (b1 > t->row0 && b0 < t->row0 + t->rows && rowmin[bz] < strip_min) strip_min = rowmin[bz];
  }
  /* Slope and Horn normals read one row beyond the strip; two on each side is the least. */
  int north = 2, south = 2;
  *worst_frame = -1;
  *worst_rows = 0;
  const double r = DAYBAKE_SUN_RADIUS_DEG;
  int need_sun_side_edge = sc->terrain.edge == DAYBAKE_EDGE_CLAMP &&
                           (sc->light.method == DAYBAKE_METHOD_SWEEP || sc->light.method == DAYBAKE_METHOD_SWEEPFAST ||
                            sc->light.method == DAYBAKE_METHOD_HORIZON);
  for (int f = first; f <= last; f++) {
    double el = frames[f].pos.elevation_deg;
    if (el <= (soft ? -r : 0.0) || el >= 90) continue; /* night, zenith: nothing is cast */
    double az = db_wrap360(frames[f].pos.azimuth_deg - sc->terrain.north_offset);
    int n, s;
    (void)frame_halo(ov, t, rowmax, strip_min, az, soft ? el - r : el, &n, &s);
    /* The sweeps continue a clamped map beyond its sun-side edge from that edge's row: they need
     * the map's own edge there, not the window's. */
    if (need_sun_side_edge && n) n = t->row0;
    if (need_sun_side_edge && s) s = ov->height - t->row0 - t->rows;
    if (n > north) north = n;
    if (s > south) south = s;
    if (n + s > *worst_rows) { *worst_rows = n + s; *worst_frame = f; }
  }
  *w0 = t->row0 - north > 0 ? t->row0 - north : 0;
  *w1 = t->row0 + t->rows + south < ov->height ? t->row0 + t->rows + south : ov->height;
}

void tile_notice_peak(const daybake_bake_options *opt, const tile_part *t) {
  struct rusage ru;
  if (!opt->notice || getrusage(RUSAGE_SELF, &ru) != 0) return;
  char buf[160];
  snprintf(buf, sizeof buf, "tile %d/%d: peak memory %.1f MiB (the process's maximum resident set)", t->index, t->count,
           ru.ru_maxrss / 1024.0);
  opt->notice(opt->user, buf);
}
