/* Every tracer method against the same yardsticks: a flat plane casts nothing, a box casts a
 * shadow of the closed-form length, and on the Mont Blanc DEM each method agrees with the
 * reference within its documented bound (the table below). A method whose tracer answers
 * DAYBAKE_E_UNSUPPORTED for a configuration is skipped for it, with a message. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <time.h>

#include "trace_scenes.h"

/* ===================== Accuracy bounds per method (one place) =====================
 * dem_pct: max % of sun-facing samples (N.L > 0.05) whose hard-shadow mask differs from the
 *          reference on a 256 x 256 window of the Mont Blanc DEM, for elevations 5, 20, 45 deg
 *          (azimuths 213.7 and 90).
 * box_cells: max error of the box's shadow length along the sun direction, in cells.
 * soft_mae: max mean absolute error of soft visibility against the reference (-1: hard only).
 * Owners set their own rows: reference/march/seed (traceA), sweep/horizon (traceB). */
typedef struct method_bounds {
  daybake_method method;
  double dem_pct[3];
  double box_cells;
  double soft_mae;
} method_bounds;

static const double dem_elevations[3] = {5, 20, 45};

static const method_bounds bounds[] = {
  /* exact by construction */
  {DAYBAKE_METHOD_REFERENCE, {0.0, 0.0, 0.0}, 0.5, 0.0},
  /* 1-cell fixed step: measured 1.1% (5, 20 deg) and 0.4% (45 deg) at az 213.7, 0 on the axis */
  {DAYBAKE_METHOD_MARCH, {2.0, 2.0, 0.8}, 0.5, 0.03},
  /* 1-cell step plus the flag-map blend (defect 7, kept): measured 1.25%, 1.15%, 0.43%; the box
   * shadow is up to a cell short at az 123.4 */
  {DAYBAKE_METHOD_SEED, {2.5, 2.5, 0.9}, 1.0, -1},
  /* exact near field + exact tests at the neighbours' maxima + exact walk where the propagated
   * shadow height is within 1 m: measured 0.000% at 5, 20, 45 deg, soft MAE 0.0004 (traceB) */
  {DAYBAKE_METHOD_SWEEP, {0.05, 0.05, 0.05}, 0.5, 0.005},
  /* hull lines (2 per cell) resampled to the grid, first 2 steps exact: measured 0.31%, 0.17%,
   * 0.025% at az 213.7, 0 on the axis; soft MAE 0.0014 (horizon) */
  {DAYBAKE_METHOD_HORIZON, {0.5, 0.3, 0.06}, 1.0, 0.005},
  /* exact first cell + interpolated far field + exact walks of marginal samples: measured 0.076%,
   * 0.053%, 0.035% at az 213.7, 0 on the axis; soft MAE 0.0059 (no walks when soft) (fast) */
  {DAYBAKE_METHOD_SWEEPFAST, {0.2, 0.2, 0.2}, 0.5, 0.012},
};
/* =================================================================================== */

static const method_bounds *bounds_of(daybake_method m) {
  for (size_t k = 0; k < sizeof bounds / sizeof bounds[0]; k++)
    if (bounds[k].method == m) return &bounds[k];
  return NULL;
}

static const double azimuths[] = {0, 45, 90, 180, 270, 123.4};

/* Returns 0 when the method cannot serve this configuration (and says so once). */
static int trace_or_skip(const daybake_heightmap *hm, const daybake_trace_options *o, double az, double el,
                         float *out) {
  daybake_status s = scene_trace(hm, o, az, el, out);
  if (s == DAYBAKE_E_UNSUPPORTED) {
    static int said[DAYBAKE_METHOD_COUNT][2];
    if (!said[o->method][o->soft]) {
      fprintf(stderr, "SKIP: method %s%s is not available (unsupported)\n", daybake_method_name(o->method),
              o->soft ? " with soft shadows" : "");
      said[o->method][o->soft] = 1;
    }
    return 0;
  }
  CHECK_MSG(s == DAYBAKE_OK, "%s az %g el %g failed", daybake_method_name(o->method), az, el);
  return s == DAYBAKE_OK;
}

