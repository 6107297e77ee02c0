/* The shared overview of a tiled bake (README "Tiled bakes"): `daybake plan` makes the whole map's
 * overview once and keeps it as DIR/overview.bin, so that each part reads only its window instead
 * of the whole map again. The file is ours: a fixed little-endian header, the identity text of the
 * map it was made from (terrain_source_identity), the block maxima and minima, and an XXH3-64 of
 * everything before it. Every size is checked against its bound before anything is allocated. */
#define _POSIX_C_SOURCE 200809L /* strnlen */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <xxhash.h>

#include "core/internal.h"
#include "daybake/error.h"
#include "scene/tile.h"

#define MAGIC "DAYBAKE-OVERVIEW"       /* 16 bytes, no terminator in the file */
#define VERSION 1u
#define HEADER_BYTES 176             /* fields up to byte 168, then zeros */
#define MAX_IDENTITY 65536u
#define MAX_BLOCKS (1u << 20)          /* as terrain/window.c: 8 MiB of maxima and minima at most */

daybake_status tile_overview_identity(const terrain_source *src, char **out, daybake_error *err) {
  *out = NULL;
  db_buf b = {0};
  db_buf_printf(&b, "daybake-overview %u\ndaybake %s\n", VERSION, daybake_version());
  daybake_status s = terrain_source_identity(src, &b, err);
  if (s == DAYBAKE_OK && (b.failed || b.len > MAX_IDENTITY))
    s = db_fail(err, DAYBAKE_E_NOMEM, "overview: the map's identity is too long (%zu bytes)", b.len);
  if (s != DAYBAKE_OK) { db_buf_free(&b); return s; }
  *out = b.data;
  return DAYBAKE_OK;
}

static void put32(unsigned char *p, uint32_t v) { for (int i = 0; i < 4; i++) p[i] = (unsigned char)(v >> (8 * i)); }
static void put64(unsigned char *p, uint64_t v) { for (int i = 0; i < 8; i++) p[i] = (unsigned char)(v >> (8 * i)); }
static uint32_t get32(const unsigned char *p) { uint32_t v = 0; for (int i = 3; i >= 0; i--) v = v << 8 | p[i]; return v; }
static uint64_t get64(const unsigned char *p) { uint64_t v = 0; for (int i = 7; i >= 0; i--) v = v << 8 | p[i]; return v; }
static void putf(unsigned char *p, float f) { uint32_t v; memcpy(&v, &f, 4); put32(p, v); }
static void putd(unsigned char *p, double d) { uint64_t v; memcpy(&v, &d, 8); put64(p, v); }
static float getf(const unsigned char *p) { uint32_t v = get32(p); float f; memcpy(&f, &v, 4); return f; }
static double getd(const unsigned char *p) { uint64_t v = get64(p); double d; memcpy(&d, &v, 8); return d; }

daybake_status tile_overview_save(const char *path, const terrain_overview *ov, const char *identity,
                                  daybake_error *err) {
  size_t L = strlen(identity), nb = (size_t)ov->nbx * (size_t)ov->nbz;
  size_t size = HEADER_BYTES + L + nb * 8 + 8;
  unsigned char *b = db_calloc(size, 1, err);
  if (!b) return db_fail_prefix(err, DAYBAKE_E_NOMEM, "%s: ", path);
  memcpy(b, MAGIC, 16);
  put32(b + 16, VERSION);
  put32(b + 20, (uint32_t)L);
  put32(b + 24, (uint32_t)ov->width);
  put32(b + 28, (uint32_t)ov->height);
  put32(b + 32, (uint32_t)ov->block);
  put32(b + 36, (uint32_t)ov->nbx);
  put32(b + 40, (uint32_t)ov->nbz);
  putd(b + 48, ov->dx);
  putd(b + 56, ov->dy);
  putd(b + 64, ov->base);
  putd(b + 72, ov->raw_lo);
  putd(b + 80, ov->raw_span);
  putf(b + 88, ov->hmax);
  put64(b + 96, (uint64_t)ov->missing);
  memcpy(b + 104, ov->reader, strnlen(ov->reader, sizeof ov->reader - 1));
  memcpy(b + HEADER_BYTES, identity, L);
  unsigned char *p = b + HEADER_BYTES + L;
  for (size_t k = 0; k < nb; k++) putf(p + 4 * k, ov->bmax[k]);
  for (size_t k = 0; k < nb; k++) putf(p + 4 * (nb + k), ov->bmin[k]);
  put64(b + size - 8, (uint64_t)XXH3_64bits(b, size - 8));
  daybake_status s = db_write_file_atomic(path, b, size, err);
  free(b);
  return s;
}

/* The first line where two identities differ, for the message. */
static void first_difference(const char *a, const char *b, char *was, char *now, size_t size) {
  while (*a && *b) {
    size_t la = strcspn(a, "\n"), lb = strcspn(b, "\n");
    if (la != lb || memcmp(a, b, la) != 0) break;
    a += la + (a[la] == '\n');
    b += lb + (b[lb] == '\n');
  }
  snprintf(was, size, "%.*s", (int)strcspn(a, "\n"), *a ? a : "(nothing)");
  snprintf(now, size, "%.*s", (int)strcspn(b, "\n"), *b ? b : "(nothing)");
}

