/* Tracer method "horizon": the horizon angle along the sun azimuth for every sample, from an
 * upper-convex-hull sweep along parallel lines (Stewart 1998; Timonen & Westerholm 2010), and a
 * per-day precompute of those angles for the azimuths the day's sun covers.
 *
 * Lines: in the line frame of sweep_geom.h, HORIZON_SUBLINES lines per cell across the minor axis
 * pass the map in the sun direction. A line's profile is its crossings of the major and minor grid
 * lines (exact points of the bilinear surface) plus the midpoint of a step inside one cell where
 * the patch's twist lifts it above its chord. Walking a line from the sun side, a point's horizon
 * is its tangent to the upper convex hull of the profile points at least HORIZON_NEAR_STEPS steps
 * ahead (amortised O(1)). A sample takes the distance-weighted far-field slope of the two
 * crossings of its major line beside it; its first HORIZON_NEAR_STEPS steps are exact (max of
 * (patch - h)/d per cell piece in closed form, including the patch's own slope, DESIGN.md).
 * Precompute (prepare): K azimuths, the fewest of the day's own that leave no gap wider than
 * horizon_tolerance_deg, or evenly spaced over the arc the day spans when fewer; 16-bit angles, a
 * frame interpolates between the two nearest; over HORIZON_PRECOMPUTE_CAP_BYTES a per-frame
 * horizon instead (horizon_plan.h). Accuracy and cost: README tables, `daybake bench`.
 * Edges: clamp and wrap start each line one map length beyond the sun-side edge. Curvature is
 * DAYBAKE_E_UNSUPPORTED (the drop depends on the viewer, which breaks the hull). Hull and near
 * field in double on float heights; same bytes whatever the thread count. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "trace/horizon_plan.h"
#include "trace/sweep_geom.h"

/* Steps next to the sample tested exactly; the hull holds only points at least this far ahead
 * (the lines' errors are largest next to the sample, where a line beside the ray sees other
 * terrain at a steep angle). Measured on the Mont Blanc DEM, see the file comment. */
#ifndef HORIZON_NEAR_STEPS
#define HORIZON_NEAR_STEPS 2
#endif
/* Lines per cell across the minor axis: a sample mixes two lines at most 1/HORIZON_SUBLINES
 * cell away from its own ray. */
#ifndef HORIZON_SUBLINES
#define HORIZON_SUBLINES 2
#endif

typedef struct horizon_state {
  horizon_plan plan;
  double *rel;      /* plan.count azimuths, degrees after plan.az_start_deg, increasing */
  uint16_t *angles; /* plan.count maps of W*H quantised horizon angles */
  char note[256];   /* daybake_tracer_note: the plan, or why there is none */
} horizon_state;

/* Horizon angle (degrees) <-> 16-bit code; code 0 = no horizon at all (-90 deg). */
static inline uint16_t horizon_quantise(double deg) {
  double q = (deg + 90.0) * (65535.0 / 180.0);
  if (!(q > 0)) return 0;
  if (q > 65535.0) return 65535;
  return (uint16_t)(q + 0.5);
}
static inline double horizon_dequantise(uint16_t q) { return (double)q * (180.0 / 65535.0) - 90.0; }

/* Exact horizon slope over the first `steps` steps of the ray of sample (m, n): max over u of
 * (patch(u) - ref) / (u L). On a piece, f(u) = c0 + c1 u + c2 u^2 and f/u is extremal at the ends
 * or at u = sqrt(c0/c2). */
