/* daybake sun: prints the sun's position (SPA) for a place at one UTC instant or over a local
 * day's span, one CSV or JSON row per instant, with the grid-space direction toward the sun. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "daybake/sun.h"

static void sun_usage(FILE *f) {
  fputs(
    "usage: daybake sun --lat DEG --lon DEG [site options] --utc YYYY-MM-DDTHH:MM:SSZ [--tz ZONE]\n"
    "       daybake sun --lat DEG --lon DEG [site options] --date YYYY-MM-DD --tz ZONE\n"
    "                   [--start T] [--end T] [--step MINUTES | --frames N]\n"
    "\n"
    "Prints the topocentric sun position (NREL SPA) per instant: utc, local, azimuth_deg\n"
    "(clockwise from north), elevation_deg, zenith_deg, and the unit vector toward the sun in\n"
    "grid space dir_east, dir_up, dir_south (north offset 0).\n"
    "\n"
    "place:\n"
    "  --lat DEG              latitude, -90 .. 90, north positive (required)\n"
    "  --lon DEG              longitude, -180 .. 180, east positive (required)\n"
    "  --site-elevation M     height above sea level in metres (default 0)\n"
    "  --pressure HPA         annual mean pressure for refraction (default 1013.25)\n"
    "  --temperature C        annual mean temperature for refraction (default 15)\n"
    "  --no-refraction        elevation without atmospheric refraction\n"
    "  --delta-t S            TT - UT in seconds (default: Espenak & Meeus model)\n"
    "time:\n"
    "  --utc TIME             one instant, YYYY-MM-DDTHH:MM:SS[.fff]Z; the local column is UTC\n"
    "                         unless --tz is given\n"
    "  --date YYYY-MM-DD      a local day (years -2000 .. 6000), with --tz\n"
    "  --tz ZONE              IANA name (Europe/Paris), UTC, Z or a fixed offset (+05:30)\n"
    "  --start T              HH:MM[:SS], sunrise, sunset or noon (default sunrise)\n"
    "  --end T                HH:MM[:SS] (24:00 allowed), sunrise, sunset or noon (default sunset)\n"
    "  --step MINUTES         frames every MINUTES from start while <= end (default 60)\n"
    "  --frames N             N frames evenly spaced in UTC, start and end included\n"
    "output:\n"
    "  --format csv|json      (default csv)\n"
    "  --help                 this text\n"
    "\n"
    "On a polar day or night a sunrise/sunset start or end becomes local 00:00 / 24:00 and a\n"
    "warning is printed to stderr. Exit codes: 0 ok, 1 failure, 2 bad arguments.\n", f);
}

typedef struct row { char utc[32], local[40]; daybake_sun_position pos; } row;

static void print_rows(const row *rows, int n, int json, const daybake_site *site, const char *zone,
                       const char *warning) {
  if (!json) {
    printf("utc,local,azimuth_deg,elevation_deg,zenith_deg,dir_east,dir_up,dir_south\n");
    for (int i = 0; i < n; i++) {
      double d[3];
      daybake_sun_direction(rows[i].pos.azimuth_deg, rows[i].pos.elevation_deg, 0.0, d);
      printf("%s,%s,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f\n", rows[i].utc, rows[i].local, rows[i].pos.azimuth_deg,
             rows[i].pos.elevation_deg, rows[i].pos.zenith_deg, d[0], d[1], d[2]);
    }
    return;
  }
  printf("{\n  \"latitude_deg\": %.6f,\n  \"longitude_deg\": %.6f,\n  \"site_elevation_m\": %.3f,\n",
         site->latitude_deg, site->longitude_deg, site->elevation_m);
  printf("  \"refraction\": %s,\n  \"timezone\": \"%s\",\n", site->refraction ? "true" : "false", zone);
  printf("  \"warning\": ");
  if (warning && *warning) {
    putchar('"');
    for (const char *c = warning; *c; c++) {
      if (*c == '"' || *c == '\\') putchar('\\');
      putchar(*c);
    }
    printf("\",\n");
  } else {
    printf("null,\n");
  }
  printf("  \"frames\": [");
  for (int i = 0; i < n; i++) {
    double d[3];
    daybake_sun_direction(rows[i].pos.azimuth_deg, rows[i].pos.elevation_deg, 0.0, d);
    printf("%s\n    {\"utc\": \"%s\", \"local\": \"%s\", \"azimuth_deg\": %.6f, \"elevation_deg\": %.6f, "
           "\"zenith_deg\": %.6f, \"elevation_true_deg\": %.6f, \"delta_t_s\": %.3f, "
           "\"dir_east\": %.9f, \"dir_up\": %.9f, \"dir_south\": %.9f}",
           i ? "," : "", rows[i].utc, rows[i].local, rows[i].pos.azimuth_deg, rows[i].pos.elevation_deg,
           rows[i].pos.zenith_deg, rows[i].pos.elevation_true_deg, rows[i].pos.delta_t_s, d[0], d[1], d[2]);
  }
  printf("\n  ]\n}\n");
}

static int bad_value(const char *opt, const char *value, const char *what) {
  cli_error("sun: %s '%s': %s", opt, value, what);
  return 2;
}

static int exit_for(daybake_status s) { return s == DAYBAKE_E_INVALID ? 2 : 1; }

int cmd_sun(int argc, char **argv) {
  daybake_site site;
  daybake_site_default(&site);
  const char *utc_text = NULL, *date_text = NULL, *tz_text = NULL, *start_text = "sunrise", *end_text = "sunset";
  const char *step_text = NULL, *frames_text = NULL, *format = "csv";
  int have_lat = 0, have_lon = 0;

  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) { sun_usage(stdout); return 0; }
    if (!strcmp(a, "--no-refraction")) { site.refraction = 0; continue; }
    /* Every other option takes a value, as "--opt VALUE" or "--opt=VALUE". */
    char name[64];
    const char *value = NULL;
    const char *eq = strchr(a, '=');
    if (strncmp(a, "--", 2) != 0) { cli_error("sun: unexpected argument '%s' (try daybake sun --help)", a); return 2; }
    if (eq) {
      size_t len = (size_t)(eq - a);
      if (len >= sizeof name) len = sizeof name - 1;
      memcpy(name, a, len);
      name[len] = '\0';
      value = eq + 1;
    } else {
      snprintf(name, sizeof name, "%s", a);
    }
    static const char *known[] = {"--lat", "--lon", "--site-elevation", "--pressure", "--temperature",
                                  "--delta-t", "--utc", "--date", "--tz", "--start", "--end", "--step",
                                  "--frames", "--format", NULL};
    int k = 0;
    while (known[k] && strcmp(known[k], name)) k++;
    if (!known[k]) { cli_error("sun: unknown option '%s' (try daybake sun --help)", a); return 2; }
    if (!value) {
      if (i + 1 >= argc) { cli_error("sun: option %s needs a value", name); return 2; }
      value = argv[++i];
    }
    double v;
    if (!strcmp(name, "--lat")) {
      if (cli_parse_double(value, &v) || v < -90.0 || v > 90.0) return bad_value(name, value, "latitude must be -90 .. 90");
      site.latitude_deg = v;
      have_lat = 1;
    } else if (!strcmp(name, "--lon")) {
      if (cli_parse_double(value, &v) || v < -180.0 || v > 180.0) return bad_value(name, value, "longitude must be -180 .. 180");
      site.longitude_deg = v;
      have_lon = 1;
    } else if (!strcmp(name, "--site-elevation")) {
      if (cli_parse_double(value, &v) || v < -500.0 || v > 100000.0) return bad_value(name, value, "metres, -500 .. 100000");
      site.elevation_m = v;
    } else if (!strcmp(name, "--pressure")) {
      if (cli_parse_double(value, &v) || v < 0.0 || v > 5000.0) return bad_value(name, value, "hPa, 0 .. 5000");
      site.pressure_hpa = v;
    } else if (!strcmp(name, "--temperature")) {
      if (cli_parse_double(value, &v) || v <= -273.0 || v > 6000.0) return bad_value(name, value, "degrees C, above -273");
      site.temperature_c = v;
    } else if (!strcmp(name, "--delta-t")) {
      if (cli_parse_double(value, &v) || fabs(v) > 1.0e6) return bad_value(name, value, "seconds, a number");
      site.delta_t_s = v;
    } else if (!strcmp(name, "--utc")) utc_text = value;
    else if (!strcmp(name, "--date")) date_text = value;
    else if (!strcmp(name, "--tz")) tz_text = value;
    else if (!strcmp(name, "--start")) start_text = value;
    else if (!strcmp(name, "--end")) end_text = value;
    else if (!strcmp(name, "--step")) step_text = value;
    else if (!strcmp(name, "--frames")) frames_text = value;
    else if (!strcmp(name, "--format")) {
      if (strcmp(value, "csv") && strcmp(value, "json")) return bad_value(name, value, "must be csv or json");
      format = value;
    }
  }
  if (!have_lat) { cli_error("sun: --lat is required (try daybake sun --help)"); return 2; }
  if (!have_lon) { cli_error("sun: --lon is required (try daybake sun --help)"); return 2; }
  if (!utc_text == !date_text) { cli_error("sun: give exactly one of --utc or --date"); return 2; }
  int json = !strcmp(format, "json");

  daybake_error err = {0};
  daybake_status s;
  daybake_timezone tz;
  if (tz_text && (s = daybake_timezone_parse(tz_text, &tz, &err))) {
    cli_error("sun: --tz: %s", err.message);
    return exit_for(s);
  }

  if (utc_text) {
    if (step_text || frames_text) { cli_error("sun: --step and --frames need --date, not --utc"); return 2; }
    row r;
    double utc;
    if ((s = daybake_utc_parse(utc_text, &utc, &err))) { cli_error("sun: --utc: %s", err.message); return exit_for(s); }
    if ((s = daybake_sun_position_at(&site, utc, &r.pos, &err))) { cli_error("sun: %s", err.message); return exit_for(s); }
    daybake_format_utc(utc, r.utc, sizeof r.utc);
    if (tz_text) {
      if ((s = daybake_format_local(&tz, utc, r.local, sizeof r.local, &err))) { cli_error("sun: %s", err.message); return exit_for(s); }
    } else {
      snprintf(r.local, sizeof r.local, "%s", r.utc);
    }
    print_rows(&r, 1, json, &site, tz_text ? tz.name : "UTC", NULL);
    return 0;
  }

  if (!tz_text) { cli_error("sun: --date needs --tz (an IANA zone such as Europe/Paris, UTC or +02:00)"); return 2; }
  daybake_span span;
  memset(&span, 0, sizeof span);
  span.tz = tz;
  if ((s = daybake_date_parse(date_text, &span.date, &err))) { cli_error("sun: --date: %s", err.message); return exit_for(s); }
  if ((s = daybake_time_spec_parse(start_text, &span.start, &err))) { cli_error("sun: --start: %s", err.message); return exit_for(s); }
  if ((s = daybake_time_spec_parse(end_text, &span.end, &err))) { cli_error("sun: --end: %s", err.message); return exit_for(s); }
  if (step_text && frames_text) { cli_error("sun: give --step or --frames, not both"); return 2; }
  if (frames_text) {
    int n;
    if (cli_parse_int(frames_text, &n) || n < 1) return bad_value("--frames", frames_text, "a whole number >= 1");
    span.frames = n;
  } else {
    double step = 60.0;
    if (step_text && (cli_parse_double(step_text, &step) || step <= 0.0))
      return bad_value("--step", step_text, "minutes, a number > 0");
    span.step_minutes = step;
  }
  daybake_sun_frame *frames = NULL;
  int count = 0;
  char warning[512];
  if ((s = daybake_sun_frames(&site, &span, &frames, &count, warning, sizeof warning, &err))) {
    cli_error("sun: %s", err.message);
    return exit_for(s);
  }
  if (*warning) cli_error("sun: warning: %s", warning);
  row *rows = calloc((size_t)count, sizeof *rows);
  if (!rows) { free(frames); cli_error("sun: out of memory for %d rows", count); return 1; }
  for (int i = 0; i < count; i++) {
    memcpy(rows[i].utc, frames[i].utc_text, sizeof rows[i].utc);
    memcpy(rows[i].local, frames[i].local_text, sizeof rows[i].local);
    rows[i].pos = frames[i].pos;
  }
  print_rows(rows, count, json, &site, tz.name, warning);
  free(rows);
  free(frames);
  return 0;
}
