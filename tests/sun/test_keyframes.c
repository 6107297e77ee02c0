/* Keyframed (stylised) sun paths: slerp between neighbours on the unit sphere, held outside the
 * first/last keyframe, local clock times on the span's date, and errors naming the bad keyframe. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "daybake/sun.h"
#include "test.h"

static daybake_span span_of(const char *zone, const char *start, const char *end, double step) {
  daybake_error err;
  daybake_span sp;
  memset(&sp, 0, sizeof sp);
  daybake_date_parse("2026-06-21", &sp.date, &err);
  daybake_timezone_parse(zone, &sp.tz, &err);
  daybake_time_spec_parse(start, &sp.start, &err);
  daybake_time_spec_parse(end, &sp.end, &err);
  sp.step_minutes = step;
  return sp;
}

static void interpolation(void) {
  daybake_error err;
  daybake_sun_frame *f;
  int n;
  /* East on the horizon at 06:00, due south 60 up at 12:00, west on the horizon at 18:00. */
  daybake_span sp = span_of("+02:00", "04:00", "20:00", 60.0);
  CHECK_OK(daybake_sun_frames_keyframes("06:00 90 0; 12:00 180 60; 18:00 270 0", &sp, &f, &n, &err), &err);
  CHECK(n == 17);
  /* Held before the first and after the last keyframe. */
  CHECK_NEAR(f[0].pos.azimuth_deg, 90.0, 1e-9);
  CHECK_NEAR(f[0].pos.elevation_deg, 0.0, 1e-9);
  CHECK_NEAR(f[16].pos.azimuth_deg, 270.0, 1e-9);
  /* At a keyframe exactly. */
  CHECK_NEAR(f[8].pos.azimuth_deg, 180.0, 1e-9);
  CHECK_NEAR(f[8].pos.elevation_deg, 60.0, 1e-9);
  /* Midpoint 09:00 of (east, 0) and (south, 60): the normalised sum of the two unit vectors,
   * computed here independently: a = (1, 0, 0), b = (0, sin 60, cos 60) in (east, up, south). */
  double a[3] = {1, 0, 0}, b[3] = {0, sqrt(3.0) / 2.0, 0.5}, m[3], len = 0;
  for (int i = 0; i < 3; i++) { m[i] = a[i] + b[i]; len += m[i] * m[i]; }
  len = sqrt(len);
  double el = asin(m[1] / len) * 180.0 / 3.14159265358979323846;
  double az = atan2(m[0] / len, -m[2] / len) * 180.0 / 3.14159265358979323846;
  if (az < 0) az += 360.0;
  CHECK_NEAR(f[5].pos.elevation_deg, el, 1e-9);
  CHECK_NEAR(f[5].pos.azimuth_deg, az, 1e-9);
  CHECK_NEAR(f[5].pos.elevation_deg, 37.761, 0.001); /* asin(0.866/1.732*...) by hand: 37.76 */
  /* Constant angular speed: 07:00 is one third of the 90-degree arc from east to the 12:00 sun. */
  double d7[3], d6[3];
  daybake_sun_direction(f[3].pos.azimuth_deg, f[3].pos.elevation_deg, 0, d7);
  daybake_sun_direction(90, 0, 0, d6);
  double ang = acos(d7[0] * d6[0] + d7[1] * d6[1] + d7[2] * d6[2]) * 180.0 / 3.14159265358979323846;
  CHECK_NEAR(ang, 90.0 / 6.0, 1e-9); /* arc a->b is 90 deg over 6 h; 07:00 is 1 h in */
  /* Stylised: no astronomy. */
  CHECK(f[5].pos.delta_t_s == 0.0 && f[5].pos.elevation_true_deg == f[5].pos.elevation_deg);
  CHECK(!strcmp(f[0].local_text, "2026-06-21T04:00:00+02:00") && !strcmp(f[0].utc_text, "2026-06-21T02:00:00Z"));
  free(f);

  /* Azimuth wrap: 350 -> 10 passes north, not south. */
  sp = span_of("UTC", "00:00", "02:00", 60.0);
  CHECK_OK(daybake_sun_frames_keyframes("00:00 350 10; 02:00:00 10 10;", &sp, &f, &n, &err), &err);
  CHECK(n == 3);
  CHECK(f[1].pos.azimuth_deg < 1e-6 || f[1].pos.azimuth_deg > 360.0 - 1e-6);
  CHECK(f[1].pos.elevation_deg > 10.0); /* the great circle bows upward */
  free(f);
}

static void errors(void) {
  daybake_error err;
  daybake_sun_frame *f = NULL;
  int n;
  daybake_span sp = span_of("UTC", "06:00", "18:00", 60.0);
  CHECK(daybake_sun_frames_keyframes("06:00 90 0; 12:00 south 60", &sp, &f, &n, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "keyframe 2 '12:00 south 60'") != NULL);
  CHECK(daybake_sun_frames_keyframes("06:00 90 0; 25:00 180 60", &sp, &f, &n, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "25:00 180 60") != NULL);
  CHECK(daybake_sun_frames_keyframes("06:00 90 95", &sp, &f, &n, &err) == DAYBAKE_E_INVALID);
  /* decimal only, as everywhere in a preset */
  CHECK(daybake_sun_frames_keyframes("06:00 0x5a 0; 12:00 180 60", &sp, &f, &n, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_sun_frames_keyframes("06:00 90 0; 12:00 180 nan", &sp, &f, &n, &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_sun_frames_keyframes("12:00 90 10; 11:00 180 20", &sp, &f, &n, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "not later") != NULL);
  CHECK(daybake_sun_frames_keyframes("06:00 90 0; 12:00 270 0", &sp, &f, &n, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "opposite") != NULL);
  CHECK(daybake_sun_frames_keyframes("  ;  ", &sp, &f, &n, &err) == DAYBAKE_E_INVALID);
  sp = span_of("UTC", "sunrise", "18:00", 60.0);
  CHECK(daybake_sun_frames_keyframes("06:00 90 0", &sp, &f, &n, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "sunrise") != NULL);
  CHECK(f == NULL);
}

int main(void) {
  interpolation();
  errors();
  return test_done();
}
