/* KTX 2.0 texture-array sink: one array layer per frame, optional full mip chain, written by our
 * own code (no Debian package writes KTX2). Layout per the Khronos KTX 2.0 specification:
 * identifier, header, index, level index, Basic Data Format Descriptor, key/value data, then
 * the levels smallest first, each aligned to lcm(texel size, 4); no supercompression.
 *
 * Memory: frames arrive one at a time (whole, or in rows), and each mip level's layers are
 * appended to a nameless scratch file beside PATH as they come, so memory stays, whatever the
 * number of layers, at the rows being encoded without mipmaps, and with mipmaps at level 0 and
 * one level in float (each level is filtered from the whole level above); finish() assembles a
 * temp file from them (db_temp_open) and renames it into place. */
#define _POSIX_C_SOURCE 200809L /* fdopen */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal.h"
#include "encode/encode_internal.h"
#include "encode/quantize.h"

/* VkFormat values and the Data Format Specification constants this writer needs */
enum {
  VK_FORMAT_R8_UNORM = 9, VK_FORMAT_R8G8B8A8_SRGB = 43, VK_FORMAT_R16_SFLOAT = 76,
  VK_FORMAT_R16G16B16A16_SFLOAT = 97,
  KHR_DF_MODEL_RGBSDA = 1, KHR_DF_PRIMARIES_BT709 = 1, KHR_DF_TRANSFER_LINEAR = 1, KHR_DF_TRANSFER_SRGB = 2,
  KHR_DF_CHANNEL_R = 0, KHR_DF_CHANNEL_G = 1, KHR_DF_CHANNEL_B = 2, KHR_DF_CHANNEL_A = 15,
  KHR_DF_SAMPLE_LINEAR = 0x10, KHR_DF_SAMPLE_SIGNED = 0x40, KHR_DF_SAMPLE_FLOAT = 0x80
};

static const unsigned char ktx2_identifier[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};

typedef struct ktx2_format_info {
  uint32_t vk_format;
  int channels;      /* 1 or 4 */
  int half;          /* 1: binary16, 0: 8-bit unsigned normalised */
  int srgb;
  const char *name;
} ktx2_format_info;

static const ktx2_format_info ktx2_formats[] = {
  {VK_FORMAT_R8_UNORM, 1, 0, 0, "R8_UNORM"},
  {VK_FORMAT_R8G8B8A8_SRGB, 4, 0, 1, "R8G8B8A8_SRGB"},
  {VK_FORMAT_R16_SFLOAT, 1, 1, 0, "R16_SFLOAT"},
  {VK_FORMAT_R16G16B16A16_SFLOAT, 4, 1, 0, "R16G16B16A16_SFLOAT"},
};

typedef struct sink_ktx2 {
  char path[4096];
  ktx2_format_info fmt;
  int auto_format;
  int mipmaps;
  int layers;          /* expected */
  int layers_written;
  int width, height, in_channels, levels;
  FILE *level_file[17];
  char level_path[17][4200];
  db_sink_color color;
  db_sink_color color_linear; /* AUTO without a colour space: used if the first frame picks R8_UNORM */
  db_buf frames_json;
  float *base, *level, *tmp; /* linear level 0 and the current level (mipmaps only), a converted copy */
  unsigned char *stored;
  size_t tmp_count, stored_count; /* floats / bytes held: rows of level 0 or a whole mip level */
  int started, next_row;     /* frames may come in rows (next_row: the frame's next row) */
} sink_ktx2;

static size_t texel_bytes(const ktx2_format_info *f) { return (size_t)f->channels * (f->half ? 2 : 1); }
static int level_dim(int d, int l) { int v = d >> l; return v < 1 ? 1 : v; }

static void put_u32(unsigned char *p, uint32_t v) { for (int i = 0; i < 4; i++) p[i] = (unsigned char)(v >> (8 * i)); }
static void put_u64(unsigned char *p, uint64_t v) { for (int i = 0; i < 8; i++) p[i] = (unsigned char)(v >> (8 * i)); }

