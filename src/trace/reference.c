/* Tracer method "reference": the ground truth. Each sample walks the cells its ray crosses
 * (surf_ray_shadowed / surf_ray_horizon in surface.c) and answers exactly, in double, whether the
 * ray dips strictly below a bilinear patch; soft shadows use the exact horizon angle along the sun
 * azimuth and the visible fraction of the sun's disk above it. Samples are independent, so the
 * OpenMP loop gives the same bytes for any thread count. */
#include <math.h>
#include <string.h>
#include <stdlib.h>

#include "trace/trace_internal.h"
#include "trace/surface.h"

/* Block maxima (surface.h) let a walk jump over blocks the ray already clears: exact, and on the
 * DEMs several times faster at low sun, where most of a long ray runs above the terrain. */
static daybake_status reference_create(const daybake_heightmap *hm, const daybake_trace_options *opt,
                                       void **state, daybake_error *err) {
  surf_blockmax *bm = db_calloc(1, sizeof *bm, err);
  if (!bm) return DAYBAKE_E_NOMEM;
  daybake_status s = surf_blockmax_build(bm, hm, opt->edge, err);
  if (s != DAYBAKE_OK) { free(bm); return s; }
  *state = bm;
  return DAYBAKE_OK;
}

static void reference_destroy(void *state) {
  if (!state) return;
  surf_blockmax_free(state);
  free(state);
}

static daybake_status reference_shadow(void *state, const daybake_heightmap *hm,
                                       const daybake_trace_options *opt, const trace_sun *sun,
                                       float *visibility, daybake_error *err) {
  (void)err;
  const surf_blockmax *bm = state;
  const long W = hm->width;
  const daybake_edge e = opt->edge;
  const int soft = opt->soft;
  const double r_deg = opt->sun_radius_deg > 0 ? opt->sun_radius_deg : DAYBAKE_SUN_RADIUS_DEG;
  const double el = sun->elevation_deg;
  const int zenith = !(sun->tan_el < INFINITY) || (sun->east == 0 && sun->south == 0);
  const double d_max = surf_max_distance(hm, e, sun->east, sun->south);
  /* Soft: only horizons inside the disk's band of elevations matter. */
  const double tan_lo = tan(db_rad(el - r_deg));
  const double tan_hi = el + r_deg >= 90 ? INFINITY : tan(db_rad(el + r_deg));

  /* A row subset: a tile's strip in its window, or the bench's evenly spaced rows of a large map.
   * Each row is traced exactly as in a whole map. */
  long j0, step;
  const long nrows = trace_rows(opt, hm, &j0, &step);
#pragma omp parallel for schedule(dynamic, 4) num_threads(trace_threads(opt))
  for (long q = 0; q < nrows; q++) {
    const long j = j0 + q * step;
    for (long i = 0; i < W; i++) {
      size_t k = (size_t)j * (size_t)W + (size_t)i;
      if (isnan(hm->h[k])) { visibility[k] = 0.0f; continue; }
      surf_ray r;
      surf_ray_init(&r, hm, sun->east, sun->south, sun->tan_el, opt->earth_radius_eff_m, i, j);
      if (!soft) {
        /* A vertical ray never dips below a height field: nothing is cast at the zenith. */
        visibility[k] = zenith ? 1.0f : (surf_ray_shadowed_accel(hm, e, bm, &r, 0.0, d_max) ? 0.0f : 1.0f);
      } else {
        double g = surf_ray_horizon_accel(hm, e, bm, &r, 0.0, d_max, tan_lo, tan_hi);
        visibility[k] = surf_visibility_from_slope(g, el, r_deg, tan_lo, tan_hi);
      }
    }
  }
  return DAYBAKE_OK;
}

static size_t reference_bytes(int width, int height, const daybake_trace_options *opt) {
  (void)opt;
  return surf_blockmax_bytes(width, height); /* the block maxima; each walk lives on the stack */
}

const trace_method_ops trace_reference_ops = {
  "reference", reference_create, NULL, reference_shadow, reference_destroy, reference_bytes, NULL,
};
