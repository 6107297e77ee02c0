/* The bilinear terrain surface every tracer method shares: edge-mode sample fetch, heights at
 * fractional positions, one cell's patch restricted to a ray (a quadratic in distance), and the
 * exact cell walk (2-D DDA, Amanatides & Woo) that the reference method is built on.
 *
 * Units: positions are in grid index units (X = column, east; Z = row, south); distances d along
 * a ray are horizontal metres; heights are metres above hm->base. Everything here is double: the
 * patch coefficients are differences of float samples (exact in double), so a flat plane gives
 * exact zeros and a ray's start point lies exactly on its own surface.
 *
 * Surface (DESIGN.md): bilinear through the samples. A cell (ci, cj) spans columns ci..ci+1 and
 * rows cj..cj+1; it is absent when any corner is NaN (a hole casts no shadow) or, with the open
 * edge, when a corner lies outside the map. clamp continues the edge values outward; wrap repeats
 * the map with period W*dx by H*dy. A map one sample wide or tall has no cells in open mode. */
#ifndef TRACE_SURFACE_H
#define TRACE_SURFACE_H

#include <math.h>
#include "core/internal.h"
#include "daybake/trace.h"

/* Wrap mode: a ray is followed until it has crossed SURF_WRAP_PERIODS periods of the map along
 * the axis it crosses a period of first (see surf_max_distance). A tiling terrain seen along a
 * near-horizontal ray otherwise never ends; two periods make every axis-aligned ray exact (the
 * second period repeats the first, higher) and bound the work at ~2*max(W, H) cells a sample. */
#define SURF_WRAP_PERIODS 2.0

/* One sample's ray toward the sun, in the units above. */
typedef struct surf_ray {
  double i0, j0;  /* start, grid index units (integers for a sample) */
  double h0;      /* start height, metres above base */
  double pu, pv;  /* index units per metre of horizontal travel: east/dx, south/dy */
  double tan_el;  /* ray rise per metre */
  double inv_2r;  /* 1 / (2 R_eff) for Earth curvature (the surface drops inv_2r * d^2), or 0 */
} surf_ray;

/* i folded into [0, n): floor modulo. */
static inline long surf_wrap_index(long i, long n) {
  long r = i % n;
  return r < 0 ? r + n : r;
}

/* Index of column/row i on an axis of n samples under edge mode e; -1 when open and outside. */
static inline long surf_axis_index(long i, long n, daybake_edge e) {
  if (i >= 0 && i < n) return i;
  switch (e) {
    case DAYBAKE_EDGE_CLAMP: return i < 0 ? 0 : n - 1;
    case DAYBAKE_EDGE_WRAP: return surf_wrap_index(i, n);
    default: return -1;
  }
}

/* Sample (i, j) under edge mode e: NaN when absent (open and outside, or a hole). */
static inline double surf_sample(const daybake_heightmap *hm, daybake_edge e, long i, long j) {
  long ii = surf_axis_index(i, hm->width, e), jj = surf_axis_index(j, hm->height, e);
  if (ii < 0 || jj < 0) return NAN;
  return hm->h[(size_t)jj * (size_t)hm->width + (size_t)ii];
}

/* Rows of the map hm is a window of (hm itself when it is none). */
static inline long surf_map_rows(const daybake_heightmap *hm) {
  return hm->map_height > 0 ? hm->map_height : hm->height;
}

/* Index in hm->h's rows of map row j under edge mode e; -1 when absent: open and outside the map,
 * or outside the window hm holds (the tile's halo guarantees that nothing there matters). */
static inline long surf_row_index(const daybake_heightmap *hm, daybake_edge e, long j) {
  long jj = surf_axis_index(j, surf_map_rows(hm), e) - hm->row0;
  return jj >= 0 && jj < hm->height ? jj : -1;
}

