/* Image-sequence sink: one EXR, PNG or TIFF file per frame (OpenImageIO), written under a temp
 * name and renamed, so a frame file on disk is always complete. Each frame uses its own buffers,
 * so a bake writes the files of several frames at once (OIIO outputs are independent objects and
 * OCIO's CPU processors are thread-safe). */
#include <ctype.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/internal.h"
#include "encode/encode_internal.h"
#include "manifest/checksum.h"
#include "encode/quantize.h"

/* Samples (pixels x channels) converted and written at a time, and the fewest rows a band has
 * (EXR's zip compresses 16 scan lines a chunk). */
#define IMAGE_BAND_SAMPLES (1 << 20)
#define IMAGE_BAND_MIN_ROWS 16

typedef enum image_format { FORMAT_EXR, FORMAT_PNG, FORMAT_TIFF } image_format;

typedef struct sink_images {
  char dir[2048];
  char pattern[512];
  image_format format;
  db_pixel_type type;
  db_sink_color color;   /* only its processor is used while frames are written */
  pthread_mutex_t lock;  /* guards color_seconds */
  double color_seconds;
  daybake_raster_geo geo; /* crs_wkt owned (strdup'd) */
  int has_geo;
} sink_images;

/* Accepts exactly one integer conversion (%d or %i with optional flags "-+ 0#" and a width);
 * "%%" is a literal percent. Anything else could make snprintf read arguments we do not pass. */
static daybake_status pattern_check(const char *pattern, daybake_error *err) {
  int conversions = 0;
  for (const char *p = pattern; *p; p++) {
    if (*p != '%') continue;
    if (p[1] == '%') { p++; continue; }
    const char *q = p + 1;
    while (*q && strchr("-+ 0#", *q)) q++;
    int width = 0;
    while (isdigit((unsigned char)*q)) { width = width * 10 + (*q - '0'); q++; if (width > 32) break; }
    if (width > 32)
      return db_fail(err, DAYBAKE_E_INVALID, "images pattern '%s': field width too large (at most 32)", pattern);
    if (*q != 'd' && *q != 'i')
      return db_fail(err, DAYBAKE_E_INVALID,
                     "images pattern '%s': only one %%d-style conversion (e.g. %%04d) is allowed, found '%.*s'",
                     pattern, (int)(q - p + (*q ? 1 : 0)), p);
    conversions++;
    p = q;
  }
  if (conversions != 1)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "images pattern '%s': needs exactly one %%d-style conversion for the frame index, found %d",
                   pattern, conversions);
  if (pattern[0] == '/')
    return db_fail(err, DAYBAKE_E_INVALID, "images pattern '%s': must be relative to the output folder", pattern);
  if (!db_utf8_valid(pattern))
    return db_fail(err, DAYBAKE_E_INVALID, "images pattern '%s': not UTF-8 (the manifest, JSON, names files in UTF-8)",
                   pattern);
  if (db_has_dotdot(pattern))
    return db_fail(err, DAYBAKE_E_INVALID, "images pattern '%s': a '..' would leave the output folder", pattern);
  return DAYBAKE_OK;
}

