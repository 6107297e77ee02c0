/* A structural pre-check of PNG files before OpenImageIO opens them: libpng (Debian 12's build,
 * through OIIO 2.4, which sets no chunk limit) allocates and clears each chunk's declared length
 * before reading it, so a 300-byte file whose tEXt chunk claims 2 GiB costs 2 GiB. Neither
 * library exposes that limit to daybake, so the chunk lengths (PNG spec, section 5.3: 4-byte
 * big-endian length, type, data, CRC) are checked against the file's size here. */
#define _POSIX_C_SOURCE 200809L /* fileno, fseeko under -std=c11 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "core/internal.h"

daybake_status db_png_check_chunks(const char *path, daybake_error *err) {
  FILE *f = fopen(path, "rb");
  if (!f) return DAYBAKE_OK; /* the image reader reports why it cannot open it */
  struct stat st;
  unsigned char b[8];
  daybake_status s = DAYBAKE_OK;
  if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode) || fread(b, 1, 8, f) != 8 ||
      memcmp(b, "\x89PNG\r\n\x1a\n", 8) != 0) {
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
  fclose(f);
  return s;
}