/* Box filter of a linear image to (dw x dh), each output texel the area-weighted mean of the
 * source texels under its footprint, so odd sizes lose no row or column. Separable; each output
 * depends only on its inputs in a fixed order, so the result is deterministic. */
static void box_axis(const float *src, int sw, int sh, int ch, int dw, int horizontal, float *dst) {
  int s_len = horizontal ? sw : sh, d_len = dw;
  int other = horizontal ? sh : sw;
  double scale = (double)s_len / d_len;
  for (int o = 0; o < other; o++) {
    for (int x = 0; x < d_len; x++) {
      double start = x * scale, end = (x + 1) * scale;
      int i0 = (int)floor(start), i1 = (int)ceil(end);
      if (i1 > s_len) i1 = s_len;
      for (int c = 0; c < ch; c++) {
        double acc = 0.0;
        for (int i = i0; i < i1; i++) {
          double w = fmin(end, i + 1.0) - fmax(start, (double)i);
          size_t at = horizontal ? ((size_t)o * sw + i) : ((size_t)i * sw + o);
          acc += w * src[at * ch + c];
        }
        size_t to = horizontal ? ((size_t)o * d_len + x) : ((size_t)x * sw + o);
        dst[to * ch + c] = (float)(acc / (end - start));
      }
    }
  }
}

static daybake_status box_downsample(const float *src, int sw, int sh, int ch, int dw, int dh, float *dst,
                                     daybake_error *err) {
  float *mid = db_alloc((size_t)dw * sh * ch, sizeof *mid, err);
  if (!mid) return DAYBAKE_E_NOMEM;
  box_axis(src, sw, sh, ch, dw, 1, mid);
  box_axis(mid, dw, sh, ch, dh, 0, dst);
  free(mid);
  return DAYBAKE_OK;
}

/* The level files are nameless scratch files: closing them is removing them. */
static void close_level_files(sink_ktx2 *s, int remove_them) {
  (void)remove_them;
  for (int l = 0; l < s->levels; l++) {
    if (s->level_file[l]) { fclose(s->level_file[l]); s->level_file[l] = NULL; }
  }
}

/* The folder is made here, not at open, so that opening a sink (validation) touches no disk. */
static daybake_status sink_ktx2_start(sink_ktx2 *s, const daybake_frame *frame, daybake_error *err) {
  daybake_status made = db_mkdir_parents(s->path, err);
  if (made != DAYBAKE_OK) return made;
  s->width = frame->width;
  s->height = frame->height;
  s->in_channels = frame->channels;
  if (s->auto_format) {
    s->fmt = ktx2_formats[frame->channels == 1 ? 0 : 1];
    if (!s->fmt.srgb && s->color_linear.space[0]) {
      db_sink_color t = s->color;
      s->color = s->color_linear;
      s->color_linear = t;
    }
  }
  s->levels = 1;
  if (s->mipmaps) {
    int m = s->width > s->height ? s->width : s->height;
    while ((m >> s->levels) >= 1) s->levels++;
  }
  /* Without mipmaps level 0 is encoded as its rows come, so only those rows are held; the mip
   * chain filters each level from the whole level above, so it keeps level 0 and a level. */
  size_t n = (size_t)s->width * s->height * 4;
  if (s->mipmaps && (!(s->base = db_alloc(n, sizeof(float), err)) || !(s->level = db_alloc(n, sizeof(float), err))))
    return DAYBAKE_E_NOMEM;
  s->started = 1;
  for (int l = 0; l < s->levels; l++) {
    snprintf(s->level_path[l], sizeof s->level_path[l], "level %d scratch file", l);
    if (!(s->level_file[l] = db_scratch_file(s->path, err))) return DAYBAKE_E_IO;
  }
  return DAYBAKE_OK;
}