static void test_flat(daybake_method m) {
  const int n = 40;
  daybake_heightmap hm = scene_new(n, n, 25, 25);
  for (int k = 0; k < n * n; k++) hm.h[k] = 812.25f;
  scene_finish(&hm);
  float *v = malloc(sizeof(float) * n * n);
  const double els[] = {0.5, 3, 20, 60};
  for (int e = 0; e < 3; e++) {
    daybake_trace_options o = scene_options(m, (daybake_edge)e);
    for (int a = 0; a < 6; a++)
      for (int k = 0; k < 4; k++) {
        if (!trace_or_skip(&hm, &o, azimuths[a], els[k], v)) continue;
        int lit = 0;
        for (int q = 0; q < n * n; q++) lit += v[q] == 1.0f;
        CHECK_MSG(lit == n * n, "%s flat edge %s az %g el %g: %d of %d lit", daybake_method_name(m),
                  daybake_edge_name((daybake_edge)e), azimuths[a], els[k], lit, n * n);
      }
  }
  free(v);
  scene_free(&hm);
}

/* Box of 40 m (20 cells) over samples [70, 90]^2 of a 161 x 161 plane with 2 m cells. Along a
* ray that enters the plateau through a side (2+ cells from its corners), a sample is shadowed iff
 * its distance s to the plateau is below L = hb / tan(el); samples with |L - s| > tol must agree. */
static void test_box(daybake_method m) {
  const method_bounds *b = bounds_of(m);
  const int n = 161, a0 = 70, a1 = 90;
  const double c = 2.0, hb = 40.0, tol = b->box_cells * c;
  daybake_heightmap hm = scene_new(n, n, c, c);
  for (int j = a0; j <= a1; j++)
    for (int i = a0; i <= a1; i++) hm.h[(size_t)j * n + i] = (float)hb;
  scene_finish(&hm);
  float *v = malloc(sizeof(float) * n * n);
  daybake_trace_options o = scene_options(m, DAYBAKE_EDGE_OPEN);
  const double els[] = {20, 45};
  double lo = a0 * c, hi = a1 * c;
  for (int ai = 0; ai < 6; ai++)
    for (int ei = 0; ei < 2; ei++) {
      double az = azimuths[ai], el = els[ei];
      if (!trace_or_skip(&hm, &o, az, el, v)) continue;
      double e = sin(az * M_PI / 180), s = -cos(az * M_PI / 180), L = hb / tan(el * M_PI / 180);
      int bad = 0, tested = 0;
      for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
          double x = i * c, z = j * c;
          if (x > lo - 1.5 * c && x < hi + 1.5 * c && z > lo - 1.5 * c && z < hi + 1.5 * c) continue;
          double t0 = 0, t1 = INFINITY, p0[2] = {x, z}, dd[2] = {e, s};
          for (int ax = 0; ax < 2; ax++) {
            if (fabs(dd[ax]) < 1e-12) {
              if (p0[ax] < lo || p0[ax] > hi) t0 = INFINITY;
            } else {
              double ta = (lo - p0[ax]) / dd[ax], tb = (hi - p0[ax]) / dd[ax];
              if (ta > tb) { double tmp = ta; ta = tb; tb = tmp; }
              if (ta > t0) t0 = ta;
              if (tb < t1) t1 = tb;
            }
          }
          if (!(t0 <= t1)) continue;
          double ex = x + e * t0, ez = z + s * t0;
          /* Lateral edges are not the length: rays entering within 2 cells of a corner are left
           * out (the seed's flag blend, defect 7, narrows its shadow there by up to ~2 cells). */
          if ((fabs(ex - lo) < 2 * c || fabs(ex - hi) < 2 * c) && (fabs(ez - lo) < 2 * c || fabs(ez - hi) < 2 * c)) continue;
          if (fabs(L - t0) <= tol) continue;
          tested++;
          int expect = t0 < L, got = v[(size_t)j * n + i] < 0.5f;
          if (expect != got) bad++;
        }
      CHECK_MSG(bad == 0, "%s box az %g el %g: %d of %d samples off by more than %g cells", daybake_method_name(m), az,
                el, bad, tested, b->box_cells);
      CHECK(tested > 500);
    }
  free(v);
  scene_free(&hm);
}

