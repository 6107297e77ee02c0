/* The reference method's own rules: the exact patch test, the start-point rule (d > 0), Earth
 * curvature, soft shadows from the exact horizon, clamp's extension beyond the map (against a
 * padded map traced open), and bytes(). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <time.h>

#include "trace_scenes.h"
#include "trace/surface.h"
#include "trace/trace_internal.h"

static void test_quadratic(void) {
  /* f(t) = -(t - 1)^2 + 0.01 peaks inside [0, 2] only: ends negative, vertex positive. */
  CHECK(surf_quad_positive(-1, 2, -0.99, 2.0) == 1);
  CHECK(surf_quad_positive(-1, 2, -1.01, 2.0) == 0);
  /* Vertex beyond the interval: only the end counts. */
  CHECK(surf_quad_positive(-1, 2, -0.99, 0.5) == 0);
  /* Starts at 0 and rises: positive just after the start (the d > 0 rule). */
  CHECK(surf_quad_positive(0, 1e-9, 0, 1.0) == 1);
  CHECK(surf_quad_positive(0, -1e-9, 0, 1.0) == 0);
  /* Convex, positive only far away: an infinite interval sees it. */
  CHECK(surf_quad_positive(1e-6, -1, 0, INFINITY) == 1);
  CHECK(surf_quad_positive(0, -1, 0, INFINITY) == 0);
  /* The patch quadratic reproduces bilinear heights along a line. */
  double c[4] = {3, 7, -2, 11};
  surf_quad q = surf_patch_quad(c, 0.2, 0.9, 0.37, -0.41);
  for (double t = 0; t <= 1.5; t += 0.25) {
    double u = 0.2 + 0.37 * t, v = 0.9 - 0.41 * t;
    CHECK_NEAR((q.a * t + q.b) * t + q.c, surf_bilinear(c, u, v), 1e-12);
  }
  CHECK_NEAR(surf_disk_visible_fraction(10, 0.25, 10), 0.5, 1e-15);
  CHECK(surf_disk_visible_fraction(10, 0.25, 9.7) == 1.0);
  CHECK(surf_disk_visible_fraction(10, 0.25, 10.3) == 0.0);
}

/* A plane rising toward the sun faster than the ray shadows every sample from its start (the
 * patch is above the ray for every d > 0), except the edge row the ray leaves the map from. */
static void test_start_rule(void) {
  const int w = 30, h = 20;
  daybake_heightmap hm = scene_new(w, h, 10, 10);
  for (int j = 0; j < h; j++)
    for (int i = 0; i < w; i++) hm.h[(size_t)j * w + i] = (float)(0.5 * 10 * i); /* slope 0.5 east */
  scene_finish(&hm);
  float v[600];
  daybake_trace_options o = scene_options(DAYBAKE_METHOD_REFERENCE, DAYBAKE_EDGE_OPEN);
  const double el_steep = 26.0, el_flat = 27.0; /* atan(0.5) = 26.565 deg */
  CHECK(scene_trace(&hm, &o, 90, el_steep, v) == DAYBAKE_OK);
  for (int j = 0; j < h; j++)
    for (int i = 0; i < w; i++) CHECK(v[j * w + i] == (i == w - 1 ? 1.0f : 0.0f));
  CHECK(scene_trace(&hm, &o, 90, el_flat, v) == DAYBAKE_OK);
  for (int k = 0; k < w * h; k++) CHECK(v[k] == 1.0f);
  /* Off-axis, the slope along the ray is 0.5 sin(az): lit above atan of that. */
  double az = 60, s = atan(0.5 * sin(az * M_PI / 180)) * 180 / M_PI;
  CHECK(scene_trace(&hm, &o, az, s + 0.05, v) == DAYBAKE_OK);
  for (int k = 0; k < w * h; k++) CHECK(v[k] == 1.0f);
  CHECK(scene_trace(&hm, &o, az, s - 0.05, v) == DAYBAKE_OK);
  size_t sh = 0;
  for (int k = 0; k < w * h; k++) sh += v[k] == 0.0f;
  CHECK(sh > (size_t)(w * h) / 2);
  scene_free(&hm);
}

