/* Tracer method "sweepfast": a lean one-step sweep (exact first cell, interpolated far field,
 * exact walks where that is marginal) in float, 16, 8 or 4 samples at a time (AVX-512, AVX2 or
 * SSE2, the widest the CPU has and daybake_trace_options.max_isa allows: the same bytes on all
 * three): the default method.
 *
 * The grid is seen as lines across the major axis (sweep_geom.h), processed from the sun side.
 * Each sample p keeps its shadow height H(p) = sup_{d>0} surface(d) - d tan(el) - d^2/2R along its
 * ray (the height p would need to see the sun) and the distance D (steps) where it is reached:
 *   near: the first step of the ray lies inside ONE cell (a sample sits on integer indices and
 *         |t| <= 1), where patch minus ray is a quadratic in u: its maximum is at u = 1 or the
 *         vertex, exactly (this is where a one-step sweep errs most);
 *   far:  H of the ray's point one step toward the sun, interpolated (Catmull-Rom, 4 samples;
 *         linear next to "no surface") from the previous line (the weights are the same for every
 *         sample of a frame), minus the rise of one step and the curvature drop (1 + 2D) L^2/2R.
 * p is in shadow when the near quadratic is positive or far > h(p). Only the far term is not
 * exact (H is not linear across rays, and interpolating it every step blurs it: 1.5% of samples
 * differ with linear weights, 0.8% with the Catmull-Rom weights used here); so where the far
 * estimate decides and lies within its own uncertainty of h(p) (a band of SF_TAU_SPREAD times the
 * two neighbours' disagreement, where their maxima are not in their first cell, plus SF_TAU_BEND
 * times the cubic and linear interpolations' disagreement, plus SF_TAU_METRES; narrower on a map
 * that is smooth within a cell, wider again in its regions much rougher than the map,
 * sf_band_scale), the sample's ray
 * is walked exactly (surface.c, block-maximum pyramid) and H is bounded by the answer; no walk is
 * needed where the far point lies on a sample (axes, diagonals), and soft shadows skip the walks.
 * Accuracy, walk rates and cost: README tables, `daybake bench`.
 * Layout: lines must be contiguous to vectorise, so an x-major frame reads a transposed copy of
 * the heights kept by the tracer (4 bytes per sample) and keeps its last SF_TILE columns in a ring
 * that is written out in transposed 4 x 4 blocks; y-major frames write their rows in place.
 * Parallel: threads own chunks of each line and wait only for their neighbours (sweep_sync.h:
 * a short spin, then asleep), which read only a few samples at each end of a chunk: a line is
 * handed over once those are final, before the chunk's other walks (sf_chunk_line). A thread
 * that has slept over a millisecond in all takes the rest of the frame over alone, so that other
 * work on the machine costs one hand-over, not one per line.
 * Every sample depends only on the previous line, so the bytes do not depend on the threads.
 * Edges: clamp and wrap start the sweep beyond the sun-side edge (as sweep.c does) and map minor
 * indices through the edge mode, which is exact for both (beyond a clamped minor edge every ray
 * sees the edge line's surface). Holes: a cell with a NaN corner has no surface; H propagates
 * across it. Soft: the horizon slope is the larger of the first cell's exact maximum slope and
 * the slope to the far maximum, tan(el) + (H - h)/(D L), exact at the shadow edge. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#ifdef __SSE2__
#include <immintrin.h>
#endif

#include "trace/surface.h"
#include "trace/sweep_geom.h"
#include "trace/sweep_sync.h"

/* "No surface on this ray": finite, so that 0 * SF_NONE stays a number in the interpolation. */
#define SF_NONE (-1e30f)
/* Values below this are SF_NONE after interpolation and subtraction. */
#define SF_NONE_BELOW (-1e29f)
/* Columns of an x-major frame kept before they are written out row by row (a multiple of 4). */
#define SF_TILE 16
/* Roughness (sf_band_scale) at and above which the marginal band is the full one (SF_TAU_*). */
#define SF_ROUGH_REF 0.3
/* Regions of the map's band (sf_band_scale): their side in samples; how much rougher than the
 * map's a region's r must be to widen its own band; the weight of the map's r in a region's r,
 * in samples at the map's mean slope per sample of the region. */
#define SF_BAND_BLOCK 64
#define SF_BAND_ROUGHER 2.0
#define SF_BAND_PRIOR 0.25

typedef struct sf_state {
  float *ht;      /* transposed heights: ht[i * H + j] = h[j * W + i] (x-major frames) */
  float *nanline; /* max(W, H) NaNs: the line beyond an open map's sun-side edge */
  surf_blockmax bm; /* block maxima for the exact walks of marginal samples */
  double band_scale; /* sf_band_scale: the marginal band's spread, bend and metres terms scale by it */
  /* per SF_BAND_BLOCK^2 region (bw x bh, row-major) the scale its band's terms are multiplied by:
   * band_scale, or more where the region or a neighbour is much rougher than the map (see
   * sf_band_scale); NULL where no region is (a map uniformly smooth or rough: one band). */
  float *region_scale;
  int bw, bh;
} sf_state;

static size_t sf_bytes(int width, int height, const daybake_trace_options *opt) {
  (void)opt;
  size_t n = (size_t)(width > height ? width : height);
  /* transposed heights, block maxima, the NaN line; per frame 11 padded lines (ring of (H, D),
   * accumulators, result), the marginal list and the column ring of x-major frames */
  /* per region of the band: its scale twice (before and after its neighbours'), its sums while
   * they are made, a flag per frame */
  const size_t regions = ((size_t)width / SF_BAND_BLOCK + 1) * ((size_t)height / SF_BAND_BLOCK + 1);
  return (size_t)width * (size_t)height * sizeof(float) + surf_blockmax_bytes(width, height) + n * sizeof(float) +
         (11 * (n + 10) + SF_TILE * n) * sizeof(float) /* lines padded by K + 4 = 5 a side */ +
         n * sizeof(int) + regions * (2 * sizeof(float) + 3 * sizeof(double) + 1);
}

/* The marginal band's scale for this map: r = (mean |second difference|) / (mean |first
 * difference|) of the heights (central, both axes, where the neighbours are finite) says how much
 * the terrain bends within a cell; the scale is (r / SF_ROUGH_REF)^2, at most 1. A DEM at its
 * native resolution has relief at the cell scale (r about 0.5-0.7: the full band, as the band was
 * sized on such maps); one resampled several times finer is smooth within a cell (r about 0.1).
 * There the shadow heights of neighbouring rays are smooth between the rays too, so the far
 * estimate errs far less than the band's terms assume, and fewer samples lie near a shadow edge
 * per sample of the map, so the same disagreement bound allows a narrower band. Only ever
 * narrower than the full band: a map rough at the cell scale keeps it.
 * One figure for a map smooth in one part and rough in another gave the rough part the smooth
 * part's band: a generated map upsampled 4 x to 2049^2 with rough relief over a tenth of it (the
 * map's r 0.17, its band 0.32 of the full one) disagreed on 0.200% of the rough part's sun-facing
 * samples at 290 / 20 degrees, against 0.063% with the full band. So each SF_BAND_BLOCK^2 region
 * much rougher than the map (st->region_scale) gets its own band, and its neighbours get it too.
 * Rows are summed separately and added in order (a region's rows by one thread), so that no value
 * depends on the thread count. */
static double sf_scale_of(double r) {
  const double q = r / SF_ROUGH_REF;
  return q < 1.0 ? q * q : 1.0;
}

