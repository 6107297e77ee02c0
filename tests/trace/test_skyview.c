/* Sky-view factor on analytic scenes: a flat plane sees the whole sky (1); the bottom of a cone pit
 * whose walls rise at angle g sees cos^2(g); the floor of a long trench sees the discrete form
 * 1 - mean sin^2(atan(T |cos az|)) of its 16 directions (-> cos(atan T) as they grow). Plus the
 * argument checks, holes and thread-count determinism. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <omp.h>
#include <time.h>

#include "trace/surface.h"
#include "trace_scenes.h"

int main(void) {
  daybake_error err;
  memset(&err, 0, sizeof err);
  /* Flat plane: exactly 1 (every horizon is at 0). */
  {
    daybake_heightmap hm = scene_new(64, 48, 10, 10);
    for (size_t k = 0; k < 64 * 48; k++) hm.h[k] = 123.0f;
    scene_finish(&hm);
    float *v = malloc(64 * 48 * 4);
    CHECK_OK(daybake_sky_view(&hm, DAYBAKE_EDGE_OPEN, 0, v, &err), &err);
    size_t ones = 0;
    for (size_t k = 0; k < 64 * 48; k++) ones += v[k] == 1.0f;
    CHECK(ones == 64 * 48);
    CHECK(daybake_sky_view(&hm, DAYBAKE_EDGE_OPEN, 2, v, &err) == DAYBAKE_E_INVALID);
    CHECK(strstr(err.message, "directions") != NULL);
    free(v);
    scene_free(&hm);
  }
  /* Cone pit h = k r around the centre: horizon atan(k) in every direction. */
  {
    const int N = 201;
    const double k = 0.5;
    daybake_heightmap hm = scene_new(N, N, 5, 5);
    for (int j = 0; j < N; j++)
      for (int i = 0; i < N; i++) hm.h[j * N + i] = (float)(k * 5 * hypot(i - 100, j - 100));
    scene_finish(&hm);
    float *v = malloc((size_t)N * N * 4), *v1 = malloc((size_t)N * N * 4);
    CHECK_OK(daybake_sky_view(&hm, DAYBAKE_EDGE_OPEN, 16, v, &err), &err);
    /* The smooth cone's closed form is cos^2(atan k); the bilinear surface of its samples rises
     * faster than k out of the apex off the axes (sqrt(2) k along a diagonal), and DESIGN.md's
     * surface is the bilinear one: so the expectation is the same formula over the exact horizons
     * of the reference walk in the same 16 directions, and the smooth cone bounds it from above. */
    double smooth = 1.0 / (1.0 + k * k);
    double sum = 0;
    for (int d = 0; d < 16; d++) {
      double a = (d + 0.5) * 360.0 / 16 * DB_PI / 180.0;
      surf_ray r;
      surf_ray_init(&r, &hm, sin(a), -cos(a), 0.1, 0.0, 100, 100);
      double g = surf_ray_horizon(&hm, DAYBAKE_EDGE_OPEN, &r, 0.0, INFINITY, -INFINITY, INFINITY);
      if (g > 0) sum += g * g / (1.0 + g * g);
    }
    double expect = 1.0 - sum / 16;
    fprintf(stderr, "cone pit: svf %.4f, exact bilinear %.4f, smooth cone %.4f\n", v[100 * N + 100], expect, smooth);
    CHECK_NEAR(v[100 * N + 100], expect, 0.01);
    CHECK(v[100 * N + 100] < smooth);
    /* Determinism across thread counts. */
    omp_set_num_threads(1);
    CHECK_OK(daybake_sky_view(&hm, DAYBAKE_EDGE_OPEN, 16, v1, &err), &err);
    omp_set_num_threads(2);
    CHECK(memcmp(v, v1, (size_t)N * N * 4) == 0);
    /* A hole gets 0. */
    hm.h[5 * N + 5] = NAN;
    scene_finish(&hm);
    CHECK_OK(daybake_sky_view(&hm, DAYBAKE_EDGE_OPEN, 16, v, &err), &err);
    CHECK(v[5 * N + 5] == 0.0f);
    free(v); free(v1);
    scene_free(&hm);
  }
  /* Trench along x: floor rows 35..45 at 0, walls reach H at 6 rows from the centre row 40. */
  {
    const int W = 401, Hh = 81;
    const double dx = 10, wall = 300;
    daybake_heightmap hm = scene_new(W, Hh, dx, dx);
    for (int j = 0; j < Hh; j++) {
      int dz = abs(j - 40);
      float h = dz <= 5 ? 0.0f : (float)wall;
      for (int i = 0; i < W; i++) hm.h[j * W + i] = h;
    }
    scene_finish(&hm);
    float *v = malloc((size_t)W * Hh * 4);
    CHECK_OK(daybake_sky_view(&hm, DAYBAKE_EDGE_OPEN, 16, v, &err), &err);
    /* The wall top (row 40 +- 6) is the horizon: tan g0 = wall / (6 dx) across the trench. */
    double T = wall / (6 * dx), sum = 0;
    for (int d = 0; d < 16; d++) {
      double az = (M_PI / 180.0) * ((d + 0.5) * 22.5), tg = T * fabs(cos(az));
      sum += tg * tg / (1 + tg * tg);
    }
    double expect = 1 - sum / 16;
    fprintf(stderr, "trench: svf %.4f, closed form (16 directions) %.4f, continuous cos(g0) %.4f\n",
            v[40 * W + 200], expect, 1 / sqrt(1 + T * T));
    CHECK_NEAR(v[40 * W + 200], expect, 0.02);
    free(v);
    scene_free(&hm);
  }
  return test_done();
}
