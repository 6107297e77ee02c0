/* A structural pre-check of PNG files before OpenImageIO opens them: libpng (Debian 12's build,
 * through OIIO 2.4, which sets no chunk limit) allocates and clears each chunk's declared length
 * before reading it, so a 300-byte file whose tEXt chunk claims 2 GiB costs 2 GiB. Neither
 * library exposes that limit to daybake, so the chunk lengths (PNG spec, section 5.3: 4-byte
 * big-endian length, type, data, CRC) are checked against the file's size here.
 * Then the file is decoded once through libpng itself, row by row into one row, with an error
 * handler of daybake's own: OIIO 2.4 creates its libpng reader without one, so libpng's default
 * handler prints "libpng error: ..." to stderr for a corrupt file before OIIO reports it (and a
 * truncated file reads as zeros without an error). Any libpng error is found here first and
 * returned in daybake_error. A heightmap read by OIIO's rules is then taken from this pass
 * (db_png_read_first_channel) instead of decoding it again through OIIO: the same transforms as
 * OIIO 2.4's PNG reader (png_pvt.h read_info: png_set_expand, 16-bit samples in host order, alpha
 * kept unassociated as daybake asks for), so the same samples. */
#define _POSIX_C_SOURCE 200809L /* fdopen, fseeko under -std=c11 */
#include <errno.h>
#include <fcntl.h>
#include <png.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/internal.h"

typedef struct png_msg { char text[256]; } png_msg;

static void on_png_error(png_structp png, png_const_charp msg) {
  png_msg *m = png_get_error_ptr(png);
  snprintf(m->text, sizeof m->text, "%s", msg ? msg : "unknown libpng error");
  png_longjmp(png, 1);
}

/* Warnings (an sRGB profile libpng knows to be wrong, say) do not stop OIIO's reader either. */
static void on_png_warning(png_structp png, png_const_charp msg) {
  (void)png;
  (void)msg;
}

/* Channel 0 of each decoded row into out->data (when out is not NULL): bytes (1 or 2) per sample. */
static void keep_channel0(const unsigned char *row, png_uint_32 w, int channels, int bytes, unsigned char *dst) {
  const size_t step = (size_t)channels * (size_t)bytes;
  if (bytes == 1)
    for (png_uint_32 i = 0; i < w; i++) dst[i] = row[i * step];
  else
    for (png_uint_32 i = 0; i < w; i++) {
      uint16_t v = (uint16_t)(row[i * step] << 8 | row[i * step + 1]); /* PNG stores big-endian */
      memcpy(dst + 2 * (size_t)i, &v, 2);
    }
}

static daybake_status decode_pass(FILE *f, const char *path, long long max_samples, db_png_image *out,
                                  daybake_error *err) {
  png_msg m = {{0}};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &m, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : NULL;
  if (!info) {
    png_destroy_read_struct(&png, NULL, NULL);
    return db_fail(err, DAYBAKE_E_NOMEM, "%s: cannot allocate a PNG reader", path);
  }
  unsigned char *volatile row = NULL, *volatile data = NULL;
  volatile int too_large = 0, nomem = 0;
  volatile png_uint_32 w = 0, h = 0;
  if (setjmp(png_jmpbuf(png))) {
    free(row);
    free(data);
    png_destroy_read_struct(&png, &info, NULL);
    if (nomem) return db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory for %s", path, m.text);
    if (too_large)
      return db_fail(err, DAYBAKE_E_INVALID, "%s: declares %lu x %lu samples, more than the image size limit of %lld "
                     "(raise it with --max-image-samples)", path, (unsigned long)w, (unsigned long)h, max_samples);
    return db_fail(err, DAYBAKE_E_FORMAT, "%s: corrupt PNG: %s", path, m.text);
  }
  png_init_io(png, f);
  png_set_user_limits(png, 0x7fffffffu, 0x7fffffffu);
  png_read_info(png, info);
  w = png_get_image_width(png, info);
  h = png_get_image_height(png, info);
  if ((double)w * (double)h > (double)max_samples) {
    too_large = 1;
    png_longjmp(png, 1);
  }
  if (out) png_set_expand(png); /* 1-, 2-, 4-bit grey to 8 bits, palette to RGB, tRNS to alpha (as OIIO) */
  int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const size_t rowbytes = png_get_rowbytes(png, info);
  const int channels = png_get_channels(png, info), bytes = png_get_bit_depth(png, info) == 16 ? 2 : 1;
  /* An interlaced image's passes each fill part of every row: all rows are kept until the last. */
  const size_t rows_kept = out && passes > 1 ? h : 1;
  if (rowbytes > (SIZE_MAX - 1) / rows_kept || !(row = malloc(rowbytes * rows_kept + 1)) ||
      (out && !(data = malloc((size_t)w * (size_t)h * (size_t)bytes)))) {
    nomem = 1;
    snprintf(m.text, sizeof m.text, "%s", !row ? (rows_kept > 1 ? "the interlaced image" : "one row") : "the samples");
    png_longjmp(png, 1);
  }
  for (int pass = 0; pass < passes; pass++)
    for (png_uint_32 y = 0; y < h; y++) {
      unsigned char *r = row + (rows_kept > 1 ? (size_t)y * rowbytes : 0);
      png_read_row(png, r, NULL);
      if (out && pass == passes - 1) keep_channel0(r, w, channels, bytes, data + (size_t)y * w * (size_t)bytes);
    }
  png_read_end(png, NULL);
  free(row);
  png_destroy_read_struct(&png, &info, NULL);
  if (out) {
    out->width = (int)w;
    out->height = (int)h;
    out->channels = channels;
    out->bytes = bytes;
    out->data = data;
  }
  return DAYBAKE_OK;
}