static double sf_band_scale(const daybake_heightmap *hm, int threads, sf_state *st) {
  const long W = hm->width, H = hm->height;
  if (W < 3 || H < 3) return 1.0;
  const long B = SF_BAND_BLOCK, bw = (W + B - 1) / B, bh = (H + B - 1) / B;
  double *rs = malloc((size_t)H * 2 * sizeof(double));
  double *rb = calloc((size_t)(bw * bh) * 3, sizeof(double)); /* per region: its two sums, its samples */
  if (!rs || !rb) { free(rs); free(rb); return 1.0; } /* the band as at native resolution: only slower */
  /* One thread per row of regions, so that each region's sums, too, are added in row order. */
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long by = 0; by < bh; by++)
    for (long j = by * B > 1 ? by * B : 1; j < (by + 1) * B && j < H - 1; j++) {
      double a = 0, b = 0;
      const float *r = hm->h + (size_t)j * (size_t)W;
      for (long bx = 0; bx < bw; bx++) {
        double ra = 0, rf = 0, rn = 0;
        for (long i = bx * B > 1 ? bx * B : 1; i < (bx + 1) * B && i < W - 1; i++) {
          const double c = r[i], xm = r[i - 1], xp = r[i + 1], ym = r[i - W], yp = r[i + W];
          const double s = fabs(xp - 2.0 * c + xm) + fabs(yp - 2.0 * c + ym), f = 0.5 * (fabs(xp - xm) + fabs(yp - ym));
          if (s == s && f == f) { a += s; b += f; ra += s; rf += f; rn += 1.0; }
        }
        double *q = rb + 3 * (by * bw + bx);
        q[0] += ra;
        q[1] += rf;
        q[2] += rn;
      }
      rs[2 * j] = a;
      rs[2 * j + 1] = b;
    }
  double a = 0, b = 0, n = 0;
  for (long j = 1; j < H - 1; j++) { a += rs[2 * j]; b += rs[2 * j + 1]; }
  for (long q = 0; q < bw * bh; q++) n += rb[3 * q + 2];
  free(rs);
  if (!(b > 0)) { free(rb); return 1.0; }
  const double rg = a / b, g = sf_scale_of(rg);
  /* A region's r is pulled toward the map's by a prior of SF_BAND_PRIOR of its samples at the
   * map's mean first difference, so that a nearly flat region (whose centimetres of slope are
   * mostly the rounding of the stored heights: r up to 1) says little. It widens its band only
   * where that r exceeds SF_BAND_ROUGHER times the map's: the regions of a map rough or smooth
   * throughout vary less (no region does on both DEMs resampled to 1024-4096^2 nor on generated
   * maps of 512-2048^2: those keep their one band and their bytes). */
  float *rsc = malloc((size_t)(bw * bh) * sizeof(float));
  int any = 0;
  const double fm = b / n;
  for (long q = 0; rsc && q < bw * bh; q++) {
    const double *v = rb + 3 * q, prior = SF_BAND_PRIOR * v[2] * fm;
    const double rq = (v[0] + rg * prior) / (v[1] + prior);
    rsc[q] = (float)(v[1] > 0 && rq > SF_BAND_ROUGHER * rg ? sf_scale_of(rq) : g);
    if (rsc[q] != (float)g) any = 1;
  }
  /* A sample's ray, and the casters that shape the shadow heights interpolated for it, run on
   * into the next region: each region takes the widest band of itself and its eight neighbours
   * (without them the rough part's edge regions, half smooth, kept the narrow band: 0.12% of the
   * rough part against 0.04% at 1017^2). Out of memory: the regions' own bands. */
  float *dil = any ? malloc((size_t)(bw * bh) * sizeof(float)) : NULL;
  if (dil) {
    for (long y = 0; y < bh; y++)
      for (long x = 0; x < bw; x++) {
        float m = rsc[y * bw + x];
        for (long yy = y > 0 ? y - 1 : 0; yy <= y + 1 && yy < bh; yy++)
          for (long xx = x > 0 ? x - 1 : 0; xx <= x + 1 && xx < bw; xx++)
            if (rsc[yy * bw + xx] > m) m = rsc[yy * bw + xx];
        dil[y * bw + x] = m;
      }
    free(rsc);
    rsc = dil;
  }
  free(rb);
  if (any) { st->region_scale = rsc; st->bw = (int)bw; st->bh = (int)bh; }
  else free(rsc); /* out of memory too: the map's one band, as before */
  return g;
}

static daybake_status sf_create(const daybake_heightmap *hm, const daybake_trace_options *opt, void **state,
                                daybake_error *err) {
  (void)opt;
  const size_t W = (size_t)hm->width, H = (size_t)hm->height;
  sf_state *st = db_calloc(1, sizeof *st, err);
  if (!st) return DAYBAKE_E_NOMEM;
  st->ht = db_alloc(W * H, sizeof(float), err);
  st->nanline = db_alloc(W > H ? W : H, sizeof(float), err);
  if (!st->ht || !st->nanline) {
    free(st->ht); free(st->nanline); free(st);
    return DAYBAKE_E_NOMEM;
  }
  for (size_t k = 0; k < (W > H ? W : H); k++) st->nanline[k] = NAN;
  daybake_status bs = surf_blockmax_build(&st->bm, hm, opt->edge, err);
  if (bs != DAYBAKE_OK) { free(st->ht); free(st->nanline); free(st); return bs; }
  /* 32 x 32 tiles keep both sides of the transpose in cache. */
#pragma omp parallel for schedule(static) num_threads(trace_threads(opt))
  for (long jb = 0; jb < (long)H; jb += 32)
    for (size_t ib = 0; ib < W; ib += 32)
      for (size_t j = (size_t)jb; j < H && j < (size_t)jb + 32; j++)
        for (size_t i = ib; i < W && i < ib + 32; i++) st->ht[i * H + j] = hm->h[j * W + i];
  st->band_scale = sf_band_scale(hm, trace_threads(opt), st);
  *state = st;
  return DAYBAKE_OK;
}

static void sf_destroy(void *state) {
  sf_state *st = state;
  if (!st) return;
  free(st->ht);
  free(st->nanline);
  free(st->region_scale);
  surf_blockmax_free(&st->bm);
  free(st);
}

/* Exact near field, in major steps, and the largest number of cell pieces it crosses. */
/* One step: the first step of a ray lies in one cell; longer exact near fields (2, 4 steps) cut
 * the disagreement only as 1/sqrt(K) (0.8, 0.5, 0.36% before the checks below) at K times the
 * cost, so the checks of marginal samples do that job instead. */
#define SF_NEAR_STEPS 1
/* Marginal band of the far estimate (see sf_finish): SF_TAU_SPREAD * |H1 - H0| where either
 * neighbour's maximum lies beyond its own first cell, plus SF_TAU_BEND * |cubic - linear| (how far
 * H bends between the rays: where neighbouring rays see different casters the two interpolations
 * part, where H is merely steep across rays they agree), plus SF_TAU_METRES per 4356 m of relief,
 * all three times the map's (or its region's) sf_band_scale (1 on the native DEMs these figures were
 * measured on).
 * Measured worst disagreement on the real DEMs (Mont Blanc / Jacksboro) and walks per frame at
 * 4096^2, 290 deg, 10 deg: (2, 0, 1): 0.097 / 0.172%, 241k walks; (1, 2, 0.5): 0.114 / 0.130%,
 * 186k; (1, 3, 0.5): 0.099 / 0.108%, 199k; (0.75, 2.5, 0.5): 0.128 / 0.158%, 173k. */
#define SF_TAU_SPREAD 1.0
#define SF_TAU_BEND 3.0
#define SF_TAU_METRES 0.5
#define SF_D_FAR 1.0f
#define SF_MAX_PIECES (2 * SF_NEAR_STEPS)

/* One piece of the first SF_NEAR_STEPS steps of every ray of a frame: the same for every sample
 * (a sample sits on integer indices), so its bounds and cell offsets are frame constants. */
typedef struct sf_piece {
  float ua, ub;  /* steps along the ray */
  int s, j;      /* cell: major offset s (steps), minor offset j (cells toward the ray's side) */
} sf_piece;

