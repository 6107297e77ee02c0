/* Checked allocation, folder creation and a string buffer: the small
 * system-level pieces every stage needs, each reporting failures as daybake_error. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/internal.h"

char *db_strdup(const char *s, daybake_error *err) {
  size_t n = strlen(s) + 1;
  char *p = db_alloc(n, 1, err);
  if (p) memcpy(p, s, n);
  return p;
}

void *db_alloc(size_t count, size_t size, daybake_error *err) {
  if (size && count > SIZE_MAX / size) {
    db_fail(err, DAYBAKE_E_NOMEM, "allocation of %zu x %zu bytes overflows", count, size);
    return NULL;
  }
  size_t bytes = count * size;
  void *p = malloc(bytes ? bytes : 1);
  if (!p) db_fail(err, DAYBAKE_E_NOMEM, "cannot allocate %.1f MiB", (double)count * size / 1048576.0);
  return p;
}

void *db_calloc(size_t count, size_t size, daybake_error *err) {
  if (size && count > SIZE_MAX / size) {
    db_fail(err, DAYBAKE_E_NOMEM, "allocation of %zu x %zu bytes overflows", count, size);
    return NULL;
  }
  void *p = calloc(count ? count : 1, size ? size : 1);
  if (!p) db_fail(err, DAYBAKE_E_NOMEM, "cannot allocate %.1f MiB", (double)count * size / 1048576.0);
  return p;
}

double db_wrap360(double deg) {
  double r = fmod(deg, 360.0);
  if (r < 0) r += 360.0;
  if (r >= 360.0) r = 0.0; /* fmod of a tiny negative can round up to 360 */
  return r;
}

int db_has_ext(const char *path, const char *ext) {
  size_t n = strlen(path), m = strlen(ext);
  return n > m && strcasecmp(path + n - m, ext) == 0;
}

int db_has_dotdot(const char *path) {
  for (const char *p = path; (p = strstr(p, "..")) != NULL; p += 2)
    if ((p == path || p[-1] == '/') && (p[2] == 0 || p[2] == '/')) return 1;
  return 0;
}

daybake_status db_mkdir_p(const char *path, daybake_error *err) {
  char buf[4096];
  size_t n = strlen(path);
  if (n == 0) return DAYBAKE_OK;
  if (n >= sizeof buf) return db_fail(err, DAYBAKE_E_INVALID, "%s: path too long", path);
  memcpy(buf, path, n + 1);
  for (size_t i = 1; i <= n; i++) {
    if (buf[i] == '/' || buf[i] == 0) {
      char c = buf[i];
      buf[i] = 0;
      if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        return db_fail(err, DAYBAKE_E_IO, "%s: cannot create folder: %s", buf, strerror(errno));
      struct stat st;
      if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode))
        return db_fail(err, DAYBAKE_E_IO, "%s: exists and is not a folder", buf);
      buf[i] = c;
    }
  }
  return DAYBAKE_OK;
}

daybake_status db_mkdir_parents(const char *path, daybake_error *err) {
  const char *slash = strrchr(path, '/');
  if (!slash || slash == path) return DAYBAKE_OK;
  char buf[4096];
  size_t n = (size_t)(slash - path);
  if (n >= sizeof buf) return db_fail(err, DAYBAKE_E_INVALID, "%s: path too long", path);
  memcpy(buf, path, n);
  buf[n] = 0;
  return db_mkdir_p(buf, err);
}

static void buf_reserve(db_buf *b, size_t extra) {
  if (b->failed) return;
  if (b->len + extra + 1 <= b->cap) return;
  size_t cap = b->cap ? b->cap : 256;
  while (cap < b->len + extra + 1) cap *= 2;
  char *p = realloc(b->data, cap);
  if (!p) { b->failed = 1; return; }
  b->data = p;
  b->cap = cap;
}

void db_buf_printf(db_buf *b, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  va_list ap2;
  va_copy(ap2, ap);
  int n = vsnprintf(NULL, 0, fmt, ap);
  va_end(ap);
  if (n < 0) { b->failed = 1; va_end(ap2); return; }
  buf_reserve(b, (size_t)n);
  if (!b->failed) {
    vsnprintf(b->data + b->len, (size_t)n + 1, fmt, ap2);
    b->len += (size_t)n;
  }
  va_end(ap2);
}