static double horizon_near(const sweep_geom *g, int m, int n, double ref, int steps) {
  double best = -INFINITY;
  const double t = g->t;
  const int sa = g->sa;
  for (int s = 0; s < steps; s++) {
    double us[3];
    int nu = 0;
    us[nu++] = s;
    double p0 = n + t * s, p1 = n + t * (s + 1);
    if (t > 0) { double k = sweep_floor(p0) + 1.0; if (k < p1) us[nu++] = (k - n) / t; }
    else if (t < 0) { double k = -sweep_floor(-p0) - 1.0; if (k > p1) us[nu++] = (k - n) / t; }
    us[nu++] = s + 1;
    for (int q = 0; q + 1 < nu; q++) {
      double ua = us[q], ub = us[q + 1], mid = 0.5 * (ua + ub);
      int m0 = (int)sweep_floor(m + sa * mid), n0 = (int)sweep_floor(n + t * mid);
      double h00 = sweep_height(g, m0, n0), h10 = sweep_height(g, m0 + 1, n0);
      double h01, h11;
      if (t == 0) { h01 = h00; h11 = h10; }
      else { h01 = sweep_height(g, m0, n0 + 1); h11 = sweep_height(g, m0 + 1, n0 + 1); }
      if (isnan(h00) || isnan(h10) || isnan(h01) || isnan(h11)) return best / g->step_m; /* off the map or a hole */
      double a0 = (double)(m - m0), b0 = (double)(n - n0);
      double A = h10 - h00, B = h01 - h00, G = h00 - h10 - h01 + h11;
      double c0 = (h00 - ref) + A * a0 + B * b0 + G * a0 * b0;
      double c1 = A * sa + B * t + G * (a0 * t + b0 * sa);
      double c2 = G * sa * t;
      /* At the sample itself (u -> 0+, c0 = 0) f/u tends to c1, the patch's slope along the ray:
       * a patch rising faster than the ray right at the start shadows the sample (DESIGN.md). */
      if (ua == 0 && c1 > best) best = c1;
      /* The piece's start is the previous piece's end (the surface is continuous): only its end
       * and, where f/u = c0/u + c1 + c2 u is concave (c0 < 0, c2 < 0), its stationary point (with
       * c0 > 0 that is a minimum). Slopes per step here, per metre at the end. */
      double vb = (c0 + (c1 + c2 * ub) * ub) / ub;
      if (vb > best) best = vb;
      if (c0 < 0 && c2 < 0) {
        double u = sqrt(c0 / c2);
        if (u > ua && u < ub) {
          double v = c0 / u + c1 + c2 * u;
          if (v > best) best = v;
        }
      }
    }
  }
  return best / g->step_m;
}

/* Horizon slope (tan of the horizon angle; -INFINITY where nothing rises ahead) of every sample
 * for one azimuth, with `sub` lines per cell across the minor axis and the first `near` steps
 * tested exactly (the hull then holds only points at least `near` steps ahead). */
/* Tangent-point slots for either line frame (x- or y-major) of a width x height map. */
static size_t horizon_slots(int width, int height, int sub) {
  size_t w = (size_t)width, h = (size_t)height;
  size_t a = w * ((size_t)sub * (h - 1) + 2), b = h * ((size_t)sub * (w - 1) + 2);
  return a > b ? a : b;
}