/* Corners of cell (ci, cj), cj a map row (see daybake_heightmap.row0): c[0] = (ci, cj),
 * c[1] = (ci+1, cj), c[2] = (ci, cj+1), c[3] = (ci+1, cj+1). Returns 1 when the patch is
 * present (all four finite), else 0. */
static inline int surf_cell_corners(const daybake_heightmap *hm, daybake_edge e, long ci, long cj,
                                    double c[4]) {
  long W = hm->width, H = hm->height;
  long i0, i1, j0, j1;
  cj -= hm->row0;
  if (ci >= 0 && ci + 1 < W && cj >= 0 && cj + 1 < H) {
    i0 = ci; i1 = ci + 1; j0 = cj; j1 = cj + 1;
  } else {
    i0 = surf_axis_index(ci, W, e); i1 = surf_axis_index(ci + 1, W, e);
    j0 = surf_row_index(hm, e, cj + hm->row0); j1 = surf_row_index(hm, e, cj + hm->row0 + 1);
    if (i0 < 0 || i1 < 0 || j0 < 0 || j1 < 0) return 0;
  }
  const float *r0 = hm->h + (size_t)j0 * (size_t)W, *r1 = hm->h + (size_t)j1 * (size_t)W;
  c[0] = r0[i0]; c[1] = r0[i1]; c[2] = r1[i0]; c[3] = r1[i1];
  return !(isnan(c[0]) || isnan(c[1]) || isnan(c[2]) || isnan(c[3]));
}

/* Bilinear height inside a cell at local (u, v) in [0, 1]^2. */
static inline double surf_bilinear(const double c[4], double u, double v) {
  return c[0] + (c[1] - c[0]) * u + (c[2] - c[0]) * v + (c[0] - c[1] - c[2] + c[3]) * u * v;
}

/* Cell containing the fractional position X along an axis of n samples. With the open edge the
 * last sample (X = n-1) belongs to cell n-2 (local 1), so the whole map is covered. */
static inline long surf_cell_of(double X, long n, daybake_edge e) {
  long c = (long)floor(X);
  if (e != DAYBAKE_EDGE_WRAP && c >= n - 1 && X <= (double)(n - 1)) c = n - 2 < 0 ? 0 : n - 2;
  return c;
}

/* Surface height at fractional index position (X, Z), Z in map rows: NaN where there is no
 * surface. With the open edge the map is [0, W-1] x [0, H-1]; a 1-sample-wide axis interpolates
 * along the other. */
static inline double surf_height_at(const daybake_heightmap *hm, daybake_edge e, double X, double Z) {
  long W = hm->width, H = surf_map_rows(hm);
  if (e == DAYBAKE_EDGE_OPEN &&
      (!(X >= 0) || !(Z >= 0) || X > (double)(W - 1) || Z > (double)(H - 1))) return NAN;
  if (e == DAYBAKE_EDGE_CLAMP) {
    X = X < 0 ? 0 : (X > (double)(W - 1) ? (double)(W - 1) : X);
    Z = Z < 0 ? 0 : (Z > (double)(H - 1) ? (double)(H - 1) : Z);
  }
  long ci = surf_cell_of(X, W, e), cj = surf_cell_of(Z, H, e);
  double u = X - (double)ci, v = Z - (double)cj;
  double c[4];
  /* Degenerate 1-sample axes: fetch the second corner clamped so the cell is a segment. */
  daybake_edge fe = (W == 1 || H == 1) && e == DAYBAKE_EDGE_OPEN ? DAYBAKE_EDGE_CLAMP : e;
  if (!surf_cell_corners(hm, fe, ci, cj, c)) return NAN;
  if (u < 0) u = 0; else if (u > 1) u = 1;
  if (v < 0) v = 0; else if (v > 1) v = 1;
  return surf_bilinear(c, u, v);
}

/* A quadratic q(t) = a t^2 + b t + c. */
typedef struct surf_quad { double a, b, c; } surf_quad;

