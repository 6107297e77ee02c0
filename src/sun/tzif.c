/* Reader of the tz database's TZif files (RFC 8536, versions 1 to 4: the 64-bit data block of
 * version 2+, transitions, local time types, leap-second records checked and skipped) and of the
 * POSIX TZ string footer that decides instants after the last transition (POSIX.1-2017 section
 * 8.3, with RFC 8536 3.3.1's hours -167..167 for rule times and <+03>-style quoted names).
 * Hand-written because glibc offers no per-zone API that leaves process state alone (its only
 * way to another zone is $TZ + tzset) and no Debian package provides a reentrant TZif reader.
 * Where the RFC leaves a choice, glibc's localtime is followed so that offsets stay what they
 * were: before the first transition the first standard-time type applies, and a TZ rule's
 * changes are computed for the UTC year of the instant (so RFC 8536 3.3.1's all-year DST form
 * "EST5EDT,0/0,J365/25" reads as glibc reads it; no zone of the tz database uses it). */
#define _POSIX_C_SOURCE 200809L /* open, fstat, read under -std=c11 */
#include "sun/tzif.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sun/sun_internal.h"

/* ---- POSIX TZ strings ---- */

/* 1 .. max_digits decimal digits at *p, value <= max. */
static int tz_number(const char **p, int max_digits, int max, int *out) {
  const char *s = *p;
  int v = 0, n = 0;
  while (*s >= '0' && *s <= '9' && n < max_digits) { v = v * 10 + (*s - '0'); s++; n++; }
  if (n == 0 || v > max || (*s >= '0' && *s <= '9')) return -1;
  *p = s;
  *out = v;
  return 0;
}

/* [+-]hh[:mm[:ss]], hh <= max_h; seconds, signed as written. */
static int tz_hms(const char **p, int max_h, int32_t *out) {
  const char *s = *p;
  int sign = 1, h, m = 0, sec = 0;
  if (*s == '+' || *s == '-') sign = *s++ == '-' ? -1 : 1;
  if (tz_number(&s, 3, max_h, &h)) return -1;
  if (*s == ':') {
    s++;
    if (tz_number(&s, 2, 59, &m)) return -1;
    if (*s == ':') { s++; if (tz_number(&s, 2, 59, &sec)) return -1; }
  }
  *p = s;
  *out = sign * (h * 3600 + m * 60 + sec);
  return 0;
}