void db_buf_puts(db_buf *b, const char *s) {
  size_t n = strlen(s);
  buf_reserve(b, n);
  if (b->failed) return;
  memcpy(b->data + b->len, s, n + 1);
  b->len += n;
}

/* Length of the well-formed UTF-8 sequence at p (RFC 3629: no overlongs, surrogates or values
 * past U+10FFFF), 0 when it is not one. */
static int utf8_length(const unsigned char *p) {
  if (p[0] < 0x80) return 1;
  int n = p[0] >= 0xF0 ? 4 : p[0] >= 0xE0 ? 3 : p[0] >= 0xC2 ? 2 : 0;
  if (n == 0 || p[0] > 0xF4) return 0;
  for (int i = 1; i < n; i++)
    if ((p[i] & 0xC0) != 0x80) return 0;
  if (n == 3 && ((p[0] == 0xE0 && p[1] < 0xA0) || (p[0] == 0xED && p[1] >= 0xA0))) return 0;
  if (n == 4 && ((p[0] == 0xF0 && p[1] < 0x90) || (p[0] == 0xF4 && p[1] >= 0x90))) return 0;
  return n;
}

int db_utf8_valid(const char *s) {
  for (const unsigned char *p = (const unsigned char *)s; *p;) {
    int n = utf8_length(p);
    if (!n) return 0;
    p += n;
  }
  return 1;
}

/* JSON text must be UTF-8 (RFC 8259): a byte that does not start a well-formed sequence (a
 * Latin-1 file name, a stray byte in a preset) becomes U+FFFD, so the document stays valid. */
void db_buf_json_string(db_buf *b, const char *s) {
  db_buf_puts(b, "\"");
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    if (*p >= 0x80) {
      int n = utf8_length(p);
      if (n == 0) { db_buf_puts(b, "\\ufffd"); continue; }
      db_buf_printf(b, "%.*s", n, (const char *)p);
      p += n - 1;
      continue;
    }
    switch (*p) {
    case '"': db_buf_puts(b, "\\\""); break;
    case '\\': db_buf_puts(b, "\\\\"); break;
    case '\n': db_buf_puts(b, "\\n"); break;
    case '\r': db_buf_puts(b, "\\r"); break;
    case '\t': db_buf_puts(b, "\\t"); break;
    default:
      if (*p < 0x20) db_buf_printf(b, "\\u%04x", *p);
      else { char c[2] = {(char)*p, 0}; db_buf_puts(b, c); }
    }
  }
  db_buf_puts(b, "\"");
}

void db_buf_free(db_buf *b) {
  free(b->data);
  b->data = NULL;
  b->len = b->cap = 0;
  b->failed = 0;
}

int db_parse_decimal(const char *s, double *out) {
  const char *p = s;
  if (*p == '+' || *p == '-') p++;
  int digits = 0;
  while (*p >= '0' && *p <= '9') { p++; digits++; }
  if (*p == '.') {
    p++;
    while (*p >= '0' && *p <= '9') { p++; digits++; }
  }
  if (!digits) return -1;
  if (*p == 'e' || *p == 'E') {
    p++;
    if (*p == '+' || *p == '-') p++;
    if (!(*p >= '0' && *p <= '9')) return -1;
    while (*p >= '0' && *p <= '9') p++;
  }
  if (*p) return -1;
  errno = 0;
  double d = strtod(s, NULL);
  if (errno == ERANGE && fabs(d) > 1.0) return -1; /* overflow; underflow to ~0 is fine */
  if (!isfinite(d)) return -1;
  *out = d;
  return 0;
}

int daybake_parse_decimal(const char *text, double *out) { return text && out ? db_parse_decimal(text, out) : -1; }

void db_notice(void (*notice)(void *user, const char *text), void *user, const char *fmt, ...) {
  if (!notice) return;
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  notice(user, buf);
}
