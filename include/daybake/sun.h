/* Sun path: NREL's Solar Position Algorithm (Reda & Andreas 2004/2008), time zones from the
 * system tz database, and the list of frames a day's span yields.
 *
 * Azimuth is degrees clockwise from north (0 N, 90 E, 180 S, 270 W), elevation degrees above the
 * horizon. Instants are UTC seconds since 1970-01-01T00:00:00Z as double (the proleptic
 * Gregorian calendar is used for labels at every year, -2000 .. 6000 included). */
#ifndef DAYBAKE_SUN_H
#define DAYBAKE_SUN_H

#include "daybake/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct daybake_site {
  double latitude_deg;    /* -90 .. 90, north positive */
  double longitude_deg;   /* -180 .. 180, east positive */
  double elevation_m;     /* site height above sea level, metres */
  double pressure_hpa;    /* annual mean local pressure, for refraction (default 1013.25) */
  double temperature_c;   /* annual mean local temperature, for refraction (default 15) */
  double delta_t_s;       /* TT - UT1 in seconds; NaN means "from the Espenak & Meeus model" */
  int refraction;         /* 1: elevation includes SPA's atmospheric refraction (default 1) */
} daybake_site;

void daybake_site_default(daybake_site *site); /* 0,0,0 m, 1013.25 hPa, 15 C, delta T model, refraction on */

typedef struct daybake_sun_position {
  double azimuth_deg;        /* [0, 360), clockwise from north (topocentric) */
  double elevation_deg;      /* refracted when site->refraction, else equal to elevation_true_deg */
  double zenith_deg;         /* 90 - elevation_deg */
  double elevation_true_deg; /* topocentric elevation without refraction */
  double delta_t_s;          /* the delta T that was used */
} daybake_sun_position;

/* Topocentric sun position at a UTC instant. */
daybake_status daybake_sun_position_at(const daybake_site *site, double utc,
                                       daybake_sun_position *out, daybake_error *err);

/* Delta T (TT - UT) in seconds from Espenak & Meeus' polynomials, for a decimal year. */
double daybake_delta_t_model(double decimal_year);

/* Unit vector toward the sun in grid space (east, up, south):
 * (sin(az)cos(el), sin(el), -cos(az)cos(el)) with az = azimuth - north_offset. */
void daybake_sun_direction(double azimuth_deg, double elevation_deg, double north_offset_deg,
                           double dir[3]);

/* ---- Time zones and calendar ---- */

typedef struct daybake_timezone {
  char name[64];  /* IANA name ("Europe/Paris") or the fixed offset as given ("+02:00") */
  int fixed;      /* 1: fixed offset, 0: rules from the system tz database */
  int offset_s;   /* for fixed offsets: seconds east of UTC */
} daybake_timezone;

/* Accepts an IANA zone name present in the system tz database, "UTC"/"Z", or a fixed offset
 * "+HH:MM" / "-HH:MM" / "+HH". Unknown names are an error naming the value; a zone whose file
 * is damaged is DAYBAKE_E_FORMAT naming the file. */
daybake_status daybake_timezone_parse(const char *spec, daybake_timezone *tz, daybake_error *err);

/* Seconds east of UTC in force at a UTC instant (daylight saving applied). */
daybake_status daybake_timezone_offset(const daybake_timezone *tz, double utc, int *offset_s,
                                       daybake_error *err);

typedef struct daybake_date { int year, month, day; } daybake_date;

/* "YYYY-MM-DD", years -2000 .. 6000 (a leading '-' for years before 1). Rejects 2026-02-30. */
daybake_status daybake_date_parse(const char *text, daybake_date *date, daybake_error *err);

/* "YYYY-MM-DDTHH:MM:SSZ" (fractional seconds allowed) -> UTC seconds. */
daybake_status daybake_utc_parse(const char *text, double *utc, daybake_error *err);

/* Local wall-clock time on a date in a zone -> UTC. A time in a daylight-saving gap is moved
 * forward by the gap; an ambiguous time (the repeated hour) takes the first occurrence. */
daybake_status daybake_local_to_utc(const daybake_timezone *tz, daybake_date date,
                                    double seconds_of_day, double *utc, daybake_error *err);

/* "2026-06-21T04:12:00Z" (whole seconds, rounded). buf >= 32 bytes. */
void daybake_format_utc(double utc, char *buf, int size);
/* "2026-06-21T06:12:00+02:00" in the zone. buf >= 40 bytes. */
daybake_status daybake_format_local(const daybake_timezone *tz, double utc, char *buf, int size,
                                    daybake_error *err);

/* ---- Sun events of a local day ---- */

