/* daybake bench: times every tracer method on one map and measures its error against the exact
 * reference in the same run (per frame, or over a whole day with --day), as a table, JSON and an
 * SVG error-vs-time scatter. `--models` hands over to bench_models.c. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "cli/bench_bake.h"
#include "cli/bench_load.h"
#include "cli/bench_models.h"
#include "cli/bench_report.h"
#include "cli/commands.h"
#include "core/internal.h"
#include "daybake/sun.h"
#include "daybake/terrain.h"
#include "daybake/trace.h"
#include "trace/horizon_plan.h"
#include "trace/surface.h"

/* Maps larger than this get the reference on a subset of rows only (it is O(ray length) per
 * sample): BENCH_REF_ROWS rows spread evenly, its time scaled to the whole map. */
#define BENCH_REF_FULL_SAMPLES (1024L * 1024L)
#define BENCH_REF_ROWS 128

static void bench_usage(FILE *f) {
  fputs("usage: daybake bench [--heightmap FILE --cell-size M [--cell-size-y M] [--height-scale S]\n"
        "                      [--height-offset O] | --size N [--relief M]] [--methods LIST]\n"
        "                      [--elevations LIST] [--azimuths LIST] [--repeat N] [--soft] [--day]\n"
        "                      [--horizon-tolerances LIST] [--json FILE] [--plot FILE.svg|.png] [--threads N]\n"
        "                      [--ref-rows N] [--load N] [--resample N]\n"
        "       daybake bench --models [...]   (effect of each optional model, see --models --help)\n"
        "       daybake bench --bake [PRESET] [...]   (the whole bake by stage, see --bake --help)\n"
        "Times each tracer method per frame (median of --repeat runs) and compares it with the exact\n"
        "reference measured in the same run: % of sun-facing samples (N.L > 0.05) whose shadow differs,\n"
        "MAE of the lightmap 0.2 + 0.8 * vis * max(0, N.L), MAE of soft visibility (--soft), working\n"
        "bytes per method and the process's peak RSS.\n"
        "  --size N         generated terrain N x N (seed 1, 30 m cells, --relief metres, default 2000)\n"
        "  --methods        comma list of reference,march,seed,sweep,horizon,sweepfast (default all)\n"
        "  --elevations     degrees (default 2,5,10,20,45,70)\n"
        "  --azimuths       degrees, grid space (default 90,135,213.7,290)\n"
        "  --repeat N       timed runs per frame (default 3)\n"
        "  --soft           also soft shadows (sun disk), compared with the soft reference\n"
        "  --day            a whole day (144 frames, 21 June at 45.83 N 6.87 E) per method, horizon\n"
        "                   prepared once for the day; accuracy on every 8th daytime frame\n"
        "  --horizon-tolerances LIST  with --day: the horizon day once per tolerance (degrees,\n"
        "                   e.g. 0,1,2.5,5,10; 0 = every frame's own azimuth), rows named\n"
        "                   \"horizon tol=T K=N own|even (day)\" with N the azimuths precomputed\n"
        "  --ref-rows N     rows the reference runs on for maps over 1024^2 (default 128; 0 = all)\n"
        "  --threads N      OpenMP threads (default: all)\n"
        "  --load N         N busy threads competing for the CPUs while it measures (default 0)\n"
        "  --resample N     with --heightmap: resample it to N x N (Catmull-Rom, corner-aligned;\n"
        "                   cell sizes scaled to keep the extent)\n"
        "  --json FILE      every row as JSON\n"
        "  --plot FILE      error against time per frame (log-log), .svg or .png (860x560)\n", f);
}

/* Splits a comma list and hands each item to `item`; returns the count, -1 on an empty, overlong
 * or rejected item or more than max items. */
static int bench_split_list(const char *text, int max, int (*item)(const char *tok, void *out, int i), void *out) {
  int n = 0;
  const char *p = text;
  while (*p) {
    char buf[64];
    size_t len = strcspn(p, ",");
    if (len == 0 || len >= sizeof buf || n >= max) return -1;
    memcpy(buf, p, len);
    buf[len] = 0;
    if (item(buf, out, n++) != 0) return -1;
    p += len;
    if (*p == ',') p++;
  }
  return n;
}

