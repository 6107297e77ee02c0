/* daybake shade: one frame for one sun direction, written as an image — the entry point scripts
 * and tests use. The options become a scene and the frame is rendered through the library's frame
 * path, as a bake renders it. Values are written as data (no colour transform), so a script reads
 * numbers. */
#define _POSIX_C_SOURCE 200809L /* POSIX calls (strtok_r, clock_gettime, isatty) under -std=c11 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "commands.h"
#include "daybake/daybake.h"

static void shade_usage(FILE *f) {
  fputs("usage: daybake shade (--heightmap FILE [--cell-size M] | --size N [--seed S] [--cell-size M])\n"
        "                     --azimuth DEG --elevation DEG --out FILE [options]\n"
        "\n"
        "Bakes one frame for one sun direction and writes it (PNG, TIFF or EXR by extension).\n"
        "\n"
        "  --heightmap FILE        heightmap raster (GDAL: GeoTIFF, COG, VRT, HGT, ...) or image; a\n"
        "                          georeferenced file gives the cell size, NoData and height scale\n"
        "                          of the options not given, and a .tif output its georeferencing\n"
        "  --band N                band of the heightmap file (default 1)\n"
        "  --size N, --seed S      generated terrain instead (N x N samples; relief = --height-scale)\n"
        "  --cell-size M           cell width in metres (east-west); required for a file without\n"
        "                          georeferencing\n"
        "  --cell-size-y M         cell height in metres (north-south; default = --cell-size)\n"
        "  --height-scale S        metres per stored unit (default 1; generated terrain: 1000)\n"
        "  --height-offset O       metres added after scaling (default 0)\n"
        "  --nodata V              stored value that marks missing samples\n"
        "  --nodata-mode fill|hole missing samples filled from neighbours (default) or holes\n"
        "  --edge open|clamp|wrap  surface outside the map (default open)\n"
        "  --azimuth DEG           sun azimuth, clockwise from grid north\n"
        "  --elevation DEG         sun elevation above the horizon\n"
        "  --method NAME           reference, march, seed, sweep, horizon, sweepfast (default)\n"
        "  --soft                  soft shadows from the sun's disk\n"
        "  --curvature             Earth curvature with refraction k = 0.13\n"
        "  --normals central|horn  gradient operator of the slope term (default central)\n"
        "  --ambient A             ambient term of the lightmap (default 0.2)\n"
        "  --layer shadow|slope|lightmap\n"
        "                          shadow: visibility (8-bit 0 = in shadow, 255 = lit);\n"
        "                          slope: max(0, N.L), no shadows traced; lightmap: the combined\n"
        "                          frame (default)\n"
        "  --bits B                8 or 16 (PNG/TIFF), 16 or 32 (EXR); default shadow 8 / 16 (EXR),\n"
        "                          slope and lightmap 16 (PNG/TIFF) / 32 (EXR)\n"
        "  --threads N             worker threads\n"
        "  --max-image-samples N   largest heightmap, width x height, file or generated (default\n"
        "                          268435456)\n"
        "  --verbose               print on stderr whether the frame was traced, and the times\n"
        "  --out FILE              output image\n", f);
}

static int ext_is(const char *path, const char *ext) {
  const char *dot = strrchr(path, '.');
  return dot && !strcasecmp(dot, ext);
}

static void shade_notice(void *user, const char *text) {
  (void)user;
  /* What the heightmap file gave and its caveats; the models are fixed by the options. */
  if (strstr(text, "heightmap '")) fprintf(stderr, "daybake: %s\n", text);
}

typedef struct shade_args {
  const char *heightmap, *out, *layer;
  double cell, cell_y, scale, offset, az, el, ambient, nodata, max_samples;
  int size, has_nodata, hole, soft, curvature, bits, threads, band, has_offset, verbose;
  unsigned long long seed;
  daybake_method method;
  daybake_edge edge;
  daybake_normal_alg normals;
} shade_args;

