/* Frame lists of a day's span: polar day and night clamps with warnings, poles and the date
 * line, daylight-saving days (even in UTC, labels jump), steps that do not divide the span,
 * N evenly spaced frames, far years, and the errors a bad span gives. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "daybake/sun.h"
#include "test.h"

static daybake_span make_span(const char *date, const char *zone, const char *start, const char *end,
                              double step, int frames) {
  daybake_error err;
  daybake_span sp;
  memset(&sp, 0, sizeof sp);
  if (daybake_date_parse(date, &sp.date, &err) || daybake_timezone_parse(zone, &sp.tz, &err) ||
      daybake_time_spec_parse(start, &sp.start, &err) || daybake_time_spec_parse(end, &sp.end, &err)) {
    fprintf(stderr, "bad span: %s\n", err.message);
    exit(1);
  }
  sp.step_minutes = step;
  sp.frames = frames;
  return sp;
}

static daybake_site place(double lat, double lon) {
  daybake_site s;
  daybake_site_default(&s);
  s.latitude_deg = lat;
  s.longitude_deg = lon;
  return s;
}

static int sane(const daybake_sun_frame *f, int n) {
  for (int i = 0; i < n; i++) {
    const daybake_sun_position *p = &f[i].pos;
    if (!(p->elevation_deg >= -90.0 && p->elevation_deg <= 90.0)) return 0;
    if (!(p->azimuth_deg >= 0.0 && p->azimuth_deg < 360.0)) return 0;
    if (!isfinite(p->zenith_deg) || fabs(p->zenith_deg + p->elevation_deg - 90.0) > 1e-9) return 0;
  }
  return 1;
}

static void polar(void) {
  daybake_error err;
  char warning[512];
  daybake_sun_frame *f;
  int n;
  daybake_site s = place(78.22, 15.65);
  daybake_sun_day day;
  daybake_span sp = make_span("2026-06-21", "Arctic/Longyearbyen", "sunrise", "sunset", 60.0, 0);
  CHECK_OK(daybake_sun_day_events(&s, &sp.tz, sp.date, &day, &err), &err);
  CHECK(day.kind == DAYBAKE_DAY_POLAR_DAY);
  CHECK(isnan(day.sunrise_utc) && isnan(day.sunset_utc) && isfinite(day.transit_utc));
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(n == 25); /* 00:00 .. 24:00 local (CEST), hourly */
  CHECK(strstr(warning, "no sunrise on 2026-06-21 at 78.2200, 15.6500 (polar day): span starts at 00:00") != NULL);
  CHECK(strstr(warning, "no sunset on 2026-06-21") != NULL && strstr(warning, "ends at 24:00") != NULL);
  CHECK(!strcmp(f[0].local_text, "2026-06-21T00:00:00+02:00"));
  CHECK(!strcmp(f[n - 1].local_text, "2026-06-22T00:00:00+02:00"));
  int above = 1;
  for (int i = 0; i < n; i++) above &= f[i].pos.elevation_deg > 0.0;
  CHECK(above);
  /* Midnight sun: lowest near local solar midnight, in the north. */
  CHECK(f[0].pos.azimuth_deg > 300.0 || f[0].pos.azimuth_deg < 60.0);
  free(f);

  sp = make_span("2026-12-21", "Arctic/Longyearbyen", "sunrise", "sunset", 30.0, 0);
  CHECK_OK(daybake_sun_day_events(&s, &sp.tz, sp.date, &day, &err), &err);
  CHECK(day.kind == DAYBAKE_DAY_POLAR_NIGHT);
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(n == 49);
  CHECK(strstr(warning, "no sunrise on 2026-12-21 at 78.2200, 15.6500 (polar night): span starts at 00:00") != NULL);
  int below = 1;
  for (int i = 0; i < n; i++) below &= f[i].pos.elevation_deg < 0.0;
  CHECK(below);
  CHECK(!strcmp(f[0].local_text, "2026-12-21T00:00:00+01:00"));
  free(f);

  /* A clock span gives no warning; noon works on a polar day. */
  sp = make_span("2026-06-21", "Arctic/Longyearbyen", "06:00", "noon", 15.0, 0);
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(warning[0] == '\0');
  CHECK(n > 20 && f[n - 1].utc <= day.transit_utc + 1.0);
  free(f);
}

