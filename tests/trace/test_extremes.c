/* Every method at the edges of its input space (DESIGN.md issue 5): zenith and grazing suns,
 * night, azimuths on the axes and diagonals and one ulp beside them, degenerate and odd-shaped
 * maps, extreme heights and cell sizes, holes, wrap tiling, and thread-count independence. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <omp.h>
#include <time.h>

#include "trace_scenes.h"

/* ===================== Per-method allowances (one place) =====================
 * seam: samples allowed to differ between az and nextafter(az) on the axes and diagonals;
 * wrap_tile_pct: % of samples of a 2x2 repetition allowed to differ from the tile (wrap);
 * nonsquare_pct: % of samples allowed to differ from the reference on 101x57 hills, dx 12, dy 31.
 * Owners set their own rows: reference/march/seed (traceA), sweep/horizon (traceB). */
typedef struct extreme_allowance { daybake_method method; size_t seam; double wrap_tile_pct, nonsquare_pct; } extreme_allowance;
static const extreme_allowance allowances[] = {
  {DAYBAKE_METHOD_REFERENCE, 0, 0.0, 0.0},
  {DAYBAKE_METHOD_MARCH, 0, 0.0, 3.0},
  /* the flag map's answer (defect 7) depends on where the map edge lies */
  {DAYBAKE_METHOD_SEED, 0, 1.0, 3.5},
  {DAYBAKE_METHOD_SWEEP, 0, 0.0, 1.0},
  /* the hull lines are resampled to the grid (t = 1 - 1e-16 is snapped to the diagonal, so no
   * seam); measured 0 seam samples, 4 of 7680 wrap samples, 0.35% on the non-square hills */
  {DAYBAKE_METHOD_HORIZON, 0, 0.2, 1.0},
  {DAYBAKE_METHOD_SWEEPFAST, 0, 0.0, 1.0},
};
static const extreme_allowance *allowance_of(daybake_method m) {
  for (size_t k = 0; k < sizeof allowances / sizeof allowances[0]; k++)
    if (allowances[k].method == m) return &allowances[k];
  return &allowances[0];
}
/* ============================================================================== */

/* Smooth hills (deterministic), amplitude amp metres on cells of c metres. */
static daybake_heightmap hills(int w, int h, double dx, double dy, double amp) {
  daybake_heightmap hm = scene_new(w, h, dx, dy);
  for (int j = 0; j < h; j++)
    for (int i = 0; i < w; i++) {
      double x = i / 7.3, z = j / 5.1;
      hm.h[(size_t)j * w + i] = (float)(amp * (0.5 + 0.25 * sin(x) * cos(z * 1.3) + 0.2 * sin(0.7 * x + 1.1 * z) +
                                               0.05 * cos(2.3 * x - 0.4 * z)));
    }
  scene_finish(&hm);
  return hm;
}

/* Wrap-periodic hills: an integer number of periods across the tile. */
static daybake_heightmap tile_hills(int w, int h, double c, double amp) {
  daybake_heightmap hm = scene_new(w, h, c, c);
  for (int j = 0; j < h; j++)
    for (int i = 0; i < w; i++) {
      double x = 2 * M_PI * i / w, z = 2 * M_PI * j / h;
      hm.h[(size_t)j * w + i] = (float)(amp * (1.2 + sin(x) * cos(2 * z) + 0.6 * sin(2 * x + z + 0.3)));
    }
  scene_finish(&hm);
  return hm;
}

static int method_ok(daybake_method m, daybake_edge e, int *printed) {
  daybake_heightmap hm = hills(8, 8, 1, 1, 1);
  float v[64];
  daybake_trace_options o = scene_options(m, e);
  daybake_status s = scene_trace(&hm, &o, 10, 30, v);
  scene_free(&hm);
  if (s == DAYBAKE_E_UNSUPPORTED && !(printed[m] & (1 << e))) {
    fprintf(stderr, "SKIP: method %s with edge %s is not available (unsupported)\n", daybake_method_name(m),
            daybake_edge_name(e));
    printed[m] |= 1 << e;
  }
  return s == DAYBAKE_OK;
}

