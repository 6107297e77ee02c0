/* daybake's TZif and POSIX TZ string reader (src/sun/tzif.c) against glibc's localtime_r: every
 * zone of the system tz database from 1800 to 2100, at and beside every transition and far in
 * the footer's future; hand-made TZ strings (southern hemisphere, Jn, n, negative and over-24h
 * times, quoted names); hand-made files (version 1, leap seconds, no transitions); damaged and
 * truncated files refused. This process may set $TZ: it is the reference's only input. */
#define _DEFAULT_SOURCE 1 /* setenv, tzset, localtime_r, tm_gmtoff under -std=c11 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "daybake/sun.h"
#include "sun/tzif.h"
#include "test.h"

#define ZONEINFO "/usr/share/zoneinfo"
#define Y1800 INT64_C(-5364662400)
#define Y1900 INT64_C(-2208988800)
#define Y2100 INT64_C(4102444800)

static long glibc_off(int64_t t) {
  time_t tt = (time_t)t;
  struct tm tm;
  if (!localtime_r(&tt, &tm)) return -999999;
  return tm.tm_gmtoff;
}

static void glibc_zone(const char *tz) {
  setenv("TZ", tz, 1);
  tzset();
}

typedef struct checker {
  const char *what;
  const sun_tzif *z;         /* one of z, p */
  const sun_tz_posix *p;
  long bad;
} checker;

static int32_t ours(const checker *c, int64_t t) {
  return c->z ? sun_tzif_offset(c->z, t) : sun_tz_posix_offset(c->p, t);
}

static void at(checker *c, int64_t t) {
  long want = glibc_off(t);
  int32_t got = ours(c, t);
  if (got != want) {
    if (c->bad < 3) fprintf(stderr, "%s: at %lld ours %d, glibc %ld\n", c->what, (long long)t, (int)got, want);
    c->bad++;
  }
}

/* Samples every `step` seconds over [a, b); where glibc's offset changes between two samples,
 * the change is found to the second by bisection and both sides are compared. */
static void sweep(checker *c, int64_t a, int64_t b, int64_t step) {
  int64_t prev_t = a;
  long prev = glibc_off(a);
  at(c, a);
  for (int64_t t = a + step; t < b; t += step) {
    long o = glibc_off(t);
    if (ours(c, t) != o) at(c, t);
    if (o != prev) {
      int64_t lo = prev_t, hi = t; /* offset(lo) == prev, offset(hi) != prev */
      while (hi - lo > 1) {
        int64_t mid = lo + (hi - lo) / 2;
        if (glibc_off(mid) == prev) lo = mid;
        else hi = mid;
      }
      at(c, lo);
      at(c, hi);
    }
    prev = o;
    prev_t = t;
  }
}

static int64_t be_time(const unsigned char *p, int tsize) {
  if (tsize == 4) return (int32_t)((uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3]);
  uint64_t u = 0;
  for (int i = 0; i < 8; i++) u = u << 8 | p[i];
  return (int64_t)u;
}

