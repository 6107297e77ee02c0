/* daybake shade: one frame for one sun direction, written as an image — the entry point scripts
 * and tests use. Values are written as data (no colour transform), so a script reads numbers. */
#define _POSIX_C_SOURCE 200809L /* POSIX calls (strtok_r, clock_gettime, isatty) under -std=c11 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cli/commands.h"
#include "core/internal.h"
#include "daybake/daybake.h"
#include "encode/oiio_image.h"
#include "encode/quantize.h"
#include "scene/bake_internal.h"
#include "scene/lightmap.h"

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
        "                          slope: max(0, N.L); lightmap: the combined frame (default)\n"
        "  --bits B                8 or 16 (PNG/TIFF), 16 or 32 (EXR); default shadow 8 / 16 (EXR),\n"
        "                          slope and lightmap 16 (PNG/TIFF) / 32 (EXR)\n"
        "  --threads N             worker threads\n"
        "  --out FILE              output image\n", f);
}

static int ext_is(const char *path, const char *ext) {
  const char *dot = strrchr(path, '.');
  return dot && !strcasecmp(dot, ext);
}

static void shade_notice(void *user, const char *text) {
  (void)user;
  fprintf(stderr, "daybake: %s\n", text);
}

/* A heightmap file goes through a scene, so shade takes the file's georeferencing exactly as a
 * bake does (the options given count as set keys). */
static daybake_status shade_load_file(const char *path, int band, double cell, double cell_y, double scale, int has_offset,
                                      double offset, int has_nodata, double nodata, int hole, daybake_edge edge,
                                      daybake_heightmap *hm, scene_geo *geo, daybake_error *err) {
  daybake_scene *sc = db_alloc(1, sizeof *sc, err);
  if (!sc) return DAYBAKE_E_NOMEM;
  daybake_scene_init(sc);
  char set[DAYBAKE_PATH_MAX + 64];
  daybake_status s = DAYBAKE_OK;
#define SET(...) do { if (s == DAYBAKE_OK) { snprintf(set, sizeof set, __VA_ARGS__); s = daybake_scene_set(sc, set, err); } } while (0)
  SET("terrain.heightmap=%s", path);
  SET("terrain.band=%d", band);
  /* shade's azimuth is on the grid already, and it has no place */
  SET("terrain.north_offset=0");
  SET("sun.latitude=0");
  SET("sun.longitude=0");
  SET("terrain.edge=%s", daybake_edge_name(edge));
  SET("terrain.nodata_mode=%s", hole ? "hole" : "fill");
  if (cell > 0) SET("terrain.cell_size=%.17g", cell);
  if (cell_y > 0) SET("terrain.cell_size_y=%.17g", cell_y);
  if (!isnan(scale)) SET("terrain.height_scale=%.17g", scale);
  if (has_offset) SET("terrain.height_offset=%.17g", offset);
  if (has_nodata) SET("terrain.nodata=%.17g", nodata);
#undef SET
  if (s == DAYBAKE_OK) s = scene_resolve_georef(sc, sc, geo, shade_notice, NULL, err);
  if (s == DAYBAKE_OK) s = scene_load_terrain(sc, 0, hm, err);
  if (s != DAYBAKE_OK && !strncmp(err->message, "terrain.cell_size:", 18))
    db_fail_prefix(err, s, "shade: --cell-size M is required: ");
  free(sc);
  return s;
}

