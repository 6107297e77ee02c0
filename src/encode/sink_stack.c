/* Whole-day stacks in one file: a multi-subimage EXR (one half-float subimage per frame, named by
 * its local time) and a flipbook atlas (frames in a near-square grid of one 8-bit image).
 *
 * Memory: the EXR stack appends each frame's half pixels to a nameless scratch file beside PATH
 * as they come (frames may come in rows) and assembles the file at finish one subimage at a time
 * (one half frame in memory); the atlas quantises rows into their cell as they come and keeps
 * its 8-bit canvas (columns*w x rows*h x channels bytes) in memory. Both appear under their name only at a
 * successful finish (temp name + rename); abort removes every temp file. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/internal.h"
#include "encode/encode_internal.h"
#include "encode/quantize.h"

typedef struct stack_frame { daybake_frame_info info; char name[64]; } stack_frame;

typedef struct sink_stack {
  char path[4096];
  int atlas;
  int frames_expected;
  int width, height, channels;
  db_sink_color color;
  stack_frame *infos;
  int count, cap;
  /* EXR */
  char tmp_frames[4200];
  FILE *frames_file;
  uint16_t *half_buf;
  /* atlas */
  int columns, rows;
  uint8_t *canvas;
  int next_row;        /* frames may come in rows: the frame's next row */
} sink_stack;

/* Near-square: the fewest columns c with c*c >= n, then as many rows as needed. */
static void atlas_grid(int n, int *columns, int *rows) {
  int c = (int)ceil(sqrt((double)n));
  while (c > 1 && (c - 1) * (c - 1) >= n) c--;
  while (c * c < n) c++;
  *columns = c;
  *rows = (n + c - 1) / c;
}

static daybake_status stack_remember(sink_stack *s, const daybake_frame *frame, daybake_error *err) {
  if (s->count == s->cap) {
    int nc = s->cap ? s->cap * 2 : 32;
    stack_frame *p = realloc(s->infos, (size_t)nc * sizeof *p);
    if (!p) return db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory", s->path);
    s->infos = p;
    s->cap = nc;
  }
  stack_frame *f = &s->infos[s->count];
  f->info = frame->info;
  const char *t = frame->info.local_text[0] ? frame->info.local_text : frame->info.utc_text;
  if (t[0]) snprintf(f->name, sizeof f->name, "%s", t);
  else snprintf(f->name, sizeof f->name, "frame_%d", frame->info.index);
  /* EXR part names must be unique */
  for (int i = 0; i < s->count; i++)
    if (!strcmp(s->infos[i].name, f->name)) {
      snprintf(f->name, sizeof f->name, "%.40s #%d", t[0] ? t : "frame", frame->info.index);
      break;
    }
  s->count++;
  return DAYBAKE_OK;
}

/* The folder is made here, not at open, so that opening a sink (validation) touches no disk. */
static daybake_status stack_first_frame(sink_stack *s, const daybake_frame *frame, daybake_error *err) {
  daybake_status made = db_mkdir_parents(s->path, err);
  if (made != DAYBAKE_OK) return made;
  s->width = frame->width;
  s->height = frame->height;
  s->channels = frame->channels;
  size_t n = (size_t)s->width * s->height * s->channels;
  if (s->atlas) {
    atlas_grid(s->frames_expected, &s->columns, &s->rows);
    s->canvas = db_calloc(n * s->columns, (size_t)s->rows, err);
    return s->canvas ? DAYBAKE_OK : DAYBAKE_E_NOMEM;
  }
  if (!(s->half_buf = db_alloc(n, sizeof *s->half_buf, err))) return DAYBAKE_E_NOMEM;
  snprintf(s->tmp_frames, sizeof s->tmp_frames, "%s (scratch file)", s->path);
  s->frames_file = db_scratch_file(s->path, err);
  return s->frames_file ? DAYBAKE_OK : DAYBAKE_E_IO;
}

/* Rows y0 .. y0 + rows - 1 of a frame (frame: its info and whole size; pixels: those rows), in
 * order: the atlas quantises them into their cell of the canvas, the EXR stack appends them in
 * half to its scratch file, so a caller never needs the whole frame. */