/* Grows the stored bytes, and the converted copy when `copy` is set, to `values` samples. */
static daybake_status ktx2_room(sink_ktx2 *s, size_t values, int copy, daybake_error *err) {
  if (copy && values > s->tmp_count) {
    float *t = db_alloc(values, sizeof *t, err);
    if (!t) return DAYBAKE_E_NOMEM;
    free(s->tmp);
    s->tmp = t;
    s->tmp_count = values;
  }
  if (values * 2 > s->stored_count) {
    unsigned char *b = db_alloc(values, 2, err);
    if (!b) return DAYBAKE_E_NOMEM;
    free(s->stored);
    s->stored = b;
    s->stored_count = values * 2;
  }
  return DAYBAKE_OK;
}

/* n texels of level l in linear light (lin: tmp, the frame's rows or a level): encoded to the
 * output space only now (filtered in linear light before), stored and appended to the level's
 * file. The conversion works on a copy in tmp; without one (a linear format) lin is stored as it
 * is, with no copy of the frame. */
static daybake_status ktx2_put(sink_ktx2 *s, int l, const float *lin, size_t n, daybake_error *err) {
  int ch = s->fmt.channels;
  size_t values = n * ch;
  daybake_status st = ktx2_room(s, values, s->color.proc != NULL, err);
  if (st != DAYBAKE_OK) return st;
  const float *enc = lin;
  if (s->color.proc) {
    if (lin != s->tmp) memcpy(s->tmp, lin, values * sizeof(float));
    if ((st = db_sink_color_apply_inplace(&s->color, s->tmp, n, ch, err)) != DAYBAKE_OK)
      return db_fail_prefix(err, st, "%s: ", s->path);
    enc = s->tmp;
  }
  if (s->fmt.half)
    for (size_t i = 0; i < values; i++) {
      uint16_t hv = db_float_to_half(enc[i]);
      s->stored[2 * i] = (unsigned char)(hv & 0xff);
      s->stored[2 * i + 1] = (unsigned char)(hv >> 8);
    }
  else db_quantize_u8(enc, values, s->stored);
  size_t bytes = values * (s->fmt.half ? 2 : 1);
  if (fwrite(s->stored, 1, bytes, s->level_file[l]) != bytes)
    return db_fail(err, DAYBAKE_E_IO, "%s: cannot write temp file %s: %s", s->path, s->level_path[l], strerror(errno));
  return DAYBAKE_OK;
}

