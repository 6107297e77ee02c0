/* Per-frame ray geometry shared by the fast tracers (sweep, horizon, sky view): the grid seen as
 * "lines" stepped along the axis that dominates the sun direction, and the exact near-field test
 * of the bilinear patches a ray crosses in its first few steps.
 *
 * Frame: the major axis is the grid axis along which the horizontal sun direction moves fastest
 * (in cells); one step toward the sun moves 1 sample along it (sign sa), t samples along the minor
 * axis (|t| <= 1) and L metres horizontally. A sample's ray is then (m + sa*u, n + t*u) for u >= 0
 * steps, rising u*L*tan(el) plus the curvature drop (u*L)^2 / (2 R).
 *
 * Precision: the near field runs in double, relative to the sample's own height, so that the
 * start of the ray (value exactly 0 at u = 0) is not lost to rounding next to a 4000 m summit. */
#ifndef DAYBAKE_SWEEP_GEOM_H
#define DAYBAKE_SWEEP_GEOM_H

#include <math.h>
#include <stdint.h>
#include <stddef.h>

#include "trace/trace_internal.h"

typedef struct sweep_geom {
  const float *h;      /* heights, row-major W x H */
  int nm, nn;          /* samples along the major / minor axis */
  ptrdiff_t sm, sn;    /* strides of one major / minor step in h[] */
  int sa;              /* +1 / -1: the sun lies toward increasing / decreasing major index */
  double t;            /* minor samples per major step toward the sun, |t| <= 1 */
  double step_m;       /* horizontal metres per major step (L) */
  double rise;         /* ray rise per step: L * tan(el) */
  double curv;         /* curvature drop per step^2: L^2 / (2 R), 0 for a flat Earth */
  daybake_edge edge;
  int x_major;         /* 1 when the major axis is x (columns) */
} sweep_geom;

/* Sets up the line frame for a horizontal direction (east, south) (unit vector toward the sun). */
static inline void sweep_geom_init(sweep_geom *g, const daybake_heightmap *hm, daybake_edge edge,
                                   double east, double south, double tan_el, double earth_radius_eff_m) {
  int W = hm->width, H = hm->height;
  g->h = hm->h;
  g->edge = edge;
  /* Cells per metre along each axis decide which axis the direction crosses fastest. */
  if (fabs(east) / hm->dx >= fabs(south) / hm->dy) {
    g->x_major = 1;
    g->nm = W; g->nn = H; g->sm = 1; g->sn = W;
    g->sa = east > 0 ? 1 : -1;
    g->step_m = hm->dx / fabs(east);
    g->t = south * g->step_m / hm->dy;
  } else {
    g->x_major = 0;
    g->nm = H; g->nn = W; g->sm = W; g->sn = 1;
    g->sa = south > 0 ? 1 : -1;
    g->step_m = hm->dy / fabs(south);
    g->t = east * g->step_m / hm->dx;
  }
  if (g->t > 1.0) g->t = 1.0; /* rounding at exactly 45 degrees in cells */
  if (g->t < -1.0) g->t = -1.0;
  /* sin/cos of 90, 180, 270 degrees leave ~1e-16 instead of 0: snap, so that an axis-aligned ray
   * runs exactly along its grid line instead of leaving the map's edge line at once. */
  if (fabs(g->t) < 1e-12) g->t = 0.0;
  g->rise = g->step_m * tan_el;
  g->curv = earth_radius_eff_m > 0 ? g->step_m * g->step_m / (2.0 * earth_radius_eff_m) : 0.0;
}

/* floor() for |x| < 2^31 without the libm call (baseline x86-64 has no SSE4.1 round): the hot
 * loops call it several times per cell piece. */
static inline double sweep_floor(double x) {
  double t = (double)(long)x;
  return t > x ? t - 1.0 : t;
}

/* Maps an index along an axis of n samples through the edge mode; -1 when it is off an open map. */
static inline int sweep_edge_index(int k, int n, daybake_edge edge) {
  if (k >= 0 && k < n) return k;
  if (edge == DAYBAKE_EDGE_CLAMP) return k < 0 ? 0 : n - 1;
  if (edge == DAYBAKE_EDGE_WRAP) { int r = k % n; return r < 0 ? r + n : r; }
  return -1;
}

