/* Maps one or two samples wide (1x1, 1xN, Nx1, 2xN, Nx2) traced by every method at many azimuths
 * and compared with the reference, sample by sample: the fast methods' line buffers and column
 * rings are sized by the map, and a line shorter than the near field or the far interpolation's
 * reach must still stay inside them (an ASan build reports the overflow, a release build a wrong
 * shadow: a 64x1 map at azimuth 60 came out 89% in shadow where the reference has none). */
#define _POSIX_C_SOURCE 200809L
#include <time.h>

#include "trace_scenes.h"

/* Ridges along the long side plus a bump, so that rays along the map's line are shadowed. */
static daybake_heightmap thin_map(int w, int h) {
  daybake_heightmap hm = scene_new(w, h, 30, 30);
  for (int j = 0; j < h; j++)
    for (int i = 0; i < w; i++) {
      double s = (double)(i + j);
      hm.h[(size_t)j * w + i] = (float)(200 + 150 * sin(s / 3.1) + 60 * cos(s / 1.7 + i) + (i == j ? 40 : 0));
    }
  scene_finish(&hm);
  return hm;
}

/* Samples a method may differ from the reference on (shadow edges of the approximate methods on
 * maps this small); the exact reference none. A line shorter than a kernel's reach that is read
 * or written past its end shows as 10-90% wrong. */
static size_t allowed_diff(daybake_method m, size_t n) {
  switch (m) {
  case DAYBAKE_METHOD_REFERENCE: return 0;
  case DAYBAKE_METHOD_MARCH: case DAYBAKE_METHOD_SEED: return n / 4 + 1;
  case DAYBAKE_METHOD_HORIZON: return n / 10 + 1; /* its resampled lines: 10 of 128 on 2x64 */
  default: return n / 16 + 1;
  }
}

/* Where the surface conventions of the reference and the line-based methods part, so that the
 * reference does not decide the answer (README "Limits and edge cases"):
 * - open edge, a map one sample wide, a ray exactly along that line: the reference has no cell
 *   (surface.h), the other methods take the line's own samples as surface;
 * - wrap on a map one or two samples across: the reference follows a ray SURF_WRAP_PERIODS
 *   periods of the axis it crosses first (a few cells here), the sweeps as far as the sun sees.
 * - horizon, clamp, a map one or two samples across: its lines start one map length beyond the
 *   sun-side edge (horizon.c), which here ignores nearly all of the clamped terrain.
 * Those cases are still traced and checked for valid values. */
static int convention_case(daybake_method m, daybake_edge e, int w, int h, double az) {
  if (e == DAYBAKE_EDGE_WRAP || (m == DAYBAKE_METHOD_HORIZON && e == DAYBAKE_EDGE_CLAMP)) return w <= 2 || h <= 2;
  if (e == DAYBAKE_EDGE_OPEN && (w == 1 || h == 1)) {
    const double a = fmod(az, 180.0);
    return w == 1 ? a == 0.0 : a == 90.0;
  }
  return 0;
}

int main(void) {
  const int dims[][2] = {{1, 1}, {1, 64}, {64, 1}, {2, 64}, {64, 2}, {1, 150}, {150, 1}, {2, 3}, {3, 2}};
  const int ndims = (int)(sizeof dims / sizeof dims[0]);
  const double els[] = {3, 10, 35};
  for (int mi = 0; mi < DAYBAKE_METHOD_COUNT; mi++) {
    daybake_method m = (daybake_method)mi;
    for (int e = 0; e < 3; e++) {
      for (int d = 0; d < ndims; d++) {
        const int w = dims[d][0], h = dims[d][1];
        const size_t n = (size_t)w * (size_t)h;
        daybake_heightmap hm = thin_map(w, h);
        float *ref = malloc(n * sizeof(float)), *v = malloc(n * sizeof(float));
        daybake_trace_options ro = scene_options(DAYBAKE_METHOD_REFERENCE, (daybake_edge)e);
        daybake_trace_options o = scene_options(m, (daybake_edge)e);
        size_t worst = 0;
        double worst_az = 0, worst_el = 0;
        int unsupported = 0;
        for (int a = 0; a < 32 && !unsupported; a++) {
          /* axes, diagonals and the slopes between */
          const double az = 11.25 * a;
          for (int k = 0; k < 3; k++) {
            CHECK(scene_trace(&hm, &ro, az, els[k], ref) == DAYBAKE_OK);
            daybake_status s = scene_trace(&hm, &o, az, els[k], v);
            if (s == DAYBAKE_E_UNSUPPORTED) { unsupported = 1; break; }
            CHECK(s == DAYBAKE_OK);
            const int compare = !convention_case(m, (daybake_edge)e, w, h, az);
            size_t diff = 0, bad = 0;
            for (size_t q = 0; q < n; q++) {
              diff += (v[q] >= 0.5f) != (ref[q] >= 0.5f);
              bad += !(v[q] >= 0.0f && v[q] <= 1.0f);
            }
            CHECK_MSG(bad == 0, "%s %s %dx%d az %g el %g: %zu values outside [0, 1]", daybake_method_name(m),
                      daybake_edge_name((daybake_edge)e), w, h, az, els[k], bad);
            if (n == 1) CHECK_MSG(v[0] == 1.0f, "%s %s 1x1 az %g: a single sample cannot be shadowed",
                                  daybake_method_name(m), daybake_edge_name((daybake_edge)e), az);
            if (compare && diff > worst) { worst = diff; worst_az = az; worst_el = els[k]; }
          }
        }
        if (!unsupported)
          CHECK_MSG(worst <= allowed_diff(m, n), "%s %s %dx%d: %zu of %zu samples differ from the reference (az %g el %g)",
                    daybake_method_name(m), daybake_edge_name((daybake_edge)e), w, h, worst, n, worst_az, worst_el);
        free(ref); free(v);
        scene_free(&hm);
      }
    }
  }
  return test_done();
}