/* All finite in [0, 1], holes 0. Returns the number of shadowed (< 0.5) samples. */
static size_t check_frame(const daybake_heightmap *hm, const float *v, const char *what) {
  size_t n = (size_t)hm->width * hm->height, sh = 0, bad = 0;
  for (size_t k = 0; k < n; k++) {
    if (!(v[k] >= 0 && v[k] <= 1)) bad++;
    if (isnan(hm->h[k]) && v[k] != 0) bad++;
    sh += v[k] < 0.5f && !isnan(hm->h[k]);
  }
  CHECK_MSG(bad == 0, "%s: %zu samples NaN, out of [0, 1] or non-zero holes", what, bad);
  return sh;
}

static size_t count_diff(const float *a, const float *b, size_t n) {
  size_t d = 0;
  for (size_t k = 0; k < n; k++) d += (a[k] >= 0.5f) != (b[k] >= 0.5f);
  return d;
}

static void test_sun_extremes(daybake_method m, daybake_edge e) {
  daybake_heightmap hm = hills(64, 52, 30, 30, 300);
  size_t n = 64 * 52;
  float *v = malloc(n * 4);
  daybake_trace_options o = scene_options(m, e);
  char what[160];
  const char *mn = daybake_method_name(m), *en = daybake_edge_name(e);
  /* Zenith and a hair from it: nothing is cast. */
  const double zen[] = {90, 89.9999};
  for (int k = 0; k < 2; k++) {
    CHECK(scene_trace(&hm, &o, 123.4, zen[k], v) == DAYBAKE_OK);
    snprintf(what, sizeof what, "%s %s el %g", mn, en, zen[k]);
    CHECK_MSG(check_frame(&hm, v, what) == 0, "%s: shadows at the zenith", what);
  }
  /* Grazing suns: bounded time, valid values, and most of the hills in shadow. */
  const double graze[] = {0.001, 0.01};
  for (int k = 0; k < 2; k++) {
    double t0 = scene_now();
    CHECK(scene_trace(&hm, &o, 201.3, graze[k], v) == DAYBAKE_OK);
    double dt = scene_now() - t0;
    snprintf(what, sizeof what, "%s %s el %g", mn, en, graze[k]);
    size_t sh = check_frame(&hm, v, what);
    CHECK_MSG(dt < 10.0, "%s took %.2f s", what, dt);
    CHECK_MSG(sh > n / 2, "%s: only %zu of %zu in shadow", what, sh, n);
  }
  /* Soft shadows where the method has them: the zenith (the disk straddles it) is fully lit, a
   * sun half below the horizon (el - r < 0: the walk cannot stop on height) ends and stays in
   * [0, 1], and el <= -r is night. */
  daybake_trace_options os = o;
  os.soft = 1;
  daybake_status ss = scene_trace(&hm, &os, 123.4, 90, v);
  if (ss == DAYBAKE_OK) {
    size_t full = 0;
    for (size_t k = 0; k < n; k++) full += v[k] == 1.0f;
    CHECK_MSG(full == n, "%s %s soft zenith: %zu of %zu fully lit", mn, en, full, n);
    const double soft_els[] = {-0.1, 0.001, 0.2};
    for (int k = 0; k < 3; k++) {
      double t0 = scene_now();
      CHECK(scene_trace(&hm, &os, 201.3, soft_els[k], v) == DAYBAKE_OK);
      double dt = scene_now() - t0;
      snprintf(what, sizeof what, "%s %s soft el %g", mn, en, soft_els[k]);
      check_frame(&hm, v, what);
      CHECK_MSG(dt < 10.0, "%s took %.2f s", what, dt);
    }
    CHECK(scene_trace(&hm, &os, 201.3, -DAYBAKE_SUN_RADIUS_DEG, v) == DAYBAKE_OK);
    size_t nz = 0;
    for (size_t k = 0; k < n; k++) nz += v[k] != 0;
    CHECK_MSG(nz == 0, "%s %s soft night: %zu non-zero", mn, en, nz);
  } else {
    CHECK(ss == DAYBAKE_E_UNSUPPORTED);
  }
  /* Night: all zero. */
  CHECK(scene_trace(&hm, &o, 40, -3, v) == DAYBAKE_OK);
  size_t nz = 0;
  for (size_t k = 0; k < n; k++) nz += v[k] != 0;
  CHECK_MSG(nz == 0, "%s %s night: %zu non-zero", mn, en, nz);
  free(v);
  scene_free(&hm);
}

