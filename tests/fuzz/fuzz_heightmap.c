/* libFuzzer target: the heightmap loader (OpenImageIO through src/terrain). The loader reads
 * files only, so each input is written to a private temporary file whose extension follows the
 * input's magic bytes (PNG, TIFF, EXR; PNG otherwise), as a user's file would be named. */
#define _DEFAULT_SOURCE 1 /* mkstemps */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "daybake/daybake.h"

/* OpenImageIO's PNG reader leaks a string on some truncated text chunks (as in
 * tests/terrain/test_values.c); the full unwind lets the suppression see its frame. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:PngReadCallback\n"; }
const char *__asan_default_options(void);
const char *__asan_default_options(void) { return "fast_unwind_on_malloc=0"; }

static const char *suffix_for(const uint8_t *d, size_t n) {
  if (n >= 4 && (!memcmp(d, "II*\0", 4) || !memcmp(d, "MM\0*", 4))) return ".tif";
  if (n >= 4 && !memcmp(d, "\x76\x2f\x31\x01", 4)) return ".exr";
  return ".png";
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *suffix = suffix_for(data, size);
  char path[64];
  const char *tmp = getenv("TMPDIR");
  snprintf(path, sizeof path, "%.40s/daybake-fuzz-XXXXXX%s", tmp && *tmp && strlen(tmp) < 40 ? tmp : "/tmp", suffix);
  int fd = mkstemps(path, (int)strlen(suffix));
  if (fd < 0) abort();
  if (write(fd, data, size) != (ssize_t)size) abort();
  close(fd);
  daybake_terrain_options opt;
  daybake_terrain_options_default(&opt);
  opt.cell_size = 30.0;
  /* A few hundred bytes of TIFF declaring up to the default limit (16384^2 samples) in strips of
   * Deflate, LZW, PackBits, ZSTD or LZMA, or uncompressed, are now refused before decoding by the
   * block check (src/core/tiff_check.c: no block may declare more than its codec can expand to).
   * The codecs it cannot bound (JPEG, LERC, WebP, JPEG XL, CCITT, ...) can still store constant
   * blocks of any size in a few bytes, which a sanitized build decodes and converts for longer
   * than libFuzzer's 30 s per input: the fuzzer is after parsing faults, so it still runs at 4 M
   * samples; the default limit's own refusals are tested by tests/cli/hostile_inputs.sh and
   * tests/cli/tiff_blocks.sh. */
  opt.max_samples = 1LL << 22;
  daybake_heightmap hm;
  daybake_error err = {0};
  if (daybake_heightmap_load(path, &opt, &hm, &err) == DAYBAKE_OK) daybake_heightmap_free(&hm);
  unlink(path);
  return 0;
}