/* The bilinear patch with corners c restricted to the line (u0 + pu t, v0 + pv t): exact. */
static inline surf_quad surf_patch_quad(const double c[4], double u0, double v0, double pu, double pv) {
  double hu = c[1] - c[0], hv = c[2] - c[0], k = c[0] - c[1] - c[2] + c[3];
  surf_quad q;
  q.c = c[0] + hu * u0 + hv * v0 + k * u0 * v0;
  q.b = hu * pu + hv * pv + k * (u0 * pv + v0 * pu);
  q.a = k * pu * pv;
  return q;
}

/* Is a t^2 + b t + c > 0 for some t in [0, tlen] (tlen may be +Inf)? Exact up to the rounding of
 * one evaluation: the maximum of a quadratic on an interval is at an end or at the vertex. */
static inline int surf_quad_positive(double a, double b, double c, double tlen) {
  if (c > 0) return 1;
  if (isinf(tlen)) {
    if (a > 0 || (a == 0 && b > 0)) return 1;
  } else if ((a * tlen + b) * tlen + c > 0) {
    return 1;
  }
  if (a < 0) {
    double tv = -b / (2 * a);
    if (tv > 0 && tv < tlen && (a * tv + b) * tv + c > 0) return 1;
  }
  return 0;
}

/* A horizontal direction component that is only rounding (cos(90 deg) = 6e-17 in double) is 0:
 * otherwise an axis-aligned sun drifts off the grid line by 1e-16 cells per cell, which on an
 * open map's boundary row decides whether the ray starts inside or outside the map, and makes a
 * seam between az and nextafter(az). Over the longest walk (~1e5 cells) 1e-12 is 1e-7 cells. */
#define SURF_AXIS_EPS 1e-12
static inline double surf_snap_axis(double v) { return fabs(v) < SURF_AXIS_EPS ? 0.0 : v; }

/* Sun of one frame as the surface walkers need it, plus the ray of sample (i, j) of hm->h (j0 is
 * the map row, j + hm->row0, so that a window's walks round as the whole map's). */
static inline void surf_ray_init(surf_ray *r, const daybake_heightmap *hm, double east, double south,
                                 double tan_el, double earth_radius_eff_m, long i, long j) {
  r->i0 = (double)i;
  r->j0 = (double)(j + hm->row0);
  r->h0 = hm->h[(size_t)j * (size_t)hm->width + (size_t)i];
  r->pu = surf_snap_axis(east) / hm->dx;
  r->pv = surf_snap_axis(south) / hm->dy;
  r->tan_el = tan_el;
  r->inv_2r = earth_radius_eff_m > 0 ? 0.5 / earth_radius_eff_m : 0.0;
}

/* The longest distance (metres) a ray is followed under edge mode e: +Inf for open and clamp
 * (those walks end by themselves), SURF_WRAP_PERIODS periods for wrap. */
double surf_max_distance(const daybake_heightmap *hm, daybake_edge e, double east, double south);

/* Exact hard-shadow test: 1 when the ray lies strictly below the surface at some distance d with
 * d_start < d <= d_max (d_start = 0 for a sample's own ray: only d > 0 counts, so a patch rising
 * faster than the ray right at the start shadows it). Ends where the ray rises above hm->hmax
 * (curvature included), leaves an open map, or reaches d_max. Bounded: at most ~(W + H) cells
 * in the map plus, for clamp, ~(W + H) cells of the edge strips (outside the map a clamped patch
 * is constant along the clamped axis, so that axis stops being stepped). */
int surf_ray_shadowed(const daybake_heightmap *hm, daybake_edge e, const surf_ray *r,
                      double d_start, double d_max);

/* Exact horizon along the ray's azimuth: the maximum over d in (d_start, d_max] of
 * (surface(d) - d^2/(2R) - h0) / d, as a tangent (slope). Only the band [tan_lo, tan_hi] matters
 * to the caller: the walk stops as soon as the maximum reaches tan_hi, and where a ray of slope
 * tan_lo has risen above hm->hmax (no later point can beat tan_lo). Returns -Inf when no surface
 * was met. r->tan_el is not used. */