/* One option with its value; 1 when the value is bad, -1 when the option is unknown. */
static int shade_option(shade_args *a, const char *opt, const char *v) {
  if (!strcmp(opt, "--heightmap")) a->heightmap = v;
  else if (!strcmp(opt, "--out")) a->out = v;
  else if (!strcmp(opt, "--layer")) {
    a->layer = v;
    return strcmp(v, "shadow") && strcmp(v, "slope") && strcmp(v, "lightmap");
  }
  else if (!strcmp(opt, "--cell-size")) return cli_parse_double(v, &a->cell) || !(a->cell > 0);
  else if (!strcmp(opt, "--cell-size-y")) return cli_parse_double(v, &a->cell_y) || !(a->cell_y > 0);
  else if (!strcmp(opt, "--height-scale")) return cli_parse_double(v, &a->scale) || a->scale == 0;
  else if (!strcmp(opt, "--height-offset")) { a->has_offset = 1; return cli_parse_double(v, &a->offset) != 0; }
  else if (!strcmp(opt, "--band")) return cli_parse_int(v, &a->band) || a->band < 1 || a->band > 65535;
  else if (!strcmp(opt, "--nodata")) { a->has_nodata = 1; return cli_parse_double(v, &a->nodata) != 0; }
  else if (!strcmp(opt, "--nodata-mode")) { a->hole = !strcmp(v, "hole"); return !a->hole && strcmp(v, "fill"); }
  else if (!strcmp(opt, "--azimuth")) return cli_parse_double(v, &a->az) != 0;
  else if (!strcmp(opt, "--elevation")) return cli_parse_double(v, &a->el) || a->el < -90 || a->el > 90;
  else if (!strcmp(opt, "--ambient")) return cli_parse_double(v, &a->ambient) || a->ambient < 0 || a->ambient > 1;
  else if (!strcmp(opt, "--size")) return cli_parse_int(v, &a->size) || a->size < 1;
  else if (!strcmp(opt, "--seed")) { char *end; a->seed = strtoull(v, &end, 10); return !*v || *end; }
  else if (!strcmp(opt, "--bits")) return cli_parse_int(v, &a->bits) || (a->bits != 8 && a->bits != 16 && a->bits != 32);
  else if (!strcmp(opt, "--threads")) return cli_parse_int(v, &a->threads) || a->threads < 1;
  else if (!strcmp(opt, "--max-image-samples"))
    return cli_parse_double(v, &a->max_samples) || a->max_samples < 1 || a->max_samples > 1e15;
  else if (!strcmp(opt, "--method")) return daybake_method_parse(v, &a->method) != 0;
  else if (!strcmp(opt, "--edge")) return daybake_edge_parse(v, &a->edge) != 0;
  else if (!strcmp(opt, "--normals")) {
    if (!strcmp(v, "horn")) a->normals = DAYBAKE_NORMAL_HORN;
    else return strcmp(v, "central") != 0;
  } else return -1;
  return 0;
}

/* The options in argv, checked against each other; 0, or the exit code (help: -1 for 0). */
static int shade_parse(int argc, char **argv, shade_args *a) {
  *a = (shade_args){.layer = "lightmap", .scale = NAN, .az = NAN, .el = NAN, .ambient = 0.2, .band = 1, .seed = 1,
                    .method = DAYBAKE_METHOD_SWEEPFAST, .edge = DAYBAKE_EDGE_OPEN, .normals = DAYBAKE_NORMAL_CENTRAL};
  for (int i = 1; i < argc; i++) {
    const char *opt = argv[i];
    if (!strcmp(opt, "--help") || !strcmp(opt, "-h")) { shade_usage(stdout); return -1; }
    if (!strcmp(opt, "--soft")) { a->soft = 1; continue; }
    if (!strcmp(opt, "--curvature")) { a->curvature = 1; continue; }
    if (!strcmp(opt, "--verbose")) { a->verbose = 1; continue; }
    if (opt[0] != '-' || i + 1 >= argc) {
      cli_error("shade: %s '%s' (try daybake shade --help)", opt[0] == '-' ? "missing value for" : "unexpected argument", opt);
      return 2;
    }
    const char *v = argv[++i];
    int bad = shade_option(a, opt, v);
    if (bad < 0) { cli_error("shade: unknown option '%s' (try daybake shade --help)", opt); return 2; }
    if (bad) { cli_error("shade: %s: invalid value '%s'", opt, v); return 2; }
  }
  if (!a->out) { cli_error("shade: --out FILE is required"); return 2; }
  if (!a->heightmap && a->size == 0) { cli_error("shade: give --heightmap FILE (with --cell-size) or --size N"); return 2; }
  if (a->heightmap && a->size) { cli_error("shade: give --heightmap or --size, not both"); return 2; }
  if (isnan(a->az) || isnan(a->el)) { cli_error("shade: --azimuth and --elevation are required"); return 2; }
  int exr = ext_is(a->out, ".exr");
  if (!exr && !ext_is(a->out, ".png") && !ext_is(a->out, ".tif") && !ext_is(a->out, ".tiff")) {
    cli_error("shade: --out %s: the extension must be .png, .tif, .tiff or .exr", a->out);
    return 2;
  }
  int shadow_layer = !strcmp(a->layer, "shadow");
  if (!a->bits) a->bits = exr ? (shadow_layer ? 16 : 32) : (shadow_layer ? 8 : 16);
  if (exr ? (a->bits == 8) : (a->bits == 32)) { cli_error("shade: --bits %d is not available for %s", a->bits, a->out); return 2; }
  return 0;
}