static daybake_status png_pass(const char *path, long long max_samples, db_png_image *out, daybake_error *err) {
  if (max_samples <= 0) max_samples = DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
  /* O_NONBLOCK, and fstat before anything is read: opening a FIFO for reading would wait for a
   * writer, and reading a device need not end (as src/sun/tzif.c) */
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return DAYBAKE_OK; /* the image reader reports why it cannot open it */
  struct stat st;
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd);
    return DAYBAKE_OK; /* not a regular file: the image reader refuses it (db_open_regular) */
  }
  int fl = fcntl(fd, F_GETFL);
  if (fl >= 0) fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
  FILE *f = fdopen(fd, "rb");
  if (!f) {
    close(fd);
    return DAYBAKE_OK;
  }
  unsigned char b[8];
  daybake_status s = DAYBAKE_OK;
  if (fread(b, 1, 8, f) != 8 || memcmp(b, "\x89PNG\r\n\x1a\n", 8) != 0) {
    fclose(f);
    return DAYBAKE_OK; /* not a PNG file: nothing to check here */
  }
  uint64_t size = (uint64_t)st.st_size, pos = 8;
  while (pos + 12 <= size) {
    if (fread(b, 1, 8, f) != 8) break;
    uint64_t len = (uint64_t)b[0] << 24 | (uint64_t)b[1] << 16 | (uint64_t)b[2] << 8 | b[3];
    char type[5];
    for (int i = 0; i < 4; i++) type[i] = (b[4 + i] >= 0x20 && b[4 + i] < 0x7f) ? (char)b[4 + i] : '?';
    type[4] = 0;
    if (len > size - pos - 12) {
      s = db_fail(err, DAYBAKE_E_FORMAT, "%s: corrupt PNG: chunk '%s' at byte %llu declares %llu bytes, the file "
                  "has %llu left", path, type, (unsigned long long)pos, (unsigned long long)len,
                  (unsigned long long)(size - pos - 12));
      break;
    }
    if (!memcmp(b + 4, "IEND", 4)) break;
    pos += 12 + len;
    if (fseeko(f, (off_t)pos, SEEK_SET) != 0) break;
  }
  if (s == DAYBAKE_OK && fseeko(f, 0, SEEK_SET) == 0) s = decode_pass(f, path, max_samples, out, err);
  fclose(f);
  return s;
}

daybake_status db_png_check(const char *path, long long max_samples, daybake_error *err) {
  return png_pass(path, max_samples, NULL, err);
}

daybake_status db_png_read_first_channel(const char *path, long long max_samples, db_png_image *out,
                                         daybake_error *err) {
  memset(out, 0, sizeof *out);
  return png_pass(path, max_samples, out, err);
}