double surf_ray_horizon(const daybake_heightmap *hm, daybake_edge e, const surf_ray *r,
                        double d_start, double d_max, double tan_lo, double tan_hi);

/* Optional acceleration for the walks: a pyramid of maxima over blocks of 8^(L+1) x 8^(L+1)
 * cells inside the map (8, 64, 512, ...). Where the ray (plus the curvature drop) is already
 * above a block's maximum it cannot dip below any patch of that block later, so the walk jumps to
 * the block's exit: the answer is unchanged (exact), only cells that cannot matter are skipped.
 * The coarse levels matter at low suns, where a ray takes hundreds of cells to rise above the
 * relief; a walk tries a coarser block only after the ray clears the finer one, so it costs one
 * lookup per cell where it runs close to the surface. */
#define SURF_BLOCK 8 /* walk_block shifts by 3 (L + 1): a power of two, 8 */
#define SURF_BLOCK_LEVELS 4
typedef struct surf_blockmax_level {
  long nbx, nbz; /* blocks along x, z (of the whole map, so that a window's levels are its) */
  long bz0, nbz_held; /* a window holds block rows bz0 .. bz0 + nbz_held - 1 (all for a map) */
  float *max;    /* nbx * nbz_held maxima over the corner samples of each block's cells (those
                    in the window); -Inf if none */
} surf_blockmax_level;
typedef struct surf_blockmax {
  long ncx, ncz; /* cells along x, z inside the map: W-1, H-1 (open, clamp) or W, H (wrap) */
  int levels;    /* levels in use: block sizes SURF_BLOCK << (3 L), L < levels */
  surf_blockmax_level lv[SURF_BLOCK_LEVELS];
  /* Maxima of the edge lines: column 0, column W-1, row 0, row H-1. Past a clamped edge every
   * patch is made of that line's samples, so a ray above its maximum there is lit: without this
   * a ray leaving the map at a low sun walked the edge strip until it cleared the whole map's
   * maximum. */
  float edge_max[4];
} surf_blockmax;

/* Builds the block maxima of hm under edge mode e (wrap: the last cell's corners wrap). */
daybake_status surf_blockmax_build(surf_blockmax *bm, const daybake_heightmap *hm, daybake_edge e,
                                   daybake_error *err);
void surf_blockmax_free(surf_blockmax *bm);
/* Bytes surf_blockmax_build allocates for a width x height map. */
size_t surf_blockmax_bytes(int width, int height);

/* surf_ray_shadowed / surf_ray_horizon with block maxima (bm may be NULL): same answers, faster. */
int surf_ray_shadowed_accel(const daybake_heightmap *hm, daybake_edge e, const surf_blockmax *bm,
                            const surf_ray *r, double d_start, double d_max);
double surf_ray_horizon_accel(const daybake_heightmap *hm, daybake_edge e, const surf_blockmax *bm,
                              const surf_ray *r, double d_start, double d_max, double tan_lo,
                              double tan_hi);

/* Visible fraction of a sun disk of angular radius radius_deg centred at elevation el_deg above a
 * locally flat horizon at horizon_deg (the circular-segment area over the disk area). */
double surf_disk_visible_fraction(double el_deg, double radius_deg, double horizon_deg);

/* Soft visibility from a horizon slope g (tan of the horizon angle) when tan_lo = tan(el - r) and
 * tan_hi = tan(el + r) are already known: the two cheap ends skip the atan. */
static inline float surf_visibility_from_slope(double g, double el_deg, double radius_deg,
                                               double tan_lo, double tan_hi) {
  if (g >= tan_hi) return 0.0f;
  if (g <= tan_lo) return 1.0f;
  return (float)surf_disk_visible_fraction(el_deg, radius_deg, db_deg(atan(g)));
}

#endif
