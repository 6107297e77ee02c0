/* Calendar and time zones: proleptic-Gregorian date arithmetic of our own (any year), parsing of
 * dates and UTC instants, and zone offsets from the system tz database's files, read by
 * daybake's own TZif reader (tzif.c) so that no process-wide state ($TZ, tzset) is involved. */
#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal.h"
#include "sun/sun_internal.h"
#include "sun/tzif.h"

/* ---- Proleptic Gregorian calendar (H. Hinnant's days_from_civil, in 64-bit integers) ---- */

static int64_t floor_div(int64_t a, int64_t b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }

int64_t sun_days_from_civil(int64_t y, int m, int d) {
  y -= m <= 2;
  int64_t era = floor_div(y, 400);
  int64_t yoe = y - era * 400;                                   /* 0 .. 399 */
  int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;  /* 0 .. 365, March-based */
  int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;           /* 0 .. 146096 */
  return era * 146097 + doe - 719468;
}

void sun_civil_from_days(int64_t z, int64_t *y, int *m, int *d) {
  z += 719468;
  int64_t era = floor_div(z, 146097);
  int64_t doe = z - era * 146097;
  int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  int64_t mp = (5 * doy + 2) / 153;
  *d = (int)(doy - (153 * mp + 2) / 5 + 1);
  *m = (int)(mp < 10 ? mp + 3 : mp - 9);
  *y = yoe + era * 400 + (*m <= 2);
}