static daybake_status sink_stack_add_rows(void *self, const daybake_frame *frame, int y0, int rows, const float *pixels,
                                          daybake_error *err) {
  sink_stack *s = self;
  daybake_frame part = frame ? *frame : (daybake_frame){0};
  part.pixels = pixels;
  daybake_status st = db_frame_check(frame ? &part : NULL, s->atlas ? "atlas" : "exr_layers", err);
  if (st != DAYBAKE_OK) return st;
  if (rows < 1 || y0 < 0 || y0 + rows > frame->height || y0 != s->next_row)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: frame %d: rows %d..%d, where row %d is next", s->path, frame->info.index,
                   y0, y0 + rows - 1, s->next_row);
  if (s->count == 0 && !s->frames_file && !s->canvas && (st = stack_first_frame(s, frame, err)) != DAYBAKE_OK) return st;
  if (frame->width != s->width || frame->height != s->height || frame->channels != s->channels)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: frame %d is %dx%dx%d, the first was %dx%dx%d", s->path, frame->info.index,
                   frame->width, frame->height, frame->channels, s->width, s->height, s->channels);
  if (s->frames_expected > 0 && s->count >= s->frames_expected)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: frame %d is one more than the %d frames announced", s->path,
                   frame->info.index, s->frames_expected);
  const float *px;
  part.height = rows;
  daybake_status cs = db_sink_color_apply(&s->color, &part, &px, err);
  if (cs != DAYBAKE_OK) return cs;
  size_t row_values = (size_t)s->width * s->channels, n = row_values * rows;
  if (s->atlas) {
    int col = s->count % s->columns, row = s->count / s->columns;
    size_t canvas_row = row_values * s->columns;
    for (int y = 0; y < rows; y++)
      db_quantize_u8(px + (size_t)y * row_values, row_values,
                     s->canvas + ((size_t)row * s->height + y0 + y) * canvas_row + (size_t)col * row_values);
  } else {
    db_quantize_half(px, n, s->half_buf);
    if (fwrite(s->half_buf, sizeof *s->half_buf, n, s->frames_file) != n)
      return db_fail(err, DAYBAKE_E_IO, "%s: cannot write: %s", s->tmp_frames, strerror(errno));
  }
  s->next_row = y0 + rows == frame->height ? 0 : y0 + rows;
  return s->next_row ? DAYBAKE_OK : stack_remember(s, frame, err);
}

static daybake_status sink_stack_add_frame(void *self, const daybake_frame *frame, daybake_frame_record *record,
                                           daybake_error *err) {
  (void)record;
  return sink_stack_add_rows(self, frame, 0, frame ? frame->height : 0, frame ? frame->pixels : NULL, err);
}

typedef struct exr_loader { sink_stack *s; } exr_loader;

static daybake_status load_exr_frame(void *ctx, int i, const void **pixels, daybake_error *err) {
  sink_stack *s = ((exr_loader *)ctx)->s;
  size_t n = (size_t)s->width * s->height * s->channels;
  if (fseek(s->frames_file, (long)(n * sizeof(uint16_t) * (size_t)i), SEEK_SET) != 0 ||
      fread(s->half_buf, sizeof(uint16_t), n, s->frames_file) != n)
    return db_fail(err, DAYBAKE_E_IO, "%s: cannot read back frame %d", s->tmp_frames, i);
  *pixels = s->half_buf;
  return DAYBAKE_OK;
}

static void stack_remove_temps(sink_stack *s) {
  if (s->frames_file) { fclose(s->frames_file); s->frames_file = NULL; }
}

