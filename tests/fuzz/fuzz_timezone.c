/* libFuzzer target: the date, UTC instant, clock time and time-zone parsers (src/sun/timezone.c)
 * and the keyframe list parser (src/sun/frames.c). The input is split at '|' into a date, a
 * zone, a clock time, a UTC instant and a keyframe list; what parses is then converted and
 * formatted, so the calendar arithmetic sees every accepted value. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "daybake/daybake.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > 4096) return 0;
  char *text = fuzz_string(data, size);
  char *part[5] = {"", "", "", "", ""};
  char *p = text;
  for (int i = 0; i < 5 && p; i++) {
    part[i] = p;
    p = strchr(p, '|');
    if (p) *p++ = 0;
  }
  daybake_error err = {0};
  daybake_date date;
  daybake_timezone tz;
  daybake_time_spec ts;
  double utc;
  char buf[64];
  int have_date = daybake_date_parse(part[0], &date, &err) == DAYBAKE_OK;
  int have_tz = daybake_timezone_parse(part[1], &tz, &err) == DAYBAKE_OK;
  int have_time = daybake_time_spec_parse(part[2], &ts, &err) == DAYBAKE_OK;
  if (daybake_utc_parse(part[3], &utc, &err) == DAYBAKE_OK) {
    daybake_format_utc(utc, buf, sizeof buf);
    if (have_tz) (void)daybake_format_local(&tz, utc, buf, sizeof buf, &err);
  }
  if (have_date && have_tz) {
    double sod = have_time && ts.kind == DAYBAKE_TIME_CLOCK ? ts.seconds_of_day : 43200.0;
    if (daybake_local_to_utc(&tz, date, sod, &utc, &err) == DAYBAKE_OK)
      (void)daybake_format_local(&tz, utc, buf, sizeof buf, &err);
    daybake_span span = {.date = date, .tz = tz, .start = {DAYBAKE_TIME_CLOCK, 0.0},
                         .end = {DAYBAKE_TIME_CLOCK, 86400.0}, .frames = 4};
    daybake_sun_frame *f = NULL;
    int n = 0;
    if (daybake_sun_frames_keyframes(part[4], &span, &f, &n, &err) == DAYBAKE_OK) free(f);
  }
  free(text);
  return 0;
}
