/* libFuzzer target: daybake's TZif reader (src/sun/tzif.c). The input is parsed as a TZif file;
 * what parses answers offsets from far past to far future. The same bytes, cut at a NUL, are
 * also parsed as a POSIX TZ string and evaluated when they parse. */
#include <stdint.h>
#include <stdlib.h>

#include "sun/tzif.h"
#include "fuzz_common.h"

static const int64_t instants[] = {
  -INT64_C(100000000000000), -INT64_C(5364662400), -INT64_C(2208988800), -1, 0, 1,
  INT64_C(1751371200), INT64_C(2147483647), INT64_C(2147483648), INT64_C(4102444800),
  INT64_C(31556952000000), INT64_C(100000000000000)};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > SUN_TZIF_MAX_BYTES) return 0;
  sun_tzif z;
  volatile int32_t sink = 0;
  if (sun_tzif_parse(data, size, &z) == NULL)
    for (size_t i = 0; i < sizeof instants / sizeof *instants; i++) sink += sun_tzif_offset(&z, instants[i]);
  char *text = fuzz_string(data, size);
  sun_tz_posix p;
  if (sun_tz_posix_parse(text, &p) == NULL)
    for (size_t i = 0; i < sizeof instants / sizeof *instants; i++) sink += sun_tz_posix_offset(&p, instants[i]);
  free(text);
  (void)sink;
  return 0;
}
