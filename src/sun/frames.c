/* A local day's sun events and the frame lists a span yields: astronomical (SPA at each frame)
 * or stylised (keyframed directions slerped on the unit sphere, for game day cycles). */
#define _POSIX_C_SOURCE 200809L /* strtok_r under -std=c11 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal.h"
#include "sun/sun_internal.h"


/* "HH:MM" or "HH:MM:SS" -> seconds of day (24:00[:00] allowed); -1 when malformed. */
static double parse_clock(const char *s) {
  int hh = 0, mm = 0, ss = 0, n = 0;
  const char *p = s;
  for (int part = 0; part < 3; part++) {
    int digits = 0, v = 0;
    while (isdigit((unsigned char)*p) && digits < 3) { v = v * 10 + (*p - '0'); p++; digits++; }
    if (digits != 2) return -1;
    if (part == 0) hh = v; else if (part == 1) mm = v; else ss = v;
    n++;
    if (*p == ':' && part < 2) { p++; continue; }
    break;
  }
  if (*p || n < 2) return -1;
  if (mm > 59 || ss > 59 || hh > 24 || (hh == 24 && (mm || ss))) return -1;
  return hh * 3600.0 + mm * 60.0 + ss;
}

daybake_status daybake_time_spec_parse(const char *text, daybake_time_spec *t, daybake_error *err) {
  if (!text) return db_fail(err, DAYBAKE_E_INVALID, "time: NULL");
  daybake_time_spec r = {DAYBAKE_TIME_CLOCK, 0.0};
  if (!strcmp(text, "sunrise")) r.kind = DAYBAKE_TIME_SUNRISE;
  else if (!strcmp(text, "sunset")) r.kind = DAYBAKE_TIME_SUNSET;
  else if (!strcmp(text, "noon") || !strcmp(text, "transit")) r.kind = DAYBAKE_TIME_NOON;
  else {
    r.seconds_of_day = parse_clock(text);
    if (r.seconds_of_day < 0)
      return db_fail(err, DAYBAKE_E_INVALID, "time '%s' is not HH:MM, HH:MM:SS (00:00 .. 24:00), sunrise, sunset or noon", text);
  }
  *t = r;
  return DAYBAKE_OK;
}

static double site_delta_t(const daybake_site *site, double utc) {
  return isnan(site->delta_t_s) ? daybake_delta_t_model(sun_decimal_year(utc)) : site->delta_t_s;
}

/* SPA gives an event as a fraction of the UT day of the date and reduces it to local clock time
 * on that date (its dayfrac_to_local_hr); the same here: the UTC instant, moved by whole days
 * until its local date is the requested one. */
static daybake_status event_on_local_date(const daybake_timezone *tz, int64_t day, double frac,
                                          double *utc, daybake_error *err) {
  double u = (double)day * 86400.0 + frac * 86400.0;
  for (int iter = 0; iter < 4; iter++) {
    int off;
    daybake_status s = daybake_timezone_offset(tz, u, &off, err);
    if (s) return s;
    double local_day = floor((u + off) / 86400.0);
    if (local_day == (double)day) break;
    u += ((double)day - local_day) * 86400.0;
  }
  *utc = u;
  return DAYBAKE_OK;
}

daybake_status daybake_sun_day_events(const daybake_site *site, const daybake_timezone *tz,
                                      daybake_date date, daybake_sun_day *out, daybake_error *err) {
  if (!site || !tz || !out) return db_fail(err, DAYBAKE_E_INVALID, "sun day events: NULL argument");
  char text[32];
  snprintf(text, sizeof text, "%04d-%02d-%02d", date.year, date.month, date.day);
  daybake_date check;
  daybake_status s = daybake_date_parse(text, &check, err);
  if (s) return s;
  if (!(site->latitude_deg >= -90.0 && site->latitude_deg <= 90.0))
    return db_fail(err, DAYBAKE_E_INVALID, "sun day events: latitude %g is outside -90 .. 90", site->latitude_deg);
  if (!(site->longitude_deg >= -180.0 && site->longitude_deg <= 180.0))
    return db_fail(err, DAYBAKE_E_INVALID, "sun day events: longitude %g is outside -180 .. 180", site->longitude_deg);
  int64_t day = sun_days_from_civil(date.year, date.month, date.day);
  double jd0 = (double)day + 2440587.5;
  double dt = site_delta_t(site, (double)day * 86400.0 + 43200.0);
  spa_rts r;
  /* At the poles cos(latitude) is 0 and A.2's hour angle is undefined: nudge inside by 1e-9 deg
   * (the day kind is then decided by the sign of the declination, as it must be). */
  double lat = site->latitude_deg;
  if (lat > 90.0 - 1e-9) lat = 90.0 - 1e-9;
  if (lat < -90.0 + 1e-9) lat = -90.0 + 1e-9;
  spa_rise_transit_set(jd0, dt, lat, site->longitude_deg, &r);
  out->kind = (daybake_day_kind)r.kind;
  out->sunrise_utc = out->sunset_utc = NAN;
  if ((s = event_on_local_date(tz, day, r.transit_frac, &out->transit_utc, err))) return s;
  if (r.kind == 0) {
    if ((s = event_on_local_date(tz, day, r.sunrise_frac, &out->sunrise_utc, err))) return s;
    if ((s = event_on_local_date(tz, day, r.sunset_frac, &out->sunset_utc, err))) return s;
  }
  return DAYBAKE_OK;
}

