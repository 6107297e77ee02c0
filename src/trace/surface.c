/* The exact cell walk over the bilinear surface (2-D DDA, Amanatides & Woo) behind the reference
 * method's hard shadows and horizons, and the sun-disk visible fraction for soft shadows. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "trace/surface.h"
#include "core/internal.h"

double surf_max_distance(const daybake_heightmap *hm, daybake_edge e, double east, double south) {
  if (e != DAYBAKE_EDGE_WRAP) return INFINITY;
  east = surf_snap_axis(east);
  south = surf_snap_axis(south);
  double px = fabs(east) > 0 ? (double)hm->width * hm->dx / fabs(east) : INFINITY;
  double pz = fabs(south) > 0 ? (double)hm->height * hm->dy / fabs(south) : INFINITY;
  return SURF_WRAP_PERIODS * (px < pz ? px : pz);
}

/* DDA state along one axis: current cell, direction of travel, and the distance at which the
 * ray crosses the next cell boundary, recomputed from integers each step so it never drifts. */
typedef struct walk_axis {
  long cell;
  int step;       /* +1, -1, or 0 when the ray does not move along this axis */
  int frozen;     /* clamp: the ray has left the map along this axis; the patch is constant */
  double start;   /* i0 or j0 */
  double inv_p;   /* 1 / pu (metres per index unit), 0 when step == 0 */
  double next;    /* distance of the next boundary crossing; +Inf when none */
} walk_axis;

static void walk_axis_init(walk_axis *a, double start, double p, double d_start, long n,
                           daybake_edge e) {
  double X = start + p * d_start;
  a->start = start;
  a->frozen = 0;
  if (p > 0) {
    a->step = 1;
    a->cell = (long)floor(X);
    a->inv_p = 1.0 / p;
    a->next = ((double)(a->cell + 1) - start) * a->inv_p;
  } else if (p < 0) {
    a->step = -1;
    a->cell = (long)ceil(X) - 1;
    a->inv_p = 1.0 / p;
    a->next = ((double)a->cell - start) * a->inv_p;
  } else {
    a->step = 0;
    a->inv_p = 0;
    /* A ray along a grid line: either neighbouring cell holds the line; take one inside. */
    a->cell = surf_cell_of(X, n, e);
    a->next = INFINITY;
  }
}

static void walk_axis_advance(walk_axis *a) {
  a->cell += a->step;
  a->next = ((double)(a->step > 0 ? a->cell + 1 : a->cell) - a->start) * a->inv_p;
}

/* Open: is the cell inside the map? Clamp: freeze the axis once the ray has left the map (it
 * moves away monotonically, and every clamped cell beyond has the same profile). Wrap: always. */
static int walk_axis_check(walk_axis *a, long n, daybake_edge e) {
  if (a->cell >= 0 && a->cell + 1 < n) return 1;
  if (e == DAYBAKE_EDGE_OPEN) return 0;
  if (e == DAYBAKE_EDGE_CLAMP && !a->frozen) {
    a->frozen = 1;
    a->next = INFINITY;
    a->cell = a->cell < 0 ? -1 : n - 1; /* both corners clamp to the edge sample */
  }
  return 1;
}

/* The row axis of a walk (map rows): as walk_axis_check, and it ends where the walk leaves the
 * window hm holds inside the map (daybake_heightmap.row0). */
static int walk_row_check(walk_axis *a, const daybake_heightmap *hm, daybake_edge e) {
  if (a->cell >= hm->row0 && a->cell + 1 < hm->row0 + hm->height) return 1;
  long H = surf_map_rows(hm);
  if (a->cell >= 0 && a->cell + 1 < H) return 0;
  return walk_axis_check(a, H, e);
}

/* Walk setup shared by the hard test and the horizon. */
typedef struct walk {
  walk_axis x, z;
  double d0;
} walk;

static void walk_init(walk *w, const daybake_heightmap *hm, daybake_edge e, const surf_ray *r,
                      double d_start) {
  walk_axis_init(&w->x, r->i0, r->pu, d_start, hm->width, e);
  walk_axis_init(&w->z, r->j0, r->pv, d_start, surf_map_rows(hm), e);
  w->d0 = d_start;
}

/* Local position (u0, v0) in the current cell at distance d0, clamped against rounding. */
static inline double walk_local(const walk_axis *a, double p, double d0) {
  double u = (a->start - (double)a->cell) + p * d0;
  if (a->frozen) return 0.0;
  return u < 0 ? 0 : (u > 1 ? 1 : u);
}

