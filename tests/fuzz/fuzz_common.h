/* Shared by the libFuzzer harnesses: the input as a NUL-terminated string (inputs with a NUL
 * byte are cut there, as a C string parameter would be). */
#ifndef DAYBAKE_FUZZ_COMMON_H
#define DAYBAKE_FUZZ_COMMON_H

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static char *fuzz_string(const uint8_t *data, size_t size) {
  char *s = malloc(size + 1);
  if (!s) abort();
  memcpy(s, data, size);
  s[size] = 0;
  return s;
}

#endif