/* Azimuths on the axes and diagonals, and one ulp either side: the same shadows (no seam where
 * the dominant axis switches). */
static void test_seams(daybake_method m) {
  daybake_heightmap hm = hills(72, 72, 20, 20, 250);
  size_t n = 72 * 72;
  float *a = malloc(n * 4), *b = malloc(n * 4);
  daybake_trace_options o = scene_options(m, DAYBAKE_EDGE_OPEN);
  for (int q = 0; q < 8; q++) {
    double az = 45.0 * q;
    CHECK(scene_trace(&hm, &o, az, 12, a) == DAYBAKE_OK);
    for (int side = 0; side < 2; side++) {
      double az2 = nextafter(az, side ? 1e9 : -1e9);
      CHECK(scene_trace(&hm, &o, az2, 12, b) == DAYBAKE_OK);
      size_t d = count_diff(a, b, n);
      CHECK_MSG(d <= allowance_of(m)->seam, "%s az %.17g vs %g: %zu samples differ", daybake_method_name(m), az2, az, d);
    }
  }
  free(a); free(b);
  scene_free(&hm);
}

static void test_shapes(daybake_method m, daybake_edge e) {
  const int dims[][2] = {{1, 1}, {1, 17}, {17, 1}, {2, 2}, {3, 2}};
  char what[160];
  for (int s = 0; s < 5; s++) {
    int w = dims[s][0], h = dims[s][1];
    daybake_heightmap hm = hills(w, h, 10, 10, 50);
    float *v = malloc(sizeof(float) * w * h);
    daybake_trace_options o = scene_options(m, e);
    const double azs[] = {0, 90, 180, 270, 33.3};
    for (int a = 0; a < 5; a++) {
      CHECK(scene_trace(&hm, &o, azs[a], 5, v) == DAYBAKE_OK);
      snprintf(what, sizeof what, "%s %s %dx%d az %g", daybake_method_name(m), daybake_edge_name(e), w, h, azs[a]);
      check_frame(&hm, v, what);
      if (w * h == 1) CHECK_MSG(v[0] == 1.0f, "%s: a single sample cannot be shadowed", what);
    }
    free(v);
    scene_free(&hm);
  }
}

/* Non-square map with dx != dy, flat maps at 0 and 1e6 m, a 1e7 m mountain, cell sizes 1e-3
 * and 1e5 m (the same scene scaled: the same frame). */