static daybake_status sink_ktx2_add_rows(void *self, const daybake_frame *frame, int y0, int rows, const float *pixels,
                                         daybake_error *err) {
  sink_ktx2 *s = self;
  daybake_frame whole = frame ? *frame : (daybake_frame){0};
  whole.pixels = pixels;
  daybake_status st = db_frame_check(frame ? &whole : NULL, "texture_array", err);
  if (st != DAYBAKE_OK) return st;
  if (rows < 1 || y0 < 0 || y0 + rows > frame->height || y0 != s->next_row)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: frame %d: rows %d..%d, where row %d is next", s->path, frame->info.index,
                   y0, y0 + rows - 1, s->next_row);
  if (!s->started && (st = sink_ktx2_start(s, frame, err)) != DAYBAKE_OK) return st;
  if (frame->width != s->width || frame->height != s->height || frame->channels != s->in_channels)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: frame %d is %dx%dx%d, the first layer was %dx%dx%d", s->path,
                   frame->info.index, frame->width, frame->height, frame->channels, s->width, s->height, s->in_channels);
  if (s->layers_written >= s->layers)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: frame %d is one more than the %d layers announced", s->path,
                   frame->info.index, s->layers);

  /* these rows of level 0 in linear light, in the format's channel layout: grey rows of a grey
   * format without mipmaps are the frame's own (ktx2_put copies them only to convert them) */
  size_t count = (size_t)s->width * rows;
  int ch = s->fmt.channels;
  const float *lin;
  if (!s->mipmaps && ch == 1 && frame->channels == 1) lin = pixels;
  else {
    float *to;
    if (s->mipmaps) to = s->base + (size_t)y0 * s->width * ch;
    else if ((st = ktx2_room(s, count * ch, 1, err)) != DAYBAKE_OK) return st;
    else to = s->tmp;
    if (ch == 4) db_expand_rgba(pixels, count, frame->channels, to);
    else if (frame->channels == 1) memcpy(to, pixels, count * sizeof(float));
    else /* a grey format from colour frames: Rec.709 luminance (the working space is linear) */
      for (size_t i = 0; i < count; i++) {
        const float *p = pixels + 3 * i;
        to[i] = (float)(0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]);
      }
    lin = to;
  }
  if ((st = ktx2_put(s, 0, lin, count, err)) != DAYBAKE_OK) return st;
  s->next_row = y0 + rows == frame->height ? 0 : y0 + rows;
  if (s->next_row) return DAYBAKE_OK;

  /* Each level is filtered from the one above (base holds it): exact halves make this the box
   * filter of level 0, at 4/3 of one level's cost instead of one full pass per level; odd sizes
   * weight a partly covered texel by its mean, the usual approximation. */
  for (int l = 1; l < s->levels; l++) {
    int w = level_dim(s->width, l), h = level_dim(s->height, l);
    int pw = level_dim(s->width, l - 1), ph = level_dim(s->height, l - 1);
    if ((st = box_downsample(s->base, pw, ph, ch, w, h, s->level, err)) != DAYBAKE_OK) return st;
    float *t = s->base;
    s->base = s->level;
    s->level = t;
    if ((st = ktx2_put(s, l, s->base, (size_t)w * h, err)) != DAYBAKE_OK) return st;
  }

  db_buf *b = &s->frames_json;
  db_buf_puts(b, s->layers_written ? ",\n" : "[\n");
  db_buf_printf(b, "{\"layer\": %d, \"index\": %d, \"utc\": ", s->layers_written, frame->info.index);
  db_buf_json_string(b, frame->info.utc_text);
  db_buf_puts(b, ", \"local\": ");
  db_buf_json_string(b, frame->info.local_text);
  if (isfinite(frame->info.azimuth_deg) && isfinite(frame->info.elevation_deg))
    db_buf_printf(b, ", \"azimuth\": %.6f, \"elevation\": %.6f}", frame->info.azimuth_deg, frame->info.elevation_deg);
  else db_buf_puts(b, ", \"azimuth\": null, \"elevation\": null}");
  s->layers_written++;
  return DAYBAKE_OK;
}

static daybake_status sink_ktx2_add_frame(void *self, const daybake_frame *frame, daybake_frame_record *record,
                                          daybake_error *err) {
  (void)record;
  return sink_ktx2_add_rows(self, frame, 0, frame ? frame->height : 0, frame ? frame->pixels : NULL, err);
}