/* A single 178 m tower 10 km east of a sample on a plane, sun 1 deg up in the east: the ray
 * passes 174.55 m up there, so the tower shadows the sample on a flat Earth; with curvature
 * (R_eff = 4/3 * 6371 km) the tower sinks 5.89 m and the sample is lit. Every method of this
 * file's owner (reference, march, seed) must see it. */
static void test_curvature(void) {
  const int w = 120, h = 5;
  daybake_heightmap hm = scene_new(w, h, 100, 100);
  hm.h[2 * w + 110] = 178.0f;
  scene_finish(&hm);
  float v[600];
  const daybake_method ms[] = {DAYBAKE_METHOD_REFERENCE, DAYBAKE_METHOD_MARCH, DAYBAKE_METHOD_SEED};
  for (int m = 0; m < 3; m++) {
    daybake_trace_options o = scene_options(ms[m], DAYBAKE_EDGE_OPEN);
    CHECK(scene_trace(&hm, &o, 90, 1, v) == DAYBAKE_OK);
    CHECK_MSG(v[2 * w + 10] == 0.0f, "%s: the tower should shadow the sample on a flat Earth", daybake_method_name(ms[m]));
    o.earth_radius_eff_m = 6371000.0 * 4 / 3;
    CHECK(scene_trace(&hm, &o, 90, 1, v) == DAYBAKE_OK);
    /* The seed reuses left-over heights stored relative to nearer samples' rays, and the drop is
     * superadditive (d1^2 + d2^2 < (d1 + d2)^2): its reuse under-counts the drop by a few cells
     * of shadow length here (samples 9-11 stay dark); the effect itself must show (sample 5). */
    int probe = ms[m] == DAYBAKE_METHOD_SEED ? 5 : 10;
    CHECK_MSG(v[2 * w + probe] == 1.0f, "%s: with curvature the tower sinks below the ray", daybake_method_name(ms[m]));
    /* Nearer, the drop is smaller than the margin: still shadowed (the sample 20 cells closer). */
    CHECK_MSG(v[2 * w + 30] == 0.0f, "%s: at 8 km the tower still shadows", daybake_method_name(ms[m]));
  }
  scene_free(&hm);
}

/* Soft shadows: a wall of height hw at distance D gives the horizon atan(hw / D) exactly; the
 * visibility is the circular-segment fraction of the disk above it. */
static void test_soft(void) {
  const int w = 80, h = 3;
  const double c = 10, hw = 50;
  daybake_heightmap hm = scene_new(w, h, c, c);
  for (int j = 0; j < h; j++) hm.h[(size_t)j * w + 60] = (float)hw;
  scene_finish(&hm);
  float v[240];
  daybake_trace_options o = scene_options(DAYBAKE_METHOD_REFERENCE, DAYBAKE_EDGE_OPEN);
  o.soft = 1;
  double r = DAYBAKE_SUN_RADIUS_DEG, alpha = atan(hw / (40 * c)) * 180 / M_PI; /* sample i = 20 */
  const double off[] = {-0.3, -0.2, -0.1, 0, 0.1, 0.2, 0.3};
  for (int k = 0; k < 7; k++) {
    double el = alpha + off[k];
    CHECK(scene_trace(&hm, &o, 90, el, v) == DAYBAKE_OK);
    CHECK_NEAR(v[1 * w + 20], surf_disk_visible_fraction(el, r, alpha), 2e-6);
  }
  CHECK(scene_trace(&hm, &o, 90, alpha, v) == DAYBAKE_OK);
  CHECK_NEAR(v[1 * w + 20], 0.5, 2e-6);
  /* A flat plane: horizon 0, so half the disk at elevation 0, and the segment just below. */
  daybake_heightmap flat = scene_new(40, 40, 10, 10);
  scene_finish(&flat);
  float f[1600];
  CHECK(scene_trace(&flat, &o, 123.4, 0, f) == DAYBAKE_OK);
  CHECK_NEAR(f[20 * 40 + 20], 0.5, 1e-6);
  CHECK(scene_trace(&flat, &o, 123.4, -0.1, f) == DAYBAKE_OK);
  CHECK_NEAR(f[20 * 40 + 20], surf_disk_visible_fraction(-0.1, r, 0), 1e-6);
  CHECK(f[20 * 40 + 20] > 0.1f && f[20 * 40 + 20] < 0.5f);
  scene_free(&flat);
  scene_free(&hm);
}