static daybake_status sink_images_add_frame(void *self, const daybake_frame *frame, daybake_frame_record *record,
                                            daybake_error *err) {
  sink_images *s = self;
  daybake_status st = db_frame_check(frame, "images", err);
  if (st != DAYBAKE_OK) return st;
  char rel[512], path[2600];
  int n = snprintf(rel, sizeof rel, s->pattern, frame->info.index);
  if (n < 0 || (size_t)n >= sizeof rel)
    return db_fail(err, DAYBAKE_E_INVALID, "images pattern '%s': file name too long", s->pattern);
  if (s->dir[0]) snprintf(path, sizeof path, "%s/%s", s->dir, rel);
  else snprintf(path, sizeof path, "%s", rel);
  if ((st = db_mkdir_parents(path, err)) != DAYBAKE_OK) return st;

  /* Colour-converted, quantised and written a band of rows at a time into one open file, the
   * checksum streamed over the same rows: the bytes of a whole-frame write, with a band's buffers
   * instead of two whole-frame copies (what lets a tile part's wide strip stay in its budget). */
  size_t row_samples = (size_t)frame->width * (size_t)frame->channels;
  int band = (int)(IMAGE_BAND_SAMPLES / row_samples);
  if (band < IMAGE_BAND_MIN_ROWS) band = IMAGE_BAND_MIN_ROWS;
  if (band > frame->height) band = frame->height;
  size_t elem = db_pixel_type_size(s->type);
  void *stored = db_alloc((size_t)band * row_samples, elem, err);
  db_checksum_stream *sum = record ? db_checksum_stream_new() : NULL;
  if (!stored || (record && !sum)) {
    free(stored);
    db_checksum_stream_free(sum);
    return db_fail(err, DAYBAKE_E_NOMEM, "images: frame %d: out of memory", frame->info.index);
  }
  db_image_attr attrs[DB_FRAME_ATTRS];
  db_image im = {.width = frame->width, .height = frame->height, .channels = frame->channels,
                 .type = s->type, .pixels = NULL, .attrs = attrs, .geo = s->has_geo ? &s->geo : NULL};
  im.nattrs = db_frame_attrs(&frame->info, s->color.space, attrs);
  db_image_stream *out = NULL;
  st = db_image_stream_open(path, &im, s->format == FORMAT_EXR ? "zip" : NULL, &out, err);
  double color_s = 0;
  for (int y = 0; st == DAYBAKE_OK && y < frame->height; y += band) {
    daybake_frame rows = *frame;
    rows.height = y + band <= frame->height ? band : frame->height - y;
    rows.pixels = frame->pixels + (size_t)y * row_samples;
    float *converted;
    const float *px;
    if ((st = db_sink_color_apply_copy(&s->color, &rows, &px, &converted, &color_s, err)) != DAYBAKE_OK) break;
    size_t count = (size_t)rows.height * row_samples;
    switch (s->type) {
    case DB_PIXEL_U8: db_quantize_u8(px, count, stored); break;
    case DB_PIXEL_U16: db_quantize_u16(px, count, stored); break;
    case DB_PIXEL_HALF: db_quantize_half(px, count, stored); break;
    case DB_PIXEL_FLOAT: memcpy(stored, px, count * sizeof(float)); break;
    }
    free(converted);
    /* lossless formats: the rows written are exactly what a reader decodes */
    if (sum) db_checksum_stream_add(sum, stored, count, elem);
    st = db_image_stream_rows(out, stored, rows.height, err);
  }
  if (st == DAYBAKE_OK) st = db_image_stream_commit(out, err);
  else db_image_stream_discard(out);
  pthread_mutex_lock(&s->lock);
  s->color_seconds += color_s;
  pthread_mutex_unlock(&s->lock);
  if (st == DAYBAKE_OK && record) {
    snprintf(record->file, sizeof record->file, "%s", rel);
    db_checksum_stream_end(sum, record->checksum);
    sum = NULL;
    snprintf(record->pixel_type, sizeof record->pixel_type, "%s", db_pixel_type_name(s->type));
    record->width = frame->width;
    record->height = frame->height;
    record->channels = frame->channels;
  }
  db_checksum_stream_free(sum);
  free(stored);
  return st;
}

static double sink_images_color_seconds(void *self) {
  sink_images *s = self;
  pthread_mutex_lock(&s->lock);
  double v = s->color_seconds;
  pthread_mutex_unlock(&s->lock);
  return v;
}

static void sink_images_destroy(void *self) {
  sink_images *s = self;
  db_sink_color_close(&s->color);
  pthread_mutex_destroy(&s->lock);
  free((char *)s->geo.crs_wkt);
  free(s);
}