/* The Basic Data Format Descriptor (KDFS 1.3 section 5), dfdTotalSize included. */
static size_t build_dfd(const ktx2_format_info *f, unsigned char *out) {
  int samples = f->channels;
  uint32_t block_size = 24 + 16 * (uint32_t)samples;
  put_u32(out, 4 + block_size);
  unsigned char *b = out + 4;
  put_u32(b + 0, 0);                           /* vendorId KHRONOS, descriptorType BASICFORMAT */
  put_u32(b + 4, 2u | (block_size << 16));     /* versionNumber 2 (KDFS 1.3) */
  put_u32(b + 8, KHR_DF_MODEL_RGBSDA | (KHR_DF_PRIMARIES_BT709 << 8) |
                 ((uint32_t)(f->srgb ? KHR_DF_TRANSFER_SRGB : KHR_DF_TRANSFER_LINEAR) << 16)); /* flags: straight alpha */
  put_u32(b + 12, 0);                          /* texelBlockDimension 1x1x1x1, stored minus one */
  put_u32(b + 16, (uint32_t)texel_bytes(f));   /* bytesPlane0 */
  put_u32(b + 20, 0);
  static const int ids[4] = {KHR_DF_CHANNEL_R, KHR_DF_CHANNEL_G, KHR_DF_CHANNEL_B, KHR_DF_CHANNEL_A};
  int bits = f->half ? 16 : 8;
  for (int i = 0; i < samples; i++) {
    unsigned char *sp = b + 24 + 16 * i;
    uint32_t type = (uint32_t)ids[i];
    if (f->half) type |= KHR_DF_SAMPLE_FLOAT | KHR_DF_SAMPLE_SIGNED;
    if (f->srgb && ids[i] == KHR_DF_CHANNEL_A) type |= KHR_DF_SAMPLE_LINEAR; /* alpha is never sRGB-encoded */
    put_u32(sp + 0, (uint32_t)(i * bits) | ((uint32_t)(bits - 1) << 16) | (type << 24));
    put_u32(sp + 4, 0);                        /* sample position 0,0,0,0 */
    put_u32(sp + 8, f->half ? 0xBF800000u : 0u);   /* sampleLower: -1.0f / 0 */
    put_u32(sp + 12, f->half ? 0x3F800000u : 255u); /* sampleUpper: 1.0f / 255 */
  }
  return 4 + block_size;
}

typedef struct kv { const char *key; const char *value; } kv;
static int kv_cmp(const void *a, const void *b) { return strcmp(((const kv *)a)->key, ((const kv *)b)->key); }

/* Key/value data: entries sorted by key (byte order), key and value NUL-terminated, each padded
 * to 4 bytes; the padding is part of kvdByteLength but not of keyAndValueByteLength. */
static unsigned char *build_kvd(kv *items, int n, size_t *out_len) {
  qsort(items, (size_t)n, sizeof *items, kv_cmp);
  size_t total = 0;
  for (int i = 0; i < n; i++) total += (4 + strlen(items[i].key) + 1 + strlen(items[i].value) + 1 + 3) & ~(size_t)3;
  unsigned char *buf = calloc(total ? total : 1, 1); /* zeroed: the padding */
  if (!buf) return NULL;
  unsigned char *p = buf;
  for (int i = 0; i < n; i++) {
    size_t kl = strlen(items[i].key) + 1, vl = strlen(items[i].value) + 1;
    put_u32(p, (uint32_t)(kl + vl));
    memcpy(p + 4, items[i].key, kl);
    memcpy(p + 4 + kl, items[i].value, vl);
    p += (4 + kl + vl + 3) & ~(size_t)3;
  }
  *out_len = total;
  return buf;
}

static daybake_status copy_file(FILE *from, FILE *to, const char *what, daybake_error *err) {
  unsigned char buf[1 << 16];
  rewind(from);
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, from)) > 0)
    if (fwrite(buf, 1, n, to) != n) return db_fail(err, DAYBAKE_E_IO, "%s: write failed: %s", what, strerror(errno));
  if (ferror(from)) return db_fail(err, DAYBAKE_E_IO, "%s: cannot read back a temp file", what);
  return DAYBAKE_OK;
}