/* Height at (major m, minor n) through the edge mode; NaN off an open map or in a hole. */
static inline double sweep_height(const sweep_geom *g, int m, int n) {
  /* inside the map first: the hull and near-field loops read several heights per step, and the
   * edge modes only matter at the border */
  if ((unsigned)m < (unsigned)g->nm && (unsigned)n < (unsigned)g->nn)
    return (double)g->h[(ptrdiff_t)m * g->sm + (ptrdiff_t)n * g->sn];
  int mm = sweep_edge_index(m, g->nm, g->edge), nn = sweep_edge_index(n, g->nn, g->edge);
  if (mm < 0 || nn < 0) return NAN;
  return (double)g->h[(ptrdiff_t)mm * g->sm + (ptrdiff_t)nn * g->sn];
}

/* Result of a near-field walk. best: max over u in (0, steps] of surface - ray (metres, relative to
 * `ref`), -INFINITY when no surface was crossed; best_u: where it was reached (steps);
 * left_map: the ray left an open map (nothing farther can shadow). */
typedef struct sweep_near_result {
  double best, best_u;
  int left_map;
} sweep_near_result;

/* Max of (c0 + c1 u + c2 u^2) on [ua, ub], u = 0 excluded (the ray's start lies on the surface and
 * only d > 0 counts; evaluating u = 0 would turn the rounding of c0 into a false shadow). */
static inline void sweep_quad_max(double c0, double c1, double c2, double ua, double ub,
                                  double *best, double *best_u) {
  if (ua > 0) {
    double va = c0 + (c1 + c2 * ua) * ua;
    if (va > *best) { *best = va; *best_u = ua; }
  }
  double vb = c0 + (c1 + c2 * ub) * ub;
  if (vb > *best) { *best = vb; *best_u = ub; }
  if (c2 < 0) {
    double uv = -c1 / (2.0 * c2);
    if (uv > ua && uv < ub && uv > 0) {
      double vv = c0 + (c1 + c2 * uv) * uv;
      if (vv > *best) { *best = vv; *best_u = uv; }
    }
  }
}

/* Exact test of the bilinear patches crossed by the ray of sample (m, n) over its first `steps`
 * major steps: on each piece of the ray inside one cell the patch is a quadratic in u and the ray
 * is linear (plus the quadratic curvature drop), so the maximum of their difference is at an end
 * of the piece or at the vertex. Cells with a hole corner carry no surface. */
static inline void sweep_near_range(const sweep_geom *g, int m, int n, double ref, int s_begin, int s_end,
                                    sweep_near_result *res) {
  sweep_near_result r = *res;
  const double t = g->t;
  const int sa = g->sa;
  for (int s = s_begin; s < s_end; s++) {
    double us[3];
    int nu = 0;
    us[nu++] = s;
    double p0 = n + t * s, p1 = n + t * (s + 1);
    if (t > 0) {
      double k = sweep_floor(p0) + 1.0;
      if (k < p1) us[nu++] = (k - n) / t;
    } else if (t < 0) {
      double k = -sweep_floor(-p0) - 1.0;
      if (k > p1) us[nu++] = (k - n) / t;
    }
    us[nu++] = s + 1;
    for (int q = 0; q + 1 < nu; q++) {
      double ua = us[q], ub = us[q + 1];
      if (!(ub > ua)) continue;
      double mid = 0.5 * (ua + ub);
      int m0 = (int)sweep_floor(m + sa * mid);
      int n0 = (int)sweep_floor(n + t * mid);
      double h00, h10, h01, h11;
      if (t == 0) {
        /* The ray runs along a grid line: only that line's samples carry weight, so an open map's
         * last line is still surface. */
        h00 = sweep_height(g, m0, n0); h10 = sweep_height(g, m0 + 1, n0);
        if (g->edge == DAYBAKE_EDGE_OPEN && (isnan(h00) || isnan(h10))) {
          int mm0 = sweep_edge_index(m0, g->nm, g->edge), mm1 = sweep_edge_index(m0 + 1, g->nm, g->edge);
          if (mm0 < 0 || mm1 < 0) { r.left_map = 1; *res = r; return; }
          continue; /* a hole */
        }
        h01 = h00; h11 = h10;
      } else {
        if (g->edge == DAYBAKE_EDGE_OPEN &&
            (m0 < 0 || m0 + 1 >= g->nm || n0 < 0 || n0 + 1 >= g->nn)) {
          r.left_map = 1;
          *res = r;
          return;
        }
        if (m0 >= 0 && m0 + 1 < g->nm && n0 >= 0 && n0 + 1 < g->nn) {
          const float *c = g->h + (ptrdiff_t)m0 * g->sm + (ptrdiff_t)n0 * g->sn;
          h00 = c[0]; h10 = c[g->sm]; h01 = c[g->sn]; h11 = c[g->sm + g->sn];
        } else {
          h00 = sweep_height(g, m0, n0); h10 = sweep_height(g, m0 + 1, n0);
          h01 = sweep_height(g, m0, n0 + 1); h11 = sweep_height(g, m0 + 1, n0 + 1);
        }
        if (isnan(h00) || isnan(h10) || isnan(h01) || isnan(h11)) continue;
      }
      double a0 = (double)(m - m0), b0 = (double)(n - n0);
      double A = h10 - h00, B = h01 - h00, G = h00 - h10 - h01 + h11;
      double c0 = (h00 - ref) + A * a0 + B * b0 + G * a0 * b0;
      double c1 = A * sa + B * t + G * (a0 * t + b0 * sa) - g->rise;
      double c2 = G * sa * t - g->curv;
      sweep_quad_max(c0, c1, c2, ua, ub, &r.best, &r.best_u);
    }
  }
  *res = r;
}