typedef struct sf_frame {
  int K;               /* near steps */
  int np;              /* pieces */
  sf_piece p[SF_MAX_PIECES];
  int st;              /* minor side of the ray: +1, -1, 0 (along a grid line) */
  float tt;            /* |t| */
  int o;               /* far samples at n + o - 1 .. n + o + 2 on the line K steps back */
  float cm1, c0, c1, c2, w; /* cubic (Catmull-Rom) and linear weights of the far interpolation */
  float rise, curv;    /* per step, per step^2 */
  float far_rise, far_curv_a, far_curv_b; /* K rise; drop K^2 curv + 2 K curv D */
  float inv_l, tan_el;
  float tau_a, tau_b, tau_c; /* marginal band: tau_a |H1 - H0| + tau_c |cubic - linear| + tau_b metres */
  float d_far;
} sf_frame;

static void sf_frame_init(sf_frame *f, const sweep_geom *g, double tan_el, int K) {
  const double t = g->t, tt = fabs(t);
  f->K = K;
  f->st = t > 0 ? 1 : (t < 0 ? -1 : 0);
  f->tt = (float)tt;
  f->np = 0;
  for (int s = 0; s < K; s++) {
    double us[4];
    int nu = 0;
    us[nu++] = s;
    if (tt > 0) {
      for (double jb = sweep_floor(tt * s) + 1.0; jb < tt * (s + 1); jb += 1.0) us[nu++] = jb / tt;
    }
    us[nu++] = s + 1;
    for (int q = 0; q + 1 < nu; q++) {
      if (!(us[q + 1] > us[q])) continue;
      double mid = 0.5 * (us[q] + us[q + 1]);
      sf_piece *pc = &f->p[f->np++];
      pc->ua = (float)us[q];
      pc->ub = (float)us[q + 1];
      pc->s = s;
      pc->j = tt > 0 ? (int)sweep_floor(tt * mid) : 0;
    }
  }
  double tk = t * K, tf = sweep_floor(tk), w = tk - tf;
  f->o = (int)tf;
  f->w = (float)w;
  f->cm1 = (float)((-w * w * w + 2 * w * w - w) / 2); f->c0 = (float)((3 * w * w * w - 5 * w * w + 2) / 2);
  f->c1 = (float)((-3 * w * w * w + 4 * w * w + w) / 2); f->c2 = (float)((w * w * w - w * w) / 2);
  f->rise = (float)g->rise;
  f->curv = (float)g->curv;
  f->far_rise = (float)(g->rise * K);
  f->far_curv_a = (float)(g->curv * K * K);
  f->far_curv_b = (float)(g->curv * 2.0 * K);
  f->inv_l = (float)(1.0 / g->step_m);
  f->tan_el = (float)tan_el;
}

/* Max of patch - ray (relative to z0) on one piece: c0 + c1 u + c2 u^2 at ub, at ua (> 0) and at
 * the vertex. Returns the value, NONE for a piece without surface; *u where. Branch-free. */
static inline float sf_piece_max(const sf_frame *f, const sf_piece *pc, float z0, float h00, float h10,
                                 float h01, float h11, float *u, float *slope) {
  const int ok = (h00 == h00) & (h10 == h10) & (h01 == h01) & (h11 == h11);
  const float A = h10 - h00, B = h01 - h00, G = h00 - h10 - h01 + h11;
  const float s = (float)pc->s, j = (float)pc->j;
  const float c0 = (h00 - z0) - A * s - B * j + G * s * j;
  const float c1s = A + B * f->tt - G * (s * f->tt + j);
  const float c1 = c1s - f->rise;
  const float c2 = G * f->tt - f->curv;
  const float ua = pc->ua, ub = pc->ub;
  float best = c0 + (c1 + c2 * ub) * ub, bu = ub;
  const float va = ua > 0.0f ? c0 + (c1 + c2 * ua) * ua : SF_NONE;
  if (va > best) { best = va; bu = ua; }
  const float den = c2 < 0.0f ? c2 : -1.0f;
  const float uv = -c1 / (2.0f * den);
  const int vin = (c2 < 0.0f) & (uv > ua) & (uv < ub);
  const float vv = vin ? c0 + (c1 + c2 * uv) * uv : SF_NONE;
  if (vv > best) { best = vv; bu = uv; }
  /* soft: the slope to the piece's far end, or at u -> 0 for the piece at the sample */
  const float rel_b = c0 + (c1s + c2 * ub) * ub;
  *slope = ok ? (ua > 0.0f ? rel_b / ub : c1s + (c2 > 0.0f ? c2 * ub : 0.0f)) * f->inv_l : SF_NONE;
  *u = bu;
  return ok ? best : SF_NONE;
}

/* Combines the near maximum (best, bu, relative to z0) with the far field interpolated from the
 * line K steps back: H, D, hard visibility, soft slope. */
static inline void sf_finish(const sf_frame *f, float z0, float best, float bu, float nslope, float hm1, float h0,
                             float h1, float h2, float d0, float d1, float *Ho, float *Do, float *Vo, float *So, float *Mo) {
  const int ok = z0 == z0;
  const int near_shadow = best > 0.0f;
  const float near_h = ok ? z0 + (best > 0.0f ? best : 0.0f) : (best > SF_NONE_BELOW ? z0 : SF_NONE);
  const float near_u = best > 0.0f ? bu : 0.0f;
  const float hl = h0 + f->w * (h1 - h0);
  const float hc = f->cm1 * hm1 + f->c0 * h0 + f->c1 * h1 + f->c2 * h2;
  const int cub_ok = (hm1 > SF_NONE_BELOW) & (h0 > SF_NONE_BELOW) & (h1 > SF_NONE_BELOW) & (h2 > SF_NONE_BELOW);
  const float hi = cub_ok ? hc : hl;
  const float di = d0 + f->w * (d1 - d0);
  const float far = hi - f->far_rise - f->far_curv_a - f->far_curv_b * di;
  const int far_wins = far > near_h;
  *Ho = far_wins ? far : (ok ? near_h : SF_NONE);
  *Do = far_wins ? (float)f->K + di : near_u;
  *Vo = ok & !(near_shadow | (far > z0)) ? 1.0f : 0.0f;
  const float sfar = far > SF_NONE_BELOW ? f->tan_el + (far - z0) * f->inv_l / ((float)f->K + di) : SF_NONE;
  *So = nslope > sfar ? nslope : sfar;
  /* Marginal: the far estimate decides and lies within its own uncertainty of the sample. */
  const float dh = h1 - h0, spread0 = dh > 0.0f ? dh : -dh;
  const float spread = (d0 > f->d_far) | (d1 > f->d_far) ? spread0 : 0.0f;
  const float bend0 = hc - hl, bend = cub_ok ? (bend0 > 0.0f ? bend0 : -bend0) : 0.0f;
  const float margin = f->tau_a * spread + f->tau_c * bend + f->tau_b;
  const float gap = far - z0;
  *Mo = ok & !near_shadow & (gap < margin) & (gap > -margin) ? 1.0f : 0.0f;
}


/* The vectorised line update, once per instruction set (sweep_fast_line.h). SSE2 and AVX2 keep
 * masks in vectors (AVX2 selects with blendv), AVX-512 in mask registers. */
#ifdef __SSE2__
#define SF_VEC 1
#define SFL_NAME sf_line_sse2
#define SFL_ATTR
#define SFL_V __m128
#define SFL_M __m128
#define SFL_N 4
#define SFL_SET1 _mm_set1_ps
#define SFL_LOAD _mm_loadu_ps
#define SFL_STORE _mm_storeu_ps
#define SFL_ADD _mm_add_ps
#define SFL_SUB _mm_sub_ps
#define SFL_MUL _mm_mul_ps
#define SFL_DIV _mm_div_ps
#define SFL_ABS(a) _mm_andnot_ps(_mm_set1_ps(-0.0f), (a))
#define SFL_ZERO _mm_setzero_ps
#define SFL_LT _mm_cmplt_ps
#define SFL_GT _mm_cmpgt_ps
#define SFL_ORD _mm_cmpord_ps
#define SFL_MAND _mm_and_ps
#define SFL_MOR _mm_or_ps
#define SFL_MANDNOT _mm_andnot_ps
#define SFL_SEL(m, a, b) _mm_or_ps(_mm_and_ps((m), (a)), _mm_andnot_ps((m), (b)))
#define SFL_ONES(m, one) _mm_and_ps((m), (one))
#define SFL_BITS(m) ((unsigned)_mm_movemask_ps(m))
#include "trace/sweep_fast_line.h"

