/* The slope term max(0, N.L): N from the heightmap gradient, by central differences (one-sided
 * at open edges and beside holes) or Horn's 3x3 operator (as gdaldem hillshade -alg Horn), with
 * the tracer's edge modes for the samples beyond the map. Computed in double, stored as float. */
#include <math.h>

#include "trace/trace_internal.h"
#include "trace/surface.h"

/* Neighbour (i + di, j + dj) under edge mode e: NaN when absent (open and outside, or a hole). */
static inline double nb(const daybake_heightmap *hm, daybake_edge e, long i, long j, long di, long dj) {
  return surf_sample(hm, e, i + di, j + dj);
}

/* Central difference along one axis from the samples before (m), at (c) and after (p), spacing
 * h; one-sided where a neighbour is absent, 0 where both are. */
static inline double central(double m, double c, double p, double h) {
  int hm = !isnan(m), hp = !isnan(p);
  if (hm && hp) return (p - m) / (2 * h);
  if (hp) return (p - c) / h;
  if (hm) return (c - m) / h;
  return 0.0;
}

/* A missing edge neighbour of the 3x3 window for Horn: extrapolated linearly through the centre
 * from the opposite neighbour (exact for a plane), or the centre value when that is missing too.
 * (gdaldem leaves edges empty unless -compute_edges; this fill keeps planes exact everywhere.) */
static inline double horn_fill(double v, double centre, double opposite) {
  if (!isnan(v)) return v;
  if (!isnan(opposite)) return 2 * centre - opposite;
  return centre;
}

daybake_status daybake_slope(const daybake_heightmap *hm, daybake_normal_alg alg, daybake_edge edge,
                             double azimuth_deg, double elevation_deg, float *out, daybake_error *err) {
  return trace_slope_threads(hm, alg, edge, azimuth_deg, elevation_deg, 0, out, err);
}

daybake_status trace_slope_threads(const daybake_heightmap *hm, daybake_normal_alg alg, daybake_edge edge,
                                   double azimuth_deg, double elevation_deg, int threads, float *out,
                                   daybake_error *err) {
  if (!hm || !hm->h || hm->width < 1 || hm->height < 1)
    return db_fail(err, DAYBAKE_E_INVALID, "slope: empty heightmap");
  if (!(hm->dx > 0) || !(hm->dy > 0) || !isfinite(hm->dx) || !isfinite(hm->dy))
    return db_fail(err, DAYBAKE_E_INVALID, "slope: cell size %g x %g m is not positive", hm->dx, hm->dy);
  if (alg != DAYBAKE_NORMAL_CENTRAL && alg != DAYBAKE_NORMAL_HORN)
    return db_fail(err, DAYBAKE_E_INVALID, "slope: unknown normal algorithm %d", (int)alg);
  if (edge < 0 || edge > DAYBAKE_EDGE_WRAP)
    return db_fail(err, DAYBAKE_E_INVALID, "slope: unknown edge mode %d", (int)edge);
  if (!isfinite(azimuth_deg) || !isfinite(elevation_deg) || elevation_deg > 90 || elevation_deg < -90)
    return db_fail(err, DAYBAKE_E_INVALID, "slope: sun direction (%g, %g) deg is not valid", azimuth_deg,
                   elevation_deg);
  const long W = hm->width, H = hm->height;
  const double az = db_rad(azimuth_deg), el = db_rad(elevation_deg);
  const double le = sin(az) * cos(el), ly = sin(el), ls = -cos(az) * cos(el);
  const double dx = hm->dx, dy = hm->dy;

  daybake_trace_options nt = {.threads = threads};
#pragma omp parallel for schedule(static) num_threads(trace_threads(&nt))
  for (long j = 0; j < H; j++) {
    for (long i = 0; i < W; i++) {
      size_t k = (size_t)j * (size_t)W + (size_t)i;
      double c = hm->h[k];
      if (isnan(c)) { out[k] = 0.0f; continue; }
      double gx, gz; /* dh/dx (east), dh/dz (south) */
      if (alg == DAYBAKE_NORMAL_CENTRAL) {
        gx = central(nb(hm, edge, i, j, -1, 0), c, nb(hm, edge, i, j, 1, 0), dx);
        gz = central(nb(hm, edge, i, j, 0, -1), c, nb(hm, edge, i, j, 0, 1), dy);
      } else {
        /* a b c' / d e f / g h i' with row j-1 on top (north). */
        double w[9];
        for (int q = 0; q < 9; q++) w[q] = nb(hm, edge, i, j, q % 3 - 1, q / 3 - 1);
        double f[9];
        f[4] = c;
        for (int q = 1; q < 9; q += 2) f[q] = horn_fill(w[q], c, w[8 - q]);
        /* Missing corners from the filled edge neighbours: f(di, dj) = f(di, 0) + f(0, dj) - c. */
        for (int q = 0; q < 9; q += 2)
          if (q != 4) f[q] = !isnan(w[q]) ? w[q] : f[3 + q % 3] + f[3 * (q / 3) + 1] - c;
        gx = ((f[2] + 2 * f[5] + f[8]) - (f[0] + 2 * f[3] + f[6])) / (8 * dx);
        gz = ((f[6] + 2 * f[7] + f[8]) - (f[0] + 2 * f[1] + f[2])) / (8 * dy);
      }
      /* N = (-gx, 1, -gz) / |.| in (east, up, south). */
      double ndotl = (-gx * le + ly - gz * ls) / sqrt(gx * gx + gz * gz + 1.0);
      out[k] = ndotl > 0 ? (float)ndotl : 0.0f;
    }
  }
  return DAYBAKE_OK;
}