static void test_dem(daybake_method m, const daybake_heightmap *hm, const float *const *ref, const float *const *ref_soft,
                     const float *const *slope) {
  const method_bounds *b = bounds_of(m);
  size_t n = (size_t)hm->width * hm->height;
  float *v = malloc(n * 4);
  const double azs[2] = {213.7, 90};
  for (int a = 0; a < 2; a++)
    for (int e = 0; e < 3; e++) {
      daybake_trace_options o = scene_options(m, DAYBAKE_EDGE_OPEN);
      double t0 = scene_now();
      if (!trace_or_skip(hm, &o, azs[a], dem_elevations[e], v)) continue;
      double dt = scene_now() - t0;
      double d = scene_disagreement(hm, ref[a * 3 + e], v, slope[a * 3 + e]);
      fprintf(stderr, "%-9s az %5.1f el %2.0f: %.3f%% of sun-facing samples differ from reference (%.3f s)\n",
              daybake_method_name(m), azs[a], dem_elevations[e], d, dt);
      CHECK_MSG(d <= b->dem_pct[e], "%s az %g el %g: %.3f%% > bound %.3f%%", daybake_method_name(m), azs[a],
                dem_elevations[e], d, b->dem_pct[e]);
      if (b->soft_mae < 0 || e != 1) continue;
      o.soft = 1;
      if (!trace_or_skip(hm, &o, azs[a], dem_elevations[e], v)) continue;
      double mae = 0;
      for (size_t k = 0; k < n; k++) mae += fabs((double)v[k] - (double)ref_soft[a][k]);
      mae /= (double)n;
      fprintf(stderr, "%-9s az %5.1f el %2.0f soft: visibility MAE %.5f\n", daybake_method_name(m), azs[a],
              dem_elevations[e], mae);
      CHECK_MSG(mae <= b->soft_mae, "%s soft az %g: MAE %.5f > %.5f", daybake_method_name(m), azs[a], mae, b->soft_mae);
    }
  free(v);
}

int main(void) {
  for (int m = 0; m < DAYBAKE_METHOD_COUNT; m++) {
    CHECK_MSG(bounds_of((daybake_method)m) != NULL, "method %s has no row in the bounds table",
              daybake_method_name((daybake_method)m));
    if (!bounds_of((daybake_method)m)) continue;
    test_flat((daybake_method)m);
    test_box((daybake_method)m);
  }

  if (!scene_dem_available(0)) return test_done();
  daybake_heightmap full = scene_load_dem(0);
  daybake_heightmap hm = scene_crop(&full, 200, 180, 256, 256);
  daybake_heightmap_free(&full);
  size_t n = (size_t)hm.width * hm.height;
  float *ref[6], *slope[6], *ref_soft[2];
  const double azs[2] = {213.7, 90};
  daybake_error err;
  for (int a = 0; a < 2; a++) {
    for (int e = 0; e < 3; e++) {
      ref[a * 3 + e] = malloc(n * 4);
      slope[a * 3 + e] = malloc(n * 4);
      daybake_trace_options o = scene_options(DAYBAKE_METHOD_REFERENCE, DAYBAKE_EDGE_OPEN);
      CHECK(scene_trace(&hm, &o, azs[a], dem_elevations[e], ref[a * 3 + e]) == DAYBAKE_OK);
      CHECK_OK(daybake_slope(&hm, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_OPEN, azs[a], dem_elevations[e],
                             slope[a * 3 + e], &err), &err);
    }
    ref_soft[a] = malloc(n * 4);
    daybake_trace_options o = scene_options(DAYBAKE_METHOD_REFERENCE, DAYBAKE_EDGE_OPEN);
    o.soft = 1;
    CHECK(scene_trace(&hm, &o, azs[a], dem_elevations[1], ref_soft[a]) == DAYBAKE_OK);
  }
  for (int m = 1; m < DAYBAKE_METHOD_COUNT; m++)
    if (bounds_of((daybake_method)m))
      test_dem((daybake_method)m, &hm, (const float *const *)ref, (const float *const *)ref_soft,
               (const float *const *)slope);
  for (int k = 0; k < 6; k++) { free(ref[k]); free(slope[k]); }
  free(ref_soft[0]); free(ref_soft[1]);
  scene_free(&hm);
  return test_done();
}