#if defined(__GNUC__) && defined(__x86_64__)
/* Wider kernels without FMA: more lanes, the same roundings. */
#define SF_WIDE 1
#define SFL_NAME sf_line_avx2
#define SFL_ATTR __attribute__((target("avx2")))
#define SFL_V __m256
#define SFL_M __m256
#define SFL_N 8
#define SFL_SET1 _mm256_set1_ps
#define SFL_LOAD _mm256_loadu_ps
#define SFL_STORE _mm256_storeu_ps
#define SFL_ADD _mm256_add_ps
#define SFL_SUB _mm256_sub_ps
#define SFL_MUL _mm256_mul_ps
#define SFL_DIV _mm256_div_ps
#define SFL_ABS(a) _mm256_andnot_ps(_mm256_set1_ps(-0.0f), (a))
#define SFL_ZERO _mm256_setzero_ps
#define SFL_LT(a, b) _mm256_cmp_ps((a), (b), _CMP_LT_OQ)
#define SFL_GT(a, b) _mm256_cmp_ps((a), (b), _CMP_GT_OQ)
#define SFL_ORD(a, b) _mm256_cmp_ps((a), (b), _CMP_ORD_Q)
#define SFL_MAND _mm256_and_ps
#define SFL_MOR _mm256_or_ps
#define SFL_MANDNOT _mm256_andnot_ps
#define SFL_SEL(m, a, b) _mm256_blendv_ps((b), (a), (m))
#define SFL_ONES(m, one) _mm256_and_ps((m), (one))
#define SFL_BITS(m) ((unsigned)_mm256_movemask_ps(m))
#include "trace/sweep_fast_line.h"

#define SFL_NAME sf_line_avx512
#define SFL_ATTR __attribute__((target("avx512f")))
#define SFL_V __m512
#define SFL_M __mmask16
#define SFL_N 16
#define SFL_SET1 _mm512_set1_ps
#define SFL_LOAD _mm512_loadu_ps
#define SFL_STORE _mm512_storeu_ps
#define SFL_ADD _mm512_add_ps
#define SFL_SUB _mm512_sub_ps
#define SFL_MUL _mm512_mul_ps
#define SFL_DIV _mm512_div_ps
#define SFL_ABS _mm512_abs_ps
#define SFL_ZERO _mm512_setzero_ps
#define SFL_LT(a, b) _mm512_cmp_ps_mask((a), (b), _CMP_LT_OQ)
#define SFL_GT(a, b) _mm512_cmp_ps_mask((a), (b), _CMP_GT_OQ)
#define SFL_ORD(a, b) _mm512_cmp_ps_mask((a), (b), _CMP_ORD_Q)
#define SFL_MAND(a, b) ((__mmask16)((a) & (b)))
#define SFL_MOR(a, b) ((__mmask16)((a) | (b)))
#define SFL_MANDNOT(a, b) ((__mmask16)(~(a) & (b)))
#define SFL_SEL(m, a, b) _mm512_mask_blend_ps((m), (b), (a))
#define SFL_ONES(m, one) _mm512_maskz_mov_ps((m), (one))
#define SFL_BITS(m) ((unsigned)(m))
#include "trace/sweep_fast_line.h"
#endif
#endif

static long sf_handover_line = -1;
void trace_sweepfast_set_handover_line(long line) { sf_handover_line = line; }

/* The widest kernel this CPU runs and max_isa allows (0: any): 3 AVX-512, 2 AVX2, 1 SSE2 or none. */
static int sf_isa(int max_isa) {
  if (max_isa <= 0) max_isa = 3;
#ifdef SF_WIDE
  if (max_isa >= 3 && __builtin_cpu_supports("avx512f")) return 3;
  if (max_isa >= 2 && __builtin_cpu_supports("avx2")) return 2;
#endif
  (void)max_isa;
  return 1;
}

/* x-major frames compute columns of the output. The last SF_TILE columns' lines are kept (column c
 * in ring line c % SF_TILE) and, once a block of SF_TILE columns is done, written to rows
 * n0 .. n1-1 as 4 x 4 transposes in registers, each row getting whole cache lines (streamed: the
 * tracer never reads them again). Columns lo..hi of block blk are filled. (Scattering each column
 * into a row-major tile instead was a store per sample missing L1: a fifth of an x-major frame.) */
static void sf_ring_flush(const float *ring, size_t stride, long blk, int lo, int hi, int n0, int n1, float *vis, int W) {
  if (blk < 0 || hi < lo) return;
  const long base = blk * SF_TILE;
  int n = n0;
#ifdef __SSE2__
  if (lo == base && hi == base + SF_TILE - 1) {
    const int aligned = ((uintptr_t)(vis + base) & 15) == 0 && ((size_t)W & 3) == 0;
    for (; n + 4 <= n1; n += 4) {
      __m128 t[4][SF_TILE / 4]; /* t[row][column quad] */
      for (int q = 0; q < SF_TILE / 4; q++) {
        const float *rc = ring + (size_t)(4 * q) * stride + n;
        __m128 r0 = _mm_loadu_ps(rc), r1 = _mm_loadu_ps(rc + stride), r2 = _mm_loadu_ps(rc + 2 * stride),
               r3 = _mm_loadu_ps(rc + 3 * stride);
        _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
        t[0][q] = r0; t[1][q] = r1; t[2][q] = r2; t[3][q] = r3;
      }
      /* Each row's SF_TILE values are stored back to back: whole lines for the write combining. */
      for (int r = 0; r < 4; r++) {
        float *d = vis + (size_t)(n + r) * (size_t)W + (size_t)base;
        if (aligned)
          for (int q = 0; q < SF_TILE / 4; q++) _mm_stream_ps(d + 4 * q, t[r][q]);
        else
          for (int q = 0; q < SF_TILE / 4; q++) _mm_storeu_ps(d + 4 * q, t[r][q]);
      }
    }
  }
#endif
  for (; n < n1; n++)
    for (int c = lo; c <= hi; c++) vis[(size_t)n * (size_t)W + (size_t)c] = ring[(size_t)(c - base) * stride + (size_t)n];
}

/* One thread's share of every line (or, after a hand-over, the solo thread's record of it):
 * samples n_begin..n_end-1, vectorised v_lo..v_hi-1, its block of the column ring, and the
 * next line it needs. */
typedef struct sf_chunk {
  int n_begin, n_end, v_lo, v_hi;
  long ring_blk;
  int ring_lo, ring_hi;
  long next;
} sf_chunk;

/* What every line of one frame shares: the frame's geometry and constants, the line buffers and
 * the output. Filled once by sf_shadow, read by the per-line steps below. */
typedef struct sf_ctx {
  const sf_state *st;
  const daybake_heightmap *hm;
  const daybake_trace_options *opt;
  const trace_sun *sun;
  sweep_geom g;
  sf_frame fr;
  int nn, nm, W, soft, isa, nslot;
  daybake_edge edge;
  double el_deg, r_deg, tan_lo, tan_hi, d_max;
  long mv_first, nsteps;
  const float *heights; /* the rows (y-major) or the transposed heights (x-major) */
  float *Hr[SF_NEAR_STEPS * 4 + 1], *Dr[SF_NEAR_STEPS * 4 + 1]; /* nslot rings of (H, D) */
  float *none_h, *zero_d;           /* the line before the first: no surface, D = 0 */
  float *Vs, *Bv, *Bu, *Bs, *M;     /* scratch visibility; near best, where, slope; marginal flags (scalar paths) */
  int *mlist;                       /* marginal samples, each chunk's at mlist + n_begin */
  float *buf, *ring, *visibility;
  /* The regions' bands (sf_band_regions): the scale per region (NULL: the map's one band),
   * whether a line of regions across the major axis has the map's (major_one), and the band's
   * unscaled terms. */
  const float *scale;
  unsigned char *major_one;
  float band_a, band_b, band_c;
} sf_ctx;