static daybake_status horizon_map_lines(const daybake_heightmap *hm, daybake_edge edge, double azimuth_deg,
                                        int sub, int near, int threads, float *work, float *tan_out,
                                        daybake_error *err) {
  trace_sun sun;
  trace_sun_init(&sun, azimuth_deg, 10.0);
  sweep_geom g;
  sweep_geom_init(&g, hm, edge, sun.east, sun.south, 0.0, 0.0);
  /* A diagonal in cells gives t = 1 - 1e-16: snapped, so that the lines pass exactly through
   * the samples there instead of weighting a line one cell aside by 1e-13. */
  if (fabs(fabs(g.t) - 1.0) < 1e-12) g.t = g.t > 0 ? 1.0 : -1.0;
  /* Clamp and wrap: the lines start one map length beyond the sun-side edge (wrap: the
   * previous period), so terrain up to that far counts. */
  const int ext = edge == DAYBAKE_EDGE_OPEN ? 0 : g.nm;
  const int nm = g.nm, nn = g.nn;
  const double t = g.t, L = g.step_m;
  /* On an axis or a diagonal every sample lies on a line: sub-lines would carry weight 0. */
  if (t == 0 || fabs(t) == 1.0) sub = 1;
  const double St = (double)sub * t; /* line offsets (in 1/sub cells) per major step */
  const int sa = g.sa;
  const double inv_dp = t != 0 ? 1.0 / t : 0.0; /* 1 / (minor change per step) */
  /* Tangent point of each line crossing, stored per major line at slot c - floor(St*k): sample n
   * lies between slots sub*n and sub*n + 1. */
  const size_t ns = (size_t)sub * (size_t)(nn - 1) + 2;
  size_t slots = (size_t)nm * ns;
  float *th = work ? work : db_alloc(slots * 2, sizeof(float), err);
  if (!th) return DAYBAKE_E_NOMEM;
  /* Interleaved (height, distance) per slot: a line step writes one cache line, not two.
   * distance <= 0: no tangent point (height unset). */
  memset(th, 0, slots * 2 * sizeof(float));
  /* Lines c cover every crossing: minor positions (c - St*k)/sub must reach [0, nn-1] for some k. */
  double span = St * (double)(nm - 1);
  long c_lo = (long)sweep_floor(fmin(0.0, span)) - 1, c_hi = (long)ceil(fmax(0.0, span)) + (long)sub * (nn - 1) + 1;
  long nlines = c_hi - c_lo + 1;
  int fail = 0;
#pragma omp parallel num_threads(threads)
  {
    /* hull (x, y) pairs, newest last; the line's points not yet in the hull (x, y) */
    double *hx = malloc((size_t)(nm + ext) * 16 * sizeof(double));
    double *px = hx ? hx + 8 * (size_t)(nm + ext) : NULL;
    if (!hx) {
#pragma omp atomic write
      fail = 1;
    }
#pragma omp for schedule(dynamic, 16)
    for (long li = 0; li < nlines; li++) {
      if (!hx) continue;
      long c = c_lo + li;
      int top = -1, np = 0, ins = 0;
      double p_prev = NAN, y_prev = NAN; /* minor position and height at step k - 1 (NaN: off the map) */
      int k_begin = -ext, k_end = nm;
      if (edge == DAYBAKE_EDGE_OPEN && St != 0) {
        /* Only the steps where the line is over the map: St*k in [c - sub*(nn-1), c]. */
        double ka = ((double)c - (double)sub * (nn - 1)) / St, kb = (double)c / St;
        if (ka > kb) { double q = ka; ka = kb; kb = q; }
        if (ka > k_begin + 1) k_begin = (int)sweep_floor(ka) - 1;
        if (kb < k_end - 2) k_end = (int)ceil(kb) + 2;
        if (k_begin < 0) k_begin = 0;
      }
      for (int k = k_begin; k < k_end; k++) {
        double stk = St * (double)k;
        double p = ((double)c - stk) / (double)sub;
        int m = sa > 0 ? nm - 1 - k : k;
        double y = NAN;
        int on = !(edge == DAYBAKE_EDGE_OPEN && (p < 0 || p > (double)(nn - 1)));
        if (on) {
          int n0 = (int)sweep_floor(p);
          double w = p - n0;
          if (edge == DAYBAKE_EDGE_OPEN && n0 >= nn - 1) { n0 = nn - 1; y = sweep_height(&g, m, n0); }
          else {
            double y0 = sweep_height(&g, m, n0), y1 = w > 0 ? sweep_height(&g, m, n0 + 1) : y0;
            y = (1.0 - w) * y0 + w * y1;
          }
        }
        if (on && !isnan(p_prev) && t != 0) {
          /* Between steps k - 1 and k: where the line crosses a minor grid line the surface is
           * the linear mix of two samples along the major axis (an exact point of the profile).
           * Inside a cell the profile is a parabola (the patch's twist); on a step that stays in
           * one cell (always on a diagonal) it bulges most, by up to a quarter of the twist, and
           * where it rises above its chord its midpoint joins too. On split steps the pieces are
           * shorter and the bulge (quadratic in their length) is not worth its four reads. */
          int mp = sa > 0 ? m + 1 : m - 1;
          double lo = fmin(p_prev, p), hi = fmax(p_prev, p);
          double nc = -sweep_floor(-lo);
          if (nc == lo) nc += 1.0;
          double ab[3], yb[3];
          int nb = 0;
          ab[nb] = 0.0; yb[nb++] = y_prev;
          if (nc < hi) {
            double a = (p_prev - nc) * inv_dp;
            double y0 = sweep_height(&g, mp, (int)nc), y1 = sweep_height(&g, m, (int)nc);
            ab[nb] = a; yb[nb++] = (1.0 - a) * y0 + a * y1;
          }
          ab[nb] = 1.0; yb[nb++] = y;
          for (int q = 0; q + 1 < nb; q++) {
            if (nb == 2 && !isnan(yb[q]) && !isnan(yb[q + 1])) {
              double am = 0.5 * (ab[q] + ab[q + 1]);
              double pm = p_prev + (p - p_prev) * am;
              int nf = (int)sweep_floor(pm);
              double b = pm - nf;
              double z0 = (1.0 - am) * sweep_height(&g, mp, nf) + am * sweep_height(&g, m, nf);
              double z1 = (1.0 - am) * sweep_height(&g, mp, nf + 1) + am * sweep_height(&g, m, nf + 1);
              double zm = (1.0 - b) * z0 + b * z1;
              if (zm > 0.5 * (yb[q] + yb[q + 1])) {
                px[2 * np] = ((double)(k - 1) + am) * L; px[2 * np + 1] = zm; np++;
              }
            }
            if (q + 1 < nb - 1 && !isnan(yb[q + 1])) {
              px[2 * np] = ((double)(k - 1) + ab[q + 1]) * L; px[2 * np + 1] = yb[q + 1]; np++;
            }
          }
        }
        p_prev = on ? p : NAN;
        y_prev = y;
        if (!on || isnan(y)) continue; /* off the map; a hole casts nothing, the terrain beyond it still does */
        double x = (double)k * L;
        /* Points at least `near` steps ahead join the hull (upper hull: pop what they hide). */
        double xlim = (double)(k - near) * L;
        while (ins < np && px[2 * ins] <= xlim) {
          double xi = px[2 * ins], yi = px[2 * ins + 1];
          /* Pop the top while the one below it is seen at least as high from the new point
           * (slopes compared cross-multiplied: both distances are positive). */
          while (top >= 1) {
            double a1 = (hx[2 * top + 1] - yi) * (xi - hx[2 * top - 2]);
            double a0 = (hx[2 * top - 1] - yi) * (xi - hx[2 * top]);
            if (a0 >= a1) top--; else break;
          }
          top++;
          hx[2 * top] = xi; hx[2 * top + 1] = yi;
          ins++;
        }
        long slot = c - (long)sweep_floor(stk);
        if (k >= 0 && slot >= 0 && (size_t)slot < ns) {
          /* Tangent from (x, y) to the hull: the first vertex not beaten by the next one
           * (the slopes along an upper hull seen from beyond its end rise, then fall). */
          size_t idx = (size_t)m * ns + (size_t)slot;
          if (top >= 0) {
            /* From the newest vertex down while the one below is seen at least as high: the
             * tangent is mostly within a few vertices of the top. */
            int lo = top;
            while (lo >= 1) {
              double f1 = (hx[2 * lo + 1] - y) * (x - hx[2 * lo - 2]);
              double f0 = (hx[2 * lo - 1] - y) * (x - hx[2 * lo]);
              if (f0 >= f1) lo--; else break;
            }
            th[2 * idx] = (float)hx[2 * lo + 1]; th[2 * idx + 1] = (float)(x - hx[2 * lo]);
          } else {
            th[2 * idx + 1] = -1.0f; /* on the map, nothing ahead beyond the exact near field */
          }
        }
        px[2 * np] = x; px[2 * np + 1] = y;
        np++;
      }
    }
    free(hx);
  }
  if (fail) { if (!work) free(th); return db_fail(err, DAYBAKE_E_NOMEM, "horizon: cannot allocate the hull stacks"); }
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int m = 0; m < nm; m++) {
    int k = sa > 0 ? nm - 1 - m : m;
    double sk = St * (double)k;
    double w = sk - sweep_floor(sk); /* sample n lies at crossing slot sub*n plus w */
    const float *rt = th + 2 * (size_t)m * ns;
    for (int n = 0; n < nn; n++) {
      ptrdiff_t idx = (ptrdiff_t)m * g.sm + (ptrdiff_t)n * g.sn;
      double h = hm->h[idx];
      if (isnan(h)) { tan_out[idx] = -INFINITY; continue; }
      /* Crossings at sub*n - w (weight 1 - w) and sub*n + 1 - w (weight w), in 1/sub cells. */
      /* Where one of the two lines has nothing ahead (it leaves an open map, or only holes),
       * the nearer line decides: renormalising onto the other would hand a sample whose own
       * ray leaves the map the horizon of a line up to a cell beside it. */
      double acc = 0, wsum = 0, wmiss = 0;
      double wt[2] = { 1.0 - w, w };
      for (int q = 0; q < 2; q++) {
        if (!(wt[q] > 0)) continue;
        float hh = rt[2 * ((size_t)sub * n + q)], dd = rt[2 * ((size_t)sub * n + q) + 1];
        if (!(dd > 0) || isnan(hh)) { wmiss += wt[q]; continue; }
        acc += wt[q] * ((double)hh - h) / (double)dd;
        wsum += wt[q];
      }
      double far = wsum > 0 && wmiss <= 0.5 ? acc / wsum : -INFINITY;
      double nr = horizon_near(&g, m, n, h, near);
      tan_out[idx] = (float)(nr > far ? nr : far);
    }
  }
  if (!work) free(th);
  return DAYBAKE_OK;
}