/* The options as a scene: the terrain as a bake reads it (a heightmap file's georeferencing for
 * the options not given), the models fixed by the options, white light. */
static daybake_status shade_scene(const shade_args *a, daybake_scene *sc, daybake_error *err) {
  daybake_scene_init(sc);
  char set[DAYBAKE_PATH_MAX + 64];
  daybake_status s = DAYBAKE_OK;
#define SET(...) do { if (s == DAYBAKE_OK) { snprintf(set, sizeof set, __VA_ARGS__); s = daybake_scene_set(sc, set, err); } } while (0)
  if (a->heightmap) {
    SET("terrain.heightmap=%s", a->heightmap);
    SET("terrain.band=%d", a->band);
    if (!isnan(a->scale)) SET("terrain.height_scale=%.17g", a->scale);
  } else {
    SET("terrain.size=%d", a->size);
    SET("terrain.seed=%llu", a->seed);
    SET("terrain.height_scale=%.17g", isnan(a->scale) ? 1000.0 : a->scale);
  }
  if (a->cell > 0) SET("terrain.cell_size=%.17g", a->cell);
  if (a->cell_y > 0) SET("terrain.cell_size_y=%.17g", a->cell_y);
  if (a->has_offset) SET("terrain.height_offset=%.17g", a->offset);
  if (a->has_nodata) SET("terrain.nodata=%.17g", a->nodata);
  SET("terrain.nodata_mode=%s", a->hole ? "hole" : "fill");
  SET("terrain.edge=%s", daybake_edge_name(a->edge));
  SET("terrain.normals=%s", a->normals == DAYBAKE_NORMAL_HORN ? "horn" : "central");
  /* shade's azimuth is on the grid already, and it has no place */
  SET("terrain.north_offset=0");
  SET("sun.latitude=0");
  SET("sun.longitude=0");
  SET("light.method=%s", daybake_method_name(a->method));
  SET("light.soft=%s", a->soft ? "true" : "false");
  SET("light.curvature=%s", a->curvature ? "true" : "false");
  SET("light.atmosphere=false");
  SET("light.sky=constant");
  SET("light.sun_color=1,1,1");
  SET("light.shadow_color=1,1,1");
  SET("light.ambient=%.17g", a->ambient);
#undef SET
  return s;
}

