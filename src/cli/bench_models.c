/* daybake bench --models: how much each optional model (refraction, curvature, sun disk,
 * atmosphere, sky-view factor) changes the lightmap of a scene at sunrise, noon and sunset, so a
 * user sees when a model matters. Runs on the Mont Blanc preset unless a preset is given. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime under -std=c11 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/bench_models.h"
#include "cli/commands.h"
#include "core/internal.h"
#include "daybake/daybake.h"
#include "scene/bake_internal.h"
#include "scene/lightmap.h"

typedef struct model_case {
  const char *name;
  int refraction, curvature, soft, atmosphere, svf;
} model_case;

static double seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

typedef struct lit_frame { float *lm, *vis; double seconds; } lit_frame;

/* One frame of the scene with an explicit set of models; lm is RGB, vis the visibility. */
static daybake_status render(const daybake_scene *sc, const daybake_heightmap *hm, const float *svf,
                             const model_case *mc, double utc, double r_eff, lit_frame *out,
                             daybake_error *err) {
  daybake_site site;
  scene_site(sc, &site);
  site.refraction = mc->refraction;
  daybake_sun_position pos;
  daybake_status s = daybake_sun_position_at(&site, utc, &pos, err);
  if (s != DAYBAKE_OK) return s;
  size_t n = (size_t)hm->width * hm->height;
  out->lm = db_alloc(n * 3, sizeof(float), err);
  out->vis = db_calloc(n, sizeof(float), err);
  float *slope = db_alloc(n, sizeof(float), err);
  if (!out->lm || !out->vis || !slope) { free(slope); return DAYBAKE_E_NOMEM; }
  double t0 = seconds();
  daybake_trace_options to;
  daybake_trace_options_default(&to);
  to.method = sc->light.method;
  to.edge = sc->terrain.edge;
  to.soft = mc->soft;
  to.earth_radius_eff_m = mc->curvature ? r_eff : 0;
  daybake_tracer *t = NULL;
  double az = db_wrap360(pos.azimuth_deg - sc->terrain.north_offset);
  double el = pos.elevation_deg;
  s = daybake_tracer_create(hm, &to, &t, err);
  if (s == DAYBAKE_OK) s = daybake_tracer_shadow(t, az, el, out->vis, err);
  if (s == DAYBAKE_OK && el > 0) s = daybake_slope(hm, sc->terrain.normals, sc->terrain.edge, az, el, slope, err);
  else memset(slope, 0, n * sizeof(float));
  daybake_tracer_destroy(t);
  if (s == DAYBAKE_OK) {
    lightmap_light light = {sc->light.ambient, {1, 1, 1}, {1, 1, 1}, 3};
    double tr[3] = {1, 1, 1};
    if (mc->atmosphere) daybake_sun_transmittance(pos.elevation_true_deg, sc->sun.site_elevation, sc->light.turbidity, tr);
    for (int k = 0; k < 3; k++) {
      light.sun_rgb[k] = sc->light.sun_color[k] * tr[k];
      light.shadow_rgb[k] = sc->light.shadow_color[k];
    }
    lightmap_compose(&light, out->vis, slope, mc->svf ? svf : NULL, hm->holes ? hm->h : NULL, n, 0, out->lm);
  }
  out->seconds = seconds() - t0;
  free(slope);
  return s;
}

static void usage(FILE *f) {
  fputs("usage: daybake bench --models [PRESET.ini] [--set section.key=value]... [--markdown]\n"
        "\n"
        "For each optional model, bakes sunrise (+30 min), noon and sunset (-30 min) frames with and\n"
        "without it and prints the mean absolute lightmap difference and the % of samples whose\n"
        "shadow flips. Default preset: presets/montblanc.ini (the Mont Blanc DEM).\n", f);
}

