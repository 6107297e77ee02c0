/* Calendar and time zones: proleptic-Gregorian dates, parsing, tz database offsets, DST gaps and
 * repeated hours, fixed offsets, far years, and that the environment ($TZ) is left alone. */
#define _DEFAULT_SOURCE 1 /* setenv, unsetenv, localtime_r under -std=c11 */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "daybake/sun.h"
#include "sun/sun_internal.h"
#include "test.h"

static void calendar(void) {
  CHECK(sun_days_from_civil(1970, 1, 1) == 0);
  CHECK(sun_days_from_civil(2000, 3, 1) == 11017);
  CHECK(sun_days_from_civil(1969, 12, 31) == -1);
  /* 0001-01-01 is JD 1721425.5 in the proleptic Gregorian calendar. */
  CHECK(sun_days_from_civil(1, 1, 1) == (int64_t)(1721425.5 - 2440587.5));
  /* Round trip over years -2000 .. 6000 every 97 days. */
  int bad = 0;
  for (int64_t d = sun_days_from_civil(-2000, 1, 1); d <= sun_days_from_civil(6000, 12, 31); d += 97) {
    int64_t y; int m, dd;
    sun_civil_from_days(d, &y, &m, &dd);
    if (sun_days_from_civil(y, m, dd) != d || dd < 1 || dd > sun_days_in_month(y, m)) bad++;
  }
  CHECK(bad == 0);
  CHECK(sun_days_in_month(2024, 2) == 29 && sun_days_in_month(2023, 2) == 28);
  CHECK(sun_days_in_month(1900, 2) == 28 && sun_days_in_month(2000, 2) == 29);
  CHECK(sun_days_in_month(-2000, 2) == 29); /* -2000 is divisible by 400 */
}