static void test_scales(daybake_method m, const double *dem_bound) {
  const char *mn = daybake_method_name(m);
  daybake_trace_options o = scene_options(m, DAYBAKE_EDGE_OPEN);
  /* Non-square, dx != dy: agrees with the reference within the method's DEM-scale bound. */
  {
    daybake_heightmap hm = hills(101, 57, 12, 31, 400);
    size_t n = 101 * 57;
    float *r = malloc(n * 4), *v = malloc(n * 4);
    daybake_trace_options ro = scene_options(DAYBAKE_METHOD_REFERENCE, DAYBAKE_EDGE_OPEN);
    CHECK(scene_trace(&hm, &ro, 231.5, 15, r) == DAYBAKE_OK);
    CHECK(scene_trace(&hm, &o, 231.5, 15, v) == DAYBAKE_OK);
    double d = scene_disagreement(&hm, r, v, NULL);
    CHECK_MSG(d <= *dem_bound, "%s non-square dx 12 dy 31: %.3f%% differ from reference", mn, d);
    CHECK(count_diff(r, r, n) == 0 && check_frame(&hm, r, "reference") > n / 20);
    free(r); free(v);
    scene_free(&hm);
  }
  /* Flat at 0 and 1e6 m: nothing cast. */
  const float flats[] = {0.0f, 1e6f};
  for (int f = 0; f < 2; f++) {
    daybake_heightmap hm = scene_new(30, 20, 5, 5);
    for (int k = 0; k < 600; k++) hm.h[k] = flats[f];
    scene_finish(&hm);
    float v[600];
    CHECK(scene_trace(&hm, &o, 123.4, 1, v) == DAYBAKE_OK);
    CHECK_MSG(check_frame(&hm, v, mn) == 0, "%s: flat plane at %g m casts shadows", mn, flats[f]);
    scene_free(&hm);
  }
  /* A 1e7 m mountain: valid values, its lee side in shadow. */
  {
    daybake_heightmap hm = hills(40, 40, 1000, 1000, 1e7);
    float v[1600];
    CHECK(scene_trace(&hm, &o, 77, 30, v) == DAYBAKE_OK);
    CHECK(check_frame(&hm, v, "1e7 m") > 0);
    scene_free(&hm);
  }
  /* Cell sizes 1e-3 and 1e5 m with heights in proportion: the frame of cell size 1. */
  {
    daybake_heightmap h1 = hills(64, 48, 1, 1, 10);
    size_t n = 64 * 48;
    float *v1 = malloc(n * 4), *vk = malloc(n * 4);
    CHECK(scene_trace(&h1, &o, 300.5, 18, v1) == DAYBAKE_OK);
    const double ks[] = {1e-3, 1e5};
    for (int q = 0; q < 2; q++) {
      daybake_heightmap hk = hills(64, 48, ks[q], ks[q], 10 * ks[q]);
      CHECK(scene_trace(&hk, &o, 300.5, 18, vk) == DAYBAKE_OK);
      size_t d = count_diff(v1, vk, n);
      /* Float heights round differently after scaling: allow the odd grazing tie. */
      CHECK_MSG(d <= n / 1000, "%s cell %g m: %zu samples differ from cell 1 m", mn, ks[q], d);
      scene_free(&hk);
    }
    free(v1); free(vk);
    scene_free(&h1);
  }
}

/* Holes: a hole casts no shadow and outputs 0, for every edge mode. */
static void test_holes(daybake_method m, daybake_edge e) {
  const int w = 60, h = 50;
  daybake_heightmap hm = scene_new(w, h, 10, 10);
  /* A would-be 500 m tower made of holes, and scattered single holes. */
  for (int j = 20; j < 30; j++)
    for (int i = 25; i < 35; i++) hm.h[(size_t)j * w + i] = NAN;
  for (int k = 0; k < w * h; k += 37) hm.h[k] = NAN;
  scene_finish(&hm);
  float *v = malloc(sizeof(float) * w * h);
  daybake_trace_options o = scene_options(m, e);
  const double azs[] = {0, 90, 123.4, 250};
  char what[160];
  for (int a = 0; a < 4; a++) {
    CHECK(scene_trace(&hm, &o, azs[a], 10, v) == DAYBAKE_OK);
    snprintf(what, sizeof what, "%s %s holes az %g", daybake_method_name(m), daybake_edge_name(e), azs[a]);
    CHECK_MSG(check_frame(&hm, v, what) == 0, "%s: holes cast shadows", what);
  }
  free(v);
  scene_free(&hm);
  /* The same through the terrain stage: nodata kept as holes (DAYBAKE_NODATA_HOLE). */
  double *stored = malloc(sizeof(double) * w * h);
  for (int k = 0; k < w * h; k++) stored[k] = (k / w >= 20 && k / w < 30 && k % w >= 25 && k % w < 35) ? -9999 : 100;
  daybake_terrain_options to;
  daybake_terrain_options_default(&to);
  to.cell_size = 10;
  to.has_nodata = 1;
  to.nodata = -9999;
  to.nodata_mode = DAYBAKE_NODATA_HOLE;
  daybake_heightmap lm;
  daybake_error err;
  CHECK_OK(daybake_heightmap_from_values(stored, w, h, &to, &lm, &err), &err);
  CHECK(lm.holes == 100);
  float *lv = malloc(sizeof(float) * w * h);
  CHECK(scene_trace(&lm, &o, 123.4, 10, lv) == DAYBAKE_OK);
  snprintf(what, sizeof what, "%s %s loader holes", daybake_method_name(m), daybake_edge_name(e));
  CHECK_MSG(check_frame(&lm, lv, what) == 0, "%s: holes cast shadows", what);
  free(lv);
  free(stored);
  daybake_heightmap_free(&lm);
}

