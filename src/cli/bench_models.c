/* daybake bench --models: how much each optional model (refraction, curvature, sun disk,
 * atmosphere, sky-view factor) changes the lightmap of a scene at sunrise, noon and sunset, so a
 * user sees when a model matters. Each set of models is a frame context of the scene with the
 * model keys set, so every frame is the one a bake with those keys renders; they share the first
 * context's terrain, loaded once. Runs on the Mont Blanc preset unless a preset is given. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime under -std=c11 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_models.h"
#include "commands.h"
#include "daybake/daybake.h"

typedef struct model_case {
  const char *name;
  int refraction, curvature, soft, atmosphere, svf;
} model_case;

/* The baseline is the bare model: no refraction, flat Earth, point sun, white sun, constant sky. */
static const model_case cases[] = {
  {"none", 0, 0, 0, 0, 0},
  {"refraction", 1, 0, 0, 0, 0}, {"curvature", 0, 1, 0, 0, 0}, {"sun disk (soft)", 0, 0, 1, 0, 0},
  {"atmosphere", 0, 0, 0, 1, 0}, {"sky-view factor", 0, 0, 0, 0, 1},
};
enum { NCASES = sizeof cases / sizeof cases[0] };

static double seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void usage(FILE *f) {
  fputs("usage: daybake bench --models [PRESET.ini] [--set section.key=value]... [--markdown]\n"
        "\n"
        "For each optional model, bakes sunrise (+30 min), noon and sunset (-30 min) frames with and\n"
        "without it and prints the mean absolute lightmap difference and the % of samples whose\n"
        "shadow flips. Default preset: presets/montblanc.ini (the Mont Blanc DEM).\n", f);
}

/* The scene with exactly the models of `mc` switched on, on `terrain` when not NULL (the first
 * context's map: the model keys do not change the terrain), else loading it. */
static daybake_status case_context(daybake_scene *sc, const model_case *mc, const daybake_heightmap *terrain,
                                   daybake_frame_context **ctx, daybake_error *err) {
  char set[5][64];
  snprintf(set[0], sizeof set[0], "sun.refraction=%s", mc->refraction ? "true" : "false");
  snprintf(set[1], sizeof set[1], "light.curvature=%s", mc->curvature ? "true" : "false");
  snprintf(set[2], sizeof set[2], "light.soft=%s", mc->soft ? "true" : "false");
  snprintf(set[3], sizeof set[3], "light.atmosphere=%s", mc->atmosphere ? "true" : "false");
  snprintf(set[4], sizeof set[4], "light.sky=%s", mc->svf ? "svf" : "constant");
  daybake_status s = DAYBAKE_OK;
  for (int i = 0; i < 5 && s == DAYBAKE_OK; i++) s = daybake_scene_set(sc, set[i], err);
  if (s != DAYBAKE_OK) return s;
  return terrain ? daybake_frame_context_create_with_heightmap(sc, terrain, NULL, ctx, err)
                 : daybake_frame_context_create(sc, NULL, ctx, err);
}

typedef struct lit_frame { float *lm, *vis; int channels; } lit_frame;

/* One frame of a context at `utc` (its own refraction model places the sun). */
static daybake_status render_at(const daybake_frame_context *ctx, double utc, lit_frame *out, daybake_error *err) {
  size_t n = (size_t)daybake_frame_context_width(ctx) * (size_t)daybake_frame_context_height(ctx);
  out->channels = daybake_frame_context_channels(ctx);
  out->lm = malloc(n * (size_t)out->channels * sizeof(float));
  out->vis = calloc(n, sizeof(float)); /* stays 0 when the sun is down */
  if (!out->lm || !out->vis) { snprintf(err->message, sizeof err->message, "out of memory"); return DAYBAKE_E_NOMEM; }
  daybake_sun_position pos;
  daybake_status s = daybake_frame_context_sun_at(ctx, utc, &pos, err);
  daybake_frame_buffers buf = {out->lm, out->vis, NULL};
  return s == DAYBAKE_OK ? daybake_frame_render(ctx, &pos, &buf, NULL, err) : s;
}

/* Mean |dL| over the samples and channels (a grey frame counts as equal channels), and the % of
 * samples whose shadow flips. */
static void frame_diff(const lit_frame *a, const lit_frame *b, size_t n, double *mad, double *pct) {
  double sum = 0;
  size_t flips = 0;
  for (size_t i = 0; i < n; i++) {
    for (int k = 0; k < 3; k++) {
      double va = a->lm[i * a->channels + (a->channels == 3 ? k : 0)];
      double vb = b->lm[i * b->channels + (b->channels == 3 ? k : 0)];
      sum += fabs(va - vb);
    }
    flips += (a->vis[i] > 0.5f) != (b->vis[i] > 0.5f);
  }
  *mad = sum / (3.0 * n);
  *pct = 100.0 * flips / n;
}