static daybake_status sink_ktx2_finish(void *self, daybake_error *err) {
  sink_ktx2 *s = self;
  if (s->layers_written == 0) return db_fail(err, DAYBAKE_E_INVALID, "%s: no frames were sent", s->path);
  if (s->layers_written != s->layers) {
    daybake_status st = db_fail(err, DAYBAKE_E_INVALID, "%s: %d layers announced, %d frames sent", s->path, s->layers,
                                s->layers_written);
    close_level_files(s, 1);
    return st;
  }
  db_buf_puts(&s->frames_json, "\n]");
  char writer[64];
  snprintf(writer, sizeof writer, "daybake %s", daybake_version());
  kv items[] = {{"KTXwriter", writer}, {"KTXorientation", "rd"}, {"daybake.colorspace", s->color.space},
                {"daybake.frames", s->frames_json.data ? s->frames_json.data : "[]"}};
  size_t kvd_len = 0;
  unsigned char *kvd = s->frames_json.failed ? NULL : build_kvd(items, 4, &kvd_len);
  daybake_status st;
  if (!kvd) {
    close_level_files(s, 1);
    return db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory building key/value data", s->path);
  }
  unsigned char dfd[4 + 24 + 16 * 4];
  size_t dfd_len = build_dfd(&s->fmt, dfd);

  size_t level_index_at = 80, dfd_at = level_index_at + 24 * (size_t)s->levels;
  size_t kvd_at = dfd_at + dfd_len, data_at = kvd_at + kvd_len;
  size_t align = texel_bytes(&s->fmt) % 4 == 0 ? texel_bytes(&s->fmt) : 4; /* lcm(texel size, 4) for 1, 2, 4, 8 */
  uint64_t offset[17], length[17];
  size_t at = data_at;
  for (int l = s->levels - 1; l >= 0; l--) { /* smallest level first in the file */
    at = (at + align - 1) / align * align;
    offset[l] = at;
    length[l] = (uint64_t)level_dim(s->width, l) * level_dim(s->height, l) * texel_bytes(&s->fmt) * s->layers_written;
    at += length[l];
  }
  unsigned char head[80];
  memcpy(head, ktx2_identifier, 12);
  uint32_t header[9] = {s->fmt.vk_format, s->fmt.half ? 2u : 1u, (uint32_t)s->width, (uint32_t)s->height, 0,
                        (uint32_t)s->layers_written, 1, (uint32_t)s->levels, 0};
  for (int i = 0; i < 9; i++) put_u32(head + 12 + 4 * i, header[i]);
  put_u32(head + 48, (uint32_t)dfd_at);
  put_u32(head + 52, (uint32_t)dfd_len);
  put_u32(head + 56, (uint32_t)kvd_at);
  put_u32(head + 60, (uint32_t)kvd_len);
  put_u64(head + 64, 0); /* no supercompression global data */
  put_u64(head + 72, 0);

  db_tempfile tmp;
  FILE *f = NULL;
  if ((st = db_temp_open(s->path, &tmp, err)) == DAYBAKE_OK && !(f = fdopen(tmp.fd, "wb"))) {
    st = db_fail(err, DAYBAKE_E_IO, "%s: cannot write: %s", s->path, strerror(errno));
    db_temp_discard(&tmp);
  }
  if (st != DAYBAKE_OK) {
    free(kvd);
    close_level_files(s, 1);
    return st;
  }
  tmp.fd = -1; /* f owns it */
  int ok = fwrite(head, 1, 80, f) == 80;
  for (int l = 0; l < s->levels && ok; l++) {
    unsigned char li[24];
    put_u64(li, offset[l]);
    put_u64(li + 8, length[l]);
    put_u64(li + 16, length[l]); /* uncompressedByteLength */
    ok = fwrite(li, 1, 24, f) == 24;
  }
  ok = ok && fwrite(dfd, 1, dfd_len, f) == dfd_len && fwrite(kvd, 1, kvd_len, f) == kvd_len;
  free(kvd);
  size_t pos = data_at;
  st = ok ? DAYBAKE_OK : db_fail(err, DAYBAKE_E_IO, "%s: write failed: %s", s->path, strerror(errno));
  for (int l = s->levels - 1; l >= 0 && st == DAYBAKE_OK; l--) {
    static const unsigned char zeros[8];
    size_t pad = (size_t)offset[l] - pos;
    if (pad && fwrite(zeros, 1, pad, f) != pad) st = db_fail(err, DAYBAKE_E_IO, "%s: write failed", s->path);
    if (st == DAYBAKE_OK) st = copy_file(s->level_file[l], f, s->path, err);
    pos = (size_t)(offset[l] + length[l]);
  }
  if (fclose(f) != 0 && st == DAYBAKE_OK) st = db_fail(err, DAYBAKE_E_IO, "%s: write failed: %s", s->path, strerror(errno));
  close_level_files(s, 1);
  if (st != DAYBAKE_OK) { db_temp_discard(&tmp); return st; }
  return db_temp_commit(&tmp, s->path, err);
}

