/* Tracer method "march": the conventional per-sample ray march. Each sample steps toward the sun
 * by opt->march_step_cells cells (default 1), compares the ray with the bilinear height at each
 * step and stops at the first step below the surface, when the ray has risen above the map's
 * highest sample, or when it leaves an open map. Soft shadows use the largest elevation angle
 * seen on the march as the horizon. Samples are independent (OpenMP, deterministic). */
#include <math.h>
#include <string.h>

#include "trace/trace_internal.h"
#include "trace/surface.h"

/* One sample's march. Hard: returns 1 when a step lies strictly below the surface. Soft: sets
 * *horizon to the largest slope (surface - drop - h0) / d seen, stopping inside [tan_lo, tan_hi]
 * as the reference does. Clamp, once the march leaves the map: the clamped surface beyond is
 * walked exactly (surface.c), since it is constant along the clamped axis and a fixed-step march
 * over it would take ~(relief / tan el) / step steps at low sun. */
static int march_sample(const daybake_heightmap *hm, daybake_edge e, const surf_ray *r, double step_m,
                        double d_max, int soft, double tan_lo, double tan_hi, double *horizon) {
  const double W1 = (double)(hm->width - 1), H1 = (double)(surf_map_rows(hm) - 1);
  /* A window of a taller map (tiled bakes): past its rows nothing can shadow (the tile's halo). */
  const double Zlo = hm->row0 > 0 ? (double)hm->row0 : -INFINITY;
  const double Zhi = hm->map_height > 0 && hm->row0 + hm->height < hm->map_height ? (double)(hm->row0 + hm->height - 1) : INFINITY;
  const double hmax = hm->hmax;
  const double tan_stop = soft ? tan_lo : r->tan_el;
  double best = -INFINITY;
  for (long k = 1;; k++) {
    double d = (double)k * step_m;
    if (d > d_max) break;
    double drop = r->inv_2r * d * d;
    if ((tan_stop >= 0 || (r->inv_2r > 0 && 2 * r->inv_2r * d >= -tan_stop)) &&
        r->h0 + tan_stop * d + drop >= hmax) break;
    double X = r->i0 + r->pu * d, Z = r->j0 + r->pv * d;
    /* A step that lands on the map's edge line may round a hair outside it (3 - 3*dy/dy). */
    if (X < 0 && X > -1e-9) X = 0; else if (X > W1 && X < W1 + 1e-9) X = W1;
    if (Z < 0 && Z > -1e-9) Z = 0; else if (Z > H1 && Z < H1 + 1e-9) Z = H1;
    if (!(Z >= Zlo && Z <= Zhi)) break;
    if (!(X >= 0 && X <= W1 && Z >= 0 && Z <= H1)) {
      if (e == DAYBAKE_EDGE_OPEN) break;
      if (e == DAYBAKE_EDGE_CLAMP) {
        if (!soft) return surf_ray_shadowed(hm, e, r, d, INFINITY);
        double g = surf_ray_horizon(hm, e, r, d, INFINITY, tan_lo, tan_hi);
        if (g > best) best = g;
        break;
      }
    }
    double s = surf_height_at(hm, e, X, Z);
    if (isnan(s)) continue; /* a hole: no surface here */
    if (!soft) {
      if (s - drop > r->h0 + r->tan_el * d) return 1;
    } else {
      double g = (s - drop - r->h0) / d;
      if (g > best) {
        best = g;
        if (best >= tan_hi) break;
      }
    }
  }
  if (horizon) *horizon = best;
  return 0;
}

static daybake_status march_shadow(void *state, const daybake_heightmap *hm,
                                   const daybake_trace_options *opt, const trace_sun *sun,
                                   float *visibility, daybake_error *err) {
  (void)state;
  (void)err;
  const long W = hm->width;
  const daybake_edge e = opt->edge;
  const int soft = opt->soft;
  const double r_deg = opt->sun_radius_deg > 0 ? opt->sun_radius_deg : DAYBAKE_SUN_RADIUS_DEG;
  const double el = sun->elevation_deg;
  const int zenith = !(sun->tan_el < INFINITY) || (sun->east == 0 && sun->south == 0);
  const double d_max = surf_max_distance(hm, e, sun->east, sun->south);
  const double tan_lo = tan(db_rad(el - r_deg));
  const double tan_hi = el + r_deg >= 90 ? INFINITY : tan(db_rad(el + r_deg));
  /* A step of s cells is s index units along the ray: s * dx metres on a square grid. */
  const double cells = opt->march_step_cells > 0 ? opt->march_step_cells : 1.0;
  const double step_m = cells / hypot(surf_snap_axis(sun->east) / hm->dx, surf_snap_axis(sun->south) / hm->dy);

  long j0, step;
  const long nrows = trace_rows(opt, hm, &j0, &step);
#pragma omp parallel for schedule(dynamic, 4) num_threads(trace_threads(opt))
  for (long q = 0; q < nrows; q++) {
    const long j = j0 + q * step;
    for (long i = 0; i < W; i++) {
      size_t k = (size_t)j * (size_t)W + (size_t)i;
      if (isnan(hm->h[k])) { visibility[k] = 0.0f; continue; }
      if (zenith && !soft) { visibility[k] = 1.0f; continue; }
      surf_ray r;
      surf_ray_init(&r, hm, sun->east, sun->south, sun->tan_el, opt->earth_radius_eff_m, i, j);
      if (!soft) {
        visibility[k] = march_sample(hm, e, &r, step_m, d_max, 0, 0, 0, NULL) ? 0.0f : 1.0f;
      } else {
        double g = -INFINITY;
        march_sample(hm, e, &r, step_m, d_max, 1, tan_lo, tan_hi, &g);
        visibility[k] = surf_visibility_from_slope(g, el, r_deg, tan_lo, tan_hi);
      }
    }
  }
  return DAYBAKE_OK;
}

static size_t march_bytes(int width, int height, const daybake_trace_options *opt) {
  (void)width; (void)height; (void)opt;
  return 0; /* no per-frame buffers */
}

const trace_method_ops trace_march_ops = { "march", NULL, NULL, march_shadow, NULL, march_bytes, NULL };