/* One zone: its file parses, and agrees with glibc. full = 0 for links (same data). */
static int zone_vs_glibc(const char *name, int full) {
  char path[512], spec[520];
  snprintf(path, sizeof path, ZONEINFO "/%s", name);
  unsigned char *data;
  size_t size;
  if (sun_tzif_read_file(path, &data, &size) != SUN_TZIF_READ_OK) {
    CHECK_MSG(0, "%s: cannot read", path);
    return 1;
  }
  sun_tzif z;
  const char *why = sun_tzif_parse(data, size, &z);
  CHECK_MSG(why == NULL, "%s: %s", path, why);
  if (why) { free(data); return 1; }
  snprintf(spec, sizeof spec, ":%s", path);
  glibc_zone(spec);
  checker c = {name, &z, NULL, 0};
  for (uint32_t i = 0; i < z.timecnt; i++) {
    int64_t t = be_time(z.times + (size_t)i * z.tsize, z.tsize);
    if (t < Y1800 || t > Y2100 * 2) continue;
    at(&c, t - 1);
    at(&c, t);
    at(&c, t + 1);
  }
  if (full) {
    sweep(&c, Y1800, Y1900, 86400 * 29 + 3600);
    sweep(&c, Y1900, Y2100, 86400 * 5 + 7 * 3600);
    sweep(&c, Y2100, Y2100 + INT64_C(400) * 31556952, 86400 * 23 + 5 * 3600);
    /* Far future: the footer's rules in years 3000 .. 1000000. */
    static const int64_t years[] = {3000, 5000, 10000, 99999, 1000000};
    for (int i = 0; i < 5; i++)
      sweep(&c, (years[i] - 1970) * INT64_C(31556952), (years[i] - 1969) * INT64_C(31556952), 86400 * 2 + 1800);
  } else {
    sweep(&c, Y1900, Y2100 + INT64_C(100) * 31556952, 86400 * 37 + 3600);
  }
  CHECK_MSG(c.bad == 0, "%s: %ld instants differ from glibc", name, c.bad);
  free(data);
  return c.bad != 0;
}

static void system_zones(void) {
  FILE *f = fopen(ZONEINFO "/tzdata.zi", "r");
  int by_tab = 0;
  if (!f) { f = fopen(ZONEINFO "/zone1970.tab", "r"); by_tab = 1; }
  if (!f) { fprintf(stderr, "no " ZONEINFO "/tzdata.zi or zone1970.tab: system zones not compared\n"); return; }
  char line[1024];
  int zones = 0, links = 0, bad = 0;
  while (fgets(line, sizeof line, f)) {
    char a[256], b[256], c[256];
    if (by_tab) {
      if (line[0] == '#' || sscanf(line, "%255s %255s %255s", a, b, c) != 3) continue;
      bad += zone_vs_glibc(c, 1);
      zones++;
    } else if (line[0] == 'Z' && sscanf(line, "Z %255s", a) == 1) {
      bad += zone_vs_glibc(a, 1);
      zones++;
    } else if (line[0] == 'L' && sscanf(line, "L %255s %255s", a, b) == 2) {
      bad += zone_vs_glibc(b, 0);
      links++;
    }
  }
  fclose(f);
  fprintf(stderr, "%d zones and %d links compared with glibc, %d differ\n", zones, links, bad);
  CHECK(zones > 100);
}

/* Hand-made footers, compared with glibc reading the same string from $TZ (years after 1970:
 * glibc computes the rules of earlier years from 1970). */