static int bench_number_item(const char *tok, void *out, int i) { return cli_parse_double(tok, (double *)out + i); }

static int bench_method_item(const char *tok, void *out, int i) {
  if (daybake_method_parse(tok, (daybake_method *)out + i) == 0) return 0;
  cli_error("bench: unknown method '%s'", tok);
  return -1;
}

static int bench_parse_list(const char *text, double *out, int max) {
  return bench_split_list(text, max, bench_number_item, out);
}

static int bench_parse_methods(const char *text, daybake_method *out, int max) {
  return bench_split_list(text, max, bench_method_item, out);
}

static int bench_cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static double bench_median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, bench_cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static double bench_peak_rss_bytes(void) {
  struct rusage ru;
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return (double)ru.ru_maxrss * 1024.0;
}

/* --resample N: a loaded DEM resampled to N x N samples with Catmull-Rom weights (separable, the
 * 4 x 4 samples around each point, edges clamped; a hole among them makes a hole), corner-aligned
 * so that the first and last samples stay where they were and the extent is unchanged: the cell
 * sizes become dx (W - 1) / (N - 1) and dy (H - 1) / (N - 1). Done here rather than through
 * OpenImageIO's resize because the bench needs exactly that alignment and the cell size that
 * follows from it, on the heights in metres after the loader's conversion. The lowest height is
 * moved back to 0 (the overshoot of the cubic below the old lowest goes into base). */
static void bench_catmull_rom(double w, double c[4]) {
  c[0] = (-w * w * w + 2 * w * w - w) / 2;
  c[1] = (3 * w * w * w - 5 * w * w + 2) / 2;
  c[2] = (-3 * w * w * w + 4 * w * w + w) / 2;
  c[3] = (w * w * w - w * w) / 2;
}

static int bench_resample(daybake_heightmap *hm, int N) {
  const int W = hm->width, H = hm->height;
  if (W < 2 || H < 2) return -1;
  float *tmp = malloc((size_t)N * (size_t)H * sizeof(float)), *out = malloc((size_t)N * (size_t)N * sizeof(float));
  if (!tmp || !out) { free(tmp); free(out); return -1; }
  /* along x, every source row; then along y */
  for (int pass = 0; pass < 2; pass++) {
    const int n_src = pass ? H : W, lines = pass ? N : H;
    const float *src = pass ? tmp : hm->h;
    float *dst = pass ? out : tmp;
#pragma omp parallel for schedule(static)
    for (int o = 0; o < N; o++) {
      const double x = (double)o * (double)(n_src - 1) / (double)(N - 1);
      int i0 = (int)floor(x);
      if (i0 > n_src - 2) i0 = n_src - 2;
      double c[4];
      bench_catmull_rom(x - i0, c);
      int idx[4];
      for (int q = 0; q < 4; q++) { int i = i0 - 1 + q; idx[q] = i < 0 ? 0 : (i >= n_src ? n_src - 1 : i); }
      for (int l = 0; l < lines; l++) {
        double v = 0;
        for (int q = 0; q < 4; q++)
          v += c[q] * (double)(pass ? src[(size_t)idx[q] * (size_t)N + (size_t)l] : src[(size_t)l * (size_t)W + (size_t)idx[q]]);
        if (pass) dst[(size_t)o * (size_t)N + (size_t)l] = (float)v;
        else dst[(size_t)l * (size_t)N + (size_t)o] = (float)v;
      }
    }
  }
  free(tmp);
  float lo = INFINITY, hi = -INFINITY;
  size_t holes = 0;
  for (size_t k = 0; k < (size_t)N * (size_t)N; k++) {
    if (isnan(out[k])) { holes++; continue; }
    if (out[k] < lo) lo = out[k];
    if (out[k] > hi) hi = out[k];
  }
  if (lo > hi) lo = hi = 0;
  for (size_t k = 0; k < (size_t)N * (size_t)N; k++) out[k] -= lo;
  free(hm->h);
  hm->h = out;
  hm->base += lo;
  hm->hmin = 0;
  hm->hmax = hi - lo;
  hm->holes = holes;
  hm->dx *= (double)(W - 1) / (double)(N - 1);
  hm->dy *= (double)(H - 1) / (double)(N - 1);
  hm->width = hm->height = N;
  return 0;
}