static void sink_ktx2_abort(void *self) {
  sink_ktx2 *s = self;
  close_level_files(s, 1); /* the .ktx2 itself only appears at a successful finish */
}

static void sink_ktx2_destroy(void *self) {
  sink_ktx2 *s = self;
  close_level_files(s, 1);
  db_sink_color_close(&s->color);
  db_sink_color_close(&s->color_linear);
  db_buf_free(&s->frames_json);
  free(s->base);
  free(s->level);
  free(s->tmp);
  free(s->stored);
  free(s);
}

static double sink_ktx2_color_seconds(void *self) {
  sink_ktx2 *s = self;
  return s->color.seconds + s->color_linear.seconds;
}

static const daybake_sink_ops sink_ktx2_ops = {
  .name = "texture_array",
  .add_frame = sink_ktx2_add_frame,
  .add_rows = sink_ktx2_add_rows,
  .finish = sink_ktx2_finish,
  .abort = sink_ktx2_abort,
  .destroy = sink_ktx2_destroy,
  .color_seconds = sink_ktx2_color_seconds,
};

daybake_status daybake_sink_ktx2_open(const daybake_ktx2_options *opt, daybake_sink **out, daybake_error *err) {
  *out = NULL;
  if (!opt || !opt->path || !*opt->path) return db_fail(err, DAYBAKE_E_INVALID, "texture_array: no path given");
  if (strlen(opt->path) >= 4096) return db_fail(err, DAYBAKE_E_INVALID, "texture_array: path too long");
  if (opt->layers < 1)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: layers %d (the number of frames, at least 1)", opt->path, opt->layers);
  if ((int)opt->format < DAYBAKE_KTX2_AUTO || opt->format > DAYBAKE_KTX2_R16G16B16A16_SFLOAT)
    return db_fail(err, DAYBAKE_E_INVALID, "%s: unknown format %d", opt->path, (int)opt->format);
  sink_ktx2 *s = db_calloc(1, sizeof *s, err);
  if (!s) return DAYBAKE_E_NOMEM;
  strcpy(s->path, opt->path);
  s->auto_format = opt->format == DAYBAKE_KTX2_AUTO;
  s->fmt = ktx2_formats[s->auto_format ? 0 : (int)opt->format - 1];
  s->mipmaps = opt->mipmaps ? 1 : 0;
  s->layers = opt->layers;
  /* The DFD's transfer function must describe what is stored: only _SRGB formats hold sRGB-encoded
   * values. AUTO picks R8_UNORM or R8G8B8A8_SRGB by the first frame, so both processors are
   * built now (errors belong to open) and the first frame picks one. */
  const char *def = (!s->auto_format && !s->fmt.srgb) ? DAYBAKE_CS_LINEAR : DAYBAKE_CS_SRGB;
  daybake_status st = db_sink_color_open(&s->color, opt->color, opt->colorspace, def, "texture_array", err);
  if (st == DAYBAKE_OK && s->auto_format && !(opt->colorspace && *opt->colorspace))
    st = db_sink_color_open(&s->color_linear, opt->color, NULL, DAYBAKE_CS_LINEAR, "texture_array", err);
  if (st != DAYBAKE_OK) { sink_ktx2_destroy(s); return st; }
  *out = daybake_sink_new(&sink_ktx2_ops, s, err);
  if (!*out) { sink_ktx2_destroy(s); return DAYBAKE_E_NOMEM; }
  return DAYBAKE_OK;
}
