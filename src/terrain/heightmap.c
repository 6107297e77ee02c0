/* Heightmaps from image files and from caller-given values: scale/offset in double, heights kept
 * as float relative to a double base, NaN/Inf/nodata filled or kept as holes. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/internal.h"
#include "terrain/gdal_heightmap.h"
#include "terrain/oiio_heightmap.h"
#include "terrain/terrain_internal.h"

void daybake_terrain_options_default(daybake_terrain_options *opt) {
  if (!opt) return;
  memset(opt, 0, sizeof *opt);
  opt->cell_size = 30.0;
  opt->cell_size_y = 0.0;
  opt->height_scale = 1.0;
  opt->height_offset = 0.0;
  opt->has_nodata = 0;
  opt->nodata = 0.0;
  opt->nodata_mode = DAYBAKE_NODATA_FILL;
  opt->periodic = 0;
}

daybake_status terrain_resolve_options(const daybake_terrain_options *opt, int generated,
                                       terrain_resolved *r, daybake_error *err) {
  daybake_terrain_options def;
  if (!opt) {
    daybake_terrain_options_default(&def);
    opt = &def;
  }
  double dx = opt->cell_size;
  if (generated && dx == 0.0) dx = 30.0;
  if (!isfinite(dx) || dx <= 0.0)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: cell_size %g must be a finite number of metres > 0%s", opt->cell_size,
                   dx == 0.0 ? " (0 is a default only for generated terrain; a heightmap file needs its cell size)" : "");
  double dy = opt->cell_size_y;
  if (!isfinite(dy) || dy < 0.0)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "terrain: cell_size_y %g must be a finite number of metres > 0 (or 0 for \"same as cell_size\")",
                   opt->cell_size_y);
  if (dy == 0.0) dy = dx;
  double scale = opt->height_scale;
  if (!isfinite(scale))
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: height_scale %g must be a finite number of metres per stored unit",
                   opt->height_scale);
  /* 0 means "not set" (the header's contract), not "flatten everything". */
  if (scale == 0.0) scale = 1.0;
  if (!isfinite(opt->height_offset))
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: height_offset %g must be a finite number of metres",
                   opt->height_offset);
  if (opt->has_nodata && !isfinite(opt->nodata))
    return db_fail(err, DAYBAKE_E_INVALID,
                   "terrain: nodata %g must be finite (NaN and infinities are always treated as missing)", opt->nodata);
  if (opt->nodata_mode != DAYBAKE_NODATA_FILL && opt->nodata_mode != DAYBAKE_NODATA_HOLE)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: nodata_mode %d is neither fill (0) nor hole (1)", (int)opt->nodata_mode);
  r->dx = dx;
  r->dy = dy;
  r->scale = scale;
  r->offset = opt->height_offset;
  r->has_nodata = opt->has_nodata != 0;
  r->nodata = opt->nodata;
  r->mode = opt->nodata_mode;
  return DAYBAKE_OK;
}

daybake_status terrain_check_size(int width, int height, const char *what, daybake_error *err) {
  if (width < 1 || height < 1)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: %s size %d x %d: width and height must be >= 1", what, width, height);
  if ((size_t)width > SIZE_MAX / sizeof(float) / (size_t)height)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: %s size %d x %d is too large to address", what, width, height);
  return DAYBAKE_OK;
}

size_t daybake_heightmap_bytes(int width, int height) {
  if (width < 1 || height < 1) return sizeof(daybake_heightmap);
  return sizeof(daybake_heightmap) + (size_t)width * (size_t)height * sizeof(float);
}

void daybake_heightmap_free(daybake_heightmap *hm) {
  if (!hm) return;
  free(hm->h);
  memset(hm, 0, sizeof *hm);
}

static inline double stored_at(const void *data, terrain_sample_type type, size_t k) {
  switch (type) {
  case TERRAIN_SAMPLE_U8: return ((const uint8_t *)data)[k];
  case TERRAIN_SAMPLE_I8: return ((const int8_t *)data)[k];
  case TERRAIN_SAMPLE_U16: return ((const uint16_t *)data)[k];
  case TERRAIN_SAMPLE_I16: return ((const int16_t *)data)[k];
  case TERRAIN_SAMPLE_U32: return ((const uint32_t *)data)[k];
  case TERRAIN_SAMPLE_I32: return ((const int32_t *)data)[k];
  case TERRAIN_SAMPLE_U64: return (double)((const uint64_t *)data)[k];
  case TERRAIN_SAMPLE_I64: return (double)((const int64_t *)data)[k];
  case TERRAIN_SAMPLE_F32: return ((const float *)data)[k];
  case TERRAIN_SAMPLE_F64: return ((const double *)data)[k];
  }
  return NAN;
}