int bench_models(int argc, char **argv) {
  const char *preset = NULL;
  int markdown = 0;
  daybake_error err = {0};
  daybake_scene *sc = malloc(sizeof *sc);
  if (!sc) { cli_error("out of memory"); return 1; }
  const char **sets = calloc((size_t)argc + 1, sizeof *sets);
  int nsets = 0;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--models")) continue;
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) { usage(stdout); free(sc); free(sets); return 0; }
    if (!strcmp(argv[i], "--markdown")) { markdown = 1; continue; }
    if (!strcmp(argv[i], "--set") && i + 1 < argc) { sets[nsets++] = argv[++i]; continue; }
    if (argv[i][0] == '-') { cli_error("bench --models: unknown option '%s'", argv[i]); free(sc); free(sets); return 2; }
    preset = argv[i];
  }
  char def[4096];
  if (!preset) {
    db_data_path("presets/montblanc.ini", def, sizeof def);
    preset = def;
  }
  daybake_status s = daybake_scene_load(sc, preset, &err);
  for (int i = 0; s == DAYBAKE_OK && i < nsets; i++) s = daybake_scene_set(sc, sets[i], &err);
  free(sets);
  if (s == DAYBAKE_OK && sc->sun.mode != DAYBAKE_SUN_ASTRONOMICAL)
    s = db_fail(&err, DAYBAKE_E_INVALID, "%s: bench --models needs an astronomical sun", preset);
  if (s != DAYBAKE_OK) { cli_error("%s", err.message); free(sc); return 2; }

  daybake_heightmap hm = {0};
  scene_geo geo;
  s = scene_resolve_georef(sc, sc, &geo, NULL, NULL, &err);
  scene_geo_free(&geo);
  if (s != DAYBAKE_OK) { cli_error("%s", err.message); free(sc); return 2; }
  if ((s = scene_load_terrain(sc, 0, &hm, &err)) != DAYBAKE_OK) { cli_error("%s", err.message); free(sc); return 1; }
  daybake_site site;
  scene_site(sc, &site);
  daybake_date date;
  daybake_timezone tz;
  daybake_sun_day day;
  if ((s = daybake_date_parse(sc->sun.date, &date, &err)) != DAYBAKE_OK ||
      (s = daybake_timezone_parse(sc->sun.timezone, &tz, &err)) != DAYBAKE_OK ||
      (s = daybake_sun_day_events(&site, &tz, date, &day, &err)) != DAYBAKE_OK) {
    cli_error("%s", err.message);
    daybake_heightmap_free(&hm);
    free(sc);
    return 2;
  }
  if (day.kind != DAYBAKE_DAY_NORMAL) {
    cli_error("%s: no sunrise and sunset on %s (polar day or night)", preset, sc->sun.date);
    daybake_heightmap_free(&hm);
    free(sc);
    return 2;
  }
  size_t n = (size_t)hm.width * hm.height;
  float *svf = db_alloc(n, sizeof(float), &err);
  double t0 = seconds();
  if (!svf || (s = daybake_sky_view(&hm, sc->terrain.edge, 0, svf, &err)) != DAYBAKE_OK) {
    cli_error("%s", err.message);
    free(svf);
    daybake_heightmap_free(&hm);
    free(sc);
    return 1;
  }
  double svf_s = seconds() - t0;
  double r_eff = 6371008.8 / (1.0 - sc->light.refraction_coefficient);

  /* The baseline is the bare model: no refraction, flat Earth, point sun, white sun, constant sky. */
  const model_case base = {"none", 0, 0, 0, 0, 0};
  const model_case cases[] = {
    {"refraction", 1, 0, 0, 0, 0}, {"curvature", 0, 1, 0, 0, 0}, {"sun disk (soft)", 0, 0, 1, 0, 0},
    {"atmosphere", 0, 0, 0, 1, 0}, {"sky-view factor", 0, 0, 0, 0, 1},
  };
  const struct { const char *name; double utc; } when[] = {
    {"sunrise+30min", day.sunrise_utc + 1800}, {"noon", day.transit_utc}, {"sunset-30min", day.sunset_utc - 1800},
  };
  printf("%s: %s, %d x %d samples, %s; sky-view factor computed once in %.2f s\n",
         markdown ? "Model effects" : "daybake bench --models", preset, hm.width, hm.height, sc->sun.date, svf_s);
  if (markdown) printf("\n| model | time | mean abs lightmap difference | shadow flips (%% of samples) |\n|---|---|---|---|\n");
  else printf("%-18s %-14s %12s %14s\n", "model", "time", "mean|dL|", "shadow flips %");
  int rc = 0;
  for (size_t w = 0; w < sizeof when / sizeof when[0] && !rc; w++) {
    lit_frame b = {0};
    if ((s = render(sc, &hm, svf, &base, when[w].utc, r_eff, &b, &err)) != DAYBAKE_OK) { cli_error("%s", err.message); rc = 1; }
    for (size_t c = 0; c < sizeof cases / sizeof cases[0] && !rc; c++) {
      lit_frame m = {0};
      if ((s = render(sc, &hm, svf, &cases[c], when[w].utc, r_eff, &m, &err)) != DAYBAKE_OK) {
        cli_error("%s", err.message);
        rc = 1;
      } else {
        double sum = 0;
        size_t flips = 0;
        for (size_t i = 0; i < n; i++) {
          for (int k = 0; k < 3; k++) sum += fabs((double)m.lm[i * 3 + k] - b.lm[i * 3 + k]);
          flips += (m.vis[i] > 0.5f) != (b.vis[i] > 0.5f);
        }
        double mad = sum / (3.0 * n), pct = 100.0 * flips / n;
        if (markdown) printf("| %s | %s | %.5f | %.3f |\n", cases[c].name, when[w].name, mad, pct);
        else printf("%-18s %-14s %12.5f %14.3f\n", cases[c].name, when[w].name, mad, pct);
      }
      free(m.lm);
      free(m.vis);
    }
    free(b.lm);
    free(b.vis);
  }
  free(svf);
  daybake_heightmap_free(&hm);
  free(sc);
  return rc;
}