/* Steps to the next cell; returns the exit distance of the cell just processed. */
static inline double walk_next(walk *w) {
  double d1 = w->x.next < w->z.next ? w->x.next : w->z.next;
  int sx = w->x.next <= d1, sz = w->z.next <= d1;
  if (sx && w->x.step) walk_axis_advance(&w->x);
  if (sz && w->z.step) walk_axis_advance(&w->z);
  return d1;
}

/* Blocks of level L along an axis of n cells. */
static long blockmax_count(long n, int L) {
  long B = (long)SURF_BLOCK << (3 * L);
  return (n + B - 1) / B;
}

size_t surf_blockmax_bytes(int width, int height) {
  size_t total = 0;
  for (int L = 0; L < SURF_BLOCK_LEVELS; L++)
    total += (size_t)blockmax_count(width, L) * (size_t)blockmax_count(height, L) * sizeof(float);
  return total;
}

/* A window (daybake_heightmap.row0) gets the blocks of the whole map, so that its walks skip as
 * the map's do, but holds only the block rows its cells fall in, each block's maximum taken over
 * the corner samples the window has (a walk never meets the others: it ends at the window). */
daybake_status surf_blockmax_build(surf_blockmax *bm, const daybake_heightmap *hm, daybake_edge e,
                                   daybake_error *err) {
  long W = hm->width, H = hm->height, Hm = surf_map_rows(hm), r0 = hm->row0;
  memset(bm, 0, sizeof *bm);
  bm->ncx = e == DAYBAKE_EDGE_WRAP ? W : W - 1;
  bm->ncz = e == DAYBAKE_EDGE_WRAP ? Hm : Hm - 1;
  for (int k = 0; k < 4; k++) bm->edge_max[k] = -INFINITY;
  for (long j = 0; j < H; j++) {
    const float *row = hm->h + (size_t)j * (size_t)W;
    if (row[0] > bm->edge_max[0]) bm->edge_max[0] = row[0];
    if (row[W - 1] > bm->edge_max[1]) bm->edge_max[1] = row[W - 1];
  }
  for (long i = 0; i < W; i++) {
    float a = hm->h[i], b = hm->h[(size_t)(H - 1) * (size_t)W + (size_t)i];
    if (r0 == 0 && a > bm->edge_max[2]) bm->edge_max[2] = a;
    if (r0 + H == Hm && b > bm->edge_max[3]) bm->edge_max[3] = b;
  }
  if (bm->ncx <= 0 || bm->ncz <= 0) return DAYBAKE_OK;
  /* Cells (map rows) the window holds: r0 .. r0 + H - 2 (all of them for the map itself). */
  long c_lo = r0, c_hi = hm->map_height > 0 ? r0 + H - 2 : bm->ncz - 1;
  if (c_hi < c_lo) c_hi = c_lo;
  for (int L = 0; L < SURF_BLOCK_LEVELS; L++) {
    surf_blockmax_level *lv = &bm->lv[L];
    lv->nbx = blockmax_count(bm->ncx, L);
    lv->nbz = blockmax_count(bm->ncz, L);
    /* A level of one block (or fewer than two along both axes) skips no more than hmax does. */
    if (L > 0 && lv->nbx < 2 && lv->nbz < 2) { lv->nbx = lv->nbz = 0; break; }
    const long B = (long)SURF_BLOCK << (3 * L);
    lv->bz0 = c_lo / B;
    lv->nbz_held = (c_hi / B < lv->nbz - 1 ? c_hi / B : lv->nbz - 1) - lv->bz0 + 1;
    lv->max = db_alloc((size_t)lv->nbx * (size_t)lv->nbz_held, sizeof(float), err);
    if (!lv->max) { surf_blockmax_free(bm); return DAYBAKE_E_NOMEM; }
    bm->levels = L + 1;
    if (L == 0) {
      for (long bz = lv->bz0; bz < lv->bz0 + lv->nbz_held; bz++)
        for (long bx = 0; bx < lv->nbx; bx++) {
          float m = -INFINITY;
          long i1 = (bx + 1) * SURF_BLOCK < bm->ncx ? (bx + 1) * SURF_BLOCK : bm->ncx;
          long j1 = (bz + 1) * SURF_BLOCK < bm->ncz ? (bz + 1) * SURF_BLOCK : bm->ncz;
          long ja = bz * SURF_BLOCK > r0 ? bz * SURF_BLOCK : r0;
          if (j1 > r0 + H - 1 && hm->map_height > 0) j1 = r0 + H - 1;
          /* Corner samples of cells bx*B .. i1-1: columns bx*B .. i1 (wrapped for wrap). */
          for (long j = ja; j <= j1; j++)
            for (long i = bx * SURF_BLOCK; i <= i1; i++) {
              double v = surf_sample(hm, e, i, j - r0);
              if (v > m) m = (float)v;
            }
          lv->max[(bz - lv->bz0) * lv->nbx + bx] = m;
        }
    } else {
      /* The union of the 8 x 8 finer blocks' corner samples is exactly this block's. */
      const surf_blockmax_level *fine = &bm->lv[L - 1];
      for (long bz = lv->bz0; bz < lv->bz0 + lv->nbz_held; bz++)
        for (long bx = 0; bx < lv->nbx; bx++) {
          float m = -INFINITY;
          for (long fz = bz * 8; fz < bz * 8 + 8 && fz < fine->bz0 + fine->nbz_held; fz++) {
            if (fz < fine->bz0) continue;
            for (long fx = bx * 8; fx < bx * 8 + 8 && fx < fine->nbx; fx++) {
              float v = fine->max[(fz - fine->bz0) * fine->nbx + fx];
              if (v > m) m = v;
            }
          }
          lv->max[(bz - lv->bz0) * lv->nbx + bx] = m;
        }
    }
  }
  return DAYBAKE_OK;
}