/* Clamp beyond the map equals the open map padded with clamped copies of its edges, wherever
 * the rays rise above the relief inside the padding. */
static void test_clamp_padding(void) {
  const int w = 24, h = 18, P = 120;
  daybake_heightmap hm = scene_new(w, h, 10, 10);
  for (int j = 0; j < h; j++)
    for (int i = 0; i < w; i++)
      hm.h[(size_t)j * w + i] = (float)(40 * (1 + sin(0.9 * i) * cos(0.7 * j)) + ((i == w - 1 || j == 0) ? 60 * ((i + j) % 3) : 0));
  scene_finish(&hm);
  const int W = w + 2 * P, H = h + 2 * P;
  daybake_heightmap pad = scene_new(W, H, 10, 10);
  for (int j = 0; j < H; j++)
    for (int i = 0; i < W; i++) {
      int si = i - P < 0 ? 0 : (i - P >= w ? w - 1 : i - P), sj = j - P < 0 ? 0 : (j - P >= h ? h - 1 : j - P);
      pad.h[(size_t)j * W + i] = hm.h[(size_t)sj * w + si];
    }
  scene_finish(&pad);
  float *a = malloc(sizeof(float) * w * h), *b = malloc(sizeof(float) * W * H);
  daybake_trace_options oc = scene_options(DAYBAKE_METHOD_REFERENCE, DAYBAKE_EDGE_CLAMP);
  daybake_trace_options oo = scene_options(DAYBAKE_METHOD_REFERENCE, DAYBAKE_EDGE_OPEN);
  const double azs[] = {0, 45, 80, 123.4, 200, 290};
  size_t shadows = 0;
  for (int k = 0; k < 6; k++) {
    double el = 12; /* relief 220 m / tan(12) = 1035 m = 104 cells < P */
    CHECK(scene_trace(&hm, &oc, azs[k], el, a) == DAYBAKE_OK);
    CHECK(scene_trace(&pad, &oo, azs[k], el, b) == DAYBAKE_OK);
    size_t d = 0;
    for (int j = 0; j < h; j++)
      for (int i = 0; i < w; i++) {
        d += a[(size_t)j * w + i] != b[(size_t)(j + P) * W + i + P];
        shadows += a[(size_t)j * w + i] == 0;
      }
    CHECK_MSG(d == 0, "clamp az %g: %zu samples differ from the padded open map", azs[k], d);
    /* Soft horizons too. */
    oc.soft = oo.soft = 1;
    CHECK(scene_trace(&hm, &oc, azs[k], el, a) == DAYBAKE_OK);
    CHECK(scene_trace(&pad, &oo, azs[k], el, b) == DAYBAKE_OK);
    double worst = 0;
    for (int j = 0; j < h; j++)
      for (int i = 0; i < w; i++) {
        double e = fabs(a[(size_t)j * w + i] - b[(size_t)(j + P) * W + i + P]);
        if (e > worst) worst = e;
      }
    CHECK_MSG(worst < 1e-5, "clamp soft az %g: max difference %g from the padded open map", azs[k], worst);
    oc.soft = oo.soft = 0;
  }
  CHECK(shadows > 100);
  /* The open map differs (shadows cast by the extension are missing). */
  CHECK(scene_trace(&hm, &oo, 80, 12, a) == DAYBAKE_OK);
  CHECK(scene_trace(&hm, &oc, 80, 12, b) == DAYBAKE_OK);
  size_t d = 0;
  for (int k = 0; k < w * h; k++) d += a[k] != b[k];
  CHECK(d > 0);
  free(a); free(b);
  scene_free(&hm); scene_free(&pad);
}