int cmd_shade(int argc, char **argv) {
  const char *heightmap = NULL, *out = NULL, *layer = "lightmap";
  double cell = 0, cell_y = 0, scale = NAN, offset = 0, az = NAN, el = NAN, ambient = 0.2, nodata = 0;
  int size = 0, has_nodata = 0, hole = 0, soft = 0, curvature = 0, bits = 0, threads = 0, band = 1, has_offset = 0;
  unsigned long long seed = 1;
  daybake_method method = DAYBAKE_METHOD_SWEEPFAST;
  daybake_edge edge = DAYBAKE_EDGE_OPEN;
  daybake_normal_alg normals = DAYBAKE_NORMAL_CENTRAL;

  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) { shade_usage(stdout); return 0; }
    if (!strcmp(a, "--soft")) { soft = 1; continue; }
    if (!strcmp(a, "--curvature")) { curvature = 1; continue; }
    if (a[0] != '-' || i + 1 >= argc) {
      cli_error("shade: %s '%s' (try daybake shade --help)", a[0] == '-' ? "missing value for" : "unexpected argument", a);
      return 2;
    }
    const char *v = argv[++i];
    int bad = 0;
    if (!strcmp(a, "--heightmap")) heightmap = v;
    else if (!strcmp(a, "--out")) out = v;
    else if (!strcmp(a, "--layer")) {
      layer = v;
      bad = strcmp(v, "shadow") && strcmp(v, "slope") && strcmp(v, "lightmap");
    }
    else if (!strcmp(a, "--cell-size")) bad = cli_parse_double(v, &cell) || !(cell > 0);
    else if (!strcmp(a, "--cell-size-y")) bad = cli_parse_double(v, &cell_y) || !(cell_y > 0);
    else if (!strcmp(a, "--height-scale")) bad = cli_parse_double(v, &scale) || scale == 0;
    else if (!strcmp(a, "--height-offset")) { bad = cli_parse_double(v, &offset); has_offset = 1; }
    else if (!strcmp(a, "--band")) bad = cli_parse_int(v, &band) || band < 1 || band > 65535;
    else if (!strcmp(a, "--nodata")) { bad = cli_parse_double(v, &nodata); has_nodata = 1; }
    else if (!strcmp(a, "--nodata-mode")) { hole = !strcmp(v, "hole"); bad = !hole && strcmp(v, "fill"); }
    else if (!strcmp(a, "--azimuth")) bad = cli_parse_double(v, &az);
    else if (!strcmp(a, "--elevation")) bad = cli_parse_double(v, &el) || el < -90 || el > 90;
    else if (!strcmp(a, "--ambient")) bad = cli_parse_double(v, &ambient) || ambient < 0 || ambient > 1;
    else if (!strcmp(a, "--size")) bad = cli_parse_int(v, &size) || size < 1;
    else if (!strcmp(a, "--seed")) { char *end; seed = strtoull(v, &end, 10); bad = !*v || *end; }
    else if (!strcmp(a, "--bits")) bad = cli_parse_int(v, &bits) || (bits != 8 && bits != 16 && bits != 32);
    else if (!strcmp(a, "--threads")) bad = cli_parse_int(v, &threads) || threads < 1;
    else if (!strcmp(a, "--method")) bad = daybake_method_parse(v, &method) != 0;
    else if (!strcmp(a, "--edge")) bad = daybake_edge_parse(v, &edge) != 0;
    else if (!strcmp(a, "--normals")) {
      if (!strcmp(v, "horn")) normals = DAYBAKE_NORMAL_HORN;
      else bad = strcmp(v, "central") != 0;
    } else { cli_error("shade: unknown option '%s' (try daybake shade --help)", a); return 2; }
    if (bad) { cli_error("shade: %s: invalid value '%s'", a, v); return 2; }
  }
  if (!out) { cli_error("shade: --out FILE is required"); return 2; }
  if (!heightmap && size == 0) { cli_error("shade: give --heightmap FILE (with --cell-size) or --size N"); return 2; }
  if (heightmap && size) { cli_error("shade: give --heightmap or --size, not both"); return 2; }
  if (isnan(az) || isnan(el)) { cli_error("shade: --azimuth and --elevation are required"); return 2; }
  int exr = ext_is(out, ".exr");
  if (!exr && !ext_is(out, ".png") && !ext_is(out, ".tif") && !ext_is(out, ".tiff")) {
    cli_error("shade: --out %s: the extension must be .png, .tif, .tiff or .exr", out);
    return 2;
  }
  int shadow_layer = !strcmp(layer, "shadow"), slope_layer = !strcmp(layer, "slope");
  if (!bits) bits = exr ? (shadow_layer ? 16 : 32) : (shadow_layer ? 8 : 16);
  if (exr ? (bits == 8) : (bits == 32)) { cli_error("shade: --bits %d is not available for %s", bits, out); return 2; }
#ifdef _OPENMP
  if (threads > 0) omp_set_num_threads(threads);