static void poles_and_date_line(void) {
  daybake_error err;
  char warning[512];
  daybake_sun_frame *f;
  int n;
  /* North pole in June: polar day; the elevation barely changes over the day (~declination). */
  daybake_site s = place(90.0, 0.0);
  daybake_span sp = make_span("2026-06-21", "UTC", "sunrise", "sunset", 120.0, 0);
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(strstr(warning, "polar day") != NULL);
  CHECK(sane(f, n));
  for (int i = 0; i < n; i++) CHECK_NEAR(f[i].pos.elevation_true_deg, 23.43, 0.05);
  free(f);
  s = place(-90.0, 0.0);
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(strstr(warning, "polar night") != NULL);
  CHECK(sane(f, n) && f[n / 2].pos.elevation_deg < -23.0);
  free(f);

  /* Kiritimati (+14:00, longitude -157.4) and Pago Pago (-11:00, 170.7 W): local days 25 h apart
   * in UTC, yet each has its sunrise in the local morning and sunset in the local evening. */
  const char *zone[2] = {"Pacific/Kiritimati", "Pacific/Pago_Pago"};
  double lat[2] = {1.87, -14.28}, lon[2] = {-157.4, -170.7};
  for (int z = 0; z < 2; z++) {
    s = place(lat[z], lon[z]);
    sp = make_span("2026-06-21", zone[z], "sunrise", "sunset", 30.0, 0);
    CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
    CHECK(warning[0] == '\0' && sane(f, n));
    CHECK(!strncmp(f[0].local_text, "2026-06-21T0", 12)); /* a morning */
    CHECK(!strncmp(f[n - 1].local_text, "2026-06-21T1", 12));
    CHECK_NEAR(f[0].pos.elevation_true_deg, -0.8333, 0.05); /* sunrise: SPA horizon h0 = -0.8333 */
    free(f);
  }
  /* Longitudes -180 and 180 are the same meridian. */
  daybake_site a = place(10.0, -180.0), b = place(10.0, 180.0);
  daybake_sun_position pa, pb;
  CHECK_OK(daybake_sun_position_at(&a, 1.78e9, &pa, &err), &err);
  CHECK_OK(daybake_sun_position_at(&b, 1.78e9, &pb, &err), &err);
  CHECK_NEAR(pa.azimuth_deg, pb.azimuth_deg, 1e-9);
  CHECK_NEAR(pa.elevation_deg, pb.elevation_deg, 1e-9);
}

static void dst_days(void) {
  daybake_error err;
  char warning[256];
  daybake_sun_frame *f;
  int n;
  daybake_site s = place(48.8566, 2.3522);
  /* Spring forward: 00:00 .. 06:00 local is 5 real hours; 30 min steps give 11 frames. */
  daybake_span sp = make_span("2026-03-29", "Europe/Paris", "00:00", "06:00", 30.0, 0);
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(n == 11);
  int even = 1;
  for (int i = 1; i < n; i++) even &= fabs(f[i].utc - f[i - 1].utc - 1800.0) < 1e-6;
  CHECK(even);
  CHECK(!strcmp(f[0].local_text, "2026-03-29T00:00:00+01:00") && f[0].utc_offset_s == 3600);
  CHECK(!strcmp(f[3].local_text, "2026-03-29T01:30:00+01:00"));
  CHECK(!strcmp(f[4].local_text, "2026-03-29T03:00:00+02:00") && f[4].utc_offset_s == 7200);
  CHECK(!strcmp(f[4].utc_text, "2026-03-29T01:00:00Z"));
  free(f);
  /* Fall back: 00:00 .. 06:00 local is 7 real hours; the 02:xx labels come twice. */
  sp = make_span("2026-10-25", "Europe/Paris", "00:00", "06:00", 60.0, 0);
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(n == 8);
  CHECK(!strcmp(f[2].local_text, "2026-10-25T02:00:00+02:00"));
  CHECK(!strcmp(f[3].local_text, "2026-10-25T02:00:00+01:00"));
  CHECK(f[3].utc - f[2].utc == 3600.0);
  free(f);
  /* Sunrise/sunset on the DST day still work (CEST). */
  sp = make_span("2026-03-29", "Europe/Paris", "sunrise", "sunset", 60.0, 0);
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(!strncmp(f[0].local_text, "2026-03-29T07:", 14)); /* ~07:24 CEST */
  CHECK(f[0].utc_offset_s == 7200);
  free(f);
}