/* The marginal band's constants (see SF_TAU_SPREAD); none where the far point lies on a sample
 * (on an axis or a diagonal): the far field is then not interpolated and needs no check. (w rounds
 * to 1 in float where t = 1 - 1e-16 at 45 degrees: the weights are then (0, 0, 1, 0).) */
static void sf_frame_band(sf_frame *fr, const daybake_heightmap *hm, double band_scale) {
  const double relief_scale = hm->hmax > hm->hmin ? ((double)hm->hmax - (double)hm->hmin) / 4356.0 : 1.0;
  fr->tau_a = (float)SF_TAU_SPREAD;
  fr->d_far = SF_D_FAR;
  fr->tau_b = (float)(SF_TAU_METRES * relief_scale);
  fr->tau_c = (float)SF_TAU_BEND;
  fr->tau_a *= (float)band_scale;
  fr->tau_b *= (float)band_scale;
  fr->tau_c *= (float)band_scale;
  if (fr->w == 0.0f || fr->w == 1.0f) { fr->tau_a = 0.0f; fr->tau_c = 0.0f; fr->tau_b = -1.0f; }
}

/* The regions' bands for one frame: the band's unscaled terms (sf_frame_band's, so that a run of the
 * map's own scale gets its constants bit for bit) and, per line of regions across the major axis,
 * whether all its regions have the map's band (major_one: the line then runs as one, as before). */
static daybake_status sf_band_regions(sf_ctx *cx, const daybake_heightmap *hm, daybake_error *err) {
  const sf_state *st = cx->st;
  const double relief_scale = hm->hmax > hm->hmin ? ((double)hm->hmax - (double)hm->hmin) / 4356.0 : 1.0;
  cx->band_a = (float)SF_TAU_SPREAD;
  cx->band_b = (float)(SF_TAU_METRES * relief_scale);
  cx->band_c = (float)SF_TAU_BEND;
  const int B = SF_BAND_BLOCK, nmb = (cx->nm + B - 1) / B, nqb = (cx->nn + B - 1) / B, bw = st->bw;
  cx->major_one = db_alloc((size_t)nmb, 1, err);
  if (!cx->major_one) return DAYBAKE_E_NOMEM;
  cx->scale = st->region_scale;
  const float g = (float)st->band_scale;
  for (int mb = 0; mb < nmb; mb++) {
    int one = 1;
    for (int q = 0; q < nqb && one; q++) one = cx->scale[cx->g.x_major ? q * bw + mb : mb * bw + q] == g;
    cx->major_one[mb] = (unsigned char)one;
  }
  return DAYBAKE_OK;
}

/* The per-line buffers, padded by K + 4 a side: nslot rings of (H, D), the "no surface" line,
 * scratch V, the near accumulators, the marginal flags and the zero D line. */
static daybake_status sf_buffers_alloc(sf_ctx *cx, daybake_error *err) {
  const int K = cx->fr.K, pad = K + 4;
  const size_t stride = (size_t)cx->nn + 2 * (size_t)pad;
  cx->nslot = K + 1;
  cx->buf = db_alloc(stride * (size_t)(2 * cx->nslot + 7), sizeof(float), err);
  if (!cx->buf) return DAYBAKE_E_NOMEM;
  for (int q = 0; q < cx->nslot; q++) {
    cx->Hr[q] = cx->buf + (size_t)(2 * q) * stride + pad;
    cx->Dr[q] = cx->Hr[q] + stride;
  }
  cx->none_h = cx->buf + (size_t)(2 * cx->nslot) * stride + pad;
  cx->Vs = cx->none_h + stride;
  cx->Bv = cx->Vs + stride;
  cx->Bu = cx->Bv + stride;
  cx->Bs = cx->Bu + stride;
  cx->M = cx->Bs + stride;
  cx->zero_d = cx->M + stride;
  for (int n = -pad; n < cx->nn + pad; n++) { cx->none_h[n] = SF_NONE; cx->zero_d[n] = 0.0f; }
  cx->mlist = db_alloc((size_t)cx->nn, sizeof(int), err);
  if (!cx->mlist) { free(cx->buf); return DAYBAKE_E_NOMEM; }
  /* x-major: the last SF_TILE output columns (see sf_ring_flush). */
  cx->ring = cx->g.x_major ? db_alloc((size_t)SF_TILE * (size_t)cx->nn, sizeof(float), err) : NULL;
  if (cx->g.x_major && !cx->ring) { free(cx->buf); free(cx->mlist); return DAYBAKE_E_NOMEM; }
  return DAYBAKE_OK;
}

/* Thread q of T owns samples [n_begin, n_end) of every line; [v_lo, v_hi) is the interior, where
 * every index a sample reads lies in [0, nn) and the vector kernels run. */
static void sf_chunks_init(const sf_ctx *cx, sf_chunk *chunks, int T) {
  const int nn = cx->nn, K = cx->fr.K;
  const int jmax = (int)ceil(cx->fr.tt * K) + 1; /* minor reach of the near field */
  int lo = 0, hi = nn;
  if (cx->fr.st > 0) hi = nn - jmax; else if (cx->fr.st < 0) lo = jmax;
  if (1 - cx->fr.o > lo) lo = 1 - cx->fr.o;
  if (nn - cx->fr.o - 2 < hi) hi = nn - cx->fr.o - 2;
  for (int q = 0; q < T; q++) {
    sf_chunk *cq = &chunks[q];
    cq->n_begin = (int)((long)nn * q / T);
    cq->n_end = (int)((long)nn * (q + 1) / T);
    /* n_begin <= v_lo <= v_hi <= n_end: on a line shorter than the reach (one or two samples
     * wide) the interior is empty and every sample takes the scalar path, never past n_end. */
    cq->v_lo = lo > cq->n_begin ? lo : cq->n_begin;
    cq->v_hi = hi < cq->n_end ? hi : cq->n_end;
    if (cq->v_lo > cq->n_end) cq->v_lo = cq->n_end;
    if (cq->v_hi < cq->v_lo) cq->v_hi = cq->v_lo;
    cq->ring_blk = -1;
    cq->ring_lo = 0;
    cq->ring_hi = -1;
    cq->next = 0;
  }
}

/* One line's inputs: the K + 1 height lines it reads (through the edge mode; NaNs beyond an open
 * edge), the (H, D) line it writes and the one K steps back it reads. */
typedef struct sf_line {
  long k, mv;
  int in_map, have_far;
  const float *Ls[SF_NEAR_STEPS * 4 + 1];
  const float *Lnext; /* the next line's own heights (asked for ahead by the kernels), or Ls[0] */
  float *Hc, *Dc, *V;
  const float *Hp, *Dp;
} sf_line;

static void sf_line_init(const sf_ctx *cx, long k, sf_line *ln) {
  const int K = cx->fr.K;
  ln->k = k;
  ln->mv = cx->mv_first - (long)cx->g.sa * k;
  ln->in_map = ln->mv >= 0 && ln->mv < cx->nm;
  for (int s = 0; s <= K; s++) {
    long ms = ln->mv + (long)cx->g.sa * s;
    int mi = ms < INT32_MIN / 2 || ms > INT32_MAX / 2 ? -1 : sweep_edge_index((int)ms, cx->nm, cx->edge);
    ln->Ls[s] = mi >= 0 ? cx->heights + (size_t)mi * (size_t)cx->nn : cx->st->nanline;
  }
  const long mn = ln->mv - (long)cx->g.sa;
  ln->Lnext = mn >= 0 && mn < cx->nm ? cx->heights + (size_t)mn * (size_t)cx->nn : ln->Ls[0];
  ln->Hc = cx->Hr[k % cx->nslot];
  ln->Dc = cx->Dr[k % cx->nslot];
  ln->have_far = k >= K;
  ln->Hp = ln->have_far ? cx->Hr[(k - K) % cx->nslot] : cx->none_h;
  ln->Dp = ln->have_far ? cx->Dr[(k - K) % cx->nslot] : cx->zero_d;
  ln->V = cx->Vs;
}