static daybake_status sink_stack_finish(void *self, daybake_error *err) {
  sink_stack *s = self;
  daybake_status st = DAYBAKE_OK;
  if (s->count == 0) st = db_fail(err, DAYBAKE_E_INVALID, "%s: no frames were sent", s->path);
  else if (s->frames_expected > 0 && s->count != s->frames_expected)
    st = db_fail(err, DAYBAKE_E_INVALID, "%s: %d frames announced, %d sent", s->path, s->frames_expected, s->count);
  if (st != DAYBAKE_OK) { stack_remove_temps(s); return st; }
  if (s->atlas) {
    db_buf frames = {0};
    db_buf_puts(&frames, "[");
    for (int i = 0; i < s->count; i++) {
      const daybake_frame_info *fi = &s->infos[i].info;
      db_buf_printf(&frames, "%s{\"cell\": %d, \"index\": %d, \"local\": ", i ? ", " : "", i, fi->index);
      db_buf_json_string(&frames, fi->local_text);
      db_buf_printf(&frames, ", \"elevation\": %.6f}", isfinite(fi->elevation_deg) ? fi->elevation_deg : 0.0);
    }
    db_buf_puts(&frames, "]");
    if (frames.failed) { db_buf_free(&frames); return db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory", s->path); }
    db_image_attr attrs[6] = {
      {.name = "daybake:atlas_columns", .kind = DB_ATTR_INT, .ivalue = s->columns},
      {.name = "daybake:atlas_rows", .kind = DB_ATTR_INT, .ivalue = s->rows},
      {.name = "daybake:frames", .kind = DB_ATTR_TEXT, .text = frames.data},
      {.name = "daybake:colorspace", .kind = DB_ATTR_TEXT, .text = s->color.space},
      {.name = "oiio:ColorSpace", .kind = DB_ATTR_TEXT, .text = s->color.space},
      {.name = "Software", .kind = DB_ATTR_TEXT, .text = "daybake " DAYBAKE_VERSION_STRING},
    };
    db_image im = {.width = s->width * s->columns, .height = s->height * s->rows, .channels = s->channels,
                   .type = DB_PIXEL_U8, .pixels = s->canvas, .attrs = attrs, .nattrs = 6};
    st = db_image_write_atomic(s->path, &im, 1, NULL, NULL, NULL, err);
    db_buf_free(&frames);
  } else {
    db_image *ims = db_calloc((size_t)s->count, sizeof *ims, err);
    db_image_attr *attrs = db_calloc((size_t)s->count * DB_FRAME_ATTRS, sizeof *attrs, err);
    if (!ims || !attrs) st = DAYBAKE_E_NOMEM;
    for (int i = 0; i < s->count && st == DAYBAKE_OK; i++) {
      ims[i] = (db_image){.width = s->width, .height = s->height, .channels = s->channels, .type = DB_PIXEL_HALF,
                          .pixels = NULL, .name = s->infos[i].name, .attrs = attrs + (size_t)i * DB_FRAME_ATTRS};
      ims[i].nattrs = db_frame_attrs(&s->infos[i].info, s->color.space, attrs + (size_t)i * DB_FRAME_ATTRS);
    }
    exr_loader ctx = {s};
    if (st == DAYBAKE_OK) {
      fflush(s->frames_file);
      st = db_image_write_atomic(s->path, ims, s->count, "zip", load_exr_frame, &ctx, err);
    }
    free(ims);
    free(attrs);
    stack_remove_temps(s);
  }
  return st;
}

static void sink_stack_abort(void *self) { stack_remove_temps(self); }

static void sink_stack_destroy(void *self) {
  sink_stack *s = self;
  stack_remove_temps(s);
  db_sink_color_close(&s->color);
  free(s->infos);
  free(s->half_buf);
  free(s->canvas);
    free(s);
}

static double sink_stack_color_seconds(void *self) {
  sink_stack *s = self;
  return s->color.seconds;
}

static const daybake_sink_ops sink_exr_layers_ops = {
  .name = "exr_layers", .add_frame = sink_stack_add_frame, .add_rows = sink_stack_add_rows, .finish = sink_stack_finish,
  .abort = sink_stack_abort, .destroy = sink_stack_destroy, .color_seconds = sink_stack_color_seconds,
};
static const daybake_sink_ops sink_atlas_ops = {
  .name = "atlas", .add_frame = sink_stack_add_frame, .add_rows = sink_stack_add_rows, .finish = sink_stack_finish,
  .abort = sink_stack_abort, .destroy = sink_stack_destroy, .color_seconds = sink_stack_color_seconds,
};

static daybake_status stack_open(const daybake_stack_options *opt, int atlas, daybake_sink **out, daybake_error *err) {
  const char *kind = atlas ? "atlas" : "exr_layers";
  *out = NULL;
  if (!opt || !opt->path || !*opt->path) return db_fail(err, DAYBAKE_E_INVALID, "%s: no path given", kind);
  if (strlen(opt->path) >= 4096) return db_fail(err, DAYBAKE_E_INVALID, "%s: path too long", kind);
  if (atlas && !(db_has_ext(opt->path, ".png") || db_has_ext(opt->path, ".tif") || db_has_ext(opt->path, ".tiff")))
    return db_fail(err, DAYBAKE_E_INVALID, "%s: an atlas is a .png (or .tif) image", opt->path);
  if (!atlas && !db_has_ext(opt->path, ".exr"))
    return db_fail(err, DAYBAKE_E_INVALID, "%s: a multi-subimage stack is an .exr file", opt->path);
  if (atlas && (opt->frames < 1 || opt->frames > 100000))
    return db_fail(err, DAYBAKE_E_INVALID, "%s: frames %d (the atlas needs the frame count, 1..100000)", opt->path,
                   opt->frames);
  if (!db_image_format_supported(opt->path))
    return db_fail(err, DAYBAKE_E_UNSUPPORTED, "%s: this OpenImageIO cannot write the format", opt->path);
  sink_stack *s = db_calloc(1, sizeof *s, err);
  if (!s) return DAYBAKE_E_NOMEM;
  strcpy(s->path, opt->path);
  s->atlas = atlas;
  s->frames_expected = opt->frames > 0 ? opt->frames : 0;
  if (atlas) atlas_grid(s->frames_expected, &s->columns, &s->rows);
  daybake_status st = db_sink_color_open(&s->color, opt->color, opt->colorspace,
                                         atlas ? DAYBAKE_CS_SRGB : DAYBAKE_CS_LINEAR, kind, err);
  if (st != DAYBAKE_OK) { sink_stack_destroy(s); return st; }
  *out = daybake_sink_new(atlas ? &sink_atlas_ops : &sink_exr_layers_ops, s, err);
  if (!*out) { sink_stack_destroy(s); return DAYBAKE_E_NOMEM; }
  return DAYBAKE_OK;
}

daybake_status daybake_sink_exr_layers_open(const daybake_stack_options *opt, daybake_sink **out, daybake_error *err) {
  return stack_open(opt, 0, out, err);
}

daybake_status daybake_sink_atlas_open(const daybake_stack_options *opt, daybake_sink **out, int *columns, int *rows,
                                       daybake_error *err) {
  daybake_status st = stack_open(opt, 1, out, err);
  if (st == DAYBAKE_OK) {
    int c, r;
    atlas_grid(opt->frames, &c, &r);
    if (columns) *columns = c;
    if (rows) *rows = r;
  }
  return st;
}
