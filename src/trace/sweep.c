/* Tracer method "sweep": one pass over the grid per frame, lines processed from the sun side
 * (parallel along each line, lines in order), each sample reusing what its neighbours on the
 * previous line found about their rays; in double, the accurate companion of sweepfast (the
 * default, sweep_fast.c).
 *
 * Per sample (ray r from p, u = steps along the major axis, see sweep_geom.h):
 *  1. near field: the exact patch test (analytic max of patch - ray on each cell piece) over the
 *     first SWEEP_NEAR_STEPS steps, where one-step methods err most;
 *  2. far field, exact: the two neighbouring rays of the previous line store where their maximum
 *     of (surface - ray) lies; the same stretch of r (SWEEP_WINDOW_* steps around it) is tested
 *     exactly. Every value found is a real point of r: it can never add a false shadow;
 *  3. far field, propagated: the neighbours' shadow heights E(p) = sup_{d>0} surface - d tan(el)
 *     - d^2/2R interpolated linearly to r. That is not exact (E is convex or concave across rays),
 *     so it only decides whether r MAY be blocked farther away: within SWEEP_TAU metres of
 *     blocking with nothing found by 1-2, r is walked exactly to its end.
 * The mask is thus exact except where the estimate misses a blocker by more than tau (README
 * tables). E and D (steps to the maximum) are float, every test double relative to the sample's
 * height; curvature enters the estimate as the neighbours' drop at their maximum and the exact
 * tests exactly. Soft: at the maximum found the terrain's elevation seen from the sample is
 * atan(tan(el) + (E - h)/D), exact at the shadow edge; the visible disk is the circular segment. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "trace/surface.h"
#include "trace/sweep_geom.h"
#include "trace/sweep_sync.h"

/* Exact near-field steps. One suffices once 2 and 3 run: measured 0.000-0.003% with 1, 2 or 3. */
#define SWEEP_NEAR_STEPS 1
/* Exact window around a neighbour's maximum, in steps behind / ahead of it: a ridge crossed by
 * two rays one minor sample apart is met up to 1/|t| steps apart, the window covers the common
 * case and step 3 catches the rest. */
#define SWEEP_WINDOW_BEHIND 1
#define SWEEP_WINDOW_AHEAD 2
/* Metres (per 4356 m of relief, see relief_scale) within which the propagated estimate triggers the exact walk (the interpolation error
 * of E is of this order on the real DEMs; 1 m and 2 m measured the same disagreement). */
#define SWEEP_TAU 1.0
/* Where the propagated estimate clears the ray by more than this (metres per 4356 m of relief,
 * plus the difference of the two neighbours' shadow heights), the exact tests are skipped: the sample is lit
 * and its E is the estimate. (Skipping them on the shadow side too, where the estimate blocks the
 * ray by a lot, made low-sun frames 3x faster but broke the chain of exact maxima: 1.7% on a
 * Mont Blanc crop at 2 deg. Not done.) */
#ifndef SWEEP_SKIP
#define SWEEP_SKIP 20.0
#endif

static size_t sweep_bytes(int width, int height, const daybake_trace_options *opt) {
  size_t n = (size_t)(width > height ? width : height);
  /* two lines of (E, D) plus the block maxima of the exact walk */
  return (size_t)2 * n * 2 * sizeof(float) + surf_blockmax_bytes(width, height);
}

typedef struct sweep_state {
  surf_blockmax bm;  /* block maxima for the exact walks */
  double max_step;   /* largest height difference between neighbouring samples, metres */
} sweep_state;

static daybake_status sweep_create(const daybake_heightmap *hm, const daybake_trace_options *opt, void **state,
                                   daybake_error *err) {
  sweep_state *st = db_calloc(1, sizeof *st, err);
  if (!st) return DAYBAKE_E_NOMEM;
  daybake_status s = surf_blockmax_build(&st->bm, hm, opt->edge, err);
  if (s != DAYBAKE_OK) { free(st); return s; }
  double ms = 0;
  const int W = hm->width, H = hm->height;
  for (int j = 0; j < H; j++)
    for (int i = 0; i < W; i++) {
      double h = hm->h[(size_t)j * W + i];
      if (i + 1 < W) { double d = fabs(hm->h[(size_t)j * W + i + 1] - h); if (d > ms) ms = d; }
      if (j + 1 < H) { double d = fabs(hm->h[(size_t)(j + 1) * W + i] - h); if (d > ms) ms = d; }
    }
  st->max_step = ms;
  *state = st;
  return DAYBAKE_OK;
}

static void sweep_destroy(void *state) {
  sweep_state *st = state;
  if (!st) return;
  surf_blockmax_free(&st->bm);
  free(st);
}