void surf_blockmax_free(surf_blockmax *bm) {
  for (int L = 0; L < SURF_BLOCK_LEVELS; L++) {
    free(bm->lv[L].max);
    bm->lv[L].max = NULL;
    bm->lv[L].nbx = bm->lv[L].nbz = bm->lv[L].bz0 = bm->lv[L].nbz_held = 0;
  }
  bm->levels = 0;
}

/* The current cell's block at level L, when the walk is inside the map (not frozen): its
 * maximum, and where (unfolded index units) it begins and ends along each axis. */
static inline int walk_block(const walk *w, const surf_blockmax *bm, int L, long W, long H, float *max,
                             long lo[2], long hi[2]) {
  if (!bm || L >= bm->levels || w->x.frozen || w->z.frozen) return 0;
  const surf_blockmax_level *lv = &bm->lv[L];
  /* Block sizes are powers of two: shifts, not divisions (a 64-bit divide per cell cost a walk
   * 5-10%). */
  const int sh = 3 * (L + 1);
  const long B = 1L << sh;
  long cx = w->x.cell, cz = w->z.cell;
  long fx = cx >= 0 && cx < bm->ncx ? cx : surf_wrap_index(cx, W);
  long fz = cz >= 0 && cz < bm->ncz ? cz : surf_wrap_index(cz, H);
  if (fx >= bm->ncx || fz >= bm->ncz) return 0;
  long bx = fx >> sh, bz = fz >> sh;
  if (bz < lv->bz0 || bz >= lv->bz0 + lv->nbz_held) return 0;
  *max = lv->max[(bz - lv->bz0) * lv->nbx + bx];
  long lfx = bx * B, lfz = bz * B;
  long hfx = lfx + B < bm->ncx ? lfx + B : bm->ncx;
  long hfz = lfz + B < bm->ncz ? lfz + B : bm->ncz;
  lo[0] = cx - (fx - lfx); hi[0] = lo[0] + (hfx - lfx);
  lo[1] = cz - (fz - lfz); hi[1] = lo[1] + (hfz - lfz);
  return 1;
}

/* The highest surface the rest of the walk can meet: the map's maximum, or past a clamped edge
 * that edge line's (both edges: the corner sample, below both lines' maxima). */
static inline double walk_surface_cap(const walk *w, const surf_blockmax *bm, double hmax) {
  if (!bm || !(w->x.frozen | w->z.frozen)) return hmax;
  double cap = hmax;
  if (w->x.frozen) { double v = bm->edge_max[w->x.cell < 0 ? 0 : 1]; if (v < cap) cap = v; }
  if (w->z.frozen) { double v = bm->edge_max[w->z.cell < 0 ? 2 : 3]; if (v < cap) cap = v; }
  return cap;
}

/* The coarsest block holding the current cell that the ray at height rh clears (its bounds in
 * lo, hi); 0 when it does not clear even the finest. */