/* Where the line's visibility goes: y-major lines straight into their output row, x-major ones
 * into the column ring (flushing the chunk's previous block first), lines beyond the map into
 * scratch. */
static void sf_line_target(const sf_ctx *cx, sf_chunk *cc, sf_line *ln) {
  if (!ln->in_map) return;
  if (!cx->g.x_major) {
    ln->V = cx->visibility + (size_t)ln->mv * (size_t)cx->W;
    return;
  }
  const long blk = ln->mv / SF_TILE;
  if (blk != cc->ring_blk) {
    sf_ring_flush(cx->ring, (size_t)cx->nn, cc->ring_blk, cc->ring_lo, cc->ring_hi, cc->n_begin, cc->n_end,
                  cx->visibility, cx->W);
    cc->ring_blk = blk;
    cc->ring_lo = cc->ring_hi = (int)ln->mv;
  }
  if ((int)ln->mv < cc->ring_lo) cc->ring_lo = (int)ln->mv;
  if ((int)ln->mv > cc->ring_hi) cc->ring_hi = (int)ln->mv;
  ln->V = cx->ring + (size_t)(ln->mv - blk * SF_TILE) * (size_t)cx->nn;
}

/* Samples [a, b) near the line's ends: every index through the edge mode, scalar. */
static void sf_line_edges(const sf_ctx *cx, const sf_frame *fr, const sf_line *ln, int a, int b) {
  const int nn = cx->nn;
  const daybake_edge edge = cx->edge;
  for (int n = a; n < b; n++) {
    float z0 = ln->Ls[0][n], best = SF_NONE, bu = 0.0f, bs = SF_NONE;
    for (int q = 0; q < fr->np; q++) {
      const sf_piece *pc = &fr->p[q];
      int i0 = sweep_edge_index(n + fr->st * pc->j, nn, edge), i1 = sweep_edge_index(n + fr->st * (pc->j + 1), nn, edge);
      float h00 = i0 >= 0 ? ln->Ls[pc->s][i0] : NAN, h10 = i0 >= 0 ? ln->Ls[pc->s + 1][i0] : NAN;
      float h01 = i1 >= 0 ? ln->Ls[pc->s][i1] : NAN, h11 = i1 >= 0 ? ln->Ls[pc->s + 1][i1] : NAN;
      float u, sl, v = sf_piece_max(fr, pc, z0, h00, h10, h01, h11, &u, &sl);
      if (v > best) { best = v; bu = u; }
      if (sl > bs) bs = sl;
    }
    float hv[4], dv[2];
    for (int q = 0; q < 4; q++) {
      int pi = sweep_edge_index(n + fr->o - 1 + q, nn, edge);
      hv[q] = pi >= 0 && ln->have_far ? ln->Hp[pi] : SF_NONE;
      if (q == 1 || q == 2) dv[q - 1] = pi >= 0 && ln->have_far ? ln->Dp[pi] : 0.0f;
    }
    sf_finish(fr, z0, best, bu, bs, hv[0], hv[1], hv[2], hv[3], dv[0], dv[1], &ln->Hc[n], &ln->Dc[n], &ln->V[n],
              &cx->Bs[n], &cx->M[n]);
  }
}

/* The interior through the widest vector kernel that applies (hard shadows, one near piece);
 * returns where the scalar loop takes over, and appends the marginal samples of [v_lo, that) to
 * ml[*mc ...]. */
static int sf_line_vector(const sf_ctx *cx, const sf_frame *fr, const sf_line *ln, int v_lo, int v_hi, int *ml,
                          int *mc) {
  int v_from = v_lo;
#ifdef SF_VEC
  if (fr->K == 1 && !cx->soft && fr->np == 1) {
    const float *L0 = ln->Ls[0], *L1 = ln->Ls[1], *Hp = ln->Hp + fr->o, *Dp = ln->Dp + fr->o;
#ifdef SF_WIDE
    if (cx->isa >= 3)
      v_from = sf_line_avx512(fr, v_from, v_hi, L0, L1, L0 + fr->st, L1 + fr->st, Hp, Dp, ln->Hc, ln->Dc, ln->V, ln->Lnext, ml, mc);
    if (cx->isa >= 2)
      v_from = sf_line_avx2(fr, v_from, v_hi, L0, L1, L0 + fr->st, L1 + fr->st, Hp, Dp, ln->Hc, ln->Dc, ln->V, ln->Lnext, ml, mc);
#endif
    v_from = sf_line_sse2(fr, v_from, v_hi, L0, L1, L0 + fr->st, L1 + fr->st, Hp, Dp, ln->Hc, ln->Dc, ln->V, ln->Lnext, ml, mc);
  }
#else
  (void)cx; (void)fr; (void)ln; (void)v_hi; (void)ml; (void)mc;
#endif
  return v_from;
}

/* The interior the kernels left (soft shadows, several pieces, no SSE2): pieces outer, samples
 * inner, then the far field. */
static void sf_line_scalar(const sf_ctx *cx, const sf_frame *fr, const sf_line *ln, int v_from, int v_hi) {
  float *restrict bv = cx->Bv, *restrict bu = cx->Bu, *restrict bs = cx->Bs;
  for (int n = v_from; n < v_hi; n++) { bv[n] = SF_NONE; bu[n] = 0.0f; bs[n] = SF_NONE; }
  for (int q = 0; q < fr->np; q++) {
    const sf_piece pc = fr->p[q];
    const float *restrict a0 = ln->Ls[pc.s] + fr->st * pc.j, *restrict a1 = ln->Ls[pc.s + 1] + fr->st * pc.j;
    const float *restrict b0 = ln->Ls[pc.s] + fr->st * (pc.j + 1), *restrict b1 = ln->Ls[pc.s + 1] + fr->st * (pc.j + 1);
    const float *restrict z = ln->Ls[0];
    const float ps = (float)pc.s, pj = (float)pc.j, tt = fr->tt, rise = fr->rise, curv = fr->curv;
    const float ua = pc.ua, ub = pc.ub, inv_l = fr->inv_l, inv_ub = 1.0f / pc.ub;
    const float first = pc.ua > 0.0f ? 0.0f : 1.0f; /* the piece at the sample: no end at ua */
    for (int n = v_from; n < v_hi; n++) {
      const float h00 = a0[n], h10 = a1[n], h01 = b0[n], h11 = b1[n], z0 = z[n];
      const float A = h10 - h00, B = h01 - h00, G = h00 - h10 - h01 + h11;
      const float c0 = (h00 - z0) - A * ps - B * pj + G * ps * pj;
      const float c1s = A + B * tt - G * (ps * tt + pj);
      const float c1 = c1s - rise;
      const float c2 = G * tt - curv;
      const float vb = c0 + (c1 + c2 * ub) * ub;
      const float va0 = c0 + (c1 + c2 * ua) * ua;
      const float va = first > 0.0f ? SF_NONE : va0;
      const float den = c2 < 0.0f ? c2 : -1.0f;
      const float uv0 = -c1 / (2.0f * den);
      const float uv = uv0 > ua ? (uv0 < ub ? uv0 : ub) : ub;
      const float vv0 = c0 + (c1 + c2 * uv) * uv;
      const float vv = c2 < 0.0f ? vv0 : SF_NONE;
      float best = vb, bwhere = ub;
      best = va > best ? va : best; bwhere = va > vb ? ua : bwhere;
      const int vbest = vv > best;
      best = vbest ? vv : best; bwhere = vbest ? uv : bwhere;
      const float rel_b = c0 + (c1s + c2 * ub) * ub;
      const float sl0 = first > 0.0f ? c1s + (c2 > 0.0f ? c2 * ub : 0.0f) : rel_b * inv_ub;
      const int ok = (h00 == h00) & (h10 == h10) & (h01 == h01) & (h11 == h11);
      const float v = ok ? best : SF_NONE;
      const float sl = ok ? sl0 * inv_l : SF_NONE;
      const int better = v > bv[n];
      bv[n] = better ? v : bv[n];
      bu[n] = better ? bwhere : bu[n];
      bs[n] = sl > bs[n] ? sl : bs[n];
    }
  }
  const float *restrict hp = ln->Hp + fr->o, *restrict dp = ln->Dp + fr->o, *restrict L0 = ln->Ls[0];
  for (int n = v_from; n < v_hi; n++)
    sf_finish(fr, L0[n], bv[n], bu[n], bs[n], hp[n - 1], hp[n], hp[n + 1], hp[n + 2], dp[n], dp[n + 1], &ln->Hc[n],
              &ln->Dc[n], &ln->V[n], &bs[n], &cx->M[n]);
}