/* The memory floor of a frame: one pass that reads every height and writes one float per sample
 * (a threshold, so that neither is optimised away), with the bench's threads; median of repeat. */
static double bench_memory_floor(const daybake_heightmap *hm, float *out, int repeat) {
  const long n = (long)hm->width * (long)hm->height;
  const float cut = 0.5f * (hm->hmin + hm->hmax);
  double t[64];
  int nr = repeat < 64 ? repeat : 64;
  for (int r = 0; r < nr; r++) {
    double t0 = omp_get_wtime();
#pragma omp parallel for schedule(static)
    for (long k = 0; k < n; k++) out[k] = hm->h[k] > cut ? 1.0f : 0.0f;
    t[r] = omp_get_wtime() - t0;
  }
  return bench_median(t, nr);
}

/* The rows the comparison (and a subset reference) covers. */
typedef struct bench_rows {
  int *rows;
  int count, step; /* step 1: all rows */
} bench_rows;

/* The reference on the chosen rows only, exactly as reference.c computes a sample. */
static void bench_reference_rows(const daybake_heightmap *hm, const surf_blockmax *bm, daybake_edge e, int soft,
                                 double r_deg, double az, double el, const bench_rows *br, float *vis) {
  double a = db_rad(az), east = surf_snap_axis(sin(a)), south = surf_snap_axis(-cos(a));
  double tan_el = el >= 90 ? INFINITY : tan(db_rad(el));
  const double d_max = surf_max_distance(hm, e, east, south);
  const double tan_lo = tan(db_rad(el - r_deg));
  const double tan_hi = el + r_deg >= 90 ? INFINITY : tan(db_rad(el + r_deg));
  const long W = hm->width;
  double night = soft ? -r_deg : 0.0;
#pragma omp parallel for schedule(dynamic, 1)
  for (int q = 0; q < br->count; q++) {
    long j = br->rows[q];
    for (long i = 0; i < W; i++) {
      size_t k = (size_t)j * (size_t)W + (size_t)i;
      if (isnan(hm->h[k]) || el <= night) { vis[k] = 0.0f; continue; }
      if (!(tan_el < INFINITY)) { vis[k] = 1.0f; continue; }
      surf_ray r;
      surf_ray_init(&r, hm, east, south, tan_el, 0.0, i, j);
      if (!soft) {
        vis[k] = surf_ray_shadowed_accel(hm, e, bm, &r, 0.0, d_max) ? 0.0f : 1.0f;
      } else {
        double g = surf_ray_horizon_accel(hm, e, bm, &r, 0.0, d_max, tan_lo, tan_hi);
        vis[k] = g >= tan_hi ? 0.0f : g <= tan_lo ? 1.0f : (float)surf_disk_visible_fraction(el, r_deg, db_deg(atan(g)));
      }
    }
  }
}

/* Disagreement (% of sun-facing samples), lightmap MAE and visibility MAE on the chosen rows. */
static void bench_compare(const daybake_heightmap *hm, const bench_rows *br, const float *vis, const float *ref,
                          const float *slope, double *disagree_pct, double *light_mae, double *vis_mae) {
  long facing = 0, differ = 0, count = 0;
  double light = 0, vsum = 0;
  const long W = hm->width;
  for (int q = 0; q < br->count; q++) {
    long j = br->rows[q];
    /* Row by row in order: sums do not depend on the thread count. */
    for (long i = 0; i < W; i++) {
      size_t k = (size_t)j * (size_t)W + (size_t)i;
      if (isnan(hm->h[k])) continue;
      count++;
      double lv = 0.2 + 0.8 * vis[k] * slope[k], lr = 0.2 + 0.8 * ref[k] * slope[k];
      light += fabs(lv - lr);
      vsum += fabs((double)vis[k] - (double)ref[k]);
      if (slope[k] > 0.05f) {
        facing++;
        if ((vis[k] < 0.5f) != (ref[k] < 0.5f)) differ++;
      }
    }
  }
  *disagree_pct = facing ? 100.0 * (double)differ / (double)facing : 0.0;
  *light_mae = count ? light / (double)count : 0.0;
  *vis_mae = count ? vsum / (double)count : 0.0;
}