/* Wrap: a tile and its 2 x 2 repetition give the same frame in each tile. */
static void test_wrap_tiles(daybake_method m) {
  const int w = 48, h = 40;
  daybake_heightmap t = tile_hills(w, h, 10, 60);
  daybake_heightmap t4 = scene_new(2 * w, 2 * h, 10, 10);
  for (int j = 0; j < 2 * h; j++)
    for (int i = 0; i < 2 * w; i++) t4.h[(size_t)j * 2 * w + i] = t.h[(size_t)(j % h) * w + i % w];
  scene_finish(&t4);
  float *v = malloc(sizeof(float) * w * h), *v4 = malloc(sizeof(float) * 4 * w * h);
  daybake_trace_options o = scene_options(m, DAYBAKE_EDGE_WRAP);
  const double azs[] = {0, 63.1, 200};
  for (int a = 0; a < 3; a++) {
    CHECK(scene_trace(&t, &o, azs[a], 20, v) == DAYBAKE_OK);
    CHECK(scene_trace(&t4, &o, azs[a], 20, v4) == DAYBAKE_OK);
    size_t d = 0, sh = 0;
    for (int j = 0; j < 2 * h; j++)
      for (int i = 0; i < 2 * w; i++) {
        int a1 = v4[(size_t)j * 2 * w + i] >= 0.5f, a0 = v[(size_t)(j % h) * w + i % w] >= 0.5f;
        d += a1 != a0;
        sh += !a0;
      }
    size_t allowed = (size_t)(allowance_of(m)->wrap_tile_pct * 4 * w * h / 100);
    CHECK_MSG(d <= allowed, "%s wrap az %g: %zu samples of the 2x2 repetition differ from the tile",
              daybake_method_name(m), azs[a], d);
    CHECK(sh > 0);
  }
  free(v); free(v4);
  scene_free(&t); scene_free(&t4);
}

/* 1 and 2 OpenMP threads: identical bytes. */
static void test_threads(daybake_method m) {
  daybake_heightmap hm = hills(90, 70, 25, 25, 300);
  size_t n = 90 * 70;
  float *a = malloc(n * 4), *b = malloc(n * 4);
  for (int soft = 0; soft < 2; soft++) {
    daybake_trace_options o = scene_options(m, DAYBAKE_EDGE_CLAMP);
    o.soft = soft;
    omp_set_num_threads(1);
    daybake_status s = scene_trace(&hm, &o, 145.2, 8, a);
    omp_set_num_threads(2);
    if (s == DAYBAKE_E_UNSUPPORTED) continue;
    CHECK(s == DAYBAKE_OK);
    CHECK(scene_trace(&hm, &o, 145.2, 8, b) == DAYBAKE_OK);
    CHECK_MSG(memcmp(a, b, n * 4) == 0, "%s soft %d: 1 and 2 threads differ", daybake_method_name(m), soft);
  }
  free(a); free(b);
  scene_free(&hm);
}

int main(void) {
  int printed[DAYBAKE_METHOD_COUNT] = {0};
  for (int mi = 0; mi < DAYBAKE_METHOD_COUNT; mi++) {
    daybake_method m = (daybake_method)mi;
    if (!method_ok(m, DAYBAKE_EDGE_OPEN, printed)) continue;
    double t0 = scene_now();
    for (int e = 0; e < 3; e++) {
      if (!method_ok(m, (daybake_edge)e, printed)) continue;
      test_sun_extremes(m, (daybake_edge)e);
      test_shapes(m, (daybake_edge)e);
      test_holes(m, (daybake_edge)e);
    }
    test_seams(m);
    test_scales(m, &allowance_of(m)->nonsquare_pct);
    if (method_ok(m, DAYBAKE_EDGE_WRAP, printed)) test_wrap_tiles(m);
    if (method_ok(m, DAYBAKE_EDGE_CLAMP, printed)) test_threads(m);
    fprintf(stderr, "%s: extremes done in %.2f s\n", daybake_method_name(m), scene_now() - t0);
  }
  return test_done();
}
