/* The slope term max(0, N.L): N from the heightmap gradient, by central differences (one-sided
 * at open edges and beside holes) or Horn's 3x3 operator (as gdaldem hillshade -alg Horn), with
 * the tracer's edge modes for the samples beyond the map. Computed in double, stored as float. */
#include <math.h>
#ifdef __SSE2__
#include <immintrin.h>
#endif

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

/* max(0, N.L) of the gradient (gx, gz), N = (-gx, 1, -gz) / |.| in (east, up, south). */
static inline float slope_shade(double gx, double gz, double le, double ly, double ls) {
  double ndotl = (-gx * le + ly - gz * ls) / sqrt(gx * gx + gz * gz + 1.0);
  return ndotl > 0 ? (float)ndotl : 0.0f;
}

/* Sample (i, j) through the edge mode: the definition, for every sample. */
static float slope_sample(const daybake_heightmap *hm, daybake_normal_alg alg, daybake_edge edge, long i, long j,
                          double le, double ly, double ls) {
  const double dx = hm->dx, dy = hm->dy;
  double c = hm->h[(size_t)j * (size_t)hm->width + (size_t)i];
  if (isnan(c)) return 0.0f;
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
  return slope_shade(gx, gz, le, ly, ls);
}

/* Central differences of interior samples i0 .. (a multiple of the lanes) of row j, vector
 * lanes at a time, with slope_shade's operations in its order (-gx a sign flip, no FMA), so every
 * lane has the scalar bits; ndotl > 0 ? (float)ndotl : 0 is the float's bits kept where they are
 * a positive number (not -0, not NaN). A group with a hole among its samples or their neighbours
 * goes through slope_sample. Returns the first sample not done. (The division and square root
 * per sample are what a frame's slope term costs: lanes divide several at once.) */
#ifdef __SSE2__
static long slope_central_sse2(const daybake_heightmap *hm, daybake_edge edge, long j, double le, double ly,
                               double ls, float *out) {
  const long W = hm->width;
  const float *n = hm->h + (size_t)(j - 1) * (size_t)W, *r = n + W, *s = r + W;
  const __m128d vdx = _mm_set1_pd(2 * hm->dx), vdy = _mm_set1_pd(2 * hm->dy), vle = _mm_set1_pd(le),
                vly = _mm_set1_pd(ly), vls = _mm_set1_pd(ls), one = _mm_set1_pd(1.0), neg = _mm_set1_pd(-0.0);
  long i = 1;
  for (; i + 4 <= W - 1; i += 4) {
    __m128 c = _mm_loadu_ps(r + i), m = _mm_loadu_ps(r + i - 1), p = _mm_loadu_ps(r + i + 1), u = _mm_loadu_ps(n + i),
           d = _mm_loadu_ps(s + i);
    __m128 hole = _mm_or_ps(_mm_or_ps(_mm_cmpunord_ps(c, c), _mm_cmpunord_ps(m, p)), _mm_cmpunord_ps(u, d));
    if (_mm_movemask_ps(hole)) {
      for (int k = 0; k < 4; k++) out[i + k] = slope_sample(hm, DAYBAKE_NORMAL_CENTRAL, edge, i + k, j, le, ly, ls);
      continue;
    }
    __m128 f[2];
    for (int h = 0; h < 2; h++) { /* lanes 0-1, then 2-3 */
      __m128d dm = _mm_cvtps_pd(m), dp = _mm_cvtps_pd(p), du = _mm_cvtps_pd(u), dd = _mm_cvtps_pd(d);
      __m128d gx = _mm_div_pd(_mm_sub_pd(dp, dm), vdx), gz = _mm_div_pd(_mm_sub_pd(dd, du), vdy);
      __m128d num = _mm_sub_pd(_mm_add_pd(_mm_mul_pd(_mm_xor_pd(gx, neg), vle), vly), _mm_mul_pd(gz, vls));
      __m128d q = _mm_add_pd(_mm_add_pd(_mm_mul_pd(gx, gx), _mm_mul_pd(gz, gz)), one);
      f[h] = _mm_cvtpd_ps(_mm_div_pd(num, _mm_sqrt_pd(q)));
      m = _mm_movehl_ps(m, m);
      p = _mm_movehl_ps(p, p);
      u = _mm_movehl_ps(u, u);
      d = _mm_movehl_ps(d, d);
    }
    __m128 v = _mm_movelh_ps(f[0], f[1]);
    __m128i b = _mm_castps_si128(v);
    b = _mm_and_si128(b, _mm_cmpgt_epi32(b, _mm_setzero_si128()));
    b = _mm_and_si128(b, _mm_castps_si128(_mm_cmpord_ps(v, v)));
    _mm_storeu_si128((__m128i *)(void *)(out + i), b);
  }
  return i;
}

