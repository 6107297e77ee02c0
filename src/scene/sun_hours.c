/* Sun-hours and clear-sky direct irradiation maps of the baked span (what WhiteboxTools'
 * TimeInDaylight and the beam component of GRASS r.sun give), from the bake's own frames:
 * visibility (cast shadows, soft when the bake is) times the time each frame stands for, where the
 * sample faces the sun. Sums are fixed-point integers, so they do not depend on frame order. */
#define _POSIX_C_SOURCE 200809L /* fdopen */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <threads.h>
#include <unistd.h>

#include "core/internal.h"
#include "encode/oiio_image.h"
#include "scene/sun_hours.h"

#define HOURS_UNIT (1.0 / 65536.0)      /* seconds per integer step */
#define ENERGY_UNIT (1.0 / 1048576.0)   /* Wh/m^2 per integer step */

/* hours, irradiation: what a stored sample's integer step is, and the maps' metadata */
static const double MAP_UNIT[2] = {HOURS_UNIT / 3600.0, ENERGY_UNIT};
static const char *const MAP_QUANTITY[2] = {"hours of direct sun", "clear-sky direct irradiation on the slope"};
static const char *const MAP_UNIT_TEXT[2] = {"h", "Wh/m^2"};

struct sun_hours {
  char *hours_path, *irradiation_path;
  int width, height;
  int64_t *seconds, *energy;          /* fixed point; NULL when that map is not kept */
  mtx_t lock;
};

daybake_status sun_hours_open(const char *hours_path, const char *irradiation_path, int width, int height,
                              sun_hours **out, daybake_error *err) {
  *out = NULL;
  sun_hours *s = db_calloc(1, sizeof *s, err);
  if (!s) return DAYBAKE_E_NOMEM;
  size_t n = (size_t)width * (size_t)height;
  s->width = width;
  s->height = height;
  if (mtx_init(&s->lock, mtx_plain) != thrd_success) {
    free(s);
    return db_fail(err, DAYBAKE_E_INTERNAL, "sun hours: cannot create a lock");
  }
  int ok = 1;
  if (hours_path) ok = (s->hours_path = db_strdup(hours_path, err)) && (s->seconds = db_calloc(n, sizeof(int64_t), err));
  if (ok && irradiation_path)
    ok = (s->irradiation_path = db_strdup(irradiation_path, err)) && (s->energy = db_calloc(n, sizeof(int64_t), err));
  if (!ok) {
    sun_hours_free(s);
    return db_fail_prefix(err, DAYBAKE_E_NOMEM, "sun hours: ");
  }
  *out = s;
  return DAYBAKE_OK;
}

void sun_hours_add(sun_hours *s, const float *vis, const float *slope, double weight_s, double dni_wm2) {
  if (!(weight_s > 0)) return;
  long long n = (long long)s->width * s->height;
  const double energy_per_vis = dni_wm2 * weight_s / 3600.0 / ENERGY_UNIT;
  const double seconds_per_vis = weight_s / HOURS_UNIT;
  int64_t *sec = s->seconds, *en = s->energy;
  mtx_lock(&s->lock);
#pragma omp parallel for schedule(static)
  for (long long k = 0; k < n; k++) {
    float v = vis[k], c = slope[k];
    if (!(v > 0.0f) || !(c > 0.0f)) continue;
    if (sec) sec[k] += llround((double)v * seconds_per_vis);
    if (en) en[k] += llround((double)v * (double)c * energy_per_vis);
  }
  mtx_unlock(&s->lock);
}

double sun_hours_frame_weight(const daybake_sun_frame *f, int count, int i) {
  if (count < 2 || i < 0 || i >= count) return 0.0;
  int lo = i > 0 ? i - 1 : i, hi = i < count - 1 ? i + 1 : i;
  return (f[hi].utc - f[lo].utc) / 2.0;
}

/* The samples as the map stores them: NoData -9999 at holes (NaN in holes_h), else the sum in
 * its unit; 1 when there was a hole. */
static int to_float(const int64_t *acc, double unit, const float *holes_h, size_t n, float *px) {
  int holes = 0;
  for (size_t k = 0; k < n; k++) {
    if (holes_h && isnan(holes_h[k])) { px[k] = -9999.0f; holes = 1; continue; }
    px[k] = (float)((double)acc[k] * unit);
  }
  return holes;
}