static void posix_strings(void) {
  static const char *good[] = {
    "AEST-10AEDT,M10.1.0,M4.1.0/3",          /* southern hemisphere */
    "NZST-12NZDT,M9.5.0,M4.1.0/3",
    "<-04>4<-03>,M9.1.6/24,M4.1.6/24",       /* Chile: 24:00 */
    "<-02>2<-01>,M3.5.0/-1,M10.5.0/0",       /* America/Godthab: a negative time */
    "<-03>3<-02>,M3.5.0/-2,M10.5.0/-1",
    "IST-2IDT,M3.4.4/26,M10.5.0",            /* Asia/Jerusalem: 26:00 */
    "EST5EDT,J60/2,J300/2",                  /* Jn: February 29 never counted */
    "CET-1CEST,59/2,299/3",                  /* n: zero-based, February 29 counted */
    "<+0330>-3:30<+0430>,J79/24,J263/24",    /* Asia/Tehran before 2022 */
    "<+1245>-12:45<+1345>,M9.5.0/2:45,M4.1.0/3:45", /* Pacific/Chatham */
    "XXX3EDT4,0/0,J365/25",                  /* RFC 8536 3.3.1's all-year DST, as glibc reads it */
    "AAA-1BBB-3:30:15,M2.5.6/167,M11.1.0/-167", /* the extreme hours */
    "ABC+5DEF+4:30:30,M1.1.0/0,M12.5.6/23:59:59",
    "LMT+0:25:21",
    "<-03>3",
    "<+1345>-13:45",
  };
  for (size_t i = 0; i < sizeof good / sizeof *good; i++) {
    sun_tz_posix p;
    const char *why = sun_tz_posix_parse(good[i], &p);
    CHECK_MSG(why == NULL, "'%s': %s", good[i], why);
    if (why) continue;
    glibc_zone(good[i]);
    checker c = {good[i], NULL, &p, 0};
    sweep(&c, INT64_C(31536000) /* 1971 */, Y2100, 86400 + 3 * 3600);
    sweep(&c, (INT64_C(123456) - 1970) * 31556952, (INT64_C(123458) - 1970) * 31556952, 86400 + 1234);
    CHECK_MSG(c.bad == 0, "'%s': %ld instants differ from glibc", good[i], c.bad);
  }
  /* Values of the strings, not only agreement with glibc. */
  sun_tz_posix p;
  CHECK(!sun_tz_posix_parse("<-03>3", &p) && p.std_off == -3 * 3600 && !p.has_dst);
  CHECK(!sun_tz_posix_parse("<+0330>-3:30<+0430>,J79/24,J263/24", &p) && p.std_off == 12600 && p.dst_off == 16200);
  CHECK(p.start.kind == 'J' && p.start.d == 79 && p.start.secs == 86400);
  CHECK(!sun_tz_posix_parse("<-02>2<-01>,M3.5.0/-1,M10.5.0/0", &p) && p.start.secs == -3600 && p.end.secs == 0);
  CHECK(!sun_tz_posix_parse("AEST-10AEDT,M10.1.0,M4.1.0/3", &p));
  CHECK(sun_tz_posix_offset(&p, 1751371200 /* 2025-07-01 */) == 36000);
  CHECK(sun_tz_posix_offset(&p, 1735732800 /* 2025-01-01T12Z */) == 39600);

  static const char *bad[] = {
    "", "AB5", "EST", "EST5EDT", "EST5EDT,", "EST25", "EST5:60", "EST-24:00:60",
    "EST5EDT,M13.1.0,M11.1.0", "EST5EDT,M3.6.0,M11.1.0", "EST5EDT,M3.2.7,M11.1.0",
    "EST5EDT,M3.0.0,M11.1.0", "EST5EDT,J0,J365", "EST5EDT,366,1", "EST5EDT,M3.2.0/168,M11.1.0",
    "EST5EDT,M3.2.0,M11.1.0x", "EST5EDT,M3.2.0", "<AB>5", "<ABC5", "<A_B>5", "EST5EDT25,M3.2.0,M11.1.0",
    "EST5EDT,M3.2.0/,M11.1.0", "EST5EDT,M3.2.0/1:,M11.1.0", "EST 5",
  };
  for (size_t i = 0; i < sizeof bad / sizeof *bad; i++)
    CHECK_MSG(sun_tz_posix_parse(bad[i], &p) != NULL, "'%s' accepted", bad[i]);
}

/* ---- Hand-made files ---- */

typedef struct tzif_spec {
  char version;           /* 0, '2', '3', '4' */
  int ntimes;
  const int64_t *times;
  const unsigned char *idx;
  int ntypes;
  const int32_t *offs;
  const unsigned char *isdst;
  int nleaps;
  const char *footer;     /* version 2+ */
} tzif_spec;

static unsigned char *put32(unsigned char *p, uint32_t v) {
  p[0] = (unsigned char)(v >> 24); p[1] = (unsigned char)(v >> 16); p[2] = (unsigned char)(v >> 8); p[3] = (unsigned char)v;
  return p + 4;
}