#if defined(__GNUC__) && defined(__x86_64__)
#define SLOPE_AVX2 1
/* Four lanes of double: AVX2 without FMA (the target has none, so nothing is contracted). */
__attribute__((target("avx2"))) static long slope_central_avx2(const daybake_heightmap *hm, daybake_edge edge, long j,
                                                               double le, double ly, double ls, float *out) {
  const long W = hm->width;
  const float *n = hm->h + (size_t)(j - 1) * (size_t)W, *r = n + W, *s = r + W;
  const __m256d vdx = _mm256_set1_pd(2 * hm->dx), vdy = _mm256_set1_pd(2 * hm->dy), vle = _mm256_set1_pd(le),
                vly = _mm256_set1_pd(ly), vls = _mm256_set1_pd(ls), one = _mm256_set1_pd(1.0),
                neg = _mm256_set1_pd(-0.0);
  long i = 1;
  for (; i + 4 <= W - 1; i += 4) {
    __m128 c = _mm_loadu_ps(r + i), m = _mm_loadu_ps(r + i - 1), p = _mm_loadu_ps(r + i + 1), u = _mm_loadu_ps(n + i),
           d = _mm_loadu_ps(s + i);
    __m128 hole = _mm_or_ps(_mm_or_ps(_mm_cmpunord_ps(c, c), _mm_cmpunord_ps(m, p)), _mm_cmpunord_ps(u, d));
    if (_mm_movemask_ps(hole)) {
      for (int k = 0; k < 4; k++) out[i + k] = slope_sample(hm, DAYBAKE_NORMAL_CENTRAL, edge, i + k, j, le, ly, ls);
      continue;
    }
    __m256d gx = _mm256_div_pd(_mm256_sub_pd(_mm256_cvtps_pd(p), _mm256_cvtps_pd(m)), vdx);
    __m256d gz = _mm256_div_pd(_mm256_sub_pd(_mm256_cvtps_pd(d), _mm256_cvtps_pd(u)), vdy);
    __m256d num = _mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_xor_pd(gx, neg), vle), vly), _mm256_mul_pd(gz, vls));
    __m256d q = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(gx, gx), _mm256_mul_pd(gz, gz)), one);
    __m128 v = _mm256_cvtpd_ps(_mm256_div_pd(num, _mm256_sqrt_pd(q)));
    __m128i b = _mm_castps_si128(v);
    b = _mm_and_si128(b, _mm_cmpgt_epi32(b, _mm_setzero_si128()));
    b = _mm_and_si128(b, _mm_castps_si128(_mm_cmpord_ps(v, v)));
    _mm_storeu_si128((__m128i *)(void *)(out + i), b);
  }
  return i;
}
#endif
#endif

/* The widest central-difference kernel this CPU runs: 2 AVX2, 1 SSE2, 0 none (scalar). */
static int slope_isa(void) {
#ifdef SLOPE_AVX2
  if (__builtin_cpu_supports("avx2")) return 2;
#endif
#ifdef __SSE2__
  return 1;
#else
  return 0;
#endif
}

/* Row j of an interior row (0 < j < H - 1) of a map at least 3 samples wide: the samples whose
 * neighbours are all in the map and present are computed from the rows directly, with the
 * definition's arithmetic (a present neighbour is the sample itself under every edge mode, and
 * central and horn_fill keep every value they are given), so the bits are the definition's;
 * the edge columns and any sample beside a hole go through slope_sample. Every frame computes
 * this, and the edge-mode lookups of slope_sample were most of its time. */