static const char *time_kind_name(daybake_time_kind k) {
  switch (k) {
  case DAYBAKE_TIME_SUNRISE: return "sunrise";
  case DAYBAKE_TIME_SUNSET: return "sunset";
  case DAYBAKE_TIME_NOON: return "noon";
  default: return "clock";
  }
}

static void append_warning(char *warning, int size, const char *text) {
  if (!warning || size <= 0) return;
  size_t len = strlen(warning);
  if (len + 3 >= (size_t)size) return;
  snprintf(warning + len, (size_t)size - len, "%s%s", len ? "; " : "", text);
}

/* The UTC instant of a span's start or end; polar days/nights clamp sunrise/sunset to midnight. */
static daybake_status resolve_time(const daybake_site *site, const daybake_span *span,
                                   const daybake_time_spec *t, int is_end, daybake_sun_day *day,
                                   int *have_day, double *utc, char *warning, int warning_size,
                                   daybake_error *err) {
  daybake_status s;
  if (t->kind == DAYBAKE_TIME_CLOCK)
    return daybake_local_to_utc(&span->tz, span->date, t->seconds_of_day, utc, err);
  if (!*have_day) {
    if ((s = daybake_sun_day_events(site, &span->tz, span->date, day, err))) return s;
    *have_day = 1;
  }
  if (t->kind == DAYBAKE_TIME_NOON) { *utc = day->transit_utc; return DAYBAKE_OK; }
  if (day->kind == DAYBAKE_DAY_NORMAL) {
    *utc = t->kind == DAYBAKE_TIME_SUNRISE ? day->sunrise_utc : day->sunset_utc;
    return DAYBAKE_OK;
  }
  char msg[256];
  snprintf(msg, sizeof msg, "no %s on %04d-%02d-%02d at %.4f, %.4f (%s): span %s at %s",
           time_kind_name(t->kind), span->date.year, span->date.month, span->date.day,
           site->latitude_deg, site->longitude_deg,
           day->kind == DAYBAKE_DAY_POLAR_DAY ? "polar day" : "polar night",
           is_end ? "ends" : "starts", is_end ? "24:00" : "00:00");
  append_warning(warning, warning_size, msg);
  return daybake_local_to_utc(&span->tz, span->date, is_end ? 86400.0 : 0.0, utc, err);
}

/* The instants of a span: start + k*step while <= end, or N evenly spaced. */
static daybake_status span_instants(const daybake_span *span, double start, double end,
                                    double **out, int *count, daybake_error *err) {
  if (end < start) {
    char a[40], b[40];
    daybake_format_utc(start, a, sizeof a);
    daybake_format_utc(end, b, sizeof b);
    return db_fail(err, DAYBAKE_E_INVALID, "span ends (%s) before it starts (%s)", b, a);
  }
  int n;
  double step;
  /* one limit for both ways of asking, checked before the instants are allocated */
  int limit = span->max_frames > 0 ? span->max_frames : DAYBAKE_MAX_FRAMES_DEFAULT;
  if (span->step_minutes > 0.0 && span->frames > 0)
    return db_fail(err, DAYBAKE_E_INVALID, "span: give either step_minutes (%g) or frames (%d), not both",
                   span->step_minutes, span->frames);
  if (span->step_minutes > 0.0) {
    if (!isfinite(span->step_minutes))
      return db_fail(err, DAYBAKE_E_INVALID, "span: step_minutes %g is not finite", span->step_minutes);
    step = span->step_minutes * 60.0;
    /* A step that does not divide the span stops at the last step <= end; the 1e-9 keeps an end
     * that is hit exactly (up to rounding) in the list. */
    double k = floor((end - start) / step + 1e-9);
    if (k + 1 > limit)
      return db_fail(err, DAYBAKE_E_INVALID, "span: step of %g minutes gives %.4g frames, more than the frame "
                     "limit of %d (raise it with --max-frames)", span->step_minutes, k + 1, limit);
    n = (int)k + 1;
  } else if (span->frames > 0) {
    if (span->frames > limit)
      return db_fail(err, DAYBAKE_E_INVALID, "span: frames %d is more than the frame limit of %d (raise it "
                     "with --max-frames)", span->frames, limit);
    if (span->frames > 1 && end == start)
      return db_fail(err, DAYBAKE_E_INVALID, "span: %d frames asked for but the span is empty (start = end)", span->frames);
    n = span->frames;
    step = n > 1 ? (end - start) / (n - 1) : 0.0;
  } else {
    return db_fail(err, DAYBAKE_E_INVALID, "span: step_minutes (%g) or frames (%d) must be > 0",
                   span->step_minutes, span->frames);
  }
  double *t = db_alloc((size_t)n, sizeof *t, err);
  if (!t) return DAYBAKE_E_NOMEM;
  for (int k = 0; k < n; k++) t[k] = start + k * step;
  if (span->frames > 1 && !(span->step_minutes > 0.0)) t[n - 1] = end;
  *out = t;
  *count = n;
  return DAYBAKE_OK;
}