/* The map's image without pixels: its georeferencing (NoData declared when it has holes) and
 * metadata; attrs and geo are the caller's storage. */
static db_image map_image(int w, int h, int holes, const daybake_raster_geo *geo_in, daybake_raster_geo *geo,
                          db_image_attr attrs[4], const char *quantity, const char *unit_text, const char *span_text) {
  memset(geo, 0, sizeof *geo);
  if (geo_in) *geo = *geo_in;
  geo->has_nodata = holes;
  geo->nodata = -9999.0;
  attrs[0] = (db_image_attr){"daybake:quantity", DB_ATTR_TEXT, quantity, 0, 0};
  attrs[1] = (db_image_attr){"daybake:unit", DB_ATTR_TEXT, unit_text, 0, 0};
  attrs[2] = (db_image_attr){"daybake:span", DB_ATTR_TEXT, span_text, 0, 0};
  attrs[3] = (db_image_attr){"Software", DB_ATTR_TEXT, "daybake " DAYBAKE_VERSION_STRING, 0, 0};
  db_image im = {.width = w, .height = h, .channels = 1, .type = DB_PIXEL_FLOAT, .pixels = NULL, .attrs = attrs,
                 .nattrs = 4, .geo = geo};
  return im;
}

static daybake_status write_map(const char *path, const int64_t *acc, double unit, const float *holes_h, int w, int h,
                                const daybake_raster_geo *geo_in, const char *quantity, const char *unit_text,
                                const char *span_text, daybake_error *err) {
  size_t n = (size_t)w * (size_t)h;
  float *px = db_alloc(n, sizeof(float), err);
  if (!px) return db_fail_prefix(err, DAYBAKE_E_NOMEM, "%s: ", path);
  int holes = to_float(acc, unit, holes_h, n, px);
  daybake_raster_geo geo;
  db_image_attr attrs[4];
  db_image im = map_image(w, h, holes, geo_in, &geo, attrs, quantity, unit_text, span_text);
  im.pixels = px;
  daybake_status st = db_mkdir_parents(path, err);
  if (st == DAYBAKE_OK) st = db_image_write_atomic(path, &im, 1, NULL, NULL, NULL, err);
  free(px);
  return st;
}

daybake_status sun_hours_write(sun_hours *s, const float *holes_h, const daybake_raster_geo *geo, const char *span_text,
                               daybake_error *err) {
  daybake_status st = DAYBAKE_OK;
  if (s->seconds)
    st = write_map(s->hours_path, s->seconds, MAP_UNIT[0], holes_h, s->width, s->height, geo, MAP_QUANTITY[0],
                   MAP_UNIT_TEXT[0], span_text, err);
  if (st == DAYBAKE_OK && s->energy)
    st = write_map(s->irradiation_path, s->energy, MAP_UNIT[1], holes_h, s->width, s->height, geo, MAP_QUANTITY[1],
                   MAP_UNIT_TEXT[1], span_text, err);
  return st;
}

#define PARTIAL_MAGIC "DAYBAKE-SUNHOURS 1"

static void put_le64(unsigned char *o, int64_t v) {
  uint64_t u = (uint64_t)v;
  for (int b = 0; b < 8; b++) o[b] = (unsigned char)(u >> (8 * b));
}

static int64_t get_le64(const unsigned char *o) {
  uint64_t u = 0;
  for (int b = 0; b < 8; b++) u |= (uint64_t)o[b] << (8 * b);
  return (int64_t)u;
}

