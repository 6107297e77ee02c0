/* The slope term max(0, N.L): exact on planes (central and Horn, edges included), Horn's 3x3
 * formula on a known window, edge modes, and no NaN from edges or holes. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <time.h>

#include "trace_scenes.h"
#include "trace/trace_internal.h"

static double expected_ndotl(double gx, double gz, double az, double el) {
  double a = az * M_PI / 180, e = el * M_PI / 180;
  double le = sin(a) * cos(e), ly = sin(e), ls = -cos(a) * cos(e);
  double v = (-gx * le + ly - gz * ls) / sqrt(gx * gx + gz * gz + 1);
  return v > 0 ? v : 0;
}

static void test_plane(void) {
  const int w = 9, h = 7;
  const double dx = 2.5, dy = 4, gx = 0.3, gz = -0.45; /* metres per metre east, south */
  daybake_heightmap hm = scene_new(w, h, dx, dy);
  for (int j = 0; j < h; j++)
    for (int i = 0; i < w; i++) hm.h[j * w + i] = (float)(100 + gx * i * dx + gz * j * dy);
  scene_finish(&hm);
  float out[9 * 7];
  daybake_error err;
  const double azs[] = {0, 90, 160, 270, 123.4}, els[] = {5, 30, 70};
  for (int alg = 0; alg < 2; alg++)
    for (int a = 0; a < 5; a++)
      for (int e = 0; e < 3; e++) {
        CHECK_OK(daybake_slope(&hm, (daybake_normal_alg)alg, DAYBAKE_EDGE_OPEN, azs[a], els[e], out, &err), &err);
        double x = expected_ndotl(gx, gz, azs[a], els[e]);
        for (int k = 0; k < w * h; k++) CHECK_NEAR(out[k], x, 2e-6);
      }
  /* Sun straight overhead on the plane: N.L = 1 / sqrt(1 + |g|^2). */
  CHECK_OK(daybake_slope(&hm, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_OPEN, 0, 90, out, &err), &err);
  CHECK_NEAR(out[30], 1 / sqrt(1 + gx * gx + gz * gz), 1e-6);
  /* Clamp: the edge value continues, so the edge gradient is halved (central difference over
   * the clamped neighbour); wrap on a plane sees the cliff where the tile repeats. */
  CHECK_OK(daybake_slope(&hm, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_CLAMP, 90, 30, out, &err), &err);
  CHECK_NEAR(out[3 * w + 0], expected_ndotl(gx / 2, gz, 90, 30), 2e-6);
  CHECK_NEAR(out[3 * w + 4], expected_ndotl(gx, gz, 90, 30), 2e-6);
  CHECK_OK(daybake_slope(&hm, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_WRAP, 90, 30, out, &err), &err);
  double gwrap = ((100 + gx * 1 * dx) - (100 + gx * (w - 1) * dx)) / (2 * dx);
  CHECK_NEAR(out[3 * w + 0], expected_ndotl(gwrap, gz, 90, 30), 2e-6);
  scene_free(&hm);
}

/* Horn on a known 3x3 window: dz/dx = ((c + 2f + i) - (a + 2d + g)) / (8 dx),
 * dz/dy (south) = ((g + 2h + i) - (a + 2b + c)) / (8 dy), as gdaldem. */
static void test_horn_window(void) {
  const float v[9] = {10, 14, 19, 11, 16, 22, 15, 17, 30};
  daybake_heightmap hm = scene_new(3, 3, 2, 3);
  memcpy(hm.h, v, sizeof v);
  scene_finish(&hm);
  double gx = ((19 + 2 * 22 + 30) - (10 + 2 * 11 + 15)) / (8.0 * 2);
  double gz = ((15 + 2 * 17 + 30) - (10 + 2 * 14 + 19)) / (8.0 * 3);
  float out[9];
  daybake_error err;
  CHECK_OK(daybake_slope(&hm, DAYBAKE_NORMAL_HORN, DAYBAKE_EDGE_OPEN, 250, 35, out, &err), &err);
  CHECK_NEAR(out[4], expected_ndotl(gx, gz, 250, 35), 2e-6);
  CHECK(out[4] > 0.1f); /* the sun faces this window: the check above is not a trivial 0 */
  /* Central differences use only the 4 neighbours. */
  CHECK_OK(daybake_slope(&hm, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_OPEN, 250, 35, out, &err), &err);
  CHECK_NEAR(out[4], expected_ndotl((22 - 11) / 4.0, (17 - 14) / 6.0, 250, 35), 2e-6);
  scene_free(&hm);
}