static void slope_interior_row(const daybake_heightmap *hm, daybake_normal_alg alg, daybake_edge edge, long j,
                               double le, double ly, double ls, int isa, float *out) {
  const long W = hm->width;
  const double dx2 = 2 * hm->dx, dy2 = 2 * hm->dy, dx8 = 8 * hm->dx, dy8 = 8 * hm->dy;
  const float *n = hm->h + (size_t)(j - 1) * (size_t)W, *r = n + W, *s = r + W;
  out[0] = slope_sample(hm, alg, edge, 0, j, le, ly, ls);
  long i0 = 1;
#ifdef __SSE2__
  if (alg == DAYBAKE_NORMAL_CENTRAL && isa >= 1) {
#ifdef SLOPE_AVX2
    if (isa >= 2) i0 = slope_central_avx2(hm, edge, j, le, ly, ls, out);
    else
#endif
      i0 = slope_central_sse2(hm, edge, j, le, ly, ls, out);
  }
#endif
  (void)isa;
  for (long i = i0; i < W - 1; i++) {
    double c = r[i];
    if (alg == DAYBAKE_NORMAL_CENTRAL) {
      double m = r[i - 1], p = r[i + 1], u = n[i], d = s[i];
      if (isnan(c) || isnan(m) || isnan(p) || isnan(u) || isnan(d)) {
        out[i] = slope_sample(hm, alg, edge, i, j, le, ly, ls);
        continue;
      }
      out[i] = slope_shade((p - m) / dx2, (d - u) / dy2, le, ly, ls);
    } else {
      double f0 = n[i - 1], f1 = n[i], f2 = n[i + 1], f3 = r[i - 1], f5 = r[i + 1], f6 = s[i - 1], f7 = s[i],
             f8 = s[i + 1];
      if (isnan(c) || isnan(f0) || isnan(f1) || isnan(f2) || isnan(f3) || isnan(f5) || isnan(f6) || isnan(f7) ||
          isnan(f8)) {
        out[i] = slope_sample(hm, alg, edge, i, j, le, ly, ls);
        continue;
      }
      out[i] = slope_shade(((f2 + 2 * f5 + f8) - (f0 + 2 * f3 + f6)) / dx8,
                           ((f6 + 2 * f7 + f8) - (f0 + 2 * f1 + f2)) / dy8, le, ly, ls);
    }
  }
  out[W - 1] = slope_sample(hm, alg, edge, W - 1, j, le, ly, ls);
}

daybake_status daybake_slope(const daybake_heightmap *hm, daybake_normal_alg alg, daybake_edge edge,
                             double azimuth_deg, double elevation_deg, float *out, daybake_error *err) {
  return trace_slope_threads(hm, alg, edge, azimuth_deg, elevation_deg, 0, out, err);
}

daybake_status trace_slope_threads(const daybake_heightmap *hm, daybake_normal_alg alg, daybake_edge edge,
                                   double azimuth_deg, double elevation_deg, int threads, float *out,
                                   daybake_error *err) {
  return trace_slope_isa(hm, alg, edge, azimuth_deg, elevation_deg, threads, 0, out, err);
}

daybake_status trace_slope_isa(const daybake_heightmap *hm, daybake_normal_alg alg, daybake_edge edge,
                               double azimuth_deg, double elevation_deg, int threads, int max_isa, float *out,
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

  daybake_trace_options nt = {.threads = threads};
  const int isa = max_isa < 0 ? 0 : max_isa == 0 || slope_isa() < max_isa ? slope_isa() : max_isa;
#pragma omp parallel for schedule(static) num_threads(trace_threads(&nt))
  for (long j = 0; j < H; j++) {
    float *row = out + (size_t)j * (size_t)W;
    if (j > 0 && j < H - 1 && W >= 3 && max_isa >= -1) {
      slope_interior_row(hm, alg, edge, j, le, ly, ls, isa, row);
      continue;
    }
    for (long i = 0; i < W; i++) row[i] = slope_sample(hm, alg, edge, i, j, le, ly, ls);
  }
  return DAYBAKE_OK;
}