static void test_bytes(void) {
  CHECK(daybake_tracer_bytes(DAYBAKE_METHOD_REFERENCE, 1000, 800, NULL) == surf_blockmax_bytes(1000, 800));
  CHECK(surf_blockmax_bytes(1000, 800) < 1000u * 800 / 10);
  CHECK(daybake_tracer_bytes(DAYBAKE_METHOD_MARCH, 1000, 800, NULL) == 0);
  CHECK(daybake_tracer_bytes(DAYBAKE_METHOD_SEED, 1000, 800, NULL) == 8u * 1000 * 800);
  /* The seed is hard-shadow only: a soft tracer is refused with a message. */
  daybake_heightmap hm = scene_new(4, 4, 1, 1);
  scene_finish(&hm);
  daybake_trace_options o = scene_options(DAYBAKE_METHOD_SEED, DAYBAKE_EDGE_OPEN);
  o.soft = 1;
  daybake_tracer *t = NULL;
  daybake_error err;
  CHECK(daybake_tracer_create(&hm, &o, &t, &err) == DAYBAKE_E_UNSUPPORTED);
  CHECK(strstr(err.message, "seed") != NULL);
  scene_free(&hm);
}

/* The block maxima only skip cells that cannot matter: the accelerated reference gives the same
 * bytes as the plain cell walk, on a DEM window (synthetic relief without ../shared/data), for every edge mode, hard and soft (curvature
 * on for one case). */
static void test_block_skip_exact(void) {
  daybake_heightmap hm;
  if (scene_dem_available(0)) {
    daybake_heightmap full = scene_load_dem(0);
    hm = scene_crop(&full, 300, 250, 150, 130);
    daybake_heightmap_free(&full);
  } else { /* rough synthetic relief instead */
    hm = scene_new(150, 130, 90, 90);
    for (int j = 0; j < 130; j++)
      for (int i = 0; i < 150; i++)
        hm.h[(size_t)j * 150 + i] = (float)(900 * (1 + sin(i * 0.21) * cos(j * 0.17)) + 300 * sin(i * 0.9 + j * 1.3));
    scene_finish(&hm);
  }
  size_t n = (size_t)hm.width * hm.height;
  float *a = malloc(n * 4);
  const double azs[] = {0, 123.4, 270}, els[] = {3, 25};
  size_t shadows = 0;
  for (int e = 0; e < 3; e++)
    for (int soft = 0; soft < 2; soft++)
      for (int ai = 0; ai < 3; ai++)
        for (int ei = 0; ei < 2; ei++) {
          daybake_trace_options o = scene_options(DAYBAKE_METHOD_REFERENCE, (daybake_edge)e);
          o.soft = soft;
          o.earth_radius_eff_m = ai == 1 ? 6371000.0 * 4 / 3 : 0;
          CHECK(scene_trace(&hm, &o, azs[ai], els[ei], a) == DAYBAKE_OK);
          trace_sun sun;
          trace_sun_init(&sun, azs[ai], els[ei]);
          double d_max = surf_max_distance(&hm, (daybake_edge)e, sun.east, sun.south);
          double r = DAYBAKE_SUN_RADIUS_DEG;
          double tlo = tan((els[ei] - r) * M_PI / 180), thi = tan((els[ei] + r) * M_PI / 180);
          size_t bad = 0;
          for (long j = 0; j < hm.height; j++)
            for (long i = 0; i < hm.width; i++) {
              surf_ray ray;
              surf_ray_init(&ray, &hm, sun.east, sun.south, sun.tan_el, o.earth_radius_eff_m, i, j);
              float v;
              if (!soft) {
                v = surf_ray_shadowed(&hm, (daybake_edge)e, &ray, 0, d_max) ? 0.0f : 1.0f;
              } else {
                double g = surf_ray_horizon(&hm, (daybake_edge)e, &ray, 0, d_max, tlo, thi);
                v = g >= thi ? 0.0f : (g <= tlo ? 1.0f : (float)surf_disk_visible_fraction(els[ei], r, atan(g) * 180 / M_PI));
              }
              bad += v != a[(size_t)j * hm.width + i];
              shadows += v == 0.0f;
            }
          CHECK_MSG(bad == 0, "edge %d soft %d az %g el %g: %zu samples change with block skipping", e, soft, azs[ai],
                    els[ei], bad);
        }
  CHECK(shadows > n);
  free(a);
  scene_free(&hm);
}

