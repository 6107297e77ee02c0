/* sweepfast on a map smooth in one part and rough in another: a generated map upsampled 4 x
 * (smooth within a cell, so its marginal band is narrowed, sf_band_scale) with rough generated
 * relief at the native cell scale added over half of it or over an island of a tenth of its area
 * (the worst case: the map's mean roughness barely moves). The rough part alone must stay within
 * DESIGN.md's 0.2% of sun-facing samples against the exact reference.
 * DAYBAKE_MIXED_MEASURE=N (e.g. 2049) prints the full table instead (README "Speed and
 * accuracy"): both layouts at N x N, elevations 2..45, azimuths 90..290; nothing is asserted
 * (DAYBAKE_MIXED_F: the upsampling, default 4; DAYBAKE_MIXED_LAYOUT: 0 half, 1 island only;
 * DAYBAKE_MIXED_RELIEF: the rough relief, default 400 m). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <omp.h>
#include <time.h>

#include "trace_scenes.h"

static daybake_heightmap generated(int w, int h, int seed, double relief, double cell, int periodic) {
  daybake_terrain_options to;
  daybake_terrain_options_default(&to);
  to.cell_size = cell;
  to.height_scale = relief;
  to.periodic = periodic;
  daybake_heightmap hm;
  daybake_error err;
  memset(&err, 0, sizeof err);
  CHECK_OK(daybake_heightmap_generate(w, h, seed, &to, &hm, &err), &err);
  return hm;
}

static void catmull_rom(double w, double c[4]) {
  c[0] = (-w * w * w + 2 * w * w - w) / 2;
  c[1] = (3 * w * w * w - 5 * w * w + 2) / 2;
  c[2] = (-3 * w * w * w + 4 * w * w + w) / 2;
  c[3] = (w * w * w - w * w) / 2;
}

/* src upsampled f times, corner-aligned ((n0 - 1) f + 1 samples a side), Catmull-Rom, separable,
 * edges clamped: smooth within a cell, as a DEM resampled finer is. Heights in h[] only. */
static float *upsample(const daybake_heightmap *src, int f, int *n_out) {
  const int n0 = src->width, n = (n0 - 1) * f + 1;
  float *tmp = malloc((size_t)n * (size_t)n0 * sizeof(float)), *out = malloc((size_t)n * (size_t)n * sizeof(float));
  for (int pass = 0; pass < 2; pass++)
    for (int o = 0; o < n; o++) {
      int i0 = o / f;
      if (i0 > n0 - 2) i0 = n0 - 2;
      double c[4];
      catmull_rom((double)(o - i0 * f) / f, c);
      int idx[4];
      for (int q = 0; q < 4; q++) { int i = i0 - 1 + q; idx[q] = i < 0 ? 0 : (i >= n0 ? n0 - 1 : i); }
      for (int l = 0; l < (pass ? n : n0); l++) {
        double v = 0;
        for (int q = 0; q < 4; q++)
          v += c[q] * (pass ? tmp[(size_t)idx[q] * (size_t)n + (size_t)l] : src->h[(size_t)l * (size_t)n0 + (size_t)idx[q]]);
        if (pass) out[(size_t)o * (size_t)n + (size_t)l] = (float)v;
        else tmp[(size_t)l * (size_t)n + (size_t)o] = (float)v;
      }
    }
  free(tmp);
  *n_out = n;
  return out;
}

/* sf_band_scale's r over the samples whose 3 x 3 neighbourhood has mask value `want` (mask NULL:
 * every interior sample). */
static double roughness(const daybake_heightmap *hm, const unsigned char *mask, int want) {
  const long W = hm->width, H = hm->height;
  double a = 0, b = 0;
  for (long j = 1; j < H - 1; j++)
    for (long i = 1; i < W - 1; i++) {
      const size_t k = (size_t)(j * W + i);
      if (mask && (mask[k] != want || mask[k - 1] != want || mask[k + 1] != want || mask[k - W] != want || mask[k + W] != want))
        continue;
      const double c = hm->h[k], xm = hm->h[k - 1], xp = hm->h[k + 1], ym = hm->h[k - W], yp = hm->h[k + W];
      a += fabs(xp - 2 * c + xm) + fabs(yp - 2 * c + ym);
      b += 0.5 * (fabs(xp - xm) + fabs(yp - ym));
    }
  return b > 0 ? a / b : 0;
}