/* A zone designation: three or more letters, or <...> of letters, digits, '+' and '-'. */
static int tz_name(const char **p) {
  const char *s = *p;
  int n = 0;
  if (*s == '<') {
    s++;
    while ((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') ||
           *s == '+' || *s == '-') { s++; n++; }
    if (*s++ != '>') return -1;
  } else {
    while ((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z')) { s++; n++; }
  }
  if (n < 3) return -1;
  *p = s;
  return 0;
}

static int tz_rule(const char **p, sun_tz_rule *r) {
  const char *s = *p;
  memset(r, 0, sizeof *r);
  if (*s == 'J') {
    s++;
    r->kind = 'J';
    if (tz_number(&s, 3, 365, &r->d) || r->d < 1) return -1;
  } else if (*s == 'M') {
    s++;
    r->kind = 'M';
    if (tz_number(&s, 2, 12, &r->m) || r->m < 1 || *s++ != '.' || tz_number(&s, 1, 5, &r->w) ||
        r->w < 1 || *s++ != '.' || tz_number(&s, 1, 6, &r->d))
      return -1;
  } else {
    r->kind = 'D';
    if (tz_number(&s, 3, 365, &r->d)) return -1;
  }
  r->secs = 2 * 3600; /* POSIX's default 02:00 */
  if (*s == '/') {
    s++;
    if (tz_hms(&s, 167, &r->secs)) return -1;
  }
  *p = s;
  return 0;
}

const char *sun_tz_posix_parse(const char *s, sun_tz_posix *out) {
  sun_tz_posix t;
  memset(&t, 0, sizeof t);
  int32_t west;
  if (tz_name(&s)) return "TZ string: no standard time name of three or more characters";
  if (tz_hms(&s, 24, &west)) return "TZ string: no standard time offset [+-]hh[:mm[:ss]] (hh <= 24)";
  t.std_off = -west; /* POSIX offsets count hours west of Greenwich */
  t.dst_off = t.std_off;
  if (*s) {
    if (tz_name(&s)) return "TZ string: bad daylight saving time name";
    t.has_dst = 1;
    t.dst_off = t.std_off + 3600;
    if (*s && *s != ',') {
      if (tz_hms(&s, 24, &west)) return "TZ string: bad daylight saving time offset";
      t.dst_off = -west;
    }
    /* POSIX leaves a missing rule to the implementation; zic always writes both. */
    if (*s++ != ',' || tz_rule(&s, &t.start) || *s++ != ',' || tz_rule(&s, &t.end))
      return "TZ string: daylight saving time needs two rules ,start[/time],end[/time]";
  }
  if (*s) return "TZ string: unexpected characters after the rules";
  *out = t;
  return NULL;
}

static int64_t tz_floor_div(int64_t a, int64_t b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }

static int tz_leap(int64_t y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

/* UTC instant of a rule's change in a year, its time read in local time of offset `off`. */
static int64_t tz_change(const sun_tz_rule *r, int64_t year, int32_t off) {
  int64_t day;
  if (r->kind == 'J') {
    day = sun_days_from_civil(year, 1, 1) + r->d - 1 + (r->d >= 60 && tz_leap(year));
  } else if (r->kind == 'D') {
    day = sun_days_from_civil(year, 1, 1) + r->d;
  } else {
    int64_t first = sun_days_from_civil(year, r->m, 1);
    int dow = (int)(first + 4 - tz_floor_div(first + 4, 7) * 7); /* 1970-01-01 was a Thursday */
    int dd = r->d - dow, dim = sun_days_in_month(year, r->m);
    if (dd < 0) dd += 7;
    for (int i = 1; i < r->w && dd + 7 < dim; i++) dd += 7;
    day = first + dd;
  }
  return day * 86400 + r->secs - off;
}

#define TZ_T_LIMIT INT64_C(400000000000000) /* well past the callers' 1e14 s */

int32_t sun_tz_posix_offset(const sun_tz_posix *p, int64_t t) {
  if (!p->has_dst) return p->std_off;
  if (t > TZ_T_LIMIT) t = TZ_T_LIMIT;
  if (t < -TZ_T_LIMIT) t = -TZ_T_LIMIT;
  int64_t y;
  int m, d;
  sun_civil_from_days(tz_floor_div(t, 86400), &y, &m, &d);
  int64_t start = tz_change(&p->start, y, p->std_off), end = tz_change(&p->end, y, p->dst_off);
  /* As glibc: both changes of the instant's UTC year; DST spans the new year when it ends
   * earlier in the year than it starts (the southern hemisphere). */
  int dst = start > end ? (t < end || t >= start) : (t >= start && t < end);
  return dst ? p->dst_off : p->std_off;
}

/* ---- TZif ---- */

static uint32_t be32(const unsigned char *p) {
  return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static int64_t be_time(const unsigned char *p, int tsize) {
  if (tsize == 4) return (int32_t)be32(p);
  uint64_t u = (uint64_t)be32(p) << 32 | be32(p + 4);
  return u <= (uint64_t)INT64_MAX ? (int64_t)u : -(int64_t)(~u) - 1;
}

enum { TZ_HEADER = 44 };

typedef struct tz_counts { uint32_t isut, isstd, leap, time, type, chars; } tz_counts;

/* The header at p and the size of its data block, checked against the bytes left. */
static const char *tz_header(const unsigned char *p, size_t avail, int tsize, tz_counts *c, size_t *block) {
  if (avail < TZ_HEADER) return "truncated header";
  if (memcmp(p, "TZif", 4)) return "no TZif magic";
  const unsigned char *n = p + 20;
  c->isut = be32(n);
  c->isstd = be32(n + 4);
  c->leap = be32(n + 8);
  c->time = be32(n + 12);
  c->type = be32(n + 16);
  c->chars = be32(n + 20);
  /* Every count is below the file size before anything is multiplied by it. */
  if (c->isut > avail || c->isstd > avail || c->leap > avail || c->time > avail || c->type > avail ||
      c->chars > avail)
    return "a count in the header exceeds the file size";
  uint64_t len = (uint64_t)c->time * (uint64_t)(tsize + 1) + (uint64_t)c->type * 6 + c->chars +
                 (uint64_t)c->leap * (uint64_t)(tsize + 4) + c->isstd + c->isut;
  if (len > avail - TZ_HEADER) return "truncated data block";
  *block = TZ_HEADER + (size_t)len;
  return NULL;
}

/* The checks RFC 8536 3.2 asks of the block a reader uses. */
static const char *tz_check_block(const unsigned char *p, const tz_counts *c, int tsize, sun_tzif *z) {
  if (c->type == 0 || c->type > 256) return "local time type count is not 1 .. 256";
  if (c->chars == 0) return "no time zone designations";
  if ((c->isut && c->isut != c->type) || (c->isstd && c->isstd != c->type))
    return "standard/wall or UT/local indicator count differs from the type count";
  const unsigned char *q = p + TZ_HEADER;
  z->times = q;
  z->idx = q + (size_t)c->time * (size_t)tsize;
  z->types = z->idx + c->time;
  z->timecnt = c->time;
  z->typecnt = c->type;
  z->tsize = tsize;
  for (uint32_t i = 0; i < c->time; i++) {
    if (i && be_time(z->times + (size_t)i * tsize, tsize) <= be_time(z->times + (size_t)(i - 1) * tsize, tsize))
      return "transition times are not ascending";
    if (z->idx[i] >= c->type) return "transition to a local time type that does not exist";
  }
  z->first_type = -1;
  for (uint32_t i = 0; i < c->type; i++) {
    const unsigned char *t = z->types + (size_t)i * 6;
    int32_t off = (int32_t)be32(t);
    if (off < -89999 || off > 93599) return "UT offset is not within -25 .. +26 hours";
    if (t[4] > 1) return "isdst is not 0 or 1";
    if (t[5] >= c->chars) return "designation index beyond the designations";
    if (z->first_type < 0 && !t[4]) z->first_type = (int)i;
  }
  if (z->first_type < 0) z->first_type = 0;
  const unsigned char *leap = z->types + (size_t)c->type * 6 + c->chars;
  for (uint32_t i = 1; i < c->leap; i++)
    if (be_time(leap + (size_t)i * (tsize + 4), tsize) <= be_time(leap + (size_t)(i - 1) * (tsize + 4), tsize))
      return "leap second records are not ascending";
  const unsigned char *ind = leap + (size_t)c->leap * (tsize + 4);
  for (uint32_t i = 0; i < c->isstd + c->isut; i++)
    if (ind[i] > 1) return "standard/wall or UT/local indicator is not 0 or 1";
  return NULL;
}

const char *sun_tzif_parse(const unsigned char *data, size_t size, sun_tzif *z) {
  memset(z, 0, sizeof *z);
  if (size > SUN_TZIF_MAX_BYTES) return "larger than 1 MiB";
  tz_counts c;
  size_t block;
  const char *why = tz_header(data, size, 4, &c, &block);
  if (why) return why;
  /* Version NUL is 1; any other byte is read as version 2+ (64-bit block and footer), as glibc
   * and tzcode do, so that a file of a later version still reads. */
  if (data[4] == 0) return tz_check_block(data, &c, 4, z);
  const unsigned char *p = data + block;
  size_t avail = size - block;
  if ((why = tz_header(p, avail, 8, &c, &block))) return why;
  if (p[4] == 0) return "version 2+ file whose second header says version 1";
  if ((why = tz_check_block(p, &c, 8, z))) return why;
  p += block;
  avail -= block;
  /* Footer: newline, TZ string (possibly empty), newline. */
  if (avail < 2 || p[0] != '\n') return "no footer after the version 2+ data";
  const unsigned char *nl = memchr(p + 1, '\n', avail - 1);
  if (!nl) return "footer without its closing newline";
  size_t len = (size_t)(nl - (p + 1));
  char tz[256];
  if (len >= sizeof tz) return "footer TZ string longer than 255 characters";
  memcpy(tz, p + 1, len);
  tz[len] = 0;
  if (memchr(tz, 0, len)) return "footer TZ string contains a NUL byte";
  if (len) {
    if ((why = sun_tz_posix_parse(tz, &z->footer))) return why;
    z->has_footer = 1;
  }
  return NULL;
}

static int32_t tz_type_off(const sun_tzif *z, unsigned type) { return (int32_t)be32(z->types + (size_t)type * 6); }

int32_t sun_tzif_offset(const sun_tzif *z, int64_t t) {
  uint32_t n = z->timecnt;
  /* No transitions: the footer, when there is one, holds for all time (RFC 8536 3.3). */
  if (n == 0) return z->has_footer ? sun_tz_posix_offset(&z->footer, t) : tz_type_off(z, (unsigned)z->first_type);
  if (t < be_time(z->times, z->tsize)) return tz_type_off(z, (unsigned)z->first_type);
  if (t >= be_time(z->times + (size_t)(n - 1) * z->tsize, z->tsize)) {
    if (z->has_footer) return sun_tz_posix_offset(&z->footer, t);
    return tz_type_off(z, z->idx[n - 1]);
  }
  uint32_t lo = 0, hi = n - 1; /* times[lo] <= t < times[hi] */
  while (hi - lo > 1) {
    uint32_t mid = lo + (hi - lo) / 2;
    if (be_time(z->times + (size_t)mid * z->tsize, z->tsize) <= t) lo = mid;
    else hi = mid;
  }
  return tz_type_off(z, z->idx[lo]);
}

int sun_tzif_read_file(const char *path, unsigned char **data, size_t *size) {
  *data = NULL;
  *size = 0;
  int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK); /* a FIFO must not block us */
  if (fd < 0) return SUN_TZIF_READ_MISSING;
  struct stat st;
  if (fstat(fd, &st) || !S_ISREG(st.st_mode)) { close(fd); return SUN_TZIF_READ_MISSING; }
  if (st.st_size < 0 || (uint64_t)st.st_size > SUN_TZIF_MAX_BYTES) { close(fd); return SUN_TZIF_READ_TOO_BIG; }
  /* One byte more than the file claims, to see a file that grew meanwhile. */
  size_t cap = (size_t)st.st_size + 1, got = 0;
  unsigned char *buf = malloc(cap);
  if (!buf) { close(fd); return SUN_TZIF_READ_NOMEM; }
  while (got < cap) {
    ssize_t r = read(fd, buf + got, cap - got);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) { free(buf); close(fd); return SUN_TZIF_READ_MISSING; }
    if (r == 0) break;
    got += (size_t)r;
  }
  close(fd);
  if (got == cap) { free(buf); return SUN_TZIF_READ_TOO_BIG; }
  *data = buf;
  *size = got;
  return SUN_TZIF_READ_OK;
}