daybake_status horizon_map(const daybake_heightmap *hm, daybake_edge edge, double azimuth_deg, int threads,
                           float *tan_out, daybake_error *err) {
  return horizon_map_lines(hm, edge, azimuth_deg, HORIZON_SUBLINES, HORIZON_NEAR_STEPS, threads, NULL, tan_out, err);
}

static daybake_status horizon_check(const daybake_trace_options *opt, daybake_error *err) {
  if (opt->earth_radius_eff_m > 0)
    return db_fail(err, DAYBAKE_E_UNSUPPORTED, "method horizon does not model Earth curvature (earth_radius_eff_m %g)", opt->earth_radius_eff_m);
  return DAYBAKE_OK;
}

static daybake_status horizon_create(const daybake_heightmap *hm, const daybake_trace_options *opt, void **state,
                                     daybake_error *err) {
  daybake_status s = horizon_check(opt, err);
  if (s != DAYBAKE_OK) return s;
  horizon_state *st = db_calloc(1, sizeof *st, err);
  if (!st) return DAYBAKE_E_NOMEM;
  *state = st;
  return DAYBAKE_OK;
}

static void horizon_destroy(void *state) {
  horizon_state *st = state;
  if (!st) return;
  free(st->angles);
  free(st->rel);
  free(st);
}

