/* Status names and the error record: the one place messages are formatted, so the library can
 * report the key or file at fault without ever printing. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "core/internal.h"

const char *daybake_status_name(daybake_status status) {
  switch (status) {
  case DAYBAKE_OK: return "ok";
  case DAYBAKE_E_INVALID: return "invalid";
  case DAYBAKE_E_IO: return "io";
  case DAYBAKE_E_FORMAT: return "format";
  case DAYBAKE_E_NOMEM: return "out of memory";
  case DAYBAKE_E_UNSUPPORTED: return "unsupported";
  case DAYBAKE_E_INTERRUPTED: return "interrupted";
  case DAYBAKE_E_MISMATCH: return "mismatch";
  case DAYBAKE_E_INTERNAL: return "internal";
  }
  return "unknown";
}

const char *daybake_version(void) { return DAYBAKE_VERSION_STRING; }

daybake_status db_fail(daybake_error *err, daybake_status status, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
    err->status = status;
  }
  return status;
}

daybake_status db_fail_prefix(daybake_error *err, daybake_status status, const char *fmt, ...) {
  if (!err) return status;
  char prefix[512], old[DAYBAKE_ERROR_MESSAGE_MAX];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(prefix, sizeof prefix, fmt, ap);
  va_end(ap);
  memcpy(old, err->message, sizeof old);
  old[sizeof old - 1] = 0;
  size_t n = strlen(prefix);
  if (n >= sizeof err->message) n = sizeof err->message - 1;
  memcpy(err->message, prefix, n);
  size_t room = sizeof err->message - 1 - n;
  size_t m = strlen(old);
  if (m > room) m = room;
  memcpy(err->message + n, old, m);
  err->message[n + m] = 0;
  err->status = status;
  return status;
}

void db_error_clear(daybake_error *err) {
  if (err) { err->status = DAYBAKE_OK; err->message[0] = 0; }
}