typedef enum daybake_day_kind {
  DAYBAKE_DAY_NORMAL = 0,      /* the sun rises and sets on this date */
  DAYBAKE_DAY_POLAR_DAY = 1,   /* the sun never sets (no sunrise, no sunset) */
  DAYBAKE_DAY_POLAR_NIGHT = 2  /* the sun never rises */
} daybake_day_kind;

typedef struct daybake_sun_day {
  daybake_day_kind kind;
  double sunrise_utc, transit_utc, sunset_utc; /* UTC seconds; sunrise/sunset NaN unless NORMAL */
} daybake_sun_day;

/* SPA's sunrise, transit and sunset for a local date (refraction 0.5667 deg, sun radius 0.26667). */
daybake_status daybake_sun_day_events(const daybake_site *site, const daybake_timezone *tz,
                                      daybake_date date, daybake_sun_day *out, daybake_error *err);

/* ---- Frame lists ---- */

typedef enum daybake_time_kind {
  DAYBAKE_TIME_CLOCK = 0, DAYBAKE_TIME_SUNRISE, DAYBAKE_TIME_SUNSET, DAYBAKE_TIME_NOON
} daybake_time_kind;

typedef struct daybake_time_spec {
  daybake_time_kind kind;
  double seconds_of_day; /* for CLOCK: 0 .. 86400 (24:00 allowed as the end) */
} daybake_time_spec;

/* "HH:MM", "HH:MM:SS", "sunrise", "sunset" or "noon" (solar transit). */
daybake_status daybake_time_spec_parse(const char *text, daybake_time_spec *t, daybake_error *err);

typedef struct daybake_span {
  daybake_date date;
  daybake_timezone tz;
  daybake_time_spec start, end;
  double step_minutes; /* > 0: frames at start + k*step while <= end (end itself only if hit) */
  int frames;          /* > 0 (and step_minutes == 0): N frames evenly spaced, start and end included */
  int max_frames;      /* frame count allowed (step or frames), checked before allocation;
                          0 = DAYBAKE_MAX_FRAMES_DEFAULT */
} daybake_span;

typedef struct daybake_sun_frame {
  int index;
  double utc;
  int utc_offset_s;         /* zone offset at that instant */
  char utc_text[32];
  char local_text[40];
  daybake_sun_position pos;
} daybake_sun_frame;

/* Frames of a span, evenly spaced in UTC (local labels jump on daylight-saving days).
 * Frames with the sun below the horizon are kept (they bake as night).
 * A start or end of sunrise/sunset on a polar day or night clamps to local midnight (00:00, and
 * 24:00 for the end) and writes a warning naming the date and place into `warning`
 * ("" when none). *frames is malloc'ed; free() it. */
daybake_status daybake_sun_frames(const daybake_site *site, const daybake_span *span,
                                  daybake_sun_frame **frames, int *count,
                                  char *warning, int warning_size, daybake_error *err);

/* Stylised sun paths: keyframes "HH:MM[:SS] AZIMUTH ELEVATION; ..." (local clock times on the
 * span's date, increasing), directions interpolated on the sphere (slerp between neighbouring
 * keyframes, held constant outside the first/last). No astronomy or refraction is applied.
 * Frame times come from span->start/end (CLOCK only), step_minutes or frames. */
daybake_status daybake_sun_frames_keyframes(const char *keyframes, const daybake_span *span,
                                            daybake_sun_frame **frames, int *count,
                                            daybake_error *err);

/* Relative clear-sky transmittance of direct sunlight per channel (linear Rec.709 RGB) for a sun
 * at `elevation_deg` (true, unrefracted) seen from `site_elevation_m`: air mass from Kasten &
 * Young (1989), Rayleigh optical depth plus an Angstrom aerosol term scaled by `turbidity`
 * (Linke-style, 2 = very clear, 3 = clear, 6 = hazy). Normalised so that a sun at the zenith at
 * sea level gives (1, 1, 1): lower suns are dimmer and warmer; below the horizon (0, 0, 0). */
void daybake_sun_transmittance(double elevation_deg, double site_elevation_m, double turbidity,
                               double rgb[3]);

/* Total solar irradiance at 1 AU (Kopp & Lean 2011), W/m^2. */
#define DAYBAKE_SOLAR_CONSTANT_WM2 1361.0

/* Clear-sky direct normal irradiance in W/m^2 at a UTC instant for a sun at `elevation_deg`
 * (true): the solar constant scaled by the Earth-Sun distance (Astronomical Almanac) times the
 * same model's absolute transmittance (not normalised), averaged over its three wavelengths as a
 * broadband stand-in. 0 at or below the horizon. About 1000 W/m^2 at the zenith at sea level for
 * turbidity 3. */
double daybake_sun_direct_normal(double utc, double elevation_deg, double site_elevation_m, double turbidity);

#ifdef __cplusplus
}
#endif
#endif
