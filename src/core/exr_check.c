/* A header pre-check of OpenEXR files before OpenImageIO opens them. OIIO 2.4 opens EXRs through
 * OpenEXR's C++ library, whose scan-line reader allocates its line buffers and decompressors
 * (two per OpenEXR thread, each a whole chunk: lines per chunk x the full declared width x every
 * channel) while the file is being opened, before OIIO returns a spec daybake could check: a
 * 395-byte file declaring 16777218 x 1 ZIP samples asked for ~8 GiB. The header is read here
 * with OpenEXR's own C core (openexr.h), which reads attributes only, and the declared size of
 * one chunk and of each part are checked against the image size limit first. Before that, the
 * attribute list (OpenEXR file layout: name, type name, 4-byte little-endian size, value) is
 * walked here for sizes beyond the end of the file: the C++ library resizes a string attribute
 * to its declared size (up to 2 GiB) before reading it, where the C core reads lazily and passes
 * the file. */
#define _POSIX_C_SOURCE 200809L /* pread */
#include <openexr.h>

#include <errno.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/internal.h"

typedef struct exr_src { int fd; int64_t size; char msg[256]; } exr_src;

static int64_t src_read(exr_const_context_t c, void *ud, void *buf, uint64_t sz, uint64_t off,
                        exr_stream_error_func_ptr_t error_cb) {
  (void)c;
  (void)error_cb;
  exr_src *s = ud;
  ssize_t n;
  do n = pread(s->fd, buf, (size_t)sz, (off_t)off);
  while (n < 0 && errno == EINTR);
  return n;
}

static int64_t src_size(exr_const_context_t c, void *ud) {
  (void)c;
  return ((exr_src *)ud)->size;
}

/* The core library prints its errors to stderr unless given a handler; keep the first one for
 * our message instead (per context: nothing process-wide). */
static void src_error(exr_const_context_t c, exr_result_t code, const char *msg) {
  (void)code;
  exr_src *s = NULL;
  if (exr_get_user_data(c, (void **)&s) == EXR_ERR_SUCCESS && s && !s->msg[0])
    snprintf(s->msg, sizeof s->msg, "%s", msg ? msg : "unknown error");
}

static daybake_status check_part(exr_context_t ctx, int p, const char *path, long long limit, int max_channels,
                                 daybake_error *err) {
  exr_attr_box2i_t dw;
  const exr_attr_chlist_t *ch = NULL;
  exr_storage_t storage;
  if (exr_get_data_window(ctx, p, &dw) != EXR_ERR_SUCCESS || exr_get_channels(ctx, p, &ch) != EXR_ERR_SUCCESS ||
      !ch || exr_get_storage(ctx, p, &storage) != EXR_ERR_SUCCESS)
    return db_fail(err, DAYBAKE_E_FORMAT, "'%s': OpenEXR part %d has no data window, channels or storage type", path, p);
  double w = (double)dw.max.x - dw.min.x + 1, h = (double)dw.max.y - dw.min.y + 1, nch = ch->num_channels;
  double chunk_w = w, chunk_h = 1;
  if (storage == EXR_STORAGE_TILED || storage == EXR_STORAGE_DEEP_TILED) {
    uint32_t tx = 0, ty = 0;
    exr_tile_level_mode_t lm;
    exr_tile_round_mode_t rm;
    if (exr_get_tile_descriptor(ctx, p, &tx, &ty, &lm, &rm) != EXR_ERR_SUCCESS)
      return db_fail(err, DAYBAKE_E_FORMAT, "'%s': OpenEXR part %d is tiled without a tile size", path, p);
    chunk_w = tx, chunk_h = ty;
  } else {
    int32_t lines = 1;
    if (exr_get_scanlines_per_chunk(ctx, p, &lines) != EXR_ERR_SUCCESS || lines < 1) lines = 1;
    chunk_h = lines;
  }
  if (max_channels > 0 && ch->num_channels > max_channels)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "'%s': OpenEXR part %d declares %d channels, more than the %d a frame has at most (it would be "
                   "decoded whole, every channel)", path, p, ch->num_channels, max_channels);
  double image = w * h, chunk = chunk_w * chunk_h * nch;
  if (image > (double)limit)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "'%s': OpenEXR part %d declares %.0f x %.0f samples, more than the image size limit of %lld "
                   "(raise it with --max-image-samples)", path, p, w, h, limit);
  if (chunk > (double)(limit / DB_EXR_CHUNK_FRACTION))
    return db_fail(err, DAYBAKE_E_INVALID,
                   "'%s': OpenEXR part %d declares chunks of %.0f x %.0f samples x %.0f channels = %.0f samples, "
                   "which OpenEXR allocates whole (several times) when the file is opened: more than the chunk "
                   "limit of %lld, 1/%d of the image size limit (raise it with --max-image-samples)",
                   path, p, chunk_w, chunk_h, nch, chunk, limit / DB_EXR_CHUNK_FRACTION, DB_EXR_CHUNK_FRACTION);
  return DAYBAKE_OK;
}