int terrain_sample_height(const void *data, terrain_sample_type type, size_t k, const terrain_resolved *r, double *h) {
  double nodata = r->nodata;
  if (type == TERRAIN_SAMPLE_F32 && fabs(nodata) < (double)FLT_MAX + 0x1p103) nodata = (double)(float)nodata;
  double s = stored_at(data, type, k);
  if (!isfinite(s) || (r->has_nodata && s == nodata)) return 0;
  *h = s * r->scale + r->offset;
  return isfinite(*h);
}

/* Turns stored samples into a heightmap: h = stored*scale + offset in double, the minimum finite
 * h becomes the base, and each sample keeps (h - base) as float; `what` names the source. */
static daybake_status build_heights(const void *data, terrain_sample_type type, int width, int height,
                                    const terrain_resolved *r, const char *what, daybake_heightmap *out,
                                    daybake_error *err) {
  size_t n = (size_t)width * (size_t)height;
  /* A float file stores nodata rounded to float (GDAL's -3.4028234663852886e38 for FLT_MAX), so
   * compare with the value as the file can hold it. */
  double nodata = r->nodata;
  /* (only below FLT_MAX + half an ulp, 2^103, where the conversion stays finite) */
  if (type == TERRAIN_SAMPLE_F32 && fabs(nodata) < (double)FLT_MAX + 0x1p103) nodata = (double)(float)nodata;
  const int has_nodata = r->has_nodata;
  const double scale = r->scale, offset = r->offset;

  double lo = INFINITY, hi = -INFINITY;
  size_t missing = 0;
  int overflow = 0;
  long long nn = (long long)n;
#pragma omp parallel for reduction(min : lo) reduction(max : hi, overflow) reduction(+ : missing) schedule(static)
  for (long long k = 0; k < nn; k++) {
    double s = stored_at(data, type, (size_t)k);
    if (!isfinite(s) || (has_nodata && s == nodata)) {
      missing++;
      continue;
    }
    double h = s * scale + offset;
    if (!isfinite(h)) {
      overflow = 1;
      continue;
    }
    lo = h < lo ? h : lo;
    hi = h > hi ? h : hi;
  }
  if (overflow)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "terrain: %s: a height overflows double with height_scale %g and height_offset %g", what, scale, offset);
  if (missing == n && r->mode == DAYBAKE_NODATA_FILL)
    return db_fail(err, DAYBAKE_E_FORMAT,
                   "terrain: %s: every one of its %zu samples is NaN, infinite or nodata, so there is nothing to fill holes from",
                   what, n);
  double base = missing == n ? 0.0 : lo;
  if (missing < n && hi - base > (double)FLT_MAX)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: %s: relief %g m exceeds what a float height can hold", what,
                   hi - base);

  float *h = db_alloc(n, sizeof(float), err);
  if (!h) return db_fail_prefix(err, DAYBAKE_E_NOMEM, "terrain: %s: heights: ", what);
  float fmax = 0.0f;
#pragma omp parallel for reduction(max : fmax) schedule(static)
  for (long long k = 0; k < nn; k++) {
    double s = stored_at(data, type, (size_t)k);
    if (!isfinite(s) || (has_nodata && s == nodata)) {
      h[k] = NAN;
      continue;
    }
    float v = (float)(s * scale + offset - base);
    h[k] = v;
    fmax = v > fmax ? v : fmax;
  }
  memset(out, 0, sizeof *out);
  out->width = width;
  out->height = height;
  out->dx = r->dx;
  out->dy = r->dy;
  out->base = base;
  out->h = h;
  out->hmin = 0.0f;
  out->hmax = missing == n ? 0.0f : fmax;
  out->holes = missing;
  if (missing && r->mode == DAYBAKE_NODATA_FILL) {
    daybake_status st = terrain_fill_holes(out, err);
    if (st != DAYBAKE_OK) {
      daybake_heightmap_free(out);
      return db_fail_prefix(err, st, "terrain: %s: ", what);
    }
  }
  return DAYBAKE_OK;
}

daybake_status daybake_heightmap_from_values(const double *stored, int width, int height,
                                             const daybake_terrain_options *opt,
                                             daybake_heightmap *out, daybake_error *err) {
  if (!out) return db_fail(err, DAYBAKE_E_INVALID, "terrain: no heightmap to fill");
  memset(out, 0, sizeof *out);
  terrain_resolved r;
  daybake_status st = terrain_resolve_options(opt, 0, &r, err);
  if (st != DAYBAKE_OK) return st;
  st = terrain_check_size(width, height, "values", err);
  if (st != DAYBAKE_OK) return st;
  if (!stored) return db_fail(err, DAYBAKE_E_INVALID, "terrain: values: no samples given for %d x %d", width, height);
  return build_heights(stored, TERRAIN_SAMPLE_F64, width, height, &r, "values", out, err);
}