static daybake_status fill_labels(const daybake_timezone *tz, daybake_sun_frame *f, daybake_error *err) {
  daybake_status s = daybake_timezone_offset(tz, floor(f->utc + 0.5), &f->utc_offset_s, err);
  if (s) return s;
  daybake_format_utc(f->utc, f->utc_text, sizeof f->utc_text);
  return daybake_format_local(tz, f->utc, f->local_text, sizeof f->local_text, err);
}

daybake_status daybake_sun_frames(const daybake_site *site, const daybake_span *span,
                                  daybake_sun_frame **frames, int *count,
                                  char *warning, int warning_size, daybake_error *err) {
  if (!site || !span || !frames || !count) return db_fail(err, DAYBAKE_E_INVALID, "sun frames: NULL argument");
  *frames = NULL;
  *count = 0;
  if (warning && warning_size > 0) warning[0] = '\0';
  daybake_sun_day day;
  int have_day = 0;
  double start, end;
  daybake_status s;
  if ((s = resolve_time(site, span, &span->start, 0, &day, &have_day, &start, warning, warning_size, err))) return s;
  if ((s = resolve_time(site, span, &span->end, 1, &day, &have_day, &end, warning, warning_size, err))) return s;
  double *t;
  int n;
  if ((s = span_instants(span, start, end, &t, &n, err))) return s;
  daybake_sun_frame *f = db_calloc((size_t)n, sizeof *f, err);
  if (!f) { free(t); return DAYBAKE_E_NOMEM; }
  for (int k = 0; k < n; k++) {
    f[k].index = k;
    f[k].utc = t[k];
    if ((s = daybake_sun_position_at(site, t[k], &f[k].pos, err)) || (s = fill_labels(&span->tz, &f[k], err))) {
      free(t);
      free(f);
      return s;
    }
  }
  free(t);
  *frames = f;
  *count = n;
  return DAYBAKE_OK;
}

/* ---- Keyframed (stylised) sun paths ---- */

typedef struct keyframe { double utc; double v[3]; char text[64]; } keyframe;

static void unit_from_angles(double az, double el, double v[3]) { daybake_sun_direction(az, el, 0.0, v); }

static daybake_status parse_keyframes(const char *text, const daybake_span *span, keyframe **out,
                                      int *count, daybake_error *err) {
  size_t len = strlen(text);
  char *copy = db_alloc(len + 1, 1, err);
  if (!copy) return DAYBAKE_E_NOMEM;
  memcpy(copy, text, len + 1);
  int cap = 1;
  for (const char *c = text; *c; c++) cap += *c == ';';
  keyframe *k = db_calloc((size_t)cap, sizeof *k, err);
  if (!k) { free(copy); return DAYBAKE_E_NOMEM; }
  int n = 0, index = 0;
  daybake_status s = DAYBAKE_OK;
  char *save = NULL;
  for (char *seg = strtok_r(copy, ";", &save); seg; seg = strtok_r(NULL, ";", &save)) {
    index++;
    while (isspace((unsigned char)*seg)) seg++;
    char *e = seg + strlen(seg);
    while (e > seg && isspace((unsigned char)e[-1])) *--e = '\0';
    if (!*seg) continue; /* allows a trailing ';' */
    char tstr[32], azs[64], els[64], extra[8];
    int got = sscanf(seg, "%31s %63s %63s %7s", tstr, azs, els, extra);
    double az = 0, el = 0, sod = -1;
    int bad = got != 3;
    if (!bad) {
      sod = parse_clock(tstr);
      bad = db_parse_decimal(azs, &az) || db_parse_decimal(els, &el);
    }
    if (bad || sod < 0 || el < -90.0 || el > 90.0) {
      s = db_fail(err, DAYBAKE_E_INVALID,
                  "keyframe %d '%s' is not 'HH:MM[:SS] AZIMUTH ELEVATION' (elevation -90 .. 90 degrees)", index, seg);
      break;
    }
    snprintf(k[n].text, sizeof k[n].text, "%s", seg);
    if ((s = daybake_local_to_utc(&span->tz, span->date, sod, &k[n].utc, err))) break;
    if (n > 0 && !(k[n].utc > k[n - 1].utc)) {
      s = db_fail(err, DAYBAKE_E_INVALID, "keyframe %d '%s' is not later than the one before ('%s')",
                  index, seg, k[n - 1].text);
      break;
    }
    unit_from_angles(az, el, k[n].v);
    if (n > 0 && k[n].v[0] * k[n - 1].v[0] + k[n].v[1] * k[n - 1].v[1] + k[n].v[2] * k[n - 1].v[2] < -1.0 + 1e-12) {
      s = db_fail(err, DAYBAKE_E_INVALID, "keyframe %d '%s' points opposite to '%s': the path between them is undefined",
                  index, seg, k[n - 1].text);
      break;
    }
    n++;
  }
  free(copy);
  if (!s && n == 0) s = db_fail(err, DAYBAKE_E_INVALID, "keyframes '%s': none given", text);
  if (s) { free(k); return s; }
  *out = k;
  *count = n;
  return DAYBAKE_OK;
}