/* Frame files are complete as soon as they are renamed, so finishing and aborting leave them. */
static const daybake_sink_ops sink_images_ops = {
  .name = "images",
  .add_frame = sink_images_add_frame,
  .finish = NULL,
  .abort = NULL,
  .destroy = sink_images_destroy,
  .concurrent = 1,
  .color_seconds = sink_images_color_seconds,
};

daybake_status daybake_sink_images_open(const daybake_image_options *opt, daybake_sink **out, daybake_error *err) {
  *out = NULL;
  if (!opt || !opt->pattern || !*opt->pattern)
    return db_fail(err, DAYBAKE_E_INVALID, "images: no file pattern given");
  daybake_status st = pattern_check(opt->pattern, err);
  if (st != DAYBAKE_OK) return st;
  const char *dir = opt->dir ? opt->dir : "";
  if (strlen(dir) >= 2048 || strlen(opt->pattern) >= 512)
    return db_fail(err, DAYBAKE_E_INVALID, "images pattern '%s': path too long", opt->pattern);
  image_format format;
  const char *default_space;
  db_pixel_type type;
  if (db_has_ext(opt->pattern, ".exr")) {
    format = FORMAT_EXR;
    default_space = DAYBAKE_CS_LINEAR;
    if (opt->bits == 0 || opt->bits == 16) type = DB_PIXEL_HALF;
    else if (opt->bits == 32) type = DB_PIXEL_FLOAT;
    else return db_fail(err, DAYBAKE_E_INVALID, "images bits %d: EXR stores 16 (half) or 32 (float)", opt->bits);
  } else if (db_has_ext(opt->pattern, ".png") || db_has_ext(opt->pattern, ".tif") || db_has_ext(opt->pattern, ".tiff")) {
    format = db_has_ext(opt->pattern, ".png") ? FORMAT_PNG : FORMAT_TIFF;
    default_space = DAYBAKE_CS_SRGB;
    if (opt->bits == 0 || opt->bits == 8) type = DB_PIXEL_U8;
    else if (opt->bits == 16) type = DB_PIXEL_U16;
    else return db_fail(err, DAYBAKE_E_INVALID, "images bits %d: %s stores 8 or 16", opt->bits,
                        format == FORMAT_PNG ? "PNG" : "TIFF");
  } else {
    return db_fail(err, DAYBAKE_E_INVALID, "images pattern '%s': unknown extension (use .exr, .png, .tif or .tiff)",
                   opt->pattern);
  }
  if (!db_image_format_supported(opt->pattern))
    return db_fail(err, DAYBAKE_E_UNSUPPORTED, "images pattern '%s': this OpenImageIO cannot write the format",
                   opt->pattern);
  sink_images *s = db_calloc(1, sizeof *s, err);
  if (!s) return DAYBAKE_E_NOMEM;
  pthread_mutex_init(&s->lock, NULL);
  strcpy(s->dir, dir);
  strcpy(s->pattern, opt->pattern);
  s->format = format;
  s->type = type;
  if (opt->geo && format == FORMAT_TIFF) {
    s->geo = *opt->geo;
    s->geo.crs_wkt = NULL;
    s->has_geo = 1;
    if (opt->geo->crs_wkt && !(s->geo.crs_wkt = db_strdup(opt->geo->crs_wkt, err))) {
      sink_images_destroy(s);
      return DAYBAKE_E_NOMEM;
    }
  }
  /* folders are made with each frame, so opening the sink (validation) touches no disk */
  if ((st = db_sink_color_open(&s->color, opt->color, opt->colorspace, default_space, "images", err)) != DAYBAKE_OK) {
    sink_images_destroy(s);
    return st;
  }
  *out = daybake_sink_new(&sink_images_ops, s, err);
  if (!*out) { sink_images_destroy(s); return DAYBAKE_E_NOMEM; }
  return DAYBAKE_OK;
}