/* A row subset (rows_first + k * rows_step): reference and march trace those rows exactly as the
 * whole map and leave every other row as it was, by day and at night; the sweeps write every row,
 * the wanted ones as without the subset; a subset past the map is refused. */
static void test_row_subset(void) {
  const int w = 40, h = 37;
  daybake_heightmap hm = scene_new(w, h, 30, 30);
  for (int j = 0; j < h; j++)
    for (int i = 0; i < w; i++) hm.h[(size_t)j * w + i] = (float)(400 * (1 + sin(i * 0.4) * cos(j * 0.3)));
  scene_finish(&hm);
  size_t n = (size_t)w * h;
  float *full = malloc(n * 4), *sub = malloc(n * 4);
  const daybake_method methods[] = {DAYBAKE_METHOD_REFERENCE, DAYBAKE_METHOD_MARCH, DAYBAKE_METHOD_SWEEPFAST};
  for (int m = 0; m < 3; m++)
    for (int night = 0; night < 2; night++) {
      daybake_trace_options o = scene_options(methods[m], DAYBAKE_EDGE_OPEN);
      double el = night ? -5 : 8;
      CHECK(scene_trace(&hm, &o, 123.0, el, full) == DAYBAKE_OK);
      o.rows_first = 3;
      o.rows_count = 7;
      o.rows_step = 5; /* rows 3, 8, .., 33 */
      for (size_t k = 0; k < n; k++) sub[k] = 0.25f;
      CHECK(scene_trace(&hm, &o, 123.0, el, sub) == DAYBAKE_OK);
      int wanted_same = 1, others_kept = 1, others_traced = 1;
      for (int j = 0; j < h; j++) {
        int wanted = j >= 3 && (j - 3) % 5 == 0 && j <= 33;
        for (int i = 0; i < w; i++) {
          size_t k = (size_t)j * w + i;
          if (wanted && sub[k] != full[k]) wanted_same = 0;
          if (!wanted && sub[k] != 0.25f) others_kept = 0;
          if (!wanted && sub[k] != full[k]) others_traced = 0;
        }
      }
      CHECK(wanted_same);
      if (methods[m] == DAYBAKE_METHOD_SWEEPFAST) CHECK(others_traced);
      else CHECK(others_kept);
    }
  /* A strip (step 0 = 1) as a tile asks for it. */
  daybake_trace_options o = scene_options(DAYBAKE_METHOD_REFERENCE, DAYBAKE_EDGE_OPEN);
  CHECK(scene_trace(&hm, &o, 200.0, 6, full) == DAYBAKE_OK);
  o.rows_first = 10;
  o.rows_count = 20;
  memset(sub, 0, n * 4);
  CHECK(scene_trace(&hm, &o, 200.0, 6, sub) == DAYBAKE_OK);
  CHECK(memcmp(sub + 10 * w, full + 10 * w, 20 * (size_t)w * 4) == 0);
  int lit = 0;
  for (size_t k = 0; k < n; k++) lit += full[k] > 0;
  CHECK(lit > 0);
  daybake_tracer *t = NULL;
  daybake_error err;
  o.rows_first = 30;
  o.rows_count = 8; /* rows 30..37: one past the map */
  CHECK(daybake_tracer_create(&hm, &o, &t, &err) == DAYBAKE_E_INVALID && t == NULL);
  CHECK(strstr(err.message, "30..37") != NULL);
  o.rows_count = 2;
  o.rows_step = 7; /* rows 30, 37 */
  CHECK(daybake_tracer_create(&hm, &o, &t, &err) == DAYBAKE_E_INVALID);
  o.rows_step = -1;
  CHECK(daybake_tracer_create(&hm, &o, &t, &err) == DAYBAKE_E_INVALID);
  free(full);
  free(sub);
  scene_free(&hm);
}

int main(void) {
  test_row_subset();
  test_block_skip_exact();
  test_quadratic();
  test_start_rule();
  test_curvature();
  test_soft();
  test_clamp_padding();
  test_bytes();
  return test_done();
}