static inline sweep_near_result sweep_near_field(const sweep_geom *g, int m, int n, double ref, int steps) {
  sweep_near_result r = { -INFINITY, 0.0, 0 };
  sweep_near_range(g, m, n, ref, 0, steps, &r);
  return r;
}

/* Continues the exact walk from step s_begin (to at most s_end) until the ray has risen `clear` metres above the
 * sample (nothing higher exists), or leaves an open map, in blocks of 8 steps. */
static inline void sweep_near_range_until(const sweep_geom *g, int m, int n, double ref, int s_begin,
                                          int s_end, double clear, sweep_near_result *res) {
  long cap = 8L * (g->nm > g->nn ? g->nm : g->nn) + 16;
  if (cap > s_end) cap = s_end;
  for (long s = s_begin; s < cap && !res->left_map; s += 8) {
    sweep_near_range(g, m, n, ref, (int)s, (int)(s + 8 < cap ? s + 8 : cap), res);
    double u = (double)(s + 8);
    if (g->rise * u + g->curv * u * u > clear) break;
  }
}

/* Visible fraction of a disk of angular radius r whose centre is `above` (same unit) above the
 * horizon line: the circular segment area over the disk area. */
static inline double sweep_disk_fraction(double above, double r) {
  double x = above / r;
  if (x >= 1.0) return 1.0;
  if (x <= -1.0) return 0.0;
  return (acos(-x) + x * sqrt(1.0 - x * x)) / DB_PI;
}

/* Steps u along the ray before it has risen `relief` metres: the smallest u with
 * rise*u + curv*u^2 >= relief (the curvature drop makes the target sink as well). INFINITY when
 * the ray never rises (a horizontal sun on a flat Earth). */
static inline double sweep_steps_to_rise(const sweep_geom *g, double relief) {
  if (g->curv > 0) {
    double a = g->curv, b = g->rise;
    return (-b + sqrt(b * b + 4 * a * relief)) / (2 * a);
  }
  return g->rise > 0 ? relief / g->rise : INFINITY;
}

/* Steps beyond the sun-side edge that a clamp or wrap map needs before every ray has risen above
 * the relief (so the virtual lines before the map have converged): near_steps + 1 more than the
 * rise takes, at most SWEEP_MAX_EXTENSION_MAPS map lengths (a sun on the horizon never rises) and
 * the d_max a ray is followed (wrap; INFINITY for no bound); 0 for an open map. */
#define SWEEP_MAX_EXTENSION_MAPS 8
static inline long sweep_extension_steps(const daybake_heightmap *hm, const sweep_geom *g, daybake_edge edge,
                                         int near_steps, double d_max) {
  if (edge == DAYBAKE_EDGE_OPEN) return 0;
  long cap = (long)SWEEP_MAX_EXTENSION_MAPS * (long)(g->nm > g->nn ? g->nm : g->nn);
  if (isfinite(d_max) && d_max / g->step_m < (double)cap) cap = (long)ceil(d_max / g->step_m) + 1;
  double relief = (double)hm->hmax - (double)hm->hmin;
  if (!(relief > 0)) return near_steps + 1;
  double u = sweep_steps_to_rise(g, relief);
  if (!isfinite(u)) return cap;
  double steps = ceil(u) + near_steps + 1;
  return steps > (double)cap ? cap : (long)steps;
}

#endif