/* Holes and tiny maps: no NaN anywhere, holes give 0, samples beside a hole stay finite. */
static void test_holes_edges(void) {
  const int w = 6, h = 5;
  daybake_heightmap hm = scene_new(w, h, 1, 1);
  for (int k = 0; k < w * h; k++) hm.h[k] = (float)(k % 7);
  hm.h[7] = NAN; hm.h[8] = NAN; hm.h[0] = NAN; hm.h[29] = NAN; hm.h[14] = NAN;
  scene_finish(&hm);
  float out[30];
  daybake_error err;
  for (int alg = 0; alg < 2; alg++)
    for (int e = 0; e < 3; e++) {
      CHECK_OK(daybake_slope(&hm, (daybake_normal_alg)alg, (daybake_edge)e, 135, 40, out, &err), &err);
      for (int k = 0; k < w * h; k++) {
        CHECK(isfinite(out[k]) && out[k] >= 0 && out[k] <= 1);
        if (isnan(hm.h[k])) CHECK(out[k] == 0.0f);
      }
    }
  scene_free(&hm);
  /* A 1x1 map and a single isolated sample: flat, N.L = sin(el). */
  daybake_heightmap one = scene_new(1, 1, 1, 1);
  one.h[0] = 5;
  scene_finish(&one);
  for (int alg = 0; alg < 2; alg++) {
    CHECK_OK(daybake_slope(&one, (daybake_normal_alg)alg, DAYBAKE_EDGE_OPEN, 10, 30, out, &err), &err);
    CHECK_NEAR(out[0], 0.5, 1e-6);
  }
  scene_free(&one);
  /* Bad input is an error naming the value. */
  daybake_heightmap bad = scene_new(2, 2, 0, 1);
  CHECK(daybake_slope(&bad, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_OPEN, 0, 30, out, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "cell size") != NULL);
  scene_free(&bad);
}

/* The vector kernels and the row fast paths give the definition's bits (every sample through the
 * edge-mode lookups): odd widths (lanes left over), holes inside, beside and on the edges, each
 * algorithm and edge mode, suns from several sides and heights. */
static void test_levels_agree(void) {
  const int sizes[][2] = {{203, 17}, {37, 23}, {5, 9}, {3, 3}, {64, 2}, {9, 1}};
  unsigned seed = 12345;
  daybake_error err;
  int differ = 0;
  for (size_t z = 0; z < sizeof sizes / sizeof sizes[0]; z++) {
    const int w = sizes[z][0], h = sizes[z][1];
    daybake_heightmap hm = scene_new(w, h, 2.5, 3.0);
    for (int k = 0; k < w * h; k++) {
      seed = seed * 1103515245u + 12345u;
      hm.h[k] = (float)(200.0 * sin(k * 0.37) + (seed >> 16) % 1000 * 0.05);
      if ((seed >> 8) % 23 == 0) hm.h[k] = NAN;
    }
    scene_finish(&hm);
    size_t n = (size_t)w * (size_t)h;
    float *ref = malloc(n * sizeof *ref), *got = malloc(n * sizeof *got);
    const double suns[][2] = {{135, 40}, {20, 5}, {270, 60}, {181, 88}};
    for (int alg = 0; alg < 2; alg++)
      for (int e = 0; e < 3; e++)
        for (int q = 0; q < 4; q++) {
          CHECK_OK(trace_slope_isa(&hm, (daybake_normal_alg)alg, (daybake_edge)e, suns[q][0], suns[q][1], 1, -2, ref,
                                   &err), &err);
          for (int level = -1; level <= 2; level++) {
            CHECK_OK(trace_slope_isa(&hm, (daybake_normal_alg)alg, (daybake_edge)e, suns[q][0], suns[q][1], 2, level,
                                     got, &err), &err);
            differ += memcmp(ref, got, n * sizeof *got) != 0;
          }
        }
    free(ref);
    free(got);
    scene_free(&hm);
  }
  CHECK_MSG(differ == 0, "%d slope runs differ from the definition", differ);
}

int main(void) {
  test_plane();
  test_horn_window();
  test_holes_edges();
  test_levels_agree();
  return test_done();
}