static inline int walk_clear_block(const walk *w, const surf_blockmax *bm, long W, long H, double rh,
                                   long lo[2], long hi[2]) {
  float bmax;
  if (!walk_block(w, bm, 0, W, H, &bmax, lo, hi) || rh < (double)bmax) return 0;
  for (int L = 1; L < SURF_BLOCK_LEVELS; L++) {
    long l2[2], h2[2];
    if (!walk_block(w, bm, L, W, H, &bmax, l2, h2) || rh < (double)bmax) break;
    lo[0] = l2[0]; lo[1] = l2[1]; hi[0] = h2[0]; hi[1] = h2[1];
  }
  return 1;
}

/* Moves the walk to where the ray leaves the block [lo, hi) (index units); returns that
 * distance. The axis that exits steps into the next block; the other stays inside this block
 * (its exit is later by construction: clamping only absorbs rounding). */
static double walk_skip_block(walk *w, const long lo[2], const long hi[2]) {
  walk_axis *ax[2] = {&w->x, &w->z};
  double t[2];
  for (int k = 0; k < 2; k++) {
    walk_axis *a = ax[k];
    if (a->step == 0) { t[k] = INFINITY; continue; }
    double b = a->step > 0 ? (double)hi[k] : (double)lo[k];
    t[k] = (b - a->start) * a->inv_p;
  }
  double d = t[0] < t[1] ? t[0] : t[1];
  if (!(d > w->d0)) return w->d0; /* rounding: no progress, let the cell walk go on */
  for (int k = 0; k < 2; k++) {
    walk_axis *a = ax[k];
    if (a->step == 0) continue;
    if (t[k] <= d) {
      a->cell = a->step > 0 ? hi[k] : lo[k] - 1;
    } else {
      double X = a->start + d / a->inv_p;
      long c = a->step > 0 ? (long)floor(X) : (long)ceil(X) - 1;
      if (c < lo[k]) c = lo[k];
      if (c > hi[k] - 1) c = hi[k] - 1;
      a->cell = c;
    }
    a->next = ((double)(a->step > 0 ? a->cell + 1 : a->cell) - a->start) * a->inv_p;
  }
  w->d0 = d;
  return d;
}

int surf_ray_shadowed(const daybake_heightmap *hm, daybake_edge e, const surf_ray *r,
                      double d_start, double d_max) {
  return surf_ray_shadowed_accel(hm, e, NULL, r, d_start, d_max);
}

int surf_ray_shadowed_accel(const daybake_heightmap *hm, daybake_edge e, const surf_blockmax *bm,
                            const surf_ray *r, double d_start, double d_max) {
  walk w;
  walk_init(&w, hm, e, r, d_start);
  const double hmax = hm->hmax;
  for (;;) {
    double d0 = w.d0;
    if (!(d0 < d_max)) return 0;
    /* Above the highest sample (the dropped surface only sinks further): nothing can be hit. */
    double rh = r->h0 + r->tan_el * d0 + r->inv_2r * d0 * d0;
    if (rh >= hmax) return 0;
    if (!walk_axis_check(&w.x, hm->width, e) || !walk_row_check(&w.z, hm, e)) return 0;
    if (rh >= walk_surface_cap(&w, bm, hmax)) return 0;
    long lo[2], hi[2];
    if (walk_clear_block(&w, bm, hm->width, surf_map_rows(hm), rh, lo, hi) && walk_skip_block(&w, lo, hi) > d0) continue;
    double d1 = w.x.next < w.z.next ? w.x.next : w.z.next;
    if (d1 > d_max) d1 = d_max;
    if (d1 < d0) d1 = d0;
    double c[4];
    if (surf_cell_corners(hm, e, w.x.cell, w.z.cell, c)) {
      double u0 = walk_local(&w.x, r->pu, d0), v0 = walk_local(&w.z, r->pv, d0);
      surf_quad q = surf_patch_quad(c, u0, v0, w.x.frozen ? 0 : r->pu, w.z.frozen ? 0 : r->pv);
      /* f(t) = surface - curvature drop - ray, t = d - d0. */
      double A = q.a - r->inv_2r;
      double B = q.b - r->tan_el - 2 * r->inv_2r * d0;
      double C = d0 == 0 ? 0.0 : q.c - r->inv_2r * d0 * d0 - (r->h0 + r->tan_el * d0);
      if (surf_quad_positive(A, B, C, d1 - d0)) return 1;
    }
    if (isinf(d1) || d1 >= d_max) return 0;
    walk_next(&w);
    w.d0 = d1;
  }
}