static void spacing_and_errors(void) {
  daybake_error err;
  char warning[256];
  daybake_sun_frame *f;
  int n;
  daybake_site s = place(45.0, 6.0);
  /* 7 minutes into 60: 0, 7, ..., 56 (9 frames); the end itself is not hit. */
  daybake_span sp = make_span("2026-06-01", "+02:00", "10:00", "11:00", 7.0, 0);
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(n == 9);
  CHECK(!strcmp(f[n - 1].local_text, "2026-06-01T10:56:00+02:00"));
  free(f);
  /* 20 minutes does divide: the end is included. */
  sp.step_minutes = 20.0;
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(n == 4 && !strcmp(f[3].local_text, "2026-06-01T11:00:00+02:00"));
  free(f);
  /* N frames: start and end included, evenly spaced. */
  sp.step_minutes = 0.0;
  sp.frames = 5;
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(n == 5 && f[4].utc - f[0].utc == 3600.0 && f[1].utc - f[0].utc == 900.0);
  CHECK(f[2].index == 2);
  free(f);
  sp.frames = 1;
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(n == 1 && !strcmp(f[0].utc_text, "2026-06-01T08:00:00Z"));
  free(f);
  /* End before start. */
  sp = make_span("2026-06-01", "+02:00", "12:00", "11:00", 10.0, 0);
  CHECK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "before it starts") != NULL);
  sp = make_span("2026-06-01", "+02:00", "sunset", "sunrise", 10.0, 0);
  CHECK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err) == DAYBAKE_E_INVALID);
  /* Neither step nor frames, or both. */
  sp = make_span("2026-06-01", "+02:00", "10:00", "11:00", 0.0, 0);
  CHECK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err) == DAYBAKE_E_INVALID);
  sp.step_minutes = 5.0;
  sp.frames = 3;
  CHECK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err) == DAYBAKE_E_INVALID);
  /* A tiny step: the message bounds the count instead of printing a 300-digit number. */
  sp = make_span("2026-06-01", "+02:00", "10:00", "11:00", 1e-300, 0);
  CHECK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "more than the frame limit") && strlen(err.message) < 160, "%s", err.message);
  /* Leap day accepted (2023-02-29 is rejected by the date parser, see test_timezone). */
  sp = make_span("2024-02-29", "Europe/Paris", "sunrise", "sunset", 60.0, 0);
  CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
  CHECK(n >= 10 && !strncmp(f[0].local_text, "2024-02-29T", 11));
  free(f);
}

static void far_years(void) {
  daybake_error err;
  char warning[256];
  daybake_sun_frame *f;
  int n;
  daybake_site s = place(45.0, 6.0);
  const char *dates[4] = {"1900-06-21", "2100-06-21", "-2000-06-21", "6000-06-21"};
  double dts[4] = {NAN, NAN, 47000.0, 170000.0};
  for (int k = 0; k < 4; k++) {
    s.delta_t_s = dts[k];
    daybake_span sp = make_span(dates[k], "Europe/Paris", "sunrise", "sunset", 60.0, 0);
    CHECK_OK(daybake_sun_frames(&s, &sp, &f, &n, warning, sizeof warning, &err), &err);
    CHECK_MSG(n >= 14 && n <= 17 && sane(f, n), "%s: %d frames", dates[k], n);
    /* Near the June solstice the noon sun at 45 N stands ~68 deg high in every era (the
     * obliquity drifts between 22.1 and 24.5 deg, and the seasons drift by weeks over 8000 years). */
    double top = -90;
    for (int i = 0; i < n; i++) top = fmax(top, f[i].pos.elevation_deg);
    CHECK_MSG(top > 55.0 && top < 70.0, "%s: highest %g", dates[k], top);
    if (isnan(dts[k])) CHECK(fabs(f[0].pos.delta_t_s - daybake_delta_t_model(k == 0 ? 1900.47 : 2100.47)) < 1.0);
    else CHECK(f[0].pos.delta_t_s == dts[k]);
    free(f);
  }
}

int main(void) {
  polar();
  poles_and_date_line();
  dst_days();
  spacing_and_errors();
  far_years();
  return test_done();
}