/* The frame for the options' sun: visibility, slope term and lightmap, each n floats. */
static daybake_status shade_render(const shade_args *a, daybake_frame_context **ctx, float **layers,
                                   daybake_error *err) {
  daybake_scene *sc = daybake_scene_create();
  if (!sc) { snprintf(err->message, sizeof err->message, "shade: out of memory"); return DAYBAKE_E_NOMEM; }
  daybake_status s = shade_scene(a, sc, err);
  daybake_frame_options fo;
  daybake_frame_options_default(&fo);
  fo.threads = a->threads;
  fo.max_image_samples = (long long)a->max_samples; /* 0: the default */
  fo.notice = shade_notice;
  const int slope_only = !strcmp(a->layer, "slope");
  fo.slope_only = slope_only; /* model only what is written: no shadows for the slope term */
  if (s == DAYBAKE_OK) s = daybake_frame_context_create(sc, &fo, ctx, err);
  daybake_scene_free(sc);
  if (s != DAYBAKE_OK) {
    if (!strncmp(err->message, "terrain.cell_size:", 18)) {
      char m[sizeof err->message + 64];
      snprintf(m, sizeof m, "shade: --cell-size M is required: %s", err->message);
      snprintf(err->message, sizeof err->message, "%.*s", (int)sizeof err->message - 1, m);
    }
    return s;
  }
  /* The slope term is kept only when it is the layer written (a grey lightmap is composed over it),
   * and then alone. */
  size_t n = (size_t)daybake_frame_context_width(*ctx) * (size_t)daybake_frame_context_height(*ctx);
  for (int k = 0; k < 3; k++)
    if ((slope_only ? k == 1 : k != 1) && !(layers[k] = calloc(n, sizeof(float)))) {
      snprintf(err->message, sizeof err->message, "shade: out of memory for a frame of %zu samples", n);
      return DAYBAKE_E_NOMEM;
    }
  daybake_sun_position sun = {.azimuth_deg = a->az, .elevation_deg = a->el, .zenith_deg = 90 - a->el,
                              .elevation_true_deg = a->el};
  daybake_frame_buffers buf = {layers[2], layers[0], layers[1]};
  daybake_frame_stats st;
  s = daybake_frame_render(*ctx, &sun, &buf, &st, err); /* at night visibility and slope stay 0 */
  if (s == DAYBAKE_OK && a->verbose) {
    if (!st.lit) fprintf(stderr, "daybake: shade: the sun is below the horizon: ambient light only, not traced\n");
    else if (st.traced) fprintf(stderr, "daybake: shade: traced (%s) in %.3f s, slope term and lightmap %.3f s\n",
                                daybake_method_name(a->method), st.trace_s, st.compose_s);
    else fprintf(stderr, "daybake: shade: not traced (layer %s), slope term %.3f s\n", a->layer, st.compose_s);
  }
  return s;
}

static daybake_status shade_write(const shade_args *a, const daybake_frame_context *ctx, float *const *layers,
                                  daybake_error *err) {
  int which = !strcmp(a->layer, "shadow") ? 0 : !strcmp(a->layer, "slope") ? 1 : 2;
  daybake_image_attr attrs[4] = {
    {"daybake:layer", a->layer, 0},
    {"daybake:method", daybake_method_name(a->method), 0},
    {"daybake:sun_azimuth", NULL, a->az},
    {"daybake:sun_elevation", NULL, a->el},
  };
  daybake_raster_geo geo;
  daybake_image_write_options wo = {a->bits, attrs, 4, a->heightmap ? daybake_frame_context_geo(ctx, &geo) : NULL, 1};
  return daybake_image_write(a->out, layers[which], daybake_frame_context_width(ctx), daybake_frame_context_height(ctx),
                             1, &wo, err);
}

int cmd_shade(int argc, char **argv) {
  shade_args a;
  int rc = shade_parse(argc, argv, &a);
  if (rc) return rc < 0 ? 0 : rc;
  daybake_error err = {0};
  daybake_frame_context *ctx = NULL;
  float *layers[3] = {NULL, NULL, NULL}; /* visibility, slope, lightmap */
  daybake_status s = shade_render(&a, &ctx, layers, &err);
  if (s == DAYBAKE_OK) s = shade_write(&a, ctx, layers, &err);
  if (s != DAYBAKE_OK) cli_error("%s", err.message);
  daybake_frame_context_free(ctx);
  for (int k = 0; k < 3; k++) free(layers[k]);
  return s == DAYBAKE_OK ? 0 : (s == DAYBAKE_E_INVALID || s == DAYBAKE_E_FORMAT ? 2 : 1);
}