daybake_status sun_hours_write_partial(const sun_hours *s, int row0, int rows, const char *path, daybake_error *err) {
  if (row0 < 0 || rows < 1 || rows > s->height - row0)
    return db_fail(err, DAYBAKE_E_INTERNAL, "%s: rows %d+%d of a %d-row map", path, row0, rows, s->height);
  char head[96];
  int hl = snprintf(head, sizeof head, PARTIAL_MAGIC " %d %d %d %d\n", s->width, rows, s->seconds != NULL,
                    s->energy != NULL);
  size_t n = (size_t)s->width * (size_t)rows, off = (size_t)s->width * (size_t)row0;
  size_t maps = (size_t)(s->seconds != NULL) + (size_t)(s->energy != NULL);
  unsigned char *buf = db_alloc((size_t)hl + maps * n * 8, 1, err);
  if (!buf) return db_fail_prefix(err, DAYBAKE_E_NOMEM, "%s: ", path);
  memcpy(buf, head, (size_t)hl);
  unsigned char *o = buf + hl;
  const int64_t *arr[2] = {s->seconds, s->energy};
  for (int a = 0; a < 2; a++)
    for (size_t k = 0; arr[a] && k < n; k++, o += 8) put_le64(o, arr[a][off + k]);
  daybake_status st = db_mkdir_parents(path, err);
  if (st == DAYBAKE_OK) st = db_write_file_atomic(path, buf, (size_t)(o - buf), err);
  free(buf);
  return st;
}

/* Adds the staged part at path into the kept arrays at rows row0..; the part must hold exactly
 * want_rows rows. */
static daybake_status add_partial_rows(sun_hours *s, const char *path, int row0, int want_rows, daybake_error *err) {
  int fd;
  long long size;
  size_t whole = (size_t)s->width * (size_t)want_rows * 16 + 96; /* the most such a part can be */
  daybake_status st = db_open_regular(path, 1, (long long)whole, &fd, &size, err);
  if (st != DAYBAKE_OK) return st;
  FILE *f = fdopen(fd, "rb");
  if (!f) { close(fd); return db_fail(err, DAYBAKE_E_IO, "%s: cannot read", path); }
  char magic[32];
  int w, h, hk, ek;
  if (fscanf(f, "%31[A-Z-] 1 %d %d %d %d", magic, &w, &h, &hk, &ek) != 5 || strcmp(magic, "DAYBAKE-SUNHOURS") ||
      fgetc(f) != '\n') {
    fclose(f);
    return db_fail(err, DAYBAKE_E_FORMAT, "%s: not a staged sun-hours file", path);
  }
  if (w != s->width || h < 1 || row0 < 0 || h > s->height - row0 || h != want_rows ||
      hk != (s->seconds != NULL) || ek != (s->energy != NULL)) {
    fclose(f);
    return db_fail(err, DAYBAKE_E_FORMAT, "%s: %d x %d rows from row %d (maps %d/%d) do not fit the %d x %d strip (maps %d/%d)",
                   path, w, h, row0, hk, ek, s->width, want_rows, s->seconds != NULL, s->energy != NULL);
  }
  int64_t *arr[2] = {s->seconds, s->energy};
  unsigned char b8[8];
  for (int a = 0; a < 2; a++) {
    if (!arr[a]) continue;
    int64_t *dst = arr[a] + (size_t)row0 * (size_t)w;
    for (size_t k = 0; k < (size_t)w * (size_t)h; k++) {
      if (fread(b8, 1, 8, f) != 8) {
        fclose(f);
        return db_fail(err, DAYBAKE_E_FORMAT, "%s: truncated", path);
      }
      dst[k] += get_le64(b8);
    }
  }
  int extra = fgetc(f) != EOF;
  fclose(f);
  if (extra) return db_fail(err, DAYBAKE_E_FORMAT, "%s: longer than its header says", path);
  return DAYBAKE_OK;
}

void sun_hours_free(sun_hours *s) {
  if (!s) return;
  mtx_destroy(&s->lock);
  free(s->hours_path);
  free(s->irradiation_path);
  free(s->seconds);
  free(s->energy);
  free(s);
}

struct sun_hours_stream {
  sun_hours *acc;                     /* one strip's sums, max_rows tall */
  int width, height, y, rows;         /* y: the next row to write; rows: the strip's, 0 between strips */
  float *px;                          /* a strip of one map as stored */
  db_image_stream *out[2];            /* hours, irradiation; NULL when not kept */
};