#endif

  daybake_error err = {0};
  daybake_terrain_options to;
  daybake_terrain_options_default(&to);
  to.cell_size = cell > 0 ? cell : (heightmap ? 0 : 30);
  to.cell_size_y = cell_y;
  to.height_scale = isnan(scale) ? (heightmap ? 1 : 1000) : scale;
  to.height_offset = offset;
  to.has_nodata = has_nodata;
  to.nodata = nodata;
  to.nodata_mode = hole ? DAYBAKE_NODATA_HOLE : DAYBAKE_NODATA_FILL;
  to.periodic = edge == DAYBAKE_EDGE_WRAP; /* generated terrain tiles when the surface repeats */
  daybake_heightmap hm = {0};
  scene_geo geo = {0};
  daybake_raster_geo out_geo;
  const daybake_raster_geo *geo_out = NULL;
  daybake_status s = heightmap ? shade_load_file(heightmap, band, cell, cell_y, scale, has_offset, offset, has_nodata, nodata,
                                                 hole, edge, &hm, &geo, &err)
                               : daybake_heightmap_generate(size, size, seed, &to, &hm, &err);
  if (s != DAYBAKE_OK) { cli_error("%s", err.message); scene_geo_free(&geo); return 2; }
  if (heightmap) geo_out = scene_raster_geo(&geo, &hm, hole, &out_geo);

  size_t n = (size_t)hm.width * (size_t)hm.height;
  float *vis = db_alloc(n, sizeof(float), &err);
  float *img = db_alloc(n, sizeof(float), &err);
  void *stored = db_alloc(n, 4, &err);
  daybake_tracer *tracer = NULL;
  if (!vis || !img || !stored) { cli_error("%s", err.message); s = DAYBAKE_E_NOMEM; goto done; }

  daybake_trace_options topt;
  daybake_trace_options_default(&topt);
  topt.method = method;
  topt.edge = edge;
  topt.soft = soft;
  if (curvature) topt.earth_radius_eff_m = 6371008.8 / (1.0 - 0.13);
  if (!slope_layer) {
    if ((s = daybake_tracer_create(&hm, &topt, &tracer, &err)) != DAYBAKE_OK ||
        (s = daybake_tracer_shadow(tracer, az, el, vis, &err)) != DAYBAKE_OK) {
      cli_error("%s", err.message);
      goto done;
    }
  }
  if (shadow_layer) {
    memcpy(img, vis, n * sizeof(float));
  } else {
    if (el > 0) {
      if ((s = daybake_slope(&hm, normals, edge, az, el, img, &err)) != DAYBAKE_OK) { cli_error("%s", err.message); goto done; }
    } else {
      memset(img, 0, n * sizeof(float));
    }
    if (!slope_layer) {
      lightmap_light light = {ambient, {1, 1, 1}, {1, 1, 1}, 1};
      lightmap_compose(&light, vis, img, NULL, hm.holes ? hm.h : NULL, n, 0, img);
    }
  }

  db_image im = {0};
  im.width = hm.width;
  im.height = hm.height;
  im.channels = 1;
  if (bits == 8) { db_quantize_u8(img, n, stored); im.type = DB_PIXEL_U8; }
  else if (bits == 16 && !exr) { db_quantize_u16(img, n, stored); im.type = DB_PIXEL_U16; }
  else if (bits == 16) { db_quantize_half(img, n, stored); im.type = DB_PIXEL_HALF; }
  else { memcpy(stored, img, n * sizeof(float)); im.type = DB_PIXEL_FLOAT; }
  im.pixels = stored;
  char azs[32], els[32];
  snprintf(azs, sizeof azs, "%.6f", az);
  snprintf(els, sizeof els, "%.6f", el);
  db_image_attr attrs[4] = {
    {"daybake:layer", DB_ATTR_TEXT, layer, 0, 0},
    {"daybake:method", DB_ATTR_TEXT, daybake_method_name(method), 0, 0},
    {"daybake:sun_azimuth", DB_ATTR_FLOAT, NULL, 0, az},
    {"daybake:sun_elevation", DB_ATTR_FLOAT, NULL, 0, el},
  };
  im.attrs = attrs;
  im.nattrs = 4;
  im.geo = geo_out;
  if ((s = db_mkdir_parents(out, &err)) != DAYBAKE_OK) { cli_error("%s", err.message); goto done; }
  s = db_image_write_atomic(out, &im, 1, exr ? "zip" : NULL, NULL, NULL, &err);
  if (s != DAYBAKE_OK) cli_error("%s", err.message);

done:
  scene_geo_free(&geo);
  daybake_tracer_destroy(tracer);
  daybake_heightmap_free(&hm);
  free(vis);
  free(img);
  free(stored);
  return s == DAYBAKE_OK ? 0 : (s == DAYBAKE_E_INVALID || s == DAYBAKE_E_FORMAT ? 2 : 1);
}