static int horizon_cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* The distinct azimuths of the list, as degrees after `start` in [0, 360), increasing: *out
 * (malloc'd, count entries at most). Returns how many, -1 when out of memory. */
static int horizon_own_rel(const double *azimuths_deg, int count, double start, double **out) {
  double *r = malloc((size_t)count * sizeof *r);
  if (!r) return -1;
  for (int i = 0; i < count; i++) r[i] = db_wrap360(azimuths_deg[i] - start);
  qsort(r, (size_t)count, sizeof *r, horizon_cmp);
  int q = 0;
  for (int i = 0; i < count; i++)
    if (q == 0 || r[i] - r[q - 1] > 1e-9) r[q++] = r[i];
  *out = r;
  return q;
}

/* The fewest of the own azimuths rel[0..n-1] (increasing) that keep every gap <= tolerance where
 * a frame lies in it: greedily the farthest one within the tolerance, or the next one when none
 * is (no frame lies in a wider gap between neighbours, so nothing is interpolated across it).
 * The first and the last are always kept. Writes them to out (may be NULL); returns how many. */
static int horizon_pick_own(const double *rel, int n, double tolerance_deg, double *out) {
  if (n <= 0) return 0;
  int k = 0, i = 0;
  if (out) out[k] = rel[0];
  k++;
  while (i < n - 1) {
    int j = i + 1;
    while (j + 1 < n && rel[j + 1] - rel[i] <= tolerance_deg + 1e-9) j++;
    if (out) out[k] = rel[j];
    k++;
    i = j;
  }
  return k;
}

void horizon_plan_make(const double *azimuths_deg, int count, double tolerance_deg, int width, int height,
                       horizon_plan *plan) {
  memset(plan, 0, sizeof *plan);
  if (count <= 0) { snprintf(plan->reason, sizeof plan->reason, "no azimuths given"); return; }
  double *a = malloc((size_t)count * sizeof *a);
  if (!a) { snprintf(plan->reason, sizeof plan->reason, "out of memory planning"); return; }
  for (int i = 0; i < count; i++) a[i] = db_wrap360(azimuths_deg[i]);
  qsort(a, (size_t)count, sizeof *a, horizon_cmp);
  /* Smallest arc holding all azimuths: the complement of the largest gap between neighbours. */
  double gap = a[0] + 360.0 - a[count - 1];
  double start = a[0];
  for (int i = 1; i < count; i++)
    if (a[i] - a[i - 1] > gap) { gap = a[i] - a[i - 1]; start = a[i]; }
  free(a);
  plan->az_start_deg = start;
  plan->span_deg = 360.0 - gap;
  if (plan->span_deg < 1e-9) plan->span_deg = 0;
  /* Evenly spaced: ceil(span / tolerance) + 1 (in double: a tiny tolerance overflows an int). */
  double k_even = plan->span_deg > 0 ? ceil(plan->span_deg / tolerance_deg - 1e-9) + 1 : 1;
  double *rel = NULL;
  int distinct = horizon_own_rel(azimuths_deg, count, start, &rel);
  if (distinct < 0) { snprintf(plan->reason, sizeof plan->reason, "out of memory planning"); return; }
  int k_own = horizon_pick_own(rel, distinct, tolerance_deg, NULL);
  free(rel);
  int k;
  if ((double)k_own <= k_even) { k = k_own; plan->own_azimuths = 1; }
  else k = (int)k_even;
  plan->step_deg = k > 1 ? plan->span_deg / (k - 1) : 0; /* mean spacing when own_azimuths */
  plan->bytes = (size_t)k * (size_t)width * (size_t)height * sizeof(uint16_t);
  plan->count = k;
  if (plan->bytes > HORIZON_PRECOMPUTE_CAP_BYTES) {
    snprintf(plan->reason, sizeof plan->reason,
             "%d azimuths x %d x %d x 2 bytes = %.0f MiB exceeds the %.0f MiB cap: horizons per frame",
             k, width, height, plan->bytes / 1048576.0, HORIZON_PRECOMPUTE_CAP_BYTES / 1048576.0);
    plan->count = 0;
  }
}

static daybake_status horizon_prepare(void *state, const daybake_heightmap *hm, const daybake_trace_options *opt,
                                      const double *azimuths_deg, int count, daybake_error *err) {
  horizon_state *st = state;
  free(st->angles);
  st->angles = NULL;
  horizon_plan_make(azimuths_deg, count, opt->horizon_tolerance_deg, hm->width, hm->height, &st->plan);
  st->note[0] = 0;
  if (st->plan.count == 0) { /* per-frame fallback; plan.reason says why */
    snprintf(st->note, sizeof st->note, "horizon: per-frame horizons (%s)", st->plan.reason);
    return DAYBAKE_OK;
  }
  size_t npix = (size_t)hm->width * (size_t)hm->height;
  free(st->rel);
  st->rel = db_alloc((size_t)st->plan.count, sizeof(double), err);
  if (!st->rel) { st->plan.count = 0; return DAYBAKE_E_NOMEM; }
  if (st->plan.own_azimuths) {
    double *r = NULL;
    int n = horizon_own_rel(azimuths_deg, count, st->plan.az_start_deg, &r);
    if (n < 0) { st->plan.count = 0; return db_fail(err, DAYBAKE_E_NOMEM, "horizon: out of memory planning %d azimuths", count); }
    st->plan.count = horizon_pick_own(r, n, opt->horizon_tolerance_deg, st->rel);
    free(r);
  } else {
    for (int q = 0; q < st->plan.count; q++) st->rel[q] = q * st->plan.step_deg;
  }
  st->angles = db_alloc(st->plan.bytes, 1, err);
  float *tan_map = db_alloc(npix, sizeof(float), err);
  /* One workspace for all K sweeps (a fresh one per sweep costs its page faults K times). */
  float *work = db_alloc(2 * horizon_slots(hm->width, hm->height, HORIZON_SUBLINES), sizeof(float), err);
  if (!st->angles || !tan_map || !work) {
    free(work); free(tan_map); free(st->angles); st->angles = NULL; st->plan.count = 0;
    return DAYBAKE_E_NOMEM;
  }
  for (int q = 0; q < st->plan.count; q++) {
    daybake_status s = horizon_map_lines(hm, opt->edge, db_wrap360(st->plan.az_start_deg + st->rel[q]), HORIZON_SUBLINES,
                                         HORIZON_NEAR_STEPS, trace_threads(opt), work, tan_map, err);
    if (s != DAYBAKE_OK) { free(work); free(tan_map); free(st->angles); st->angles = NULL; st->plan.count = 0; return s; }
    uint16_t *dst = st->angles + (size_t)q * npix;
#pragma omp parallel for schedule(static) num_threads(trace_threads(opt))
    for (long k = 0; k < (long)npix; k++) dst[k] = horizon_quantise(db_deg(atan((double)tan_map[k])));
  }
  free(work);
  free(tan_map);
  snprintf(st->note, sizeof st->note, "horizon: %d directions precomputed over %.1f deg of azimuth (%s, %.0f MiB)",
           st->plan.count, st->plan.span_deg, st->plan.own_azimuths ? "the day's own azimuths" : "evenly spaced",
           (double)st->plan.count * (double)npix * 2.0 / 1048576.0);
  return DAYBAKE_OK;
}

static const char *horizon_note(const void *state) { return ((const horizon_state *)state)->note; }

static float horizon_visibility(double alpha_deg, double el_deg, int soft, double r_deg) {
  if (!soft) return el_deg > alpha_deg ? 1.0f : 0.0f;
  return (float)sweep_disk_fraction(el_deg - alpha_deg, r_deg);
}

static daybake_status horizon_shadow(void *state, const daybake_heightmap *hm, const daybake_trace_options *opt,
                                     const trace_sun *sun, float *visibility, daybake_error *err) {
  horizon_state *st = state;
  size_t npix = (size_t)hm->width * (size_t)hm->height;
  const double el = sun->elevation_deg, r = opt->sun_radius_deg;
  const int soft = opt->soft;
  if (!isfinite(sun->tan_el)) {
    trace_visibility_all_lit(hm, visibility);
    return DAYBAKE_OK;
  }
  if (st && st->angles && st->plan.count > 0) {
    double rel = db_wrap360(sun->azimuth_deg - st->plan.az_start_deg);
    double eps = 1e-9;
    if (rel <= st->plan.span_deg + eps) {
      /* The two precomputed azimuths around the sun's (binary search; evenly spaced or not). */
      int lo = 0, hi = st->plan.count - 1;
      while (hi - lo > 1) { int mid = (lo + hi) / 2; if (st->rel[mid] <= rel) lo = mid; else hi = mid; }
      int q0 = lo;
      double gap = st->plan.count > 1 ? st->rel[hi] - st->rel[lo] : 0;
      double w = gap > 0 ? (rel - st->rel[lo]) / gap : 0;
      if (w < 0) w = 0;
      if (w > 1) w = 1;
      if (st->plan.count > 1 && hi == lo) hi = lo + 1;
      const uint16_t *a0 = st->angles + (size_t)q0 * npix;
      const uint16_t *a1 = st->plan.count > 1 ? st->angles + (size_t)hi * npix : a0;
#pragma omp parallel for schedule(static) num_threads(trace_threads(opt))
      for (long k = 0; k < (long)npix; k++) {
        if (isnan(hm->h[k])) { visibility[k] = 0.0f; continue; }
        double al = (1.0 - w) * horizon_dequantise(a0[k]) + w * horizon_dequantise(a1[k]);
        visibility[k] = horizon_visibility(al, el, soft, r);
      }
      return DAYBAKE_OK;
    }
  }
  float *tan_map = db_alloc(npix, sizeof(float), err);
  if (!tan_map) return DAYBAKE_E_NOMEM;
  daybake_status s = horizon_map(hm, opt->edge, sun->azimuth_deg, trace_threads(opt), tan_map, err);
  if (s != DAYBAKE_OK) { free(tan_map); return s; }
#pragma omp parallel for schedule(static) num_threads(trace_threads(opt))
  for (long k = 0; k < (long)npix; k++) {
    if (isnan(hm->h[k])) { visibility[k] = 0.0f; continue; }
    if (!soft) { visibility[k] = (double)tan_map[k] < sun->tan_el ? 1.0f : 0.0f; continue; }
    visibility[k] = horizon_visibility(db_deg(atan((double)tan_map[k])), el, soft, r);
  }
  free(tan_map);
  return DAYBAKE_OK;
}

static size_t horizon_bytes(int width, int height, const daybake_trace_options *opt) {
  /* Per frame: a tangent point (2 floats) per line crossing, HORIZON_SUBLINES crossings per
   * sample, plus the slope map (1 float) and per thread the hull and the line's points (16
   * doubles per step); the day's precompute adds 2 bytes per sample per azimuth
   * (see horizon_plan_make). */
  (void)opt;
  size_t n = (size_t)width * (size_t)height;
  return 2 * horizon_slots(width, height, HORIZON_SUBLINES) * sizeof(float) + n * sizeof(float) +
         (size_t)(width > height ? width : height) * 16 * sizeof(double) * 2;
}

const trace_method_ops trace_horizon_ops = { "horizon", horizon_create, horizon_prepare, horizon_shadow,
                                             horizon_destroy, horizon_bytes, horizon_note };

void daybake_horizon_plan_make(const double *azimuths_deg, int count, double tolerance_deg, int width, int height,
                               daybake_horizon_plan *out) {
  horizon_plan p;
  horizon_plan_make(azimuths_deg, count, tolerance_deg, width, height, &p);
  memset(out, 0, sizeof *out);
  out->directions = p.count;
  out->own_azimuths = p.own_azimuths;
  out->span_deg = p.span_deg;
  out->step_deg = p.step_deg;
  out->bytes = p.bytes;
  snprintf(out->reason, sizeof out->reason, "%s", p.reason);
}