static unsigned char *put_block(unsigned char *p, const tzif_spec *s, char version, int tsize) {
  memcpy(p, "TZif", 4);
  p[4] = (unsigned char)version;
  memset(p + 5, 0, 15);
  p += 20;
  p = put32(p, (uint32_t)s->ntypes); /* isutcnt */
  p = put32(p, (uint32_t)s->ntypes); /* isstdcnt */
  p = put32(p, (uint32_t)s->nleaps);
  p = put32(p, (uint32_t)s->ntimes);
  p = put32(p, (uint32_t)s->ntypes);
  p = put32(p, 4); /* "ABC\0" */
  for (int i = 0; i < s->ntimes; i++) {
    if (tsize == 8) { p = put32(p, (uint32_t)((uint64_t)s->times[i] >> 32)); }
    p = put32(p, (uint32_t)(uint64_t)s->times[i]);
  }
  for (int i = 0; i < s->ntimes; i++) *p++ = s->idx[i];
  for (int i = 0; i < s->ntypes; i++) { p = put32(p, (uint32_t)s->offs[i]); *p++ = s->isdst[i]; *p++ = 0; }
  memcpy(p, "ABC", 4);
  p += 4;
  for (int i = 0; i < s->nleaps; i++) { /* leap seconds in 1972 and 1973 */
    int64_t t = 78796800 + i * 31536000;
    if (tsize == 8) p = put32(p, (uint32_t)((uint64_t)t >> 32));
    p = put32(p, (uint32_t)t);
    p = put32(p, (uint32_t)(i + 1));
  }
  for (int i = 0; i < 2 * s->ntypes; i++) *p++ = 0;
  return p;
}

static size_t make_tzif(unsigned char *buf, const tzif_spec *s) {
  unsigned char *p = buf;
  if (!s->version) return (size_t)(put_block(p, s, 0, 4) - buf);
  /* zic -b slim's version 1 block: no transitions, one type. */
  static const int32_t zero = 0;
  static const unsigned char nodst = 0;
  tzif_spec v1 = {0, 0, NULL, NULL, 1, &zero, &nodst, 0, NULL};
  p = put_block(p, &v1, s->version, 4);
  p = put_block(p, s, s->version, 8);
  p += sprintf((char *)p, "\n%s\n", s->footer);
  return (size_t)(p - buf);
}

static void handmade(void) {
  static unsigned char buf[4096];
  sun_tzif z;
  static const int64_t times[] = {-2000000000, 0, 1000000000};
  static const unsigned char idx[] = {1, 2, 1};
  static const int32_t offs[] = {3600, -18000, -14400};
  static const unsigned char dst[] = {1, 0, 1};
  /* Version 1: 32-bit times, the last type after the last transition; type 0 is DST, so the
   * first standard type (1) applies before the first transition, as in glibc. */
  tzif_spec s = {0, 3, times, idx, 3, offs, dst, 2, NULL};
  size_t n = make_tzif(buf, &s);
  CHECK(sun_tzif_parse(buf, n, &z) == NULL);
  CHECK(z.tsize == 4 && z.timecnt == 3 && !z.has_footer);
  CHECK(sun_tzif_offset(&z, -3000000000LL) == -18000);
  CHECK(sun_tzif_offset(&z, -2000000000LL) == -18000);
  CHECK(sun_tzif_offset(&z, -1) == -18000);
  CHECK(sun_tzif_offset(&z, 0) == -14400);
  CHECK(sun_tzif_offset(&z, 999999999) == -14400);
  CHECK(sun_tzif_offset(&z, 1000000000) == -18000);
  CHECK(sun_tzif_offset(&z, INT64_C(90000000000000)) == -18000);
  /* Version 2, 3 and 4 with a footer; leap-second records are skipped. */
  static const char versions[] = {'2', '3', '4'};
  for (int v = 0; v < 3; v++) {
    s.version = versions[v];
    s.footer = "AAA5BBB,M3.2.0,M11.1.0";
    n = make_tzif(buf, &s);
    CHECK(sun_tzif_parse(buf, n, &z) == NULL);
    CHECK(z.tsize == 8 && z.has_footer);
    CHECK(sun_tzif_offset(&z, 999999999) == -14400);
    CHECK(sun_tzif_offset(&z, 1751371200 /* 2025-07-01 */) == -14400);
    CHECK(sun_tzif_offset(&z, 1735732800 /* 2025-01-01 */) == -18000);
  }
  /* An empty footer: the last transition's type for ever. */
  s.footer = "";
  n = make_tzif(buf, &s);
  CHECK(sun_tzif_parse(buf, n, &z) == NULL && !z.has_footer);
  CHECK(sun_tzif_offset(&z, 1751371200) == -18000);
  /* No transitions: the footer holds for all time (RFC 8536 3.3). */
  tzif_spec none = {'2', 0, NULL, NULL, 1, offs + 1, dst + 1, 0, "AAA5BBB,M3.2.0,M11.1.0"};
  n = make_tzif(buf, &none);
  CHECK(sun_tzif_parse(buf, n, &z) == NULL);
  CHECK(sun_tzif_offset(&z, 1751371200) == -14400 && sun_tzif_offset(&z, 1735732800) == -18000);
  /* A 64-bit transition far outside 32 bits. */
  static const int64_t far[] = {-INT64_C(576460752303423488), INT64_C(100000000000)};
  static const unsigned char far_idx[] = {0, 1};
  tzif_spec big = {'2', 2, far, far_idx, 2, offs + 1, dst + 1, 0, ""};
  n = make_tzif(buf, &big);
  CHECK(sun_tzif_parse(buf, n, &z) == NULL);
  CHECK(sun_tzif_offset(&z, 99999999999) == -18000 && sun_tzif_offset(&z, 100000000000) == -14400);
}