/* The mixed map: generated n0^2 (7.5 f m cells, 2000 m relief) upsampled f x (7.5 m cells) plus
 * rough relief (generated 256^2 periodic at 7.5 m, `rough_relief` metres, tiled) weighted by w:
 * 1 over the east half (island = 0) or over a centred square of a tenth of the area (island = 1),
 * 0 elsewhere, a 16-cell smooth ramp between. *mask: 1 where w = 1 (the rough part), 0 where w = 0
 * (the smooth part), 2 on the ramp. */
static daybake_heightmap mixed_map(int n0, int f, int island, double rough_relief, unsigned char **mask) {
  daybake_heightmap src = generated(n0, n0, 5, 2000.0, 7.5 * f, 0);
  int n;
  float *sm = upsample(&src, f, &n);
  const int p = 256;
  daybake_heightmap det = generated(p, p, 11, rough_relief, 7.5, 1);
  daybake_heightmap hm = scene_new(n, n, 7.5, 7.5);
  unsigned char *m = malloc((size_t)n * (size_t)n);
  const double ramp = 16.0;
  const double side = island ? floor(sqrt(0.1) * n) : 0, lo = island ? 0.5 * (n - side) : 0.5 * n, hi = lo + side;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      /* distance inside the rough part's border, in cells (negative outside) */
      double in;
      if (island) {
        double dx = fmin(i - lo, hi - i), dy = fmin(j - lo, hi - j);
        in = fmin(dx, dy);
      } else in = i - lo;
      double w = in <= 0 ? 0 : (in >= ramp ? 1 : 0.5 - 0.5 * cos(M_PI * in / ramp));
      const size_t k = (size_t)j * (size_t)n + (size_t)i;
      hm.h[k] = (float)(sm[k] + w * det.h[(size_t)(j % p) * (size_t)p + (size_t)(i % p)]);
      m[k] = w >= 1 ? 1 : (w <= 0 ? 0 : 2);
    }
  scene_finish(&hm);
  free(sm);
  daybake_heightmap_free(&src);
  daybake_heightmap_free(&det);
  *mask = m;
  return hm;
}

/* % of sun-facing samples where sweepfast and the reference disagree: out[0] on the rough part,
 * out[1] on the smooth part, out[2] on the whole map; out[3] the sweepfast frame's milliseconds. */
static void disagreement_by_part(const daybake_heightmap *hm, const unsigned char *mask, double az, double el,
                                 double out[4]) {
  const size_t n = (size_t)hm->width * (size_t)hm->height;
  float *a = malloc(n * 4), *b = malloc(n * 4), *s = malloc(n * 4);
  daybake_trace_options o = scene_options(DAYBAKE_METHOD_SWEEPFAST, DAYBAKE_EDGE_OPEN);
  daybake_error err;
  memset(&err, 0, sizeof err);
  daybake_tracer *t = NULL;
  CHECK_OK(daybake_tracer_create(hm, &o, &t, &err), &err);
  const double t0 = scene_now();
  CHECK_OK(daybake_tracer_shadow(t, az, el, a, &err), &err);
  out[3] = 1e3 * (scene_now() - t0); /* ms for the sweepfast frame alone */
  daybake_tracer_destroy(t);
  o.method = DAYBAKE_METHOD_REFERENCE;
  CHECK(scene_trace(hm, &o, az, el, b) == DAYBAKE_OK);
  CHECK_OK(daybake_slope(hm, DAYBAKE_NORMAL_CENTRAL, o.edge, az, el, s, &err), &err);
  size_t cnt[3] = {0, 0, 0}, bad[3] = {0, 0, 0};
  for (size_t k = 0; k < n; k++) {
    if (!(s[k] > 0.05f)) continue;
    const int d = (a[k] >= 0.5f) != (b[k] >= 0.5f);
    const int part = mask[k] == 1 ? 0 : (mask[k] == 0 ? 1 : -1);
    if (part >= 0) { cnt[part]++; bad[part] += (size_t)d; }
    cnt[2]++;
    bad[2] += (size_t)d;
  }
  for (int q = 0; q < 3; q++) out[q] = cnt[q] ? 100.0 * (double)bad[q] / (double)cnt[q] : 0.0;
  free(a); free(b); free(s);
}