/* Spherical linear interpolation between unit vectors a and b. */
static void slerp(const double a[3], const double b[3], double t, double out[3]) {
  double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  if (dot > 1.0) dot = 1.0;
  if (dot < -1.0) dot = -1.0;
  double omega = acos(dot), so = sin(omega);
  double wa, wb;
  if (so < 1e-9) { wa = 1.0 - t; wb = t; } /* (nearly) the same direction: a straight blend */
  else { wa = sin((1.0 - t) * omega) / so; wb = sin(t * omega) / so; }
  double n = 0.0;
  for (int i = 0; i < 3; i++) { out[i] = wa * a[i] + wb * b[i]; n += out[i] * out[i]; }
  n = sqrt(n);
  for (int i = 0; i < 3; i++) out[i] /= n;
}

daybake_status daybake_sun_frames_keyframes(const char *keyframes, const daybake_span *span,
                                            daybake_sun_frame **frames, int *count,
                                            daybake_error *err) {
  if (!keyframes || !span || !frames || !count) return db_fail(err, DAYBAKE_E_INVALID, "keyframes: NULL argument");
  *frames = NULL;
  *count = 0;
  if (span->start.kind != DAYBAKE_TIME_CLOCK || span->end.kind != DAYBAKE_TIME_CLOCK)
    return db_fail(err, DAYBAKE_E_INVALID, "keyframed sun: span %s '%s' needs a clock time (HH:MM); "
                   "sunrise, sunset and noon only exist for the astronomical sun",
                   span->start.kind != DAYBAKE_TIME_CLOCK ? "start" : "end",
                   time_kind_name(span->start.kind != DAYBAKE_TIME_CLOCK ? span->start.kind : span->end.kind));
  keyframe *k;
  int nk;
  daybake_status s = parse_keyframes(keyframes, span, &k, &nk, err);
  if (s) return s;
  double start, end, *t;
  int n;
  if ((s = daybake_local_to_utc(&span->tz, span->date, span->start.seconds_of_day, &start, err)) ||
      (s = daybake_local_to_utc(&span->tz, span->date, span->end.seconds_of_day, &end, err)) ||
      (s = span_instants(span, start, end, &t, &n, err))) {
    free(k);
    return s;
  }
  daybake_sun_frame *f = db_calloc((size_t)n, sizeof *f, err);
  if (!f) { free(k); free(t); return DAYBAKE_E_NOMEM; }
  for (int i = 0; i < n; i++) {
    double v[3];
    if (t[i] <= k[0].utc) memcpy(v, k[0].v, sizeof v);
    else if (t[i] >= k[nk - 1].utc) memcpy(v, k[nk - 1].v, sizeof v);
    else {
      int j = 0;
      while (j + 1 < nk && k[j + 1].utc < t[i]) j++;
      slerp(k[j].v, k[j + 1].v, (t[i] - k[j].utc) / (k[j + 1].utc - k[j].utc), v);
    }
    /* Back from (east, up, south) to azimuth (clockwise from north) and elevation. */
    double el = db_deg(asin(fmax(-1.0, fmin(1.0, v[1]))));
    double az = db_wrap360(db_deg(atan2(v[0], -v[2])));
    f[i].index = i;
    f[i].utc = t[i];
    f[i].pos.azimuth_deg = az;
    f[i].pos.elevation_deg = el;
    f[i].pos.elevation_true_deg = el;
    f[i].pos.zenith_deg = 90.0 - el;
    f[i].pos.delta_t_s = 0.0;
    if ((s = fill_labels(&span->tz, &f[i], err))) { free(k); free(t); free(f); return s; }
  }
  free(k);
  free(t);
  *frames = f;
  *count = n;
  return DAYBAKE_OK;
}