int cmd_bench(int argc, char **argv) {
  const char *hm_path = NULL, *json_path = NULL, *plot_path = NULL;
  double cell = 0, cell_y = 0, hscale = 0, hoffset = 0, relief = 2000;
  int size = 0, repeat = 3, threads = 0, load = 0, resample = 0, soft = 0, day = 0, ref_rows = BENCH_REF_ROWS;
  double els[64] = {2, 5, 10, 20, 45, 70}, azs[64] = {90, 135, 213.7, 290}, tols[64];
  int nel = 6, naz = 4, ntol = 0;
  daybake_method methods[16];
  int nmeth = DAYBAKE_METHOD_COUNT; /* default: every method */
  for (int i = 0; i < DAYBAKE_METHOD_COUNT; i++) methods[i] = (daybake_method)i;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--models") == 0) return bench_models(argc, argv);
    if (strcmp(argv[i], "--bake") == 0) return bench_bake(argc, argv);
  }
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
#define NEED_VALUE() do { if (!v) { cli_error("bench: %s needs a value", a); return 2; } i++; } while (0)
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) { bench_usage(stdout); return 0; }
    else if (strcmp(a, "--heightmap") == 0) { NEED_VALUE(); hm_path = v; }
    else if (strcmp(a, "--cell-size") == 0) { NEED_VALUE(); if (cli_parse_double(v, &cell) || !(cell > 0)) { cli_error("bench: --cell-size '%s' is not a positive number", v); return 2; } }
    else if (strcmp(a, "--cell-size-y") == 0) { NEED_VALUE(); if (cli_parse_double(v, &cell_y) || !(cell_y > 0)) { cli_error("bench: --cell-size-y '%s' is not a positive number", v); return 2; } }
    else if (strcmp(a, "--height-scale") == 0) { NEED_VALUE(); if (cli_parse_double(v, &hscale) || hscale == 0) { cli_error("bench: --height-scale '%s' is not a non-zero number", v); return 2; } }
    else if (strcmp(a, "--height-offset") == 0) { NEED_VALUE(); if (cli_parse_double(v, &hoffset)) { cli_error("bench: --height-offset '%s' is not a number", v); return 2; } }
    else if (strcmp(a, "--size") == 0) { NEED_VALUE(); if (cli_parse_int(v, &size) || size < 2 || size > 16384) { cli_error("bench: --size '%s' is not in [2, 16384]", v); return 2; } }
    else if (strcmp(a, "--relief") == 0) { NEED_VALUE(); if (cli_parse_double(v, &relief) || !(relief > 0)) { cli_error("bench: --relief '%s' is not a positive number", v); return 2; } }
    else if (strcmp(a, "--methods") == 0) { NEED_VALUE(); if ((nmeth = bench_parse_methods(v, methods, 16)) <= 0) { cli_error("bench: --methods '%s' is not a list of method names", v); return 2; } }
    else if (strcmp(a, "--elevations") == 0) { NEED_VALUE(); if ((nel = bench_parse_list(v, els, 64)) <= 0) { cli_error("bench: --elevations '%s' is not a list of numbers", v); return 2; } }
    else if (strcmp(a, "--azimuths") == 0) { NEED_VALUE(); if ((naz = bench_parse_list(v, azs, 64)) <= 0) { cli_error("bench: --azimuths '%s' is not a list of numbers", v); return 2; } }
    else if (strcmp(a, "--repeat") == 0) { NEED_VALUE(); if (cli_parse_int(v, &repeat) || repeat < 1 || repeat > 1000) { cli_error("bench: --repeat '%s' is not in [1, 1000]", v); return 2; } }
    else if (strcmp(a, "--threads") == 0) { NEED_VALUE(); if (cli_parse_int(v, &threads) || threads < 1 || threads > 1024) { cli_error("bench: --threads '%s' is not in [1, 1024]", v); return 2; } }
    else if (strcmp(a, "--load") == 0) { NEED_VALUE(); if (cli_parse_int(v, &load) || load < 0 || load > BENCH_LOAD_MAX) { cli_error("bench: --load '%s' is not in [0, %d]", v, BENCH_LOAD_MAX); return 2; } }
    else if (strcmp(a, "--resample") == 0) { NEED_VALUE(); if (cli_parse_int(v, &resample) || resample < 2 || resample > 16384) { cli_error("bench: --resample '%s' is not in [2, 16384]", v); return 2; } }
    else if (strcmp(a, "--ref-rows") == 0) { NEED_VALUE(); if (cli_parse_int(v, &ref_rows) || ref_rows < 0) { cli_error("bench: --ref-rows '%s' is not a count", v); return 2; } }
    else if (strcmp(a, "--horizon-tolerances") == 0) { NEED_VALUE(); if ((ntol = bench_parse_list(v, tols, 64)) <= 0) { cli_error("bench: --horizon-tolerances '%s' is not a list of numbers", v); return 2; } }
    else if (strcmp(a, "--json") == 0) { NEED_VALUE(); json_path = v; }
    else if (strcmp(a, "--plot") == 0) { NEED_VALUE(); if (!bench_report_plot_path_ok(v)) { cli_error("bench: --plot '%s' must end in .svg or .png", v); return 2; } plot_path = v; }
    else if (strcmp(a, "--soft") == 0) soft = 1;
    else if (strcmp(a, "--day") == 0) day = 1;
    else { cli_error("bench: unknown option '%s' (see daybake bench --help)", a); return 2; }