/* Max over t in [0, tlen] of (A t^2 + B t + C) / (d0 + t); the value at d = 0 is the limit B. */
static inline double slope_max(double A, double B, double C, double d0, double tlen) {
  double best = d0 > 0 ? C / d0 : B;
  double v;
  if (isinf(tlen)) {
    v = A < 0 ? -INFINITY : (A > 0 ? INFINITY : B);
  } else {
    v = ((A * tlen + B) * tlen + C) / (d0 + tlen);
  }
  if (v > best) best = v;
  /* In absolute distance the relative height is A d^2 + beta d + gamma; its slope
   * A d + beta + gamma / d has its extremum at d = sqrt(gamma / A). */
  if (A != 0) {
    double gamma = (A * d0 - B) * d0 + C;
    double s = gamma / A;
    if (s > 0) {
      double t = sqrt(s) - d0;
      if (t > 0 && t < tlen) {
        v = ((A * t + B) * t + C) / (d0 + t);
        if (v > best) best = v;
      }
    }
  }
  return best;
}

double surf_ray_horizon(const daybake_heightmap *hm, daybake_edge e, const surf_ray *r,
                        double d_start, double d_max, double tan_lo, double tan_hi) {
  return surf_ray_horizon_accel(hm, e, NULL, r, d_start, d_max, tan_lo, tan_hi);
}

double surf_ray_horizon_accel(const daybake_heightmap *hm, daybake_edge e, const surf_blockmax *bm,
                              const surf_ray *r, double d_start, double d_max, double tan_lo,
                              double tan_hi) {
  walk w;
  walk_init(&w, hm, e, r, d_start);
  const double hmax = hm->hmax;
  double best = -INFINITY;
  for (;;) {
    double d0 = w.d0;
    if (!(d0 < d_max)) return best;
    /* A ray of slope tan_lo above hmax from here on (it must be rising: with tan_lo < 0 only
     * curvature turns it up, past d = -tan_lo / (2 inv_2r)): nothing later beats tan_lo. */
    if ((tan_lo >= 0 || (r->inv_2r > 0 && 2 * r->inv_2r * d0 >= -tan_lo)) &&
        r->h0 + tan_lo * d0 + r->inv_2r * d0 * d0 >= hmax) return best;
    if (!walk_axis_check(&w.x, hm->width, e) || !walk_row_check(&w.z, hm, e)) return best;
    if ((tan_lo >= 0 || (r->inv_2r > 0 && 2 * r->inv_2r * d0 >= -tan_lo)) &&
        r->h0 + tan_lo * d0 + r->inv_2r * d0 * d0 >= walk_surface_cap(&w, bm, hmax)) return best;
    /* A block whose maximum lies below the line of slope s = max(best, tan_lo) >= 0 from here on
     * holds no point with a larger slope (nor one that matters below tan_lo). */
    long lo[2], hi[2];
    double s_cut = best > tan_lo ? best : tan_lo;
    if (s_cut >= 0 && walk_clear_block(&w, bm, hm->width, surf_map_rows(hm), r->h0 + s_cut * d0 + r->inv_2r * d0 * d0, lo, hi) &&
        walk_skip_block(&w, lo, hi) > d0)
      continue;
    double d1 = w.x.next < w.z.next ? w.x.next : w.z.next;
    if (d1 > d_max) d1 = d_max;
    if (d1 < d0) d1 = d0;
    double c[4];
    if (surf_cell_corners(hm, e, w.x.cell, w.z.cell, c)) {
      double u0 = walk_local(&w.x, r->pu, d0), v0 = walk_local(&w.z, r->pv, d0);
      surf_quad q = surf_patch_quad(c, u0, v0, w.x.frozen ? 0 : r->pu, w.z.frozen ? 0 : r->pv);
      /* Relative height above the start, curvature drop included, t = d - d0. */
      double A = q.a - r->inv_2r;
      double B = q.b - 2 * r->inv_2r * d0;
      double C = d0 == 0 ? 0.0 : q.c - r->inv_2r * d0 * d0 - r->h0;
      double s = slope_max(A, B, C, d0, d1 - d0);
      if (s > best) {
        best = s;
        if (best >= tan_hi) return best;
      }
    }
    if (isinf(d1) || d1 >= d_max) return best;
    walk_next(&w);
    w.d0 = d1;
  }
}

double surf_disk_visible_fraction(double el_deg, double radius_deg, double horizon_deg) {
  double x = (el_deg - horizon_deg) / radius_deg;
  if (x >= 1) return 1.0;
  if (x <= -1) return 0.0;
  /* Segment of the unit disk below the chord at signed distance x from the centre. */
  double hidden = (acos(x) - x * sqrt(1 - x * x)) / DB_PI;
  double f = 1.0 - hidden;
  return f < 0 ? 0 : (f > 1 ? 1 : f);
}