/* Preset, overrides, --markdown; 0, or the exit code (help: -1 for 0). */
static int models_parse(int argc, char **argv, daybake_scene *sc, const char **preset, int *markdown, char *def,
                        size_t def_size) {
  daybake_error err = {0};
  *preset = NULL;
  *markdown = 0;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--models")) continue;
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) { usage(stdout); return -1; }
    if (!strcmp(argv[i], "--markdown")) { *markdown = 1; continue; }
    if (!strcmp(argv[i], "--set") && i + 1 < argc) { i++; continue; }
    if (argv[i][0] == '-') { cli_error("bench --models: unknown option '%s'", argv[i]); return 2; }
    *preset = argv[i];
  }
  if (!*preset) {
    daybake_data_path("presets/montblanc.ini", def, def_size);
    *preset = def;
  }
  daybake_status s = daybake_scene_load(sc, *preset, &err);
  for (int i = 1; s == DAYBAKE_OK && i < argc; i++)
    if (!strcmp(argv[i], "--set") && i + 1 < argc) s = daybake_scene_set(sc, argv[++i], &err);
  if (s != DAYBAKE_OK) { cli_error("%s", err.message); return 2; }
  return 0;
}

int bench_models(int argc, char **argv) {
  daybake_error err = {0};
  daybake_scene *sc = daybake_scene_create();
  if (!sc) { cli_error("out of memory"); return 1; }
  const char *preset;
  char def[4096];
  int markdown, rc = models_parse(argc, argv, sc, &preset, &markdown, def, sizeof def);
  if (rc) { daybake_scene_free(sc); return rc < 0 ? 0 : rc; }

  daybake_frame_context *ctx[NCASES] = {NULL};
  double setup_s[NCASES];
  daybake_status s = DAYBAKE_OK;
  for (int c = 0; c < NCASES && s == DAYBAKE_OK; c++) {
    double t0 = seconds();
    s = case_context(sc, &cases[c], c ? daybake_frame_context_heightmap(ctx[0]) : NULL, &ctx[c], &err);
    setup_s[c] = seconds() - t0;
  }
  daybake_sun_day day;
  if (s == DAYBAKE_OK) s = daybake_frame_context_day_events(ctx[0], &day, &err);
  if (s == DAYBAKE_OK && day.kind != DAYBAKE_DAY_NORMAL) {
    snprintf(err.message, sizeof err.message, "no sunrise and sunset on that date (polar day or night)");
    s = DAYBAKE_E_INVALID;
  }
  if (s != DAYBAKE_OK) {
    cli_error("%s: %s", preset, err.message);
    rc = s == DAYBAKE_E_INVALID || s == DAYBAKE_E_FORMAT ? 2 : 1;
    goto done;
  }
  const struct { const char *name; double utc; } when[] = {
    {"sunrise+30min", day.sunrise_utc + 1800}, {"noon", day.transit_utc}, {"sunset-30min", day.sunset_utc - 1800},
  };
  const int W = daybake_frame_context_width(ctx[0]), H = daybake_frame_context_height(ctx[0]);
  const size_t n = (size_t)W * (size_t)H;
  printf("%s: %s, %d x %d samples; terrain and set-up %.2f s, then set-up with the sky-view factor %.2f s, "
         "without %.2f s\n", markdown ? "Model effects" : "daybake bench --models", preset, W, H, setup_s[0],
         setup_s[NCASES - 1], setup_s[1]);
  if (markdown) printf("\n| model | time | mean abs lightmap difference | shadow flips (%% of samples) |\n|---|---|---|---|\n");
  else printf("%-18s %-14s %12s %14s\n", "model", "time", "mean|dL|", "shadow flips %");
  for (size_t w = 0; w < sizeof when / sizeof when[0] && !rc; w++) {
    lit_frame b = {0};
    if (render_at(ctx[0], when[w].utc, &b, &err) != DAYBAKE_OK) { cli_error("%s", err.message); rc = 1; }
    for (int c = 1; c < NCASES && !rc; c++) {
      lit_frame m = {0};
      if (render_at(ctx[c], when[w].utc, &m, &err) != DAYBAKE_OK) {
        cli_error("%s", err.message);
        rc = 1;
      } else {
        double mad, pct;
        frame_diff(&m, &b, n, &mad, &pct);
        if (markdown) printf("| %s | %s | %.5f | %.3f |\n", cases[c].name, when[w].name, mad, pct);
        else printf("%-18s %-14s %12.5f %14.3f\n", cases[c].name, when[w].name, mad, pct);
      }
      free(m.lm);
      free(m.vis);
    }
    free(b.lm);
    free(b.vis);
  }
done:
  for (int c = NCASES - 1; c >= 0; c--) daybake_frame_context_free(ctx[c]); /* ctx[0] lends the terrain */
  daybake_scene_free(sc);
  return rc;
}