/* Major steps of a walk's start whose rows sf_line_walks asks for ahead (three rows each): a
 * walk runs about 30 cells; one-thread frames of Jacksboro 4096^2 at 20 degrees took 8-9% less
 * CPU with 3, 10-12% with 8, 14-16% with 16, no more with 32. */
#define SF_WALK_PREFETCH 16

/* Exact walks (surface.c) of the marginal samples ml[0 .. count), which bound H by their answer.
 * Each walk reads the heights and writes only its own sample, so the order does not matter. */
static void sf_line_walks(const sf_ctx *cx, const sf_line *ln, const int *ml, int count) {
  const float *L0 = ln->Ls[0];
  /* A walk's first cells lie in the map rows around its sample, which the kernels did not read
   * (x-major frames read the transposed copy) and which on a map over the last-level cache are
   * misses: ask for all of them before the first walk, so that they overlap instead of each
   * walk waiting for its own. Cache only; no value changes. */
  const daybake_heightmap *hm = cx->hm;
  for (int q = 0; q < count; q++) {
    const long mv = ln->mv, n = ml[q];
    for (int s = 0; s < SF_WALK_PREFETCH; s++) {
      const long m = mv + (long)cx->g.sa * s, nm = n + (long)sweep_floor(cx->g.t * s);
      const long i = cx->g.x_major ? m : nm, j = cx->g.x_major ? nm : m;
      for (long jj = j - 1; jj <= j + 1; jj++)
        if (i >= 0 && i < hm->width && jj >= 0 && jj < hm->height)
          __builtin_prefetch(hm->h + (size_t)jj * (size_t)hm->width + (size_t)i);
    }
  }
  for (int q = 0; q < count; q++) {
    const int n = ml[q];
    surf_ray r;
    int ii = cx->g.x_major ? (int)ln->mv : n, jj = cx->g.x_major ? n : (int)ln->mv;
    surf_ray_init(&r, cx->hm, cx->sun->east, cx->sun->south, cx->sun->tan_el, cx->opt->earth_radius_eff_m, ii, jj);
    int blocked = surf_ray_shadowed_accel(cx->hm, cx->edge, &cx->st->bm, &r, 0.0, cx->d_max);
    float z0 = L0[n];
    ln->V[n] = blocked ? 0.0f : 1.0f;
    if (blocked) { if (!(ln->Hc[n] > z0)) ln->Hc[n] = nextafterf(z0, INFINITY); }
    else if (ln->Hc[n] > z0) ln->Hc[n] = z0;
  }
}

/* Appends the samples of [a, b) that the scalar paths flagged in M. */
static int sf_marginal_scan(const float *M, int a, int b, int *ml, int mc) {
  for (int n = a; n < b; n++)
    if (M[n] > 0.0f) ml[mc++] = n;
  return mc;
}

/* Soft shadows: the visible fraction of the sun's disk from the horizon slope. */
static void sf_line_soft(const sf_ctx *cx, const sf_line *ln, int n_begin, int n_end) {
  for (int n = n_begin; n < n_end; n++) {
    float z0 = ln->Ls[0][n];
    ln->V[n] = z0 == z0 ? surf_visibility_from_slope((double)cx->Bs[n], cx->el_deg, cx->r_deg, cx->tan_lo, cx->tan_hi)
                        : 0.0f;
  }
}

/* Chunk cc of a line whose regions' bands differ (sf_band_regions), run by run of regions with the
 * same scale, each with the frame's constants for that band (the kernels and the scalar paths
 * are the same per sample, so where a run ends changes no byte). Appends the marginal samples to
 * ml (ascending) and returns their count. */
static int sf_line_regions(const sf_ctx *cx, const sf_line *ln, const sf_chunk *cc, int *ml) {
  const long B = SF_BAND_BLOCK, mb = ln->mv / B;
  const int bw = cx->st->bw;
  int mc = 0;
  for (int a = cc->n_begin; a < cc->n_end;) {
    const long q = a / B;
    const float s = cx->scale[cx->g.x_major ? q * bw + mb : mb * bw + q];
    long qe = q + 1;
    while (qe * B < cc->n_end && cx->scale[cx->g.x_major ? qe * bw + mb : mb * bw + qe] == s) qe++;
    const int b = qe * B < cc->n_end ? (int)(qe * B) : cc->n_end;
    sf_frame fr = cx->fr;
    fr.tau_a = cx->band_a * s;
    fr.tau_b = cx->band_b * s;
    fr.tau_c = cx->band_c * s;
    const int lo = a > cc->v_lo ? a : cc->v_lo, hi = b < cc->v_hi ? b : cc->v_hi;
    if (lo < hi) {
      sf_line_edges(cx, &fr, ln, a, lo);
      mc = sf_marginal_scan(cx->M, a, lo, ml, mc);
      const int v_done = sf_line_vector(cx, &fr, ln, lo, hi, ml, &mc);
      sf_line_scalar(cx, &fr, ln, v_done, hi);
      sf_line_edges(cx, &fr, ln, hi, b);
      mc = sf_marginal_scan(cx->M, v_done, b, ml, mc);
    } else {
      sf_line_edges(cx, &fr, ln, a, b);
      mc = sf_marginal_scan(cx->M, a, b, ml, mc);
    }
    a = b;
  }
  return mc;
}

/* Samples at each end of a chunk that the neighbouring chunks read on the next line: sample n
 * reads n + o - 1 .. n + o + 2 of the line before, o = floor(t) in -1 .. 1 (SF_NEAR_STEPS 1), so
 * a neighbour reaches at most 2 samples into a chunk from its end and 3 from its start (wrap
 * included: the edge path folds those indices onto the other end's chunk). */
#define SF_GUARD 4

/* Chunk cc of line k: near field and far field of every sample, then the walks of the marginal
 * ones (hard) or the disk fraction (soft). With sync, the line is published to the neighbours
 * (sweep_sync_publish) once the samples they read are final: after the walks in the chunk's
 * first and last SF_GUARD samples, before the others. A neighbour then starts its next line
 * while this thread walks, so that the walks, a few microseconds each and unevenly spread over
 * the chunks, are no longer waited for line by line. The later walks touch only their own samples
 * of this line, which no other thread reads or writes before this thread publishes the next. */