#undef NEED_VALUE
  }
  for (int k = 0; k < nel; k++)
    if (!(els[k] > 0 && els[k] <= 90)) { cli_error("bench: elevation %g is outside (0, 90]", els[k]); return 2; }
  for (int k = 0; k < ntol; k++)
    if (!(tols[k] >= 0 && tols[k] <= 45)) { cli_error("bench: horizon tolerance %g deg is outside [0, 45]", tols[k]); return 2; }
  if (ntol && !day) { cli_error("bench: --horizon-tolerances needs --day (it sets the day's precompute)"); return 2; }
  if (hm_path && size) { cli_error("bench: give --heightmap or --size, not both"); return 2; }
  if (resample && !hm_path) { cli_error("bench: --resample needs --heightmap"); return 2; }
  if (hm_path && !(cell > 0)) { cli_error("bench: --heightmap %s needs --cell-size (metres)", hm_path); return 2; }
  if (threads) omp_set_num_threads(threads);

  daybake_error err;
  memset(&err, 0, sizeof err);
  daybake_heightmap hm;
  memset(&hm, 0, sizeof hm);
  daybake_terrain_options to;
  daybake_terrain_options_default(&to);
  char map_name[512];
  if (hm_path) {
    to.cell_size = cell;
    to.cell_size_y = cell_y;
    if (hscale != 0) to.height_scale = hscale;
    to.height_offset = hoffset;
    if (daybake_heightmap_load(hm_path, &to, &hm, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); return 2; }
    const char *base = strrchr(hm_path, '/');
    const int w0 = hm.width, h0 = hm.height;
    if (resample && bench_resample(&hm, resample) != 0) {
      cli_error("bench: cannot resample %s (%d x %d) to %d x %d (too small, or out of memory)", hm_path, w0, h0, resample, resample);
      daybake_heightmap_free(&hm);
      return 1;
    }
    if (resample) snprintf(map_name, sizeof map_name, "%s %dx%d resampled", base ? base + 1 : hm_path, w0, h0);
    else snprintf(map_name, sizeof map_name, "%s", base ? base + 1 : hm_path);
  } else {
    if (!size) size = 512;
    to.cell_size = cell > 0 ? cell : 30.0;
    to.height_scale = relief;
    if (daybake_heightmap_generate(size, size, 1, &to, &hm, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); return 2; }
    snprintf(map_name, sizeof map_name, "generated seed 1, %.0f m relief", relief);
  }
  const int W = hm.width, H = hm.height;
  const size_t npix = (size_t)W * (size_t)H;

  /* Rows compared (and traced by a subset reference). */
  bench_rows br = {0};
  br.rows = malloc((size_t)H * sizeof(int));
  int subset = (long)W * (long)H > BENCH_REF_FULL_SAMPLES && ref_rows > 0 && ref_rows < H;
  br.step = subset ? (H + ref_rows - 1) / ref_rows : 1;
  for (int j = br.step / 2; j < H; j += br.step) br.rows[br.count++] = j;
  if (!subset) { br.count = 0; for (int j = 0; j < H; j++) br.rows[br.count++] = j; }

  float *ref = malloc(npix * sizeof(float)), *vis = malloc(npix * sizeof(float)), *slope = malloc(npix * sizeof(float));
  bench_report rep;
  bench_report_init(&rep, map_name, W, H, hm.dx, hm.dy, omp_get_max_threads(), subset, br.count, br.step);
  if (!ref || !vis || !slope || !br.rows) { cli_error("bench: out of memory for a %d x %d map", W, H); return 1; }
  surf_blockmax bm;
  memset(&bm, 0, sizeof bm);
  if (surf_blockmax_build(&bm, &hm, DAYBAKE_EDGE_OPEN, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); return 1; }

  printf("daybake bench: %s, %d x %d, cells %.3f x %.3f m, %d threads\n", map_name, W, H, hm.dx, hm.dy, omp_get_max_threads());
  if (subset)
    printf("reference on %d of %d rows (every %d-th row from %d); its time is scaled by %.2f to the whole map; errors are measured on those rows for every method\n",
           br.count, H, br.step, br.step / 2, (double)H / br.count);
  int status = 0;
  rep.floor_seconds = bench_memory_floor(&hm, vis, repeat > 5 ? repeat : 5);
  printf("memory floor: %.2f ms per frame (one pass reading the heights and writing one float per sample)\n",
         rep.floor_seconds * 1e3);
  if (load) {
    if (bench_load_start(load) != 0) { cli_error("bench: could not start %d load threads", load); status = 1; goto done; }
    printf("load: %d busy threads compete for the CPUs while every row is measured\n", load);
  }

  if (!day) {
    for (int sm = 0; sm <= soft; sm++) {
      for (int ia = 0; ia < naz; ia++) {
        for (int ie = 0; ie < nel; ie++) {
          double az = azs[ia], el = els[ie];
          if (daybake_slope(&hm, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_OPEN, az, el, slope, &err) != DAYBAKE_OK) {
            cli_error("bench: %s", err.message); status = 1; goto done;
          }
          /* The reference first: every other row of this setting is compared with it. */
          double tref;
          {
            double t[64];
            int nr = subset ? 1 : repeat;
            for (int r = 0; r < nr && r < 64; r++) {
              double t0 = omp_get_wtime();
              if (subset) bench_reference_rows(&hm, &bm, DAYBAKE_EDGE_OPEN, sm, DAYBAKE_SUN_RADIUS_DEG, az, el, &br, ref);
              else {
                daybake_trace_options o;
                daybake_trace_options_default(&o);
                o.method = DAYBAKE_METHOD_REFERENCE;
                o.soft = sm;
                daybake_tracer *tr = NULL;
                if (daybake_tracer_create(&hm, &o, &tr, &err) != DAYBAKE_OK ||
                    daybake_tracer_shadow(tr, az, el, ref, &err) != DAYBAKE_OK) {
                  cli_error("bench: reference: %s", err.message); daybake_tracer_destroy(tr); status = 1; goto done;
                }
                daybake_tracer_destroy(tr);
              }
              t[r] = omp_get_wtime() - t0;
            }
            tref = bench_median(t, nr < 64 ? nr : 64) * (subset ? (double)H / br.count : 1.0);
          }
          for (int im = 0; im < nmeth; im++) {
            daybake_method m = methods[im];
            bench_result res;
            memset(&res, 0, sizeof res);
            snprintf(res.method, sizeof res.method, "%s%s", daybake_method_name(m), sm ? "+soft" : "");
            res.az = az; res.el = el; res.soft = sm;
            if (m == DAYBAKE_METHOD_REFERENCE) {
              res.seconds = tref;
            } else {
              daybake_trace_options o;
              daybake_trace_options_default(&o);
              o.method = m;
              o.soft = sm;
              daybake_tracer *tr = NULL;
              daybake_status cs = daybake_tracer_create(&hm, &o, &tr, &err);
              if (cs == DAYBAKE_E_UNSUPPORTED) {
                if (ia == 0 && ie == 0) printf("note: %s skipped: %s\n", res.method, err.message);
                continue;
              }
              if (cs != DAYBAKE_OK) {
                cli_error("bench: %s: %s", daybake_method_name(m), err.message); status = 1; continue;
              }
              double t[64];
              int nr = repeat < 64 ? repeat : 64, ok = 1;
              for (int r = 0; r < nr; r++) {
                double t0 = omp_get_wtime();
                if (daybake_tracer_shadow(tr, az, el, vis, &err) != DAYBAKE_OK) { ok = 0; break; }
                t[r] = omp_get_wtime() - t0;
              }
              daybake_tracer_destroy(tr);
              if (!ok) { cli_error("bench: %s: %s", daybake_method_name(m), err.message); status = 1; continue; }
              res.seconds = bench_median(t, nr);
              bench_compare(&hm, &br, vis, ref, slope, &res.disagree_pct, &res.light_mae, &res.vis_mae);
            }
            daybake_trace_options o;
            daybake_trace_options_default(&o);
            o.soft = sm;
            res.work_bytes = (double)daybake_tracer_bytes(m, W, H, &o);
            res.peak_rss = bench_peak_rss_bytes();
            bench_report_add(&rep, &res);
          }
        }
      }
    }
    bench_report_ratios(&rep);
    bench_report_print(&rep, stdout);
  } else {
    /* A day: 144 frames, every 10 minutes from 00:00 UTC on 2026-06-21 at Mont Blanc. */
    enum { NF = 144 };
    double faz[NF], fel[NF];
    daybake_site site;
    daybake_site_default(&site);
    site.latitude_deg = 45.83;
    site.longitude_deg = 6.87;
    site.elevation_m = 1000;
    double utc0;
    if (daybake_utc_parse("2026-06-21T00:00:00Z", &utc0, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); status = 1; goto done; }
    int nday = 0;
    for (int f = 0; f < NF; f++) {
      daybake_sun_position sp;
      if (daybake_sun_position_at(&site, utc0 + 600.0 * f, &sp, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); status = 1; goto done; }
      faz[f] = sp.azimuth_deg;
      fel[f] = sp.elevation_deg;
      if (fel[f] > 0) nday++;
    }
    double day_az[NF];
    int nd = 0;
    for (int f = 0; f < NF; f++) if (fel[f] > 0) day_az[nd++] = faz[f];
    daybake_trace_options o_def;
    daybake_trace_options_default(&o_def);
    horizon_plan plan;
    horizon_plan_make(day_az, nd, o_def.horizon_tolerance_deg, W, H, &plan);
    printf("day: 144 frames (%d with the sun up), 2026-06-21 at 45.83 N 6.87 E; horizon plan: ", nday);
    if (plan.count) printf("%d %s azimuths over %.1f deg (mean step %.3f deg, %.1f MiB)\n", plan.count,
                           plan.own_azimuths ? "of the day's own" : "evenly spaced", plan.span_deg, plan.step_deg,
                           plan.bytes / 1048576.0);
    else printf("per frame (%s)\n", plan.reason);
    for (int im = 0; im < nmeth; im++) {
      daybake_method m = methods[im];
      /* horizon with --horizon-tolerances: one day per tolerance (the trade curve). */
      int nrun = m == DAYBAKE_METHOD_HORIZON && ntol ? ntol : 1;
      for (int ir = 0; ir < nrun; ir++) {
        daybake_trace_options o;
        daybake_trace_options_default(&o);
        o.method = m;
        o.soft = soft;
        bench_result res;
        memset(&res, 0, sizeof res);
        snprintf(res.method, sizeof res.method, "%s%s (day)", daybake_method_name(m), soft ? "+soft" : "");
        horizon_plan run_plan = plan;
        if (m == DAYBAKE_METHOD_HORIZON && ntol) {
          /* Tolerance 0: below any spacing of the day's azimuths, so each frame's own is
           * precomputed (the tracer takes (0, 45]; 0 there means the default). */
          o.horizon_tolerance_deg = tols[ir] > 0 ? tols[ir] : 1e-6;
          horizon_plan_make(day_az, nd, o.horizon_tolerance_deg, W, H, &run_plan);
          char name[128];
          snprintf(name, sizeof name, "horizon%s tol=%g K=%d%s (day)", soft ? "+soft" : "", tols[ir], run_plan.count,
                   run_plan.count ? (run_plan.own_azimuths ? " own" : " even") : " per-frame");
          size_t ln = strlen(name);
          if (ln >= sizeof res.method) ln = sizeof res.method - 1;
          memcpy(res.method, name, ln);
          res.method[ln] = 0;
        }
        res.day = 1;
        daybake_tracer *tr = NULL;
        if (daybake_tracer_create(&hm, &o, &tr, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); status = 1; continue; }
        double t0 = omp_get_wtime();
        if (daybake_tracer_prepare(tr, day_az, nd, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); status = 1; daybake_tracer_destroy(tr); continue; }
        double tprep = omp_get_wtime() - t0;
        double total = tprep, dsum = 0, lsum = 0, vsum = 0;
        int ncmp = 0, ok = 1, dayi = 0;
        for (int f = 0; f < NF && ok; f++) {
          double t1 = omp_get_wtime();
          if (daybake_tracer_shadow(tr, faz[f], fel[f], vis, &err) != DAYBAKE_OK) { ok = 0; break; }
          total += omp_get_wtime() - t1;
          if (fel[f] > 0 && (dayi++ % 8) == 0 && m != DAYBAKE_METHOD_REFERENCE) {
            /* Accuracy on every 8th daytime frame (outside the timed part). */
            bench_reference_rows(&hm, &bm, DAYBAKE_EDGE_OPEN, soft, DAYBAKE_SUN_RADIUS_DEG, faz[f], fel[f], &br, ref);
            if (daybake_slope(&hm, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_OPEN, faz[f], fel[f], slope, &err) != DAYBAKE_OK) { ok = 0; break; }
            double d, l, v;
            bench_compare(&hm, &br, vis, ref, slope, &d, &l, &v);
            if (d > dsum) dsum = d;
            lsum += l; vsum += v; ncmp++;
          }
        }
        daybake_tracer_destroy(tr);
        if (!ok) { cli_error("bench: %s: %s", daybake_method_name(m), err.message); status = 1; continue; }
        res.seconds = total / NF;
        res.day_total = total;
        res.day_prepare = tprep;
        res.disagree_pct = dsum;
        res.light_mae = ncmp ? lsum / ncmp : 0;
        res.vis_mae = ncmp ? vsum / ncmp : 0;
        res.work_bytes = (double)daybake_tracer_bytes(m, W, H, &o) + (m == DAYBAKE_METHOD_HORIZON ? (double)run_plan.bytes : 0);
        res.peak_rss = bench_peak_rss_bytes();
        bench_report_add(&rep, &res);
      }
    }
    bench_report_ratios(&rep);
    bench_report_print(&rep, stdout);
    printf("day: time is per frame averaged over all 144 (night frames included, prepare included);"
           " disagreement is the worst, MAE the mean, over every 8th daytime frame\n");
  }
  if (json_path && bench_report_json(&rep, json_path, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); status = 1; }
  if (plot_path && bench_report_plot(&rep, plot_path, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); status = 1; }

done:
  bench_load_stop();
  bench_report_free(&rep);
  surf_blockmax_free(&bm);
  free(ref); free(vis); free(slope); free(br.rows);
  daybake_heightmap_free(&hm);
  return status;
}