int terrain_special_file(const char *path) {
  /* stat, not open: a FIFO opened for reading waits for a writer. A path stat cannot see (a
   * /vsizip/ name, a GDAL subdataset) is left to the readers; so is a folder (GDAL reads some
   * rasters, an ArcInfo grid, as one). */
  struct stat sb;
  return stat(path, &sb) == 0 && !S_ISREG(sb.st_mode) && !S_ISDIR(sb.st_mode);
}

daybake_status terrain_file_precheck(const char *path, long long max_samples, db_png_image *png, daybake_error *err) {
  memset(png, 0, sizeof *png);
  if (terrain_special_file(path))
    return db_fail(err, DAYBAKE_E_IO, "terrain: heightmap '%s': not a regular file (a FIFO, device or socket: refused)", path);
  /* A PNG is checked by decoding it through libpng with daybake's handler; that pass keeps the
   * samples, which are the heightmap unless GDAL reads the file. */
  daybake_status st = db_png_read_first_channel(path, max_samples, png, err);
  if (st != DAYBAKE_OK) return st;
  int fd = -1;
  if (db_open_regular(path, 0, 0, &fd, NULL, err) == DAYBAKE_OK) {
    st = db_exr_check_header(path, fd, max_samples, 0, err); /* one channel is read: the chunk limit bounds the rest */
    close(fd);
    if (st != DAYBAKE_OK) { free(png->data); png->data = NULL; return db_fail_prefix(err, st, "terrain: heightmap "); }
  } /* else the reader reports why the file cannot be opened */
  /* OIIO picks its reader by the extension: a PNG named otherwise stays OIIO's to accept or refuse */
  const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
  if (png->data && !(dot && (!slash || dot > slash) && !strcasecmp(dot, ".png"))) {
    free(png->data);
    png->data = NULL;
  }
  return DAYBAKE_OK;
}

daybake_status terrain_read_whole(const char *path, long long max_samples, db_png_image *png, terrain_image *img,
                                  daybake_error *err) {
  if (!png->data) return terrain_image_read_first_channel(path, max_samples, img, err);
  memset(img, 0, sizeof *img); /* OIIO would decode it again, the same way */
  img->width = png->width;
  img->height = png->height;
  img->channels = png->channels;
  img->type = png->bytes == 2 ? TERRAIN_SAMPLE_U16 : TERRAIN_SAMPLE_U8;
  img->data = png->data;
  png->data = NULL;
  snprintf(img->format, sizeof img->format, "png");
  snprintf(img->type_name, sizeof img->type_name, "%s", png->bytes == 2 ? "uint16" : "uint8");
  return DAYBAKE_OK;
}

daybake_status daybake_heightmap_load(const char *path, const daybake_terrain_options *opt,
                                      daybake_heightmap *out, daybake_error *err) {
  if (!out) return db_fail(err, DAYBAKE_E_INVALID, "terrain: no heightmap to load '%s' into", path ? path : "(null)");
  memset(out, 0, sizeof *out);
  if (!path || !*path) return db_fail(err, DAYBAKE_E_INVALID, "terrain: heightmap path is empty");
  terrain_resolved r;
  daybake_status st = terrain_resolve_options(opt, 0, &r, err);
  if (st != DAYBAKE_OK) return db_fail_prefix(err, st, "heightmap '%s': ", path);
  terrain_image img;
  int band = opt && opt->band > 0 ? opt->band : 1;
  if (opt && opt->band < 0) return db_fail(err, DAYBAKE_E_INVALID, "terrain.band: %d is not a band number (1, 2, ...)", opt->band);
  long long max_samples = opt ? opt->max_samples : 0;
  db_png_image png;
  if ((st = terrain_file_precheck(path, max_samples, &png, err)) != DAYBAKE_OK) return st;
  if (terrain_gdal_should_read(path, band)) {
    free(png.data);
    st = terrain_gdal_read_band(path, band, max_samples, &img, err);
  } else {
    st = terrain_read_whole(path, max_samples, &png, &img, err);
  }
  if (st != DAYBAKE_OK) return st;
  char what[4200];
  snprintf(what, sizeof what, "heightmap '%s'", path);
  st = terrain_check_size(img.width, img.height, what, err);
  if (st == DAYBAKE_OK) st = build_heights(img.data, img.type, img.width, img.height, &r, what, out, err);
  terrain_image_free(&img);
  return st;
}