static void sf_chunk_line(const sf_ctx *cx, sf_chunk *cc, long k, sweep_sync *sync, int me) {
  sf_line ln;
  sf_line_init(cx, k, &ln);
  sf_line_target(cx, cc, &ln);
  const int n_begin = cc->n_begin, n_end = cc->n_end, v_lo = cc->v_lo, v_hi = cc->v_hi;
  /* The chunk's marginal samples: its own stretch of the list (n_end - n_begin at most), filled
   * by the kernels and, for the samples the scalar paths did, from their flags. */
  const int checks = ln.in_map && !cx->soft && cx->fr.tau_b >= 0;
  int *ml = cx->mlist + n_begin, mc = 0;
  if (checks && cx->scale && !cx->major_one[ln.mv / SF_BAND_BLOCK]) {
    mc = sf_line_regions(cx, &ln, cc, ml);
  } else {
    sf_line_edges(cx, &cx->fr, &ln, n_begin, v_lo);
    sf_line_edges(cx, &cx->fr, &ln, v_hi, n_end);
    mc = checks ? sf_marginal_scan(cx->M, n_begin, v_lo, ml, 0) : 0;
    const int v_done = sf_line_vector(cx, &cx->fr, &ln, v_lo, v_hi, ml, &mc);
    sf_line_scalar(cx, &cx->fr, &ln, v_done, v_hi);
    if (checks) mc = sf_marginal_scan(cx->M, v_done, n_end, ml, mc);
  }
  int a = 0, b = 0; /* ml is ascending: [0, a) and [b, mc) lie in the guard zones */
  if (checks) {
    while (a < mc && ml[a] < n_begin + SF_GUARD) a++;
    b = mc;
    while (b > a && ml[b - 1] >= n_end - SF_GUARD) b--;
    sf_line_walks(cx, &ln, ml, a);
    sf_line_walks(cx, &ln, ml + b, mc - b);
  }
  if (sync) sweep_sync_publish(sync, me, k);
  if (checks) sf_line_walks(cx, &ln, ml + a, b - a);
  if (ln.in_map && cx->soft) sf_line_soft(cx, &ln, n_begin, n_end);
  cc->next = k + 1;
}

/* One thread of the frame: its own chunk of each line, waiting for its neighbours' previous line
 * (sweep_sync.h); after a hand-over the solo thread runs every chunk not yet done, line by line.
 * A chunk's last columns go out once it is complete, by its own thread or the solo one. */
static void sf_thread(const sf_ctx *cx, sf_chunk *chunks, int T, sweep_sync *sync) {
  const int me = omp_get_thread_num();
  const int left = me > 0 ? me - 1 : (cx->edge == DAYBAKE_EDGE_WRAP ? T - 1 : -1);
  const int right = me + 1 < T ? me + 1 : (cx->edge == DAYBAKE_EDGE_WRAP ? 0 : -1);
  const long nsteps = cx->nsteps;
  long slept = 0, sline = 0;
  /* A smaller team than asked for (a nested region): its first thread runs every chunk. */
  const int short_team = omp_get_num_threads() != T;
  if (short_team && me != 0) return;
  int solo = short_team, sc = 0;
  for (;;) {
    int c;
    long k;
    if (!solo) {
      c = me;
      k = chunks[me].next;
      if (k >= nsteps) break;
      const int r = sweep_sync_wait(sync, me, left, right, k, &slept);
      if (r == SWEEP_SYNC_STOP) break;
      if (r == SWEEP_SYNC_SOLO) {
        solo = 1;
        sweep_sync_await_stopped(sync, T - 1);
        sline = nsteps;
        for (int q = 0; q < T; q++) if (chunks[q].next < sline) sline = chunks[q].next;
        sc = 0;
        continue;
      }
    } else {
      while (sline < nsteps && (sc >= T || chunks[sc].next > sline)) {
        if (sc >= T) { sc = 0; sline++; } else sc++;
      }
      if (sline >= nsteps) break;
      c = sc;
      k = sline;
    }
    sf_chunk_line(cx, &chunks[c], k, solo ? NULL : sync, me);
  }
  for (int q = solo ? 0 : me; q < (solo ? T : me + 1); q++) {
    sf_chunk *cq = &chunks[q];
    if (cx->g.x_major && cq->next >= nsteps) {
      sf_ring_flush(cx->ring, (size_t)cx->nn, cq->ring_blk, cq->ring_lo, cq->ring_hi, cq->n_begin, cq->n_end,
                    cx->visibility, cx->W);
      cq->ring_blk = -1; /* flushed once */
    }
  }
#ifdef __SSE2__
  _mm_sfence(); /* the streamed rows are complete before the frame is returned */
#endif
  if (!solo && !short_team) sweep_sync_stopped(sync);
}

static daybake_status sf_shadow(void *state, const daybake_heightmap *hm, const daybake_trace_options *opt,
                                const trace_sun *sun, float *visibility, daybake_error *err) {
  const sf_state *st = state;
  if (!isfinite(sun->tan_el)) {
    trace_visibility_all_lit(hm, visibility);
    return DAYBAKE_OK;
  }
  sf_ctx cx;
  memset(&cx, 0, sizeof cx);
  cx.st = st;
  cx.hm = hm;
  cx.opt = opt;
  cx.sun = sun;
  cx.visibility = visibility;
  sweep_geom_init(&cx.g, hm, opt->edge, sun->east, sun->south, sun->tan_el, opt->earth_radius_eff_m);
  cx.nn = cx.g.nn;
  cx.nm = cx.g.nm;
  cx.W = hm->width;
  cx.edge = opt->edge;
  cx.soft = opt->soft;
  cx.el_deg = sun->elevation_deg;
  cx.r_deg = opt->sun_radius_deg;
  cx.tan_lo = tan(db_rad(cx.el_deg - cx.r_deg));
  cx.tan_hi = cx.el_deg + cx.r_deg >= 90 ? INFINITY : tan(db_rad(cx.el_deg + cx.r_deg));
  cx.d_max = surf_max_distance(hm, cx.edge, sun->east, sun->south);
  sf_frame_init(&cx.fr, &cx.g, sun->tan_el, SF_NEAR_STEPS);
  sf_frame_band(&cx.fr, hm, st->band_scale);
  long ext = sweep_extension_steps(hm, &cx.g, cx.edge, SF_NEAR_STEPS, cx.d_max);
  cx.mv_first = cx.g.sa > 0 ? (long)cx.nm - 1 + ext : -ext;
  cx.nsteps = (long)cx.nm + ext;
  cx.heights = cx.g.x_major ? st->ht : hm->h;
  cx.isa = sf_isa(opt->max_isa);
  if (st->region_scale && !cx.soft && cx.fr.tau_b >= 0 && sf_band_regions(&cx, hm, err) != DAYBAKE_OK) {
    free(cx.major_one);
    return DAYBAKE_E_NOMEM;
  }
  if (sf_buffers_alloc(&cx, err) != DAYBAKE_OK) { free(cx.major_one); return DAYBAKE_E_NOMEM; }

  int nthreads = trace_threads(opt);
  if (nthreads > cx.nn / 256) nthreads = cx.nn / 256 > 1 ? cx.nn / 256 : 1;
  sweep_sync sync;
  sf_chunk *chunks = NULL;
  daybake_status s = sweep_sync_init(&sync, nthreads, 1, err);
  if (s == DAYBAKE_OK) {
    sync.force_line = sf_handover_line;
    chunks = db_calloc((size_t)nthreads, sizeof *chunks, err);
    if (!chunks) s = DAYBAKE_E_NOMEM;
    else {
      sf_chunks_init(&cx, chunks, nthreads);
#pragma omp parallel num_threads(nthreads)
      sf_thread(&cx, chunks, nthreads, &sync);
    }
    free(chunks);
    sweep_sync_free(&sync);
  }
  free(cx.buf);
  free(cx.mlist);
  free(cx.ring);
  free(cx.major_one);
  return s == DAYBAKE_OK ? DAYBAKE_OK : DAYBAKE_E_NOMEM;
}

const trace_method_ops trace_sweepfast_ops = { "sweepfast", sf_create, NULL, sf_shadow, sf_destroy, sf_bytes, NULL };
