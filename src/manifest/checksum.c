/* Frame checksums: XXH3-128 of decoded pixel data in the stored type, little-endian, so the
 * manifest and `daybake verify` agree whatever the container, compression or host. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <xxhash.h>

#include "core/internal.h"
#include "encode/oiio_image.h"
#include "manifest/checksum.h"

static void hash_hex(XXH128_hash_t h, char hex[33]) {
  XXH128_canonical_t c;
  XXH128_canonicalFromHash(&c, h); /* big-endian digest bytes: high 64 bits first */
  static const char digits[] = "0123456789abcdef";
  for (int i = 0; i < 16; i++) {
    hex[2 * i] = digits[c.digest[i] >> 4];
    hex[2 * i + 1] = digits[c.digest[i] & 15];
  }
  hex[32] = 0;
}

void daybake_checksum(const void *data, size_t size, char hex[33]) {
  hash_hex(XXH3_128bits(data, size), hex);
}

static int host_is_little_endian(void) {
  const uint16_t one = 1;
  unsigned char b;
  memcpy(&b, &one, 1);
  return b == 1;
}

/* Feeds elements in little-endian order; on a big-endian host they are swapped through a small
 * block so memory use stays constant. */
static void hash_update_le(XXH3_state_t *st, const void *data, size_t count, size_t elem) {
  if (elem == 1 || host_is_little_endian()) {
    XXH3_128bits_update(st, data, count * elem);
    return;
  }
  unsigned char block[4096];
  const unsigned char *p = data;
  size_t per = sizeof block / elem;
  while (count) {
    size_t n = count < per ? count : per;
    for (size_t i = 0; i < n; i++)
      for (size_t k = 0; k < elem; k++) block[i * elem + k] = p[i * elem + (elem - 1 - k)];
    XXH3_128bits_update(st, block, n * elem);
    p += n * elem;
    count -= n;
  }
}

void db_checksum_pixels(const void *data, size_t count, size_t elem_size, char hex[33]) {
  XXH3_state_t *st = XXH3_createState();
  if (!st) { hex[0] = 0; return; }
  XXH3_128bits_reset(st);
  hash_update_le(st, data, count, elem_size);
  hash_hex(XXH3_128bits_digest(st), hex);
  XXH3_freeState(st);
}

struct db_checksum_stream { XXH3_state_t *st; };

db_checksum_stream *db_checksum_stream_new(void) {
  db_checksum_stream *cs = malloc(sizeof *cs);
  if (!cs) return NULL;
  if (!(cs->st = XXH3_createState())) { free(cs); return NULL; }
  XXH3_128bits_reset(cs->st);
  return cs;
}

void db_checksum_stream_add(db_checksum_stream *cs, const void *data, size_t count, size_t elem_size) {
  hash_update_le(cs->st, data, count, elem_size);
}

void db_checksum_stream_end(db_checksum_stream *cs, char hex[33]) {
  hash_hex(XXH3_128bits_digest(cs->st), hex);
  db_checksum_stream_free(cs);
}

void db_checksum_stream_free(db_checksum_stream *cs) {
  if (!cs) return;
  XXH3_freeState(cs->st);
  free(cs);
}

typedef struct file_hash { XXH3_state_t *st; } file_hash;

static int hash_rows(void *ctx, int subimage, const db_image *im, int y0, int rows) {
  (void)subimage;
  (void)y0;
  file_hash *fh = ctx;
  size_t count = (size_t)im->width * (size_t)rows * (size_t)im->channels;
  hash_update_le(fh->st, im->pixels, count, db_pixel_type_size(im->type));
  return 0;
}

/* Subimages are hashed one after the other as one stream, so a single-image file's checksum is
 * that of its only image. */
daybake_status db_checksum_image_file(const char *path, int nofollow, long long max_samples, char hex[33],
                                      daybake_error *err) {
  hex[0] = 0;
  int fd = -1;
  daybake_status s = db_open_regular(path, nofollow, 0, &fd, NULL, err);
  if (s != DAYBAKE_OK) return s;
  if ((s = db_png_check(path, max_samples, err)) != DAYBAKE_OK) { close(fd); return s; }
  if ((s = db_exr_check_header(path, fd, max_samples, DB_FRAME_MAX_CHANNELS, err)) != DAYBAKE_OK) { close(fd); return s; }
  file_hash fh;
  fh.st = XXH3_createState();
  if (!fh.st) { close(fd); return db_fail(err, DAYBAKE_E_NOMEM, "%s: cannot allocate the hash state", path); }
  XXH3_128bits_reset(fh.st);
  s = db_image_read_rows_fd(path, fd, max_samples, hash_rows, &fh, err); /* a band in memory, not the frame */
  close(fd);
  if (s == DAYBAKE_OK) hash_hex(XXH3_128bits_digest(fh.st), hex);
  XXH3_freeState(fh.st);
  return s;
}

daybake_status daybake_checksum_image_file(const char *path, char hex[33], daybake_error *err) {
  return db_checksum_image_file(path, 0, 0, hex, err);
}