/* A NUL-terminated name at pos, at most 255 characters; its length + 1, or 0 when there is none. */
static int read_name(int fd, int64_t pos, char out[257]) {
  ssize_t n = pread(fd, out, 256, (off_t)pos);
  if (n <= 0) return 0;
  out[n] = 0;
  size_t len = strnlen(out, (size_t)n);
  return len < (size_t)n ? (int)len + 1 : 0;
}

static daybake_status walk_attributes(int fd, int64_t size, const char *path, daybake_error *err) {
  unsigned char v[4];
  if (pread(fd, v, 4, 4) != 4) return db_fail(err, DAYBAKE_E_FORMAT, "'%s': OpenEXR file without a version", path);
  const int multipart = (v[1] & 0x10) != 0;
  int64_t pos = 8;
  for (;;) {
    char name[257], type[257];
    for (;;) {
      int nl = read_name(fd, pos, name);
      if (!nl) return db_fail(err, DAYBAKE_E_FORMAT, "'%s': corrupt OpenEXR header at byte %lld (no attribute name)", path, (long long)pos);
      pos += nl;
      if (nl == 1) break; /* the header's end */
      int tl = read_name(fd, pos, type);
      unsigned char b[4];
      if (!tl || pread(fd, b, 4, (off_t)(pos + tl)) != 4)
        return db_fail(err, DAYBAKE_E_FORMAT, "'%s': corrupt OpenEXR header: attribute '%s' has no type or size", path, name);
      pos += tl + 4;
      int64_t sz = (int64_t)(int32_t)((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24);
      if (sz < 0 || sz > size - pos)
        return db_fail(err, DAYBAKE_E_FORMAT, "'%s': corrupt OpenEXR header: attribute '%s' declares %lld bytes, the file "
                       "has %lld left", path, name, (long long)sz, (long long)(size - pos));
      pos += sz;
    }
    if (!multipart) return DAYBAKE_OK;
    unsigned char next;
    if (pread(fd, &next, 1, (off_t)pos) != 1 || next == 0) return DAYBAKE_OK; /* the list of headers ends */
  }
}

daybake_status db_exr_check_header(const char *path, int fd, long long max_samples, int max_channels,
                                   daybake_error *err) {
  unsigned char magic[4];
  struct stat st;
  if (fd < 0 || fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || pread(fd, magic, 4, 0) != 4 ||
      memcmp(magic, "\x76\x2f\x31\x01", 4) != 0)
    return DAYBAKE_OK; /* not an EXR file (or unreadable: the image reader says why) */
  long long limit = max_samples > 0 ? max_samples : DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
  daybake_status ws = walk_attributes(fd, (int64_t)st.st_size, path, err);
  if (ws != DAYBAKE_OK) return ws;
  exr_src src = {.fd = fd, .size = (int64_t)st.st_size};
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.user_data = &src;
  init.read_fn = src_read;
  init.size_fn = src_size;
  init.error_handler_fn = src_error;
  exr_context_t ctx = NULL;
  exr_result_t r = exr_start_read(&ctx, path, &init);
  if (r != EXR_ERR_SUCCESS) {
    if (ctx) exr_finish(&ctx);
    return db_fail(err, DAYBAKE_E_FORMAT, "'%s': not a readable OpenEXR header: %s", path,
                   src.msg[0] ? src.msg : exr_get_default_error_message(r));
  }
  int parts = 0;
  daybake_status s = DAYBAKE_OK;
  if (exr_get_count(ctx, &parts) != EXR_ERR_SUCCESS || parts < 1)
    s = db_fail(err, DAYBAKE_E_FORMAT, "'%s': OpenEXR file without parts", path);
  for (int p = 0; s == DAYBAKE_OK && p < parts; p++) s = check_part(ctx, p, path, limit, max_channels, err);
  exr_finish(&ctx);
  return s;
}