static void parsing(void) {
  daybake_error err;
  daybake_date d;
  CHECK_OK(daybake_date_parse("2024-02-29", &d, &err), &err);
  CHECK(d.year == 2024 && d.month == 2 && d.day == 29);
  CHECK(daybake_date_parse("2023-02-29", &d, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "2023-02-29") != NULL);
  CHECK(daybake_date_parse("2026-02-30", &d, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_date_parse("2026-13-01", &d, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_date_parse("2026-1-01", &d, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_date_parse("6001-01-01", &d, &err) == DAYBAKE_E_INVALID);
  CHECK_OK(daybake_date_parse("-2000-01-01", &d, &err), &err);
  CHECK(d.year == -2000);
  CHECK_OK(daybake_date_parse("6000-12-31", &d, &err), &err);

  double u;
  CHECK_OK(daybake_utc_parse("2003-10-17T19:30:30Z", &u, &err), &err);
  CHECK_NEAR(u, 1066419030.0, 0.0);
  CHECK_OK(daybake_utc_parse("1970-01-01T00:00:00.25Z", &u, &err), &err);
  CHECK_NEAR(u, 0.25, 1e-12);
  CHECK(daybake_utc_parse("2003-10-17T19:30:30", &u, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_utc_parse("2003-10-17T25:30:30Z", &u, &err) == DAYBAKE_E_INVALID);

  char buf[40];
  daybake_format_utc(1066419030.4, buf, sizeof buf);
  CHECK(!strcmp(buf, "2003-10-17T19:30:30Z"));
  daybake_format_utc(-125e9, buf, sizeof buf);
  CHECK(buf[0] == '-'); /* year about -1991 */
  /* Instants beyond the int64 calendar are refused, not converted (undefined behaviour). */
  daybake_format_utc(1e300, buf, sizeof buf);
  CHECK(!strcmp(buf, "invalid"));
  daybake_format_utc(-1e300, buf, sizeof buf);
  CHECK(!strcmp(buf, "invalid"));
  {
    daybake_timezone paris;
    CHECK_OK(daybake_timezone_parse("Europe/Paris", &paris, &err), &err);
    int off;
    CHECK(daybake_timezone_offset(&paris, 1e300, &off, &err) == DAYBAKE_E_INVALID);
    CHECK(daybake_format_local(&paris, 1e300, buf, sizeof buf, &err) == DAYBAKE_E_INVALID);
    CHECK(daybake_format_local(&paris, -1e300, buf, sizeof buf, &err) == DAYBAKE_E_INVALID);
  }
  double t;
  CHECK_OK(daybake_utc_parse("-2000-06-21T12:00:00Z", &t, &err), &err);
  daybake_format_utc(t, buf, sizeof buf);
  CHECK(!strcmp(buf, "-2000-06-21T12:00:00Z"));

  daybake_time_spec ts;
  CHECK_OK(daybake_time_spec_parse("06:30", &ts, &err), &err);
  CHECK(ts.kind == DAYBAKE_TIME_CLOCK && ts.seconds_of_day == 23400.0);
  CHECK_OK(daybake_time_spec_parse("24:00", &ts, &err), &err);
  CHECK(ts.seconds_of_day == 86400.0);
  CHECK_OK(daybake_time_spec_parse("sunset", &ts, &err), &err);
  CHECK(ts.kind == DAYBAKE_TIME_SUNSET);
  CHECK_OK(daybake_time_spec_parse("noon", &ts, &err), &err);
  CHECK(ts.kind == DAYBAKE_TIME_NOON);
  CHECK(daybake_time_spec_parse("24:01", &ts, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_time_spec_parse("dawn", &ts, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "dawn") != NULL);
}

static void zones(void) {
  daybake_error err;
  daybake_timezone tz;
  int off;
  CHECK_OK(daybake_timezone_parse("+05:30", &tz, &err), &err);
  CHECK(tz.fixed && tz.offset_s == 19800);
  CHECK_OK(daybake_timezone_parse("-07:00", &tz, &err), &err);
  CHECK(tz.offset_s == -25200);
  CHECK_OK(daybake_timezone_parse("+02", &tz, &err), &err);
  CHECK(tz.offset_s == 7200);
  CHECK_OK(daybake_timezone_parse("Z", &tz, &err), &err);
  CHECK(tz.fixed && tz.offset_s == 0);
  CHECK(daybake_timezone_parse("+25:00", &tz, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_timezone_parse("Mars/Olympus_Mons", &tz, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "Mars/Olympus_Mons") != NULL);
  CHECK(daybake_timezone_parse("../../etc/passwd", &tz, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_timezone_parse("Europe", &tz, &err) == DAYBAKE_E_INVALID); /* a folder */
  CHECK(daybake_timezone_parse("Europe/../Europe/Paris", &tz, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "Europe/../Europe/Paris") != NULL);

  CHECK_OK(daybake_timezone_parse("Europe/Paris", &tz, &err), &err);
  CHECK(!tz.fixed && !strcmp(tz.name, "Europe/Paris"));
  double u;
  daybake_utc_parse("2026-01-15T12:00:00Z", &u, &err);
  CHECK_OK(daybake_timezone_offset(&tz, u, &off, &err), &err);
  CHECK(off == 3600);
  daybake_utc_parse("2026-07-15T12:00:00Z", &u, &err);
  CHECK_OK(daybake_timezone_offset(&tz, u, &off, &err), &err);
  CHECK(off == 7200);
  /* Past 2037 the zone's POSIX rule applies. */
  daybake_utc_parse("2100-07-15T12:00:00Z", &u, &err);
  CHECK_OK(daybake_timezone_offset(&tz, u, &off, &err), &err);
  CHECK(off == 7200);
  /* Before 1800: the zone's standard offset. */
  daybake_utc_parse("-2000-07-15T12:00:00Z", &u, &err);
  CHECK_OK(daybake_timezone_offset(&tz, u, &off, &err), &err);
  CHECK(off == 3600);

  /* DST start 2026-03-29: 02:30 does not exist and moves forward by the gap to 03:30 CEST. */
  daybake_date d = {2026, 3, 29};
  CHECK_OK(daybake_local_to_utc(&tz, d, 2.5 * 3600, &u, &err), &err);
  char buf[48];
  daybake_format_utc(u, buf, sizeof buf);
  CHECK(!strcmp(buf, "2026-03-29T01:30:00Z"));
  CHECK_OK(daybake_format_local(&tz, u, buf, sizeof buf, &err), &err);
  CHECK(!strcmp(buf, "2026-03-29T03:30:00+02:00"));
  CHECK_OK(daybake_local_to_utc(&tz, d, 1.5 * 3600, &u, &err), &err);
  daybake_format_utc(u, buf, sizeof buf);
  CHECK(!strcmp(buf, "2026-03-29T00:30:00Z"));
  /* DST end 2026-10-25: 02:30 happens twice; the first (CEST, 00:30Z) is taken. */
  d = (daybake_date){2026, 10, 25};
  CHECK_OK(daybake_local_to_utc(&tz, d, 2.5 * 3600, &u, &err), &err);
  daybake_format_utc(u, buf, sizeof buf);
  CHECK(!strcmp(buf, "2026-10-25T00:30:00Z"));
  CHECK_OK(daybake_local_to_utc(&tz, d, 3.5 * 3600, &u, &err), &err);
  daybake_format_utc(u, buf, sizeof buf);
  CHECK(!strcmp(buf, "2026-10-25T02:30:00Z"));
  /* 24:00 is the next midnight. */
  CHECK_OK(daybake_local_to_utc(&tz, d, 86400.0, &u, &err), &err);
  CHECK_OK(daybake_format_local(&tz, u, buf, sizeof buf, &err), &err);
  CHECK(!strcmp(buf, "2026-10-26T00:00:00+01:00"));

  /* Either side of the date line. */
  CHECK_OK(daybake_timezone_parse("Pacific/Kiritimati", &tz, &err), &err);
  CHECK_OK(daybake_local_to_utc(&tz, (daybake_date){2026, 6, 21}, 0.0, &u, &err), &err);
  daybake_format_utc(u, buf, sizeof buf);
  CHECK(!strcmp(buf, "2026-06-20T10:00:00Z"));
  CHECK_OK(daybake_timezone_parse("Pacific/Pago_Pago", &tz, &err), &err);
  CHECK_OK(daybake_local_to_utc(&tz, (daybake_date){2026, 6, 21}, 0.0, &u, &err), &err);
  daybake_format_utc(u, buf, sizeof buf);
  CHECK(!strcmp(buf, "2026-06-21T11:00:00Z"));
  CHECK_OK(daybake_format_local(&tz, u, buf, sizeof buf, &err), &err);
  CHECK(!strcmp(buf, "2026-06-21T00:00:00-11:00"));

  /* Fixed offset, far years. */
  CHECK_OK(daybake_timezone_parse("+05:30", &tz, &err), &err);
  CHECK_OK(daybake_local_to_utc(&tz, (daybake_date){-2000, 3, 1}, 0.0, &u, &err), &err);
  CHECK_OK(daybake_format_local(&tz, u, buf, sizeof buf, &err), &err);
  CHECK(!strcmp(buf, "-2000-03-01T00:00:00+05:30"));
}

/* The caller's TZ and glibc's zone selected by it survive named-zone calls, set or unset. */
static void caller_tz_kept(void) {
  daybake_error err;
  daybake_timezone tz;
  int off;
  CHECK_OK(daybake_timezone_parse("Asia/Tokyo", &tz, &err), &err);
  setenv("TZ", "America/New_York", 1);
  tzset();
  CHECK_OK(daybake_timezone_offset(&tz, 1.7e9, &off, &err), &err);
  CHECK(off == 9 * 3600);
  const char *now = getenv("TZ");
  CHECK(now && !strcmp(now, "America/New_York"));
  time_t t = 1751371200; /* 2025-07-01T12:00:00Z */
  struct tm tm;
  localtime_r(&t, &tm);
  CHECK(tm.tm_hour == 8); /* EDT */
  unsetenv("TZ");
  CHECK_OK(daybake_timezone_offset(&tz, 1.7e9, &off, &err), &err);
  CHECK(getenv("TZ") == NULL);
}

extern char **environ;

/* Named zones are read from their files: the environment is not touched at all, not even set
 * and put back (the same pointer, the same text, the same environ array). */
static void environment_untouched(void) {
  daybake_error err;
  daybake_timezone tz;
  int off;
  double u;
  char buf[48];
  setenv("TZ", "SomeMarker", 1);
  const char *before = getenv("TZ");
  char **env = environ;
  CHECK_OK(daybake_timezone_parse("America/New_York", &tz, &err), &err);
  CHECK_OK(daybake_timezone_offset(&tz, 1751371200.0, &off, &err), &err);
  CHECK(off == -4 * 3600);
  CHECK_OK(daybake_timezone_offset(&tz, -6e9, &off, &err), &err); /* before 1800 */
  CHECK(off == -5 * 3600);
  CHECK_OK(daybake_local_to_utc(&tz, (daybake_date){2026, 3, 8}, 2.5 * 3600, &u, &err), &err);
  CHECK_OK(daybake_format_local(&tz, u, buf, sizeof buf, &err), &err);
  CHECK(!strcmp(buf, "2026-03-08T03:30:00-04:00"));
  CHECK(getenv("TZ") == before && !strcmp(before, "SomeMarker"));
  CHECK(environ == env);
  unsetenv("TZ");
}

/* $TZDIR decides where names are looked up. */
static void tzdir(void) {
  daybake_error err;
  daybake_timezone tz;
  setenv("TZDIR", "/nonexistent-zoneinfo", 1);
  CHECK(daybake_timezone_parse("Europe/Paris", &tz, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "/nonexistent-zoneinfo") != NULL);
  unsetenv("TZDIR");
  CHECK_OK(daybake_timezone_parse("Europe/Paris", &tz, &err), &err);
}

int main(void) {
  calendar();
  parsing();
  zones();
  caller_tz_kept();
  environment_untouched();
  tzdir();
  return test_done();
}