static int is_leap(int64_t y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int sun_days_in_month(int64_t y, int m) {
  static const int n[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && is_leap(y) ? 29 : n[m - 1];
}

/* Instants the int64 calendar code and time_t take without overflow (about +-3 million years);
 * converting a larger double to an integer type is undefined behaviour. */
#define UTC_LIMIT_S 1e14

double sun_decimal_year(double utc) {
  if (!(fabs(utc) < UTC_LIMIT_S)) return 1970.0 + utc / (365.2425 * 86400.0);
  int64_t days = (int64_t)floor(utc / 86400.0), y;
  int m, d;
  sun_civil_from_days(days, &y, &m, &d);
  double start = (double)sun_days_from_civil(y, 1, 1) * 86400.0;
  double len = (is_leap(y) ? 366.0 : 365.0) * 86400.0;
  return (double)y + (utc - start) / len;
}

/* ---- Parsing ---- */

/* Reads exactly n digits. */
static int read_digits(const char **p, int n, int *out) {
  int v = 0;
  for (int i = 0; i < n; i++) {
    if (!isdigit((unsigned char)(*p)[i])) return -1;
    v = v * 10 + ((*p)[i] - '0');
  }
  *p += n;
  *out = v;
  return 0;
}

/* "[-]YYYY-MM-DD" at *p; advances past it. */
static int read_date(const char **p, daybake_date *date) {
  const char *s = *p;
  int neg = 0, y, m, d;
  if (*s == '-') { neg = 1; s++; }
  if (read_digits(&s, 4, &y) || *s++ != '-' || read_digits(&s, 2, &m) || *s++ != '-' ||
      read_digits(&s, 2, &d))
    return -1;
  date->year = neg ? -y : y;
  date->month = m;
  date->day = d;
  *p = s;
  return 0;
}

static daybake_status check_date(const char *text, daybake_date date, daybake_error *err) {
  if (date.year < -2000 || date.year > 6000)
    return db_fail(err, DAYBAKE_E_INVALID, "date '%s': year %d is outside -2000 .. 6000", text, date.year);
  if (date.month < 1 || date.month > 12)
    return db_fail(err, DAYBAKE_E_INVALID, "date '%s': month %d is not 1 .. 12", text, date.month);
  int dim = sun_days_in_month(date.year, date.month);
  if (date.day < 1 || date.day > dim)
    return db_fail(err, DAYBAKE_E_INVALID, "date '%s': day %d does not exist (%04d-%02d has %d days)",
                   text, date.day, date.year, date.month, dim);
  return DAYBAKE_OK;
}

daybake_status daybake_date_parse(const char *text, daybake_date *date, daybake_error *err) {
  if (!text) return db_fail(err, DAYBAKE_E_INVALID, "date: NULL");
  const char *p = text;
  daybake_date d;
  if (read_date(&p, &d) || *p)
    return db_fail(err, DAYBAKE_E_INVALID, "date '%s' is not YYYY-MM-DD", text);
  daybake_status s = check_date(text, d, err);
  if (s) return s;
  *date = d;
  return DAYBAKE_OK;
}

daybake_status daybake_utc_parse(const char *text, double *utc, daybake_error *err) {
  if (!text) return db_fail(err, DAYBAKE_E_INVALID, "UTC time: NULL");
  const char *p = text;
  daybake_date d;
  int hh, mm, ss;
  if (read_date(&p, &d) || (*p != 'T' && *p != 't') || (p++, read_digits(&p, 2, &hh)) ||
      *p++ != ':' || read_digits(&p, 2, &mm) || *p++ != ':' || read_digits(&p, 2, &ss))
    return db_fail(err, DAYBAKE_E_INVALID, "UTC time '%s' is not YYYY-MM-DDTHH:MM:SSZ", text);
  double frac = 0.0;
  if (*p == '.') {
    double scale = 0.1;
    p++;
    if (!isdigit((unsigned char)*p))
      return db_fail(err, DAYBAKE_E_INVALID, "UTC time '%s': no digits after the decimal point", text);
    while (isdigit((unsigned char)*p)) { frac += (*p - '0') * scale; scale *= 0.1; p++; }
  }
  if ((*p != 'Z' && *p != 'z') || p[1])
    return db_fail(err, DAYBAKE_E_INVALID, "UTC time '%s' must end in Z (UTC)", text);
  daybake_status s = check_date(text, d, err);
  if (s) return s;
  if (hh > 23 || mm > 59 || ss > 59)
    return db_fail(err, DAYBAKE_E_INVALID, "UTC time '%s': %02d:%02d:%02d is not a time of day", text, hh, mm, ss);
  *utc = (double)sun_days_from_civil(d.year, d.month, d.day) * 86400.0 + hh * 3600.0 + mm * 60.0 + ss + frac;
  return DAYBAKE_OK;
}

/* ---- Time zones ---- */

static const char *zoneinfo_dir(void) {
  const char *d = getenv("TZDIR");
  return d && *d ? d : "/usr/share/zoneinfo";
}

/* "+HH", "+HH:MM", "+HHMM" (and '-'); returns 0 and seconds east of UTC. */
static int parse_fixed_offset(const char *s, int *offset_s) {
  if (*s != '+' && *s != '-') return -1;
  int sign = *s == '-' ? -1 : 1, hh, mm = 0;
  const char *p = s + 1;
  if (read_digits(&p, 2, &hh)) return -1;
  if (*p == ':') { p++; if (read_digits(&p, 2, &mm)) return -1; }
  else if (*p) { if (read_digits(&p, 2, &mm)) return -1; }
  if (*p || hh > 18 || mm > 59 || hh * 60 + mm > 18 * 60) return -1;
  *offset_s = sign * (hh * 3600 + mm * 60);
  return 0;
}

/* A named zone's file read and checked: data holds the file, z points into it. */
typedef struct loaded_zone {
  unsigned char *data;
  sun_tzif z;
} loaded_zone;

static daybake_status zone_load(const char *name, loaded_zone *lz, daybake_error *err) {
  char path[4096];
  size_t size = 0;
  lz->data = NULL;
  int n = snprintf(path, sizeof path, "%s/%s", zoneinfo_dir(), name);
  int r = n > 0 && (size_t)n < sizeof path ? sun_tzif_read_file(path, &lz->data, &size) : SUN_TZIF_READ_MISSING;
  if (r == SUN_TZIF_READ_NOMEM)
    return db_fail(err, DAYBAKE_E_NOMEM, "time zone '%s': no memory to read %s", name, path);
  if (r == SUN_TZIF_READ_TOO_BIG)
    return db_fail(err, DAYBAKE_E_FORMAT, "time zone '%s': tz database file %s is larger than %u bytes",
                   name, path, SUN_TZIF_MAX_BYTES);
  if (r != SUN_TZIF_READ_OK || size < 4 || memcmp(lz->data, "TZif", 4)) {
    free(lz->data);
    lz->data = NULL;
    return db_fail(err, DAYBAKE_E_INVALID, "unknown time zone '%s' (no tz database file %s)", name, path);
  }
  const char *why = sun_tzif_parse(lz->data, size, &lz->z);
  if (why) {
    free(lz->data);
    lz->data = NULL;
    return db_fail(err, DAYBAKE_E_FORMAT, "time zone '%s': tz database file %s is damaged: %s", name, path, why);
  }
  return DAYBAKE_OK;
}

daybake_status daybake_timezone_parse(const char *spec, daybake_timezone *tz, daybake_error *err) {
  if (!spec || !*spec) return db_fail(err, DAYBAKE_E_INVALID, "time zone: empty");
  if (strlen(spec) >= sizeof tz->name)
    return db_fail(err, DAYBAKE_E_INVALID, "time zone '%.80s...' is too long", spec);
  daybake_timezone t;
  memset(&t, 0, sizeof t);
  snprintf(t.name, sizeof t.name, "%s", spec);
  if (!strcmp(spec, "UTC") || !strcmp(spec, "Z") || !strcmp(spec, "utc") || !strcmp(spec, "z")) {
    t.fixed = 1;
    t.offset_s = 0;
    *tz = t;
    return DAYBAKE_OK;
  }
  if (spec[0] == '+' || spec[0] == '-') {
    if (parse_fixed_offset(spec, &t.offset_s))
      return db_fail(err, DAYBAKE_E_INVALID,
                     "time zone '%s' is not a fixed offset +HH, +HH:MM or -HH:MM within 18 hours", spec);
    t.fixed = 1;
    *tz = t;
    return DAYBAKE_OK;
  }
  /* An IANA name: a relative path of plain components inside the zoneinfo folder. */
  for (const char *c = spec; *c; c++)
    if (!(isalnum((unsigned char)*c) || *c == '/' || *c == '_' || *c == '-' || *c == '+'))
      return db_fail(err, DAYBAKE_E_INVALID, "time zone '%s' is not a tz database name (bad character '%c')", spec, *c);
  if (spec[0] == '/' || strstr(spec, "//") || spec[strlen(spec) - 1] == '/' || strstr(spec, "..") ||
      !strncmp(spec, "./", 2) || strstr(spec, "/./"))
    return db_fail(err, DAYBAKE_E_INVALID, "time zone '%s' is not a tz database name", spec);
  /* The whole file is checked now, so that a damaged one fails here rather than mid-bake. */
  loaded_zone lz;
  daybake_status s = zone_load(spec, &lz, err);
  if (s) return s;
  free(lz.data);
  t.fixed = 0;
  *tz = t;
  return DAYBAKE_OK;
}

/* Before 1800 the tz database has no rules (only a guessed local mean time), so such instants
 * take the zone's standard offset: the smaller of its January and July 2025 offsets. */
#define TZ_RULES_START_UTC (-5364662400.0) /* 1800-01-01T00:00:00Z */

/* The offset at utc (checked finite and within the calendar) in a loaded zone. */
static int zone_offset(const sun_tzif *z, double utc) {
  if (utc < TZ_RULES_START_UTC) {
    int32_t a = sun_tzif_offset(z, INT64_C(1736899200) /* 2025-01-15 */);
    int32_t b = sun_tzif_offset(z, INT64_C(1752537600) /* 2025-07-15 */);
    return a < b ? a : b;
  }
  return sun_tzif_offset(z, (int64_t)floor(utc));
}

/* daybake_timezone_offset's checks, then the offset; lz is the loaded zone of a named one (not
 * used otherwise). */
static daybake_status offset_in(const daybake_timezone *tz, const loaded_zone *lz, double utc,
                                int *offset_s, daybake_error *err) {
  if (!isfinite(utc)) return db_fail(err, DAYBAKE_E_INVALID, "time zone '%s': instant %g is not finite", tz->name, utc);
  if (tz->fixed) { *offset_s = tz->offset_s; return DAYBAKE_OK; }
  if (utc > UTC_LIMIT_S)
    return db_fail(err, DAYBAKE_E_INVALID, "time zone '%s': instant %g s is beyond the calendar", tz->name, utc);
  *offset_s = zone_offset(&lz->z, utc);
  return DAYBAKE_OK;
}

daybake_status daybake_timezone_offset(const daybake_timezone *tz, double utc, int *offset_s,
                                       daybake_error *err) {
  if (!tz) return db_fail(err, DAYBAKE_E_INVALID, "time zone: NULL");
  /* Answered without the zone's file: fixed offsets and refused instants. */
  if (tz->fixed || !isfinite(utc) || utc > UTC_LIMIT_S) return offset_in(tz, NULL, utc, offset_s, err);
  loaded_zone lz;
  daybake_status s = zone_load(tz->name, &lz, err);
  if (s) return s;
  *offset_s = zone_offset(&lz.z, utc);
  free(lz.data);
  return DAYBAKE_OK;
}

daybake_status daybake_local_to_utc(const daybake_timezone *tz, daybake_date date, double seconds_of_day,
                                    double *utc, daybake_error *err) {
  char text[32];
  snprintf(text, sizeof text, "%04d-%02d-%02d", date.year, date.month, date.day);
  daybake_status s = check_date(text, date, err);
  if (s) return s;
  if (!(seconds_of_day >= 0.0 && seconds_of_day <= 86400.0))
    return db_fail(err, DAYBAKE_E_INVALID, "local time %g s on %s is outside 00:00 .. 24:00", seconds_of_day, text);
  if (!tz) return db_fail(err, DAYBAKE_E_INVALID, "time zone: NULL");
  /* One read of the zone's file serves the four offsets below. */
  loaded_zone lz = {0};
  if (!tz->fixed && (s = zone_load(tz->name, &lz, err))) return s;
  double local = (double)sun_days_from_civil(date.year, date.month, date.day) * 86400.0 + seconds_of_day;
  /* Offsets a day before and after bracket at most one transition (zones change at most a
   * few times a year). u = local - o is a solution when the offset at u is o. */
  int oa, ob, ca, cb;
  if ((s = offset_in(tz, &lz, local - 86400.0, &oa, err)) || (s = offset_in(tz, &lz, local + 86400.0, &ob, err))) {
    free(lz.data);
    return s;
  }
  double ua = local - oa, ub = local - ob;
  if ((s = offset_in(tz, &lz, ua, &ca, err)) || (s = offset_in(tz, &lz, ub, &cb, err))) {
    free(lz.data);
    return s;
  }
  free(lz.data);
  int va = ca == oa, vb = cb == ob;
  if (va && vb) *utc = ua < ub ? ua : ub; /* ambiguous (repeated hour): the first occurrence */
  else if (va) *utc = ua;
  else if (vb) *utc = ub;
  else *utc = ua; /* in a gap: the offset before the gap moves the clock time forward by the gap */
  return DAYBAKE_OK;
}

static void format_civil(int64_t secs, char *buf, int size, const char *suffix) {
  int64_t days = floor_div(secs, 86400), y;
  int64_t sod = secs - days * 86400;
  int m, d;
  sun_civil_from_days(days, &y, &m, &d);
  snprintf(buf, (size_t)size, "%s%04lld-%02d-%02dT%02d:%02d:%02d%s", y < 0 ? "-" : "",
           (long long)(y < 0 ? -y : y), m, d, (int)(sod / 3600), (int)(sod / 60 % 60), (int)(sod % 60), suffix);
}

void daybake_format_utc(double utc, char *buf, int size) {
  if (!buf || size <= 0) return;
  if (!(fabs(utc) < UTC_LIMIT_S)) { snprintf(buf, (size_t)size, "invalid"); return; }
  format_civil((int64_t)floor(utc + 0.5), buf, size, "Z");
}

daybake_status daybake_format_local(const daybake_timezone *tz, double utc, char *buf, int size,
                                    daybake_error *err) {
  if (!buf || size <= 0) return db_fail(err, DAYBAKE_E_INVALID, "format local: no buffer");
  if (!(fabs(utc) < UTC_LIMIT_S)) return db_fail(err, DAYBAKE_E_INVALID, "format local: instant %g s is beyond the calendar", utc);
  int off = 0;
  int64_t whole = (int64_t)floor(utc + 0.5);
  daybake_status s = daybake_timezone_offset(tz, (double)whole, &off, err);
  if (s) return s;
  char suffix[16];
  int a = off < 0 ? -off : off;
  if (a % 60)
    snprintf(suffix, sizeof suffix, "%c%02d:%02d:%02d", off < 0 ? '-' : '+', a / 3600, a / 60 % 60, a % 60);
  else
    snprintf(suffix, sizeof suffix, "%c%02d:%02d", off < 0 ? '-' : '+', a / 3600, a / 60 % 60);
  format_civil(whole + off, buf, size, suffix);
  return DAYBAKE_OK;
}
