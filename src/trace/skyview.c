/* Sky-view factor per sample (daybake_sky_view): the cosine-weighted fraction of the sky
 * hemisphere that the terrain leaves open, from the horizon angle in N azimuths (horizon.c's hull
 * sweep), computed once per bake.
 *
 * For diffuse sky light on a horizontal receiver the visible sky within an azimuth sector whose
 * horizon is at elevation g is (1/pi) * integral over elevations g..90 of cos(e) sin(e) de * 2
 * = cos^2(g) = 1 - sin^2(g); averaging over the N sectors gives SVF = 1 - mean sin^2(max(0, g)).
 * A flat plane gives 1; the bottom of a cone pit whose walls rise at angle g gives cos^2(g); the
 * floor of a long trench whose walls appear at angle g0 across it gives cos(g0) as N grows
 * (the horizon in azimuth phi from the trench axis is atan(tan(g0) |sin phi|)).
 * Horizons below the local horizontal count as 0: the receiver is horizontal, so sky below 0 is
 * not in its hemisphere. Curvature is not modelled (flat Earth). Holes get 0. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "trace/horizon_plan.h"
#include "trace/trace_internal.h"

daybake_status daybake_sky_view(const daybake_heightmap *hm, daybake_edge edge, int directions,
                                float *svf, daybake_error *err) {
  return trace_sky_view_threads(hm, edge, directions, 0, svf, err);
}

daybake_status trace_sky_view_threads(const daybake_heightmap *hm, daybake_edge edge, int directions, int threads,
                                      float *svf, daybake_error *err) {
  daybake_trace_options topt = {.threads = threads};
  const int team = trace_threads(&topt);
  if (!hm || !hm->h || hm->width < 1 || hm->height < 1)
    return db_fail(err, DAYBAKE_E_INVALID, "sky view: empty heightmap");
  if (!(hm->dx > 0) || !(hm->dy > 0))
    return db_fail(err, DAYBAKE_E_INVALID, "sky view: cell size %g x %g m is not positive", hm->dx, hm->dy);
  if (edge < 0 || edge > DAYBAKE_EDGE_WRAP)
    return db_fail(err, DAYBAKE_E_INVALID, "sky view: unknown edge mode %d", (int)edge);
  if (directions == 0) directions = 16;
  if (directions < 4 || directions > 1024)
    return db_fail(err, DAYBAKE_E_INVALID, "sky view: directions %d is outside [4, 1024]", directions);
  size_t npix = (size_t)hm->width * (size_t)hm->height;
  float *tan_map = db_alloc(npix, sizeof(float), err);
  double *acc = db_calloc(npix, sizeof(double), err);
  if (!tan_map || !acc) { free(tan_map); free(acc); return DAYBAKE_E_NOMEM; }
  for (int d = 0; d < directions; d++) {
    /* Sector centres, offset by half a sector so that no direction runs exactly along a grid
     * axis on one side only (symmetric sampling of the circle). */
    double az = (d + 0.5) * 360.0 / directions;
    daybake_status s = horizon_map(hm, edge, az, team, tan_map, err);
    if (s != DAYBAKE_OK) { free(tan_map); free(acc); return s; }
    /* Summed in direction order per sample: the same bytes whatever the thread count. */
#pragma omp parallel for schedule(static) num_threads(team)
    for (long k = 0; k < (long)npix; k++) {
      double tg = tan_map[k];
      if (tg > 0) acc[k] += tg * tg / (1.0 + tg * tg); /* sin^2 of the horizon angle */
    }
  }
#pragma omp parallel for schedule(static) num_threads(team)
  for (long k = 0; k < (long)npix; k++) {
    double v = 1.0 - acc[k] / directions;
    svf[k] = isnan(hm->h[k]) ? 0.0f : (float)(v < 0 ? 0 : (v > 1 ? 1 : v));
  }
  free(tan_map);
  free(acc);
  return DAYBAKE_OK;
}