static daybake_status sweep_shadow(void *state, const daybake_heightmap *hm, const daybake_trace_options *opt,
                                   const trace_sun *sun, float *visibility, daybake_error *err) {
  if (!isfinite(sun->tan_el)) {
    /* Zenith: no ray descends below a surface that it starts on. */
    trace_visibility_all_lit(hm, visibility);
    return DAYBAKE_OK;
  }
  sweep_geom g;
  sweep_geom_init(&g, hm, opt->edge, sun->east, sun->south, sun->tan_el, opt->earth_radius_eff_m);
  const int K = SWEEP_NEAR_STEPS, nslot = 2;
  const int nn = g.nn;
  float *ring = db_alloc((size_t)nslot * (size_t)nn * 2, sizeof(float), err);
  /* The thresholds scale with the relief (they were tuned on Mont Blanc, 4356 m), so that a map
   * scaled in x, y and z together gives the same frame. */
  const double relief_scale = hm->hmax > hm->hmin ? ((double)hm->hmax - (double)hm->hmin) / 4356.0 : 1.0;
  const double tau = SWEEP_TAU * relief_scale;
  const sweep_state *st = state;
  const double skip_lit = SWEEP_SKIP * relief_scale;
  (void)st;
  const double hm_top = (double)hm->hmax;
  if (!ring) return DAYBAKE_E_NOMEM;
  long next = sweep_extension_steps(hm, &g, opt->edge, SWEEP_NEAR_STEPS, INFINITY);
  /* Virtual major coordinate: from `next` steps beyond the sun-side edge to the far edge. */
  long mv_first = g.sa > 0 ? (long)g.nm - 1 + next : -next;
  long nsteps = (long)g.nm + next;
  const double tan_el = sun->tan_el, el_deg = sun->elevation_deg, r_deg = opt->sun_radius_deg;
  const int soft = opt->soft;
  const double tan_r = tan(db_rad(2.0 * opt->sun_radius_deg));
  const double tan_lo = tan(db_rad(el_deg - r_deg));
  const double tan_hi = el_deg + r_deg >= 90 ? INFINITY : tan(db_rad(el_deg + r_deg));
  const surf_blockmax *bm = state ? &((const sweep_state *)state)->bm : NULL;
  const double d_max = surf_max_distance(hm, opt->edge, sun->east, sun->south);
  const double t = g.t;
  const daybake_edge edge = opt->edge;

  /* Threads own contiguous chunks of each line and run ahead of each other by at most one line:
   * a chunk's line k reads line k-1 of itself and its two neighbour chunks (n + t, |t| <= 1), so
   * it waits only for those (no barrier per line, which costs more than a small line's work on a
   * busy machine). The two-line ring is safe because a neighbour that finished line k-1 has also
   * finished reading line k-2, whose slot line k overwrites. */
  int nthreads = trace_threads(opt);
  if (nthreads > nn / 64) nthreads = nn / 64 > 1 ? nn / 64 : 1;
  sweep_sync sync;
  if (sweep_sync_init(&sync, nthreads, 0, err) != DAYBAKE_OK) { free(ring); return DAYBAKE_E_NOMEM; }

#pragma omp parallel num_threads(nthreads)
  {
  const int T = omp_get_num_threads(), me = omp_get_thread_num();
  const int n_begin = (int)((long)nn * me / T), n_end = (int)((long)nn * (me + 1) / T);
  const int left = me > 0 ? me - 1 : (edge == DAYBAKE_EDGE_WRAP ? T - 1 : -1);
  const int right = me + 1 < T ? me + 1 : (edge == DAYBAKE_EDGE_WRAP ? 0 : -1);
  long slept = 0;
  for (long k = 0; k < nsteps; k++) {
    sweep_sync_wait(&sync, me, left, right, k, &slept); /* only SWEEP_SYNC_GO without solo */
    long mv = mv_first - (long)g.sa * k;
    int in_map = mv >= 0 && mv < g.nm;
    float *E = ring + (size_t)(k % nslot) * (size_t)nn * 2;
    float *D = E + nn;
    const float *Ep = k >= 1 ? ring + (size_t)((k - 1) % nslot) * (size_t)nn * 2 : NULL;
    const float *Dp = Ep ? Ep + nn : NULL;
    for (int n = n_begin; n < n_end; n++) {
      double hs = in_map ? (double)hm->h[(ptrdiff_t)mv * g.sm + (ptrdiff_t)n * g.sn] : sweep_height(&g, (int)mv, n);
      double ref = isnan(hs) ? 0.0 : hs;
      sweep_near_result nr = { -INFINITY, 0.0, 0 };
      sweep_near_range(&g, (int)mv, n, ref, 0, K, &nr);
      double est = nr.best, est_u = nr.best_u; /* estimate of the ray's max, exact or propagated */
      double exact_tan = NAN; /* soft: exact horizon slope when the exact walk ran */
      if (Ep && !nr.left_map) {
        double nf = n + t;
        double f0 = sweep_floor(nf);
        double w = nf - f0;
        int i0 = sweep_edge_index((int)f0, nn, edge);
        int i1 = w > 0 ? sweep_edge_index((int)f0 + 1, nn, edge) : i0;
        if (i0 < 0 && w > 0.5) i0 = i1;
        if (i1 < 0 && w <= 0.5) i1 = i0;
        if (i0 >= 0 && i1 >= 0) {
          double e0 = Ep[i0], e1 = Ep[i1];
          if (!(e0 > -INFINITY)) e0 = w > 0.5 ? e1 : -INFINITY;
          if (!(e1 > -INFINITY)) e1 = w <= 0.5 ? e0 : -INFINITY;
          double far = -INFINITY, dq = 0;
          if (e0 > -INFINITY && e1 > -INFINITY) {
            dq = (1.0 - w) * (double)Dp[i0] + w * (double)Dp[i1];
            far = (1.0 - w) * e0 + w * e1 - ref - g.rise - g.curv * (1.0 + 2.0 * dq);
          }
          /* Soft shadows need the exact margin wherever the disk may be partly hidden: the
           * margin of a blocker at distance d that hides part of the disk is < d*tan(radius). */
          double soft_margin = soft ? (1.0 + dq) * g.step_m * tan_r : 0.0;
          /* The estimate errs most where the neighbours disagree (a cliff, a box's corner). */
          if (far > -(skip_lit + fabs(e0 - e1) + soft_margin)) {
            /* Exact test around the neighbours' critical points. */
            int lo_done = K, hi_done = K;
            for (int c = 0; c < 2; c++) {
              float dc = c ? Dp[i1] : Dp[i0];
              if (!(dc >= 0)) continue;
              int lo = (int)sweep_floor(1.0 + dc) - SWEEP_WINDOW_BEHIND, hi = (int)sweep_floor(1.0 + dc) + SWEEP_WINDOW_AHEAD;
              if (lo < K) lo = K;
              if (hi <= lo) continue;
              if (hi_done > lo_done && lo < hi_done && hi > lo_done) {
                if (lo < lo_done) sweep_near_range(&g, (int)mv, n, ref, lo, lo_done, &nr);
                if (hi > hi_done) sweep_near_range(&g, (int)mv, n, ref, hi_done, hi, &nr);
              } else {
                sweep_near_range(&g, (int)mv, n, ref, lo, hi, &nr);
              }
              if (lo < lo_done || hi_done == lo_done) lo_done = lo;
              if (hi > hi_done) hi_done = hi;
            }
            est = nr.best; est_u = nr.best_u;
          }
          if (far > -INFINITY && !nr.left_map) {
            if (!(nr.best > 0) && far > -(tau + soft_margin)) {
              /* The propagated height says the ray may be blocked and no exact test has shown it
               * yet: walk the ray exactly (rare: samples near a far shadow's edge). */
              if (in_map && bm) {
                /* The reference's walk with block maxima (surface.c): exact and much faster on
                 * long rays. Hard: only whether the ray is blocked; E keeps the estimate, bounded
                 * by what the walk proved. Soft: the exact horizon slope gives the visibility. */
                surf_ray r;
                int ii = g.x_major ? (int)mv : n, jj = g.x_major ? n : (int)mv;
                surf_ray_init(&r, hm, sun->east, sun->south, tan_el, opt->earth_radius_eff_m, ii, jj);
                if (!soft) {
                  int blocked = surf_ray_shadowed_accel(hm, edge, bm, &r, 0.0, d_max);
                  est = blocked ? fmax(far, 1e-3) : fmin(far, 0.0);
                  if (blocked && !(nr.best > 0)) { nr.best = 1e-3; nr.best_u = dq + 1.0; }
                } else {
                  exact_tan = surf_ray_horizon_accel(hm, edge, bm, &r, 0.0, d_max, tan_lo, tan_hi);
                  est = far;
                }
                est_u = dq + 1.0;
              } else {
                sweep_near_range_until(&g, (int)mv, n, ref, K, INT32_MAX, hm_top - ref, &nr);
                est = nr.best; /* the walk reached the ray's end: exact */
                est_u = nr.best_u;
              }
            } else if (far > est) {
              est = far; est_u = dq + 1.0;
            }
          }
        }
      }
      E[n] = est > -INFINITY ? (float)(ref + est) : -INFINITY;
      D[n] = est > -INFINITY ? (float)est_u : -1.0f;
      double best = nr.best, best_d = nr.best_u * g.step_m;
      if (in_map) {
        ptrdiff_t idx = (ptrdiff_t)mv * g.sm + (ptrdiff_t)n * g.sn;
        float v;
        if (isnan(hs)) v = 0.0f;
        else if (!soft) v = best > 0 ? 0.0f : 1.0f;
        else if (!isnan(exact_tan)) {
          v = exact_tan >= tan_hi ? 0.0f : exact_tan <= tan_lo ? 1.0f
            : (float)sweep_disk_fraction(el_deg - db_deg(atan(exact_tan)), r_deg);
        }
        else if (!(best > -INFINITY) || !(best_d > 0)) v = 1.0f;
        else {
          double alpha = db_deg(atan(tan_el + best / best_d));
          v = (float)sweep_disk_fraction(el_deg - alpha, r_deg);
        }
        visibility[idx] = v;
      }
    }
    sweep_sync_publish(&sync, me, k);
  }
  }
  sweep_sync_free(&sync);
  free(ring);
  return DAYBAKE_OK;
}

const trace_method_ops trace_sweep_ops = { "sweep", sweep_create, NULL, sweep_shadow, sweep_destroy, sweep_bytes, NULL };
