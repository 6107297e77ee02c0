/* Shared sink plumbing: frame validation, colour conversion of a frame copy, image metadata. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include <math.h>
#include <time.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal.h"
#include "encode/encode_internal.h"

daybake_status db_sink_color_open(db_sink_color *c, const daybake_color_config *cfg, const char *space,
                                  const char *default_space, const char *sink_name, daybake_error *err) {
  memset(c, 0, sizeof *c);
  const char *name = space && *space ? space : default_space;
  if (strlen(name) >= sizeof c->space)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: colour space name too long: '%s'", sink_name, name);
  strcpy(c->space, name);
  if (!cfg) return DAYBAKE_OK;
  daybake_status s = daybake_color_processor_create(cfg, DAYBAKE_CS_LINEAR, name, &c->proc, err);
  if (s != DAYBAKE_OK) return db_fail_prefix(err, s, "%s: ", sink_name);
  if (daybake_color_processor_is_noop(c->proc)) {
    daybake_color_processor_free(c->proc);
    c->proc = NULL;
  }
  return DAYBAKE_OK;
}

double db_sink_clock(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

daybake_status db_sink_color_apply_copy(const db_sink_color *c, const daybake_frame *frame, const float **px,
                                        float **owned, double *seconds, daybake_error *err) {
  *owned = NULL;
  *px = frame->pixels;
  if (!c->proc) return DAYBAKE_OK;
  double t0 = db_sink_clock();
  size_t count = (size_t)frame->width * (size_t)frame->height;
  size_t n = count * (size_t)frame->channels;
  float *p = db_alloc(n, sizeof *p, err);
  if (!p) return DAYBAKE_E_NOMEM;
  memcpy(p, frame->pixels, n * sizeof *p);
  daybake_status s = daybake_color_processor_apply(c->proc, p, count, frame->channels, err);
  if (s != DAYBAKE_OK) {
    free(p);
    return s;
  }
  *owned = p;
  *px = p;
  *seconds += db_sink_clock() - t0;
  return DAYBAKE_OK;
}

daybake_status db_sink_color_apply(db_sink_color *c, const daybake_frame *frame, const float **px,
                                   daybake_error *err) {
  *px = frame->pixels;
  if (!c->proc) return DAYBAKE_OK;
  double t0 = db_sink_clock();
  size_t count = (size_t)frame->width * (size_t)frame->height;
  size_t n = count * (size_t)frame->channels;
  if (n > c->scratch_count) {
    float *p = db_alloc(n, sizeof *p, err);
    if (!p) return DAYBAKE_E_NOMEM;
    free(c->scratch);
    c->scratch = p;
    c->scratch_count = n;
  }
  memcpy(c->scratch, frame->pixels, n * sizeof *c->scratch);
  daybake_status s = daybake_color_processor_apply(c->proc, c->scratch, count, frame->channels, err);
  if (s != DAYBAKE_OK) return s;
  c->seconds += db_sink_clock() - t0;
  *px = c->scratch;
  return DAYBAKE_OK;
}

daybake_status db_sink_color_apply_inplace(db_sink_color *c, float *pixels, size_t count, int channels,
                                           daybake_error *err) {
  if (!c->proc) return DAYBAKE_OK;
  double t0 = db_sink_clock();
  daybake_status s = daybake_color_processor_apply(c->proc, pixels, count, channels, err);
  c->seconds += db_sink_clock() - t0;
  return s;
}

void db_sink_color_close(db_sink_color *c) {
  if (c->proc) daybake_color_processor_free(c->proc);
  free(c->scratch);
  memset(c, 0, sizeof *c);
}

daybake_status db_frame_check(const daybake_frame *frame, const char *sink_name, daybake_error *err) {
  if (!frame) return db_fail(err, DAYBAKE_E_INVALID, "%s: no frame", sink_name);
  if (frame->width < 1 || frame->height < 1 || frame->width > 65536 || frame->height > 65536)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: frame %d: size %dx%d out of range (1..65536)", sink_name,
                   frame->info.index, frame->width, frame->height);
  if (frame->channels != 1 && frame->channels != 3)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: frame %d: %d channels (1 or 3 expected)", sink_name,
                   frame->info.index, frame->channels);
  if (!frame->pixels) return db_fail(err, DAYBAKE_E_INVALID, "%s: frame %d: no pixels", sink_name, frame->info.index);
  return DAYBAKE_OK;
}

int db_frame_attrs(const daybake_frame_info *info, const char *colorspace, db_image_attr a[DB_FRAME_ATTRS]) {
  int n = 0;
  a[n++] = (db_image_attr){.name = "daybake:frame", .kind = DB_ATTR_INT, .ivalue = info->index};
  a[n++] = (db_image_attr){.name = "daybake:utc", .kind = DB_ATTR_TEXT, .text = info->utc_text};
  a[n++] = (db_image_attr){.name = "daybake:local_time", .kind = DB_ATTR_TEXT, .text = info->local_text};
  a[n++] = (db_image_attr){.name = "daybake:sun_azimuth", .kind = DB_ATTR_FLOAT, .fvalue = info->azimuth_deg};
  a[n++] = (db_image_attr){.name = "daybake:sun_elevation", .kind = DB_ATTR_FLOAT, .fvalue = info->elevation_deg};
  a[n++] = (db_image_attr){.name = "daybake:colorspace", .kind = DB_ATTR_TEXT, .text = colorspace};
  a[n++] = (db_image_attr){.name = "oiio:ColorSpace", .kind = DB_ATTR_TEXT, .text = colorspace};
  a[n++] = (db_image_attr){.name = "Software", .kind = DB_ATTR_TEXT, .text = "daybake " DAYBAKE_VERSION_STRING};
  return n;
}