static void measure(int n_target) {
  const double els[] = {2, 5, 10, 20, 45}, azs[] = {90, 135, 213.7, 290};
  const char *rr = getenv("DAYBAKE_MIXED_RELIEF");
  const double relief = rr ? atof(rr) : 400.0;
  const char *ff = getenv("DAYBAKE_MIXED_F");
  const int f = ff ? atoi(ff) : 4;
  const char *ly = getenv("DAYBAKE_MIXED_LAYOUT");
  for (int island = ly ? atoi(ly) : 0; island <= (ly ? atoi(ly) : 1); island++) {
    unsigned char *mask;
    daybake_heightmap hm = mixed_map((n_target - 1) / f + 1, f, island, relief, &mask);
    printf("%s, %d x %d (upsampled %d x), rough relief %g m: r whole %.3f, rough part %.3f, smooth part %.3f\n",
           island ? "island (a tenth of the area)" : "east half rough", hm.width, hm.height, f, relief,
           roughness(&hm, NULL, 0), roughness(&hm, mask, 1), roughness(&hm, mask, 0));
    double worst[3] = {0, 0, 0};
    for (int a = 0; a < 4; a++)
      for (int e = 0; e < 5; e++) {
        double d[4];
        disagreement_by_part(&hm, mask, azs[a], els[e], d);
        printf("  az %5.1f el %2.0f: rough %.3f%%  smooth %.3f%%  whole %.3f%%  (sweepfast %.0f ms)\n", azs[a], els[e],
               d[0], d[1], d[2], d[3]);
        fflush(stdout);
        for (int q = 0; q < 3; q++) worst[q] = fmax(worst[q], d[q]);
      }
    printf("  worst: rough %.3f%%  smooth %.3f%%  whole %.3f%%\n", worst[0], worst[1], worst[2]);
    free(mask);
    scene_free(&hm);
  }
}

/* The island map at 1017^2 (upsampled 8 x: the map's r 0.14, its band 0.22 of the full one; the
 * rough part's r 0.36): its rough part within 0.2% where one band for the whole map gave 0.25%
 * (290 / 45) and 0.17% (290 / 20), and the same bytes for 1 and 3 threads and every kernel width
 * (lines cut into runs of regions with different bands, on x-major and y-major frames). */
static void check_island(void) {
  unsigned char *mask;
  daybake_heightmap hm = mixed_map(128, 8, 1, 400.0, &mask);
  const double set[][2] = {{290, 45}, {290, 20}, {213.7, 20}};
  for (int q = 0; q < 3; q++) {
    double d[4];
    disagreement_by_part(&hm, mask, set[q][0], set[q][1], d);
    fprintf(stderr, "mixed island %dx%d az %5.1f el %2.0f: rough part %.3f%%, smooth part %.3f%%, whole %.3f%%\n",
            hm.width, hm.height, set[q][0], set[q][1], d[0], d[1], d[2]);
    CHECK_MSG(d[0] <= 0.2, "rough part at az %g el %g: %.3f%% > 0.2%%", set[q][0], set[q][1], d[0]);
    CHECK_MSG(d[2] <= 0.2, "whole map at az %g el %g: %.3f%% > 0.2%%", set[q][0], set[q][1], d[2]);
  }
  const size_t n = (size_t)hm.width * (size_t)hm.height;
  float *v1 = malloc(n * sizeof(float)), *v2 = malloc(n * sizeof(float));
  const double azs[] = {290, 213.7};
  for (int a = 0; a < 2; a++) {
    daybake_trace_options o = scene_options(DAYBAKE_METHOD_SWEEPFAST, DAYBAKE_EDGE_OPEN);
    o.threads = 1;
    o.max_isa = 1;
    CHECK(scene_trace(&hm, &o, azs[a], 10, v1) == DAYBAKE_OK);
    o.threads = 3;
    o.max_isa = 0;
    CHECK(scene_trace(&hm, &o, azs[a], 10, v2) == DAYBAKE_OK);
    CHECK_MSG(memcmp(v1, v2, n * sizeof(float)) == 0, "mixed map az %g: 1 thread SSE2 and 3 threads widest differ", azs[a]);
  }
  free(v1);
  free(v2);
  free(mask);
  scene_free(&hm);
}

int main(void) {
  const char *mm = getenv("DAYBAKE_MIXED_MEASURE");
  if (mm) measure(atoi(mm));
  else check_island();
  return test_done();
}