/* ---- Damaged files ---- */

static void expect_bad(const unsigned char *data, size_t n, const char *what) {
  sun_tzif z;
  const char *why = sun_tzif_parse(data, n, &z);
  CHECK_MSG(why != NULL, "%s: accepted", what);
}

static size_t v2_header(const unsigned char *d) {
  /* Offset of the second header: past the version 1 block. */
  uint32_t c[6];
  for (int i = 0; i < 6; i++) c[i] = (uint32_t)be_time(d + 20 + 4 * i, 4);
  return 44 + (size_t)c[3] * 5 + (size_t)c[4] * 6 + c[5] + (size_t)c[2] * 8 + c[1] + c[0];
}

static void damaged(void) {
  unsigned char *data;
  size_t size;
  if (sun_tzif_read_file(ZONEINFO "/Europe/Paris", &data, &size) != SUN_TZIF_READ_OK) {
    fprintf(stderr, "no " ZONEINFO "/Europe/Paris: damaged files not tested\n");
    return;
  }
  sun_tzif z;
  CHECK(sun_tzif_parse(data, size, &z) == NULL);
  unsigned char *b = malloc(size);
  /* Every truncation is refused (version 2+ files end in the footer's newline). */
  int accepted = 0;
  for (size_t n = 0; n < size; n++) {
    memcpy(b, data, n);
    if (sun_tzif_parse(b, n, &z) == NULL) accepted++;
  }
  CHECK_MSG(accepted == 0, "%d truncations accepted", accepted);
  size_t h2 = v2_header(data);
  CHECK(h2 < size && !memcmp(data + h2, "TZif", 4));
  uint32_t timecnt = (uint32_t)be_time(data + h2 + 32, 4), typecnt = (uint32_t)be_time(data + h2 + 36, 4);
  CHECK(timecnt > 2 && typecnt > 1);
  const size_t times = h2 + 44, idx = times + (size_t)timecnt * 8, types = idx + timecnt;

#define MUTATE(what, stmt) do { memcpy(b, data, size); stmt; expect_bad(b, size, what); } while (0)
  MUTATE("bad magic", b[1] = 'X');
  MUTATE("bad second magic", b[h2] = 'X');
  MUTATE("huge timecnt", put32(b + h2 + 32, 0xffffffffu));
  MUTATE("timecnt + 1", put32(b + h2 + 32, timecnt + 1));
  MUTATE("huge v1 timecnt", put32(b + 32, 0x7fffffffu));
  MUTATE("no types", put32(b + h2 + 36, 0));
  MUTATE("no designations", put32(b + h2 + 40, 0));
  MUTATE("huge leapcnt", put32(b + h2 + 28, 0x10000000u));
  MUTATE("isutcnt not typecnt", put32(b + h2 + 20, typecnt + 1));
  MUTATE("type index out of range", b[idx + 1] = (unsigned char)typecnt);
  MUTATE("transitions out of order", memcpy(b + times + 8, data + times + 16, 8));
  MUTATE("isdst 2", b[types + 4] = 2);
  MUTATE("UT offset -2^31", put32(b + types, 0x80000000u));
  MUTATE("UT offset 30 h", put32(b + types, 108000));
  MUTATE("designation index", b[types + 5] = 255);
  MUTATE("footer without newlines", b[size - 1] = 'x');
  MUTATE("footer garbage", memcpy(b + size - 4, "@@@", 3));
  MUTATE("second header version NUL", b[h2 + 4] = 0);
#undef MUTATE
  CHECK(sun_tzif_parse(data, size, &z) == NULL);

  /* Random damage: never a crash, and what is accepted answers. */
  uint32_t rng = 12345;
  int ok = 0;
  for (int i = 0; i < 20000; i++) {
    memcpy(b, data, size);
    for (int k = 0; k < 1 + i % 4; k++) {
      rng = rng * 1103515245u + 12345u;
      size_t at_ = (rng >> 8) % size;
      rng = rng * 1103515245u + 12345u;
      b[at_] = (unsigned char)(rng >> 16);
    }
    rng = rng * 1103515245u + 12345u;
    size_t n = i % 3 ? size : (rng >> 8) % (size + 1);
    if (sun_tzif_parse(b, n, &z) == NULL) {
      ok++;
      for (int64_t t = -INT64_C(100000000000000); t < INT64_C(100000000000000); t += INT64_C(7777777777777))
        (void)sun_tzif_offset(&z, t);
    }
  }
  fprintf(stderr, "%d of 20000 randomly damaged files still parse\n", ok);

  /* Through the public API: damaged and empty files in a $TZDIR of our own. */
  char dir[512], path[600];
  snprintf(dir, sizeof dir, "%s/tzif_zoneinfo", DAYBAKE_TEST_TMP);
  snprintf(path, sizeof path, "%s/Bad", dir);
  mkdir(dir, 0755);
  mkdir(path, 0755);
  struct { const char *name; size_t n; int flip; } files[] = {
    {"Bad/Trunc", size - 10, 0}, {"Bad/Empty", 0, 0}, {"Bad/Magic3", 3, 0}, {"Bad/Types", size, 1}, {"Bad/Good", size, 0}};
  for (int i = 0; i < 5; i++) {
    snprintf(path, sizeof path, "%s/%s", dir, files[i].name);
    FILE *f = fopen(path, "wb");
    memcpy(b, data, size);
    if (files[i].flip) b[idx] = 0xff;
    CHECK(f && fwrite(b, 1, files[i].n, f) == files[i].n);
    if (f) fclose(f);
  }
  /* Over 1 MiB: refused before it is read. */
  snprintf(path, sizeof path, "%s/Bad/Huge", dir);
  FILE *f = fopen(path, "wb");
  if (f) {
    fwrite(data, 1, size, f);
    for (size_t k = size; k <= SUN_TZIF_MAX_BYTES; k++) fputc('\n', f);
    fclose(f);
  }
  /* A FIFO is not a zone file, and opening it must not wait for a writer. */
  snprintf(path, sizeof path, "%s/Bad/Fifo", dir);
  unlink(path);
  CHECK(mkfifo(path, 0644) == 0);
  setenv("TZDIR", dir, 1);
  daybake_error err;
  daybake_timezone tz;
  CHECK(daybake_timezone_parse("Bad/Trunc", &tz, &err) == DAYBAKE_E_FORMAT);
  CHECK(strstr(err.message, "Bad/Trunc") && strstr(err.message, "damaged"));
  CHECK(daybake_timezone_parse("Bad/Types", &tz, &err) == DAYBAKE_E_FORMAT);
  CHECK(strstr(err.message, "local time type"));
  CHECK(daybake_timezone_parse("Bad/Huge", &tz, &err) == DAYBAKE_E_FORMAT);
  CHECK(strstr(err.message, "Bad/Huge") && strstr(err.message, "larger"));
  /* Not TZif at all: the unknown-zone error as before. */
  CHECK(daybake_timezone_parse("Bad/Empty", &tz, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "unknown time zone 'Bad/Empty'"));
  CHECK(daybake_timezone_parse("Bad/Magic3", &tz, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_timezone_parse("Bad", &tz, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_timezone_parse("Bad/Fifo", &tz, &err) == DAYBAKE_E_INVALID);
  CHECK_OK(daybake_timezone_parse("Bad/Good", &tz, &err), &err);
  int off;
  CHECK_OK(daybake_timezone_offset(&tz, 1751371200.5, &off, &err), &err);
  CHECK(off == 7200);
  /* A zone whose file is damaged after it was parsed fails at use, with the error. */
  snprintf(path, sizeof path, "%s/Bad/Good", dir);
  f = fopen(path, "wb");
  if (f) { fwrite(data, 1, 60, f); fclose(f); }
  CHECK(daybake_timezone_offset(&tz, 1751371200.5, &off, &err) == DAYBAKE_E_FORMAT);
  CHECK(daybake_local_to_utc(&tz, (daybake_date){2025, 7, 1}, 0.0, &(double){0}, &err) == DAYBAKE_E_FORMAT);
  unsetenv("TZDIR");
  free(b);
  free(data);
}

/* The public calls give glibc's answers too, fractional instants floored, and before 1800 the
 * zone's standard offset. */
static void public_api(void) {
  static const char *names[] = {"Europe/Paris", "America/Sao_Paulo", "Australia/Lord_Howe", "Asia/Kathmandu",
                                "America/St_Johns", "Africa/Casablanca", "Pacific/Apia"};
  daybake_error err;
  for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
    daybake_timezone tz;
    char spec[200];
    if (daybake_timezone_parse(names[i], &tz, &err)) { CHECK_MSG(0, "%s: %s", names[i], err.message); continue; }
    snprintf(spec, sizeof spec, ":" ZONEINFO "/%s", names[i]);
    glibc_zone(spec);
    int bad = 0, off;
    for (double u = -2.2e9; u < 4.2e9; u += 86400.0 * 17.3 + 0.75) {
      if (daybake_timezone_offset(&tz, u, &off, &err) || off != glibc_off((int64_t)floor(u))) bad++;
    }
    CHECK_MSG(bad == 0, "%s: %d instants differ", names[i], bad);
    long jan = glibc_off(1736899200), jul = glibc_off(1752537600);
    CHECK_OK(daybake_timezone_offset(&tz, -6e9, &off, &err), &err);
    CHECK(off == (jan < jul ? jan : jul));
  }
}

int main(void) {
  unsetenv("TZDIR"); /* glibc and the library read the same files */
  posix_strings();
  handmade();
  FILE *probe = fopen(ZONEINFO "/Europe/Paris", "rb");
  if (!probe) {
    fprintf(stderr, "no " ZONEINFO ": files of the system tz database not compared\n");
    return test_done();
  }
  fclose(probe);
  damaged();
  public_api();
  system_zones();
  unsetenv("TZ");
  return test_done();
}