daybake_status sun_hours_stream_open(const char *hours_path, const char *irradiation_path, int width, int height,
                                     int max_rows, int has_holes, const daybake_raster_geo *geo, const char *span_text,
                                     sun_hours_stream **out, daybake_error *err) {
  *out = NULL;
  if (width < 1 || height < 1 || max_rows < 1 || max_rows > height)
    return db_fail(err, DAYBAKE_E_INTERNAL, "sun hours: strips of %d rows of a %d x %d map", max_rows, width, height);
  sun_hours_stream *s = db_calloc(1, sizeof *s, err);
  if (!s) return DAYBAKE_E_NOMEM;
  s->width = width;
  s->height = height;
  daybake_status st = sun_hours_open(hours_path, irradiation_path, width, max_rows, &s->acc, err);
  if (st == DAYBAKE_OK && !(s->px = db_alloc((size_t)width * (size_t)max_rows, sizeof(float), err)))
    st = db_fail_prefix(err, DAYBAKE_E_NOMEM, "sun hours: a strip of %d rows: ", max_rows);
  const char *paths[2] = {hours_path, irradiation_path};
  for (int i = 0; st == DAYBAKE_OK && i < 2; i++) {
    if (!paths[i]) continue;
    daybake_raster_geo g;
    db_image_attr attrs[4];
    db_image im = map_image(width, height, has_holes, geo, &g, attrs, MAP_QUANTITY[i], MAP_UNIT_TEXT[i], span_text);
    st = db_mkdir_parents(paths[i], err);
    if (st == DAYBAKE_OK) st = db_image_stream_open(paths[i], &im, NULL, &s->out[i], err);
  }
  if (st != DAYBAKE_OK) {
    sun_hours_stream_free(s);
    return st;
  }
  *out = s;
  return DAYBAKE_OK;
}

daybake_status sun_hours_strip_begin(sun_hours_stream *s, int row0, int rows, daybake_error *err) {
  if (s->rows || row0 != s->y || rows < 1 || rows > s->acc->height || rows > s->height - row0)
    return db_fail(err, DAYBAKE_E_INTERNAL, "sun hours: strip of rows %d+%d where row %d comes next (strips of at most %d)",
                   row0, rows, s->y, s->acc->height);
  size_t n = (size_t)s->width * (size_t)rows;
  if (s->acc->seconds) memset(s->acc->seconds, 0, n * sizeof(int64_t));
  if (s->acc->energy) memset(s->acc->energy, 0, n * sizeof(int64_t));
  s->rows = rows;
  return DAYBAKE_OK;
}

daybake_status sun_hours_strip_add(sun_hours_stream *s, const char *path, daybake_error *err) {
  if (!s->rows) return db_fail(err, DAYBAKE_E_INTERNAL, "%s: added outside a strip", path);
  return add_partial_rows(s->acc, path, 0, s->rows, err);
}

daybake_status sun_hours_strip_write(sun_hours_stream *s, const float *holes_h, daybake_error *err) {
  if (!s->rows) return db_fail(err, DAYBAKE_E_INTERNAL, "sun hours: no strip to write");
  size_t n = (size_t)s->width * (size_t)s->rows;
  const int64_t *arr[2] = {s->acc->seconds, s->acc->energy};
  for (int i = 0; i < 2; i++) {
    if (!s->out[i]) continue;
    to_float(arr[i], MAP_UNIT[i], holes_h, n, s->px);
    daybake_status st = db_image_stream_rows(s->out[i], s->px, s->rows, err);
    if (st != DAYBAKE_OK) return st;
  }
  s->y += s->rows;
  s->rows = 0;
  return DAYBAKE_OK;
}

daybake_status sun_hours_stream_commit(sun_hours_stream *s, daybake_error *err) {
  if (s->y != s->height || s->rows)
    return db_fail(err, DAYBAKE_E_INTERNAL, "sun hours: %d of %d rows written", s->y, s->height);
  for (int i = 0; i < 2; i++) {
    if (!s->out[i]) continue;
    db_image_stream *o = s->out[i];
    s->out[i] = NULL; /* commit frees it, whatever it returns */
    daybake_status st = db_image_stream_commit(o, err);
    if (st != DAYBAKE_OK) return st;
  }
  return DAYBAKE_OK;
}

void sun_hours_stream_free(sun_hours_stream *s) {
  if (!s) return;
  for (int i = 0; i < 2; i++)
    if (s->out[i]) db_image_stream_discard(s->out[i]);
  sun_hours_free(s->acc);
  free(s->px);
  free(s);
}