daybake_status tile_overview_load(const char *path, const char *identity, terrain_overview *ov, daybake_error *err) {
  memset(ov, 0, sizeof *ov);
  const long long most = HEADER_BYTES + MAX_IDENTITY + 8LL * MAX_BLOCKS + 8;
  int fd;
  long long size;
  daybake_status s = db_open_regular(path, 0, most, &fd, &size, err);
  if (s != DAYBAKE_OK) return db_fail_prefix(err, s, "--overview %s: ", path);
  unsigned char *b = size >= HEADER_BYTES + 8 ? db_alloc((size_t)size, 1, err) : NULL;
  size_t got = 0;
  while (b && got < (size_t)size) {
    ssize_t n = read(fd, b + got, (size_t)size - got);
    if (n <= 0) break;
    got += (size_t)n;
  }
  close(fd);
  const char *bad = NULL;
  if (size < HEADER_BYTES + 8) bad = "too short for an overview";
  else if (!b) { free(b); return db_fail_prefix(err, DAYBAKE_E_NOMEM, "--overview %s: ", path); }
  else if (got != (size_t)size) bad = "could not be read whole";
  else if (memcmp(b, MAGIC, 16) != 0) bad = "not a daybake overview (no DAYBAKE-OVERVIEW header)";
  else if (get32(b + 16) != VERSION) bad = "an overview of another format version";
  uint32_t L = bad ? 0 : get32(b + 20);
  int W = 0, H = 0, B = 0, nbx = 0, nbz = 0;
  if (!bad) {
    W = (int)get32(b + 24); H = (int)get32(b + 28); B = (int)get32(b + 32);
    nbx = (int)get32(b + 36); nbz = (int)get32(b + 40);
    if (L > MAX_IDENTITY) bad = "its identity is longer than 64 KiB";
    else if (W < 1 || H < 1 || B < 1 || nbx < 1 || nbz < 1 || (long long)nbx * nbz > MAX_BLOCKS ||
             nbx != ((long long)W + B - 1) / B || nbz != ((long long)H + B - 1) / B)
      bad = "its map and block sizes do not agree";
    else if ((long long)size != HEADER_BYTES + (long long)L + 8LL * nbx * nbz + 8) bad = "its size is not what its header says";
    else if (get64(b + size - 8) != (uint64_t)XXH3_64bits(b, (size_t)size - 8)) bad = "damaged (its checksum differs)";
  }
  if (bad) {
    free(b);
    return db_fail(err, DAYBAKE_E_FORMAT, "--overview %s: %s; make the plan again (daybake plan) or bake without --overview",
                   path, bad);
  }
  if (strlen(identity) != L || memcmp(b + HEADER_BYTES, identity, L) != 0) {
    char *stored = db_alloc((size_t)L + 1, 1, err), was[512], now[512];
    if (stored) {
      memcpy(stored, b + HEADER_BYTES, L);
      stored[L] = 0;
      first_difference(stored, identity, was, now, sizeof was);
    } else {
      snprintf(was, sizeof was, "?");
      snprintf(now, sizeof now, "?");
    }
    free(stored);
    free(b);
    return db_fail(err, DAYBAKE_E_MISMATCH,
                   "--overview %s: made for another map or terrain settings (it says '%s', the map now '%s'); make "
                   "the plan again (daybake plan) or bake without --overview", path, was, now);
  }
  size_t nb = (size_t)nbx * (size_t)nbz;
  ov->bmax = db_alloc(nb, sizeof(float), err);
  ov->bmin = db_alloc(nb, sizeof(float), err);
  if (!ov->bmax || !ov->bmin) {
    free(b);
    terrain_overview_free(ov);
    return db_fail_prefix(err, DAYBAKE_E_NOMEM, "--overview %s: ", path);
  }
  ov->width = W; ov->height = H; ov->block = B; ov->nbx = nbx; ov->nbz = nbz;
  ov->dx = getd(b + 48); ov->dy = getd(b + 56); ov->base = getd(b + 64);
  ov->raw_lo = getd(b + 72); ov->raw_span = getd(b + 80);
  ov->hmax = getf(b + 88);
  ov->missing = (size_t)get64(b + 96);
  memcpy(ov->reader, b + 104, sizeof ov->reader - 1);
  ov->reader[sizeof ov->reader - 1] = 0;
  const unsigned char *p = b + HEADER_BYTES + L;
  for (size_t k = 0; k < nb; k++) ov->bmax[k] = getf(p + 4 * k);
  for (size_t k = 0; k < nb; k++) ov->bmin[k] = getf(p + 4 * (nb + k));
  free(b);
  return DAYBAKE_OK;
}

daybake_status tile_overview_copy(const terrain_overview *from, terrain_overview *to, daybake_error *err) {
  *to = *from;
  size_t nb = (size_t)from->nbx * (size_t)from->nbz;
  to->bmax = db_alloc(nb, sizeof(float), err);
  to->bmin = db_alloc(nb, sizeof(float), err);
  if (!to->bmax || !to->bmin) { terrain_overview_free(to); return DAYBAKE_E_NOMEM; }
  memcpy(to->bmax, from->bmax, nb * sizeof(float));
  memcpy(to->bmin, from->bmin, nb * sizeof(float));
  return DAYBAKE_OK;
}
