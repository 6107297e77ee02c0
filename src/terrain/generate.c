/* The built-in default terrain: ridged multifractal gradient noise with domain warping and
 * slope-damped octaves (an erosion-like look). Integer hashing and double arithmetic with only
 * + - * / floor sqrt, so a seed gives the same bytes on every machine and thread count; optionally
 * periodic (wrapping lattices) so the map tiles. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal.h"
#include "terrain/terrain_internal.h"

/* GCC's ISO C mode already forbids contracting a*b+c into an FMA, which would round differently
 * on machines with and without FMA; say so explicitly for compilers and modes that do not. */
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

/* Shape of the generated relief (see README material: terrain). */
#define GEN_FEATURES 5.0     /* base wavelength = map's longer side / GEN_FEATURES */
#define GEN_MAX_OCTAVES 14   /* detail stops at a wavelength of ~4-8 samples or this many octaves */
#define GEN_PERSISTENCE 0.45 /* amplitude ratio between octaves (each is twice the frequency) */
#define GEN_WARP 0.25        /* domain-warp displacement, in base wavelengths */
#define GEN_RIDGE_GAIN 2.5   /* Musgrave's ridged-multifractal feedback gain */
#define GEN_VALLEY 0.12      /* ridge signal below which finer octaves fade out (smooth valleys) */
#define GEN_EROSION 0.3      /* how strongly accumulated slope damps the next octave */

typedef struct gen_seeds {
  uint32_t ridge[GEN_MAX_OCTAVES];
  double off_x[GEN_MAX_OCTAVES], off_y[GEN_MAX_OCTAVES];
  uint32_t warp_x, warp_y;
} gen_seeds;

/* The periodic map's lattices: per octave and axis, a whole number of lattice cells (p) across
 * the map and the lattice cells per base wavelength that gives (s = p / map side in base
 * wavelengths), for the ridged octaves and the warp's three. */
#define GEN_WARP_OCTAVES 3
typedef struct gen_torus {
  double sx[GEN_MAX_OCTAVES], sy[GEN_MAX_OCTAVES];
  int32_t px[GEN_MAX_OCTAVES], py[GEN_MAX_OCTAVES];
  double wsx[GEN_WARP_OCTAVES], wsy[GEN_WARP_OCTAVES];
  int32_t wpx[GEN_WARP_OCTAVES], wpy[GEN_WARP_OCTAVES];
} gen_torus;

static uint64_t splitmix64(uint64_t *state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/* lowbias32 (Chris Wellons' hash prospector): a cheap well-mixed 32-bit finaliser. */
static inline uint32_t mix32(uint32_t h) {
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

/* 8 unit gradients: axes and diagonals (the diagonal component written out, not computed). */
#define GEN_S 0.70710678118654752440
static const double grad_x[8] = {1, -1, 0, 0, GEN_S, -GEN_S, GEN_S, -GEN_S};
static const double grad_y[8] = {0, 0, 1, -1, GEN_S, GEN_S, -GEN_S, -GEN_S};

/* The row hash is already well mixed; one multiply spreads the column into the top 3 bits. */
static inline uint32_t corner_hash(uint32_t hx, uint32_t row_hash) { return ((hx ^ row_hash) * 0x2c1b3c6du) >> 29; }

/* floor() for |x| < 2^31 without a libm call (baseline x86-64 has no rounding instruction). */
static inline double floor_fast(double x) {
  double t = (double)(int32_t)x;
  return t > x ? t - 1.0 : t;
}

/* Gradient noise from the lattice corners ix0/ix1 x iy0/iy1 around a point at (fx, fy) in [0, 1)
 * within its cell, in about [-1, 1], with its analytic derivative (dx, dy) (Quilez's
 * formulation). The caller names the corners, so the same code serves the plain lattice and the
 * wrapped (periodic) one. */
static inline double noise_cell_d(double fx, double fy, uint32_t ix0, uint32_t ix1, uint32_t iy0, uint32_t iy1,
                                  uint32_t seed, double *ddx, double *ddy) {
  uint32_t r0 = mix32(iy0 * 0x9e3779b1u + seed), r1 = mix32(iy1 * 0x9e3779b1u + seed);
  uint32_t hx0 = ix0 * 0x85ebca6bu, hx1 = ix1 * 0x85ebca6bu;
  uint32_t ga = corner_hash(hx0, r0), gb = corner_hash(hx1, r0);
  uint32_t gc = corner_hash(hx0, r1), gd = corner_hash(hx1, r1);
  double va = grad_x[ga] * fx + grad_y[ga] * fy;
  double vb = grad_x[gb] * (fx - 1.0) + grad_y[gb] * fy;
  double vc = grad_x[gc] * fx + grad_y[gc] * (fy - 1.0);
  double vd = grad_x[gd] * (fx - 1.0) + grad_y[gd] * (fy - 1.0);
  double ux = fx * fx * fx * (fx * (fx * 6.0 - 15.0) + 10.0);
  double uy = fy * fy * fy * (fy * (fy * 6.0 - 15.0) + 10.0);
  double dux = 30.0 * fx * fx * (fx * (fx - 2.0) + 1.0);
  double duy = 30.0 * fy * fy * (fy * (fy - 2.0) + 1.0);
  double k = va - vb - vc + vd;
  double v = va + ux * (vb - va) + uy * (vc - va) + ux * uy * k;
  double gxk = grad_x[ga] - grad_x[gb] - grad_x[gc] + grad_x[gd];
  double gyk = grad_y[ga] - grad_y[gb] - grad_y[gc] + grad_y[gd];
  *ddx = 1.4142 * (grad_x[ga] + ux * (grad_x[gb] - grad_x[ga]) + uy * (grad_x[gc] - grad_x[ga]) + ux * uy * gxk +
                   dux * (uy * k + (vb - va)));
  *ddy = 1.4142 * (grad_y[ga] + ux * (grad_y[gb] - grad_y[ga]) + uy * (grad_y[gc] - grad_y[ga]) + ux * uy * gyk +
                   duy * (ux * k + (vc - va)));
  /* 2-D gradient noise peaks at sqrt(1/2) with unit gradients */
  return 1.4142 * v;
}

/* Gradient noise on the unbounded integer lattice. */
static inline double noise_d(double x, double y, uint32_t seed, double *ddx, double *ddy) {
  double fx0 = floor_fast(x), fy0 = floor_fast(y);
  uint32_t ix = (uint32_t)(int32_t)fx0, iy = (uint32_t)(int32_t)fy0;
  return noise_cell_d(x - fx0, y - fy0, ix, ix + 1u, iy, iy + 1u, seed, ddx, ddy);
}

/* Gradient noise on a lattice that wraps after px x py cells: periodic with period px in x and
 * py in y, exactly (the corners are the same integers, so the same gradients). */
static inline double noise_torus_d(double x, double y, int32_t px, int32_t py, uint32_t seed, double *ddx,
                                   double *ddy) {
  double fx0 = floor_fast(x), fy0 = floor_fast(y);
  int32_t ix = (int32_t)fx0 % px, iy = (int32_t)fy0 % py;
  ix += ix < 0 ? px : 0;
  iy += iy < 0 ? py : 0;
  int32_t ix1 = ix + 1 == px ? 0 : ix + 1, iy1 = iy + 1 == py ? 0 : iy + 1;
  return noise_cell_d(x - fx0, y - fy0, (uint32_t)ix, (uint32_t)ix1, (uint32_t)iy, (uint32_t)iy1, seed, ddx, ddy);
}

static inline double noise_value(double x, double y, uint32_t seed) {
  double a, b;
  return noise_d(x, y, seed, &a, &b);
}

/* Three-octave fBm for the domain warp, in about [-1, 1]. */
static inline double warp_fbm(double x, double y, uint32_t seed) {
  return 0.5714 * noise_value(x, y, seed) + 0.2857 * noise_value(2.0 * x + 17.31, 2.0 * y - 9.77, seed + 1u) +
         0.1429 * noise_value(4.0 * x - 4.13, 4.0 * y + 28.9, seed + 2u);
}

/* Domain-warp displacement at (x, y), in base wavelengths: bends the ridges so they do not line
 * up with the noise lattice. */
static inline void warp_at(double x, double y, const gen_seeds *s, double *wx, double *wy) {
  *wx = GEN_WARP * warp_fbm(x, y, s->warp_x);
  *wy = GEN_WARP * warp_fbm(x + 5.2, y + 1.3, s->warp_y);
}

/* Raw terrain value at the warped point (x, y), in base wavelengths; >= 0. */
static double ridged_at(double x, double y, int octaves, const gen_seeds *s) {
  double sum = 0.0, amp = 1.0, freq = 1.0, weight = 1.0, slope_x = 0.0, slope_y = 0.0;
  double px = x, py = y;
  for (int o = 0; o < octaves; o++) {
    double dnx, dny;
    double n = noise_d(px + s->off_x[o], py + s->off_y[o], s->ridge[o], &dnx, &dny);
    /* ridged: sharp crests where the noise crosses zero, squared for steep flanks */
    double r = 1.0 - (n < 0.0 ? -n : n);
    r *= r;
    r *= weight;
    /* slope of the plain noise so far, in base-wavelength units: steep places receive less fine
     * detail, as if eroded, while flats keep theirs (Quilez's derivative-damped fBm) */
    slope_x += amp * freq * dnx;
    slope_y += amp * freq * dny;
    sum += amp * r / (1.0 + GEN_EROSION * (slope_x * slope_x + slope_y * slope_y));
    /* Musgrave's feedback: detail follows the crests and fades out in the valleys, where the
     * octaves that would add exactly 0 are not evaluated at all */
    weight = (r - GEN_VALLEY) * GEN_RIDGE_GAIN;
    weight = weight > 1.0 ? 1.0 : (weight < 0.0 ? 0.0 : weight);
    if (weight == 0.0) break;
    amp *= GEN_PERSISTENCE;
    freq *= 2.0;
    /* lacunarity 2 with a rotation by atan(3/4): exact coefficients, lattice axes never align */
    double nx = 1.6 * px - 1.2 * py, ny = 1.2 * px + 1.6 * py;
    px = nx;
    py = ny;
  }
  /* squaring flattens the valley floors and sharpens the summits, as sediment and glaciers do */
  return sum * sum;
}

/* The periodic map's warp: the same three-octave fBm, each octave on its wrapping lattice. */
static inline double warp_fbm_torus(double x, double y, uint32_t seed, const gen_torus *t) {
  double a, b;
  return 0.5714 * noise_torus_d(x * t->wsx[0], y * t->wsy[0], t->wpx[0], t->wpy[0], seed, &a, &b) +
         0.2857 * noise_torus_d(x * t->wsx[1] + 17.31, y * t->wsy[1] - 9.77, t->wpx[1], t->wpy[1], seed + 1u, &a, &b) +
         0.1429 * noise_torus_d(x * t->wsx[2] - 4.13, y * t->wsy[2] + 28.9, t->wpx[2], t->wpy[2], seed + 2u, &a, &b);
}

static inline void warp_at_torus(double x, double y, const gen_seeds *s, const gen_torus *t, double *wx, double *wy) {
  *wx = GEN_WARP * warp_fbm_torus(x, y, s->warp_x, t);
  *wy = GEN_WARP * warp_fbm_torus(x + 5.2, y + 1.3, s->warp_y, t);
}

/* ridged_at for the periodic map. Its octaves cannot be rotated (a rotation would not keep the
 * lattice periods), so the per-octave offsets, whole-cell rounding of the frequencies and the
 * domain warp are what keep the ridges off the lattice axes. */
static double ridged_at_torus(double x, double y, int octaves, const gen_seeds *s, const gen_torus *t) {
  double sum = 0.0, amp = 1.0, weight = 1.0, slope_x = 0.0, slope_y = 0.0;
  for (int o = 0; o < octaves; o++) {
    double dnx, dny;
    double n = noise_torus_d(x * t->sx[o] + s->off_x[o], y * t->sy[o] + s->off_y[o], t->px[o], t->py[o], s->ridge[o],
                             &dnx, &dny);
    double r = 1.0 - (n < 0.0 ? -n : n);
    r *= r;
    r *= weight;
    slope_x += amp * t->sx[o] * dnx;
    slope_y += amp * t->sy[o] * dny;
    sum += amp * r / (1.0 + GEN_EROSION * (slope_x * slope_x + slope_y * slope_y));
    weight = (r - GEN_VALLEY) * GEN_RIDGE_GAIN;
    weight = weight > 1.0 ? 1.0 : (weight < 0.0 ? 0.0 : weight);
    if (weight == 0.0) break;
    amp *= GEN_PERSISTENCE;
  }
  return sum * sum;
}

/* Whole lattice cells across a side of `len` base wavelengths at `freq` cells per base
 * wavelength (at least 1), and the exact frequency that makes it. */
static void torus_axis(double len, double freq, int32_t *p, double *scale) {
  double cells = floor_fast(len * freq + 0.5);
  *p = cells < 1.0 ? 1 : (int32_t)cells;
  *scale = (double)*p / len;
}

static void torus_init(gen_torus *t, int width, int height, double inv) {
  const double lx = (double)width * inv, ly = (double)height * inv;
  double freq = 1.0;
  for (int o = 0; o < GEN_MAX_OCTAVES; o++, freq *= 2.0) {
    torus_axis(lx, freq, &t->px[o], &t->sx[o]);
    torus_axis(ly, freq, &t->py[o], &t->sy[o]);
  }
  freq = 1.0;
  for (int o = 0; o < GEN_WARP_OCTAVES; o++, freq *= 2.0) {
    torus_axis(lx, freq, &t->wpx[o], &t->wsx[o]);
    torus_axis(ly, freq, &t->wpy[o], &t->wsy[o]);
  }
}

/* Catmull-Rom through p0..p3 at t in [0, 1]: C1-continuous, so the interpolated warp leaves no
 * creases in the ridges. */
static inline double catmull_rom(double p0, double p1, double p2, double p3, double t) {
  return p1 + 0.5 * t * (p2 - p0 + t * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + t * (3.0 * (p1 - p2) + p3 - p0)));
}

/* One row of raw values. The warp varies slowly (shortest wavelength: a quarter of the base one),
 * so it is evaluated every `step` columns and interpolated, which saves 6 of ~16 noise
 * evaluations per sample on large maps; nodes[] holds 2 * (width / step + 4) doubles. */
static void generate_row(float *row, int width, int j, double inv, int step, int octaves, const gen_seeds *s,
                         const gen_torus *torus, double *nodes, float *lo, float *hi) {
  const double y = ((double)j + 0.5) * inv;
  float rlo = *lo, rhi = *hi;
  if (step == 1) {
    for (int i = 0; i < width; i++) {
      double x = ((double)i + 0.5) * inv, wx, wy;
      if (torus) warp_at_torus(x, y, s, torus, &wx, &wy);
      else warp_at(x, y, s, &wx, &wy);
      float v = (float)(torus ? ridged_at_torus(x + wx, y + wy, octaves, s, torus) : ridged_at(x + wx, y + wy, octaves, s));
      row[i] = v;
      rlo = v < rlo ? v : rlo;
      rhi = v > rhi ? v : rhi;
    }
  } else {
    /* nodes at columns (m - 1) * step for m = 0 .. count-1, covering [-step, width + 2 step] */
    int count = width / step + 4;
    for (int m = 0; m < count; m++) {
      double x = ((double)((m - 1) * step) + 0.5) * inv;
      if (torus) warp_at_torus(x, y, s, torus, &nodes[2 * m], &nodes[2 * m + 1]);
      else warp_at(x, y, s, &nodes[2 * m], &nodes[2 * m + 1]);
    }
    const double inv_step = 1.0 / (double)step;
    for (int i = 0; i < width; i++) {
      int m = i / step + 1; /* node at or left of column i */
      double t = (double)(i - (m - 1) * step) * inv_step;
      const double *q = nodes + 2 * (m - 1);
      double wx = catmull_rom(q[0], q[2], q[4], q[6], t);
      double wy = catmull_rom(q[1], q[3], q[5], q[7], t);
      double x = ((double)i + 0.5) * inv;
      float v = (float)(torus ? ridged_at_torus(x + wx, y + wy, octaves, s, torus) : ridged_at(x + wx, y + wy, octaves, s));
      row[i] = v;
      rlo = v < rlo ? v : rlo;
      rhi = v > rhi ? v : rhi;
    }
  }
  *lo = rlo;
  *hi = rhi;
}

/* Every sample is a function of (i, j) and the seed alone, so any rows can be made on their own
 * (a tile's window); only the [0, 1] normalisation needs the whole map's raw range. */
daybake_status terrain_generate_raw(int width, int height, uint64_t seed, int periodic, int row0, int rows,
                                    float *h, float *lo_out, float *hi_out, daybake_error *err) {
  gen_seeds s;
  uint64_t state = seed;
  for (int o = 0; o < GEN_MAX_OCTAVES; o++) {
    uint64_t a = splitmix64(&state);
    s.ridge[o] = (uint32_t)a;
    /* offsets in [0, 1024) base wavelengths, as exact multiples of 2^-20 */
    s.off_x[o] = (double)((a >> 32) & 0x3fffffffu) / 1048576.0;
    s.off_y[o] = (double)(splitmix64(&state) & 0x3fffffffu) / 1048576.0;
  }
  s.warp_x = (uint32_t)splitmix64(&state);
  s.warp_y = (uint32_t)splitmix64(&state);

  /* Features scale with the map, so one seed is the same landscape at every resolution; octaves
   * continue down to a wavelength of 4..8 samples (finer would only alias). */
  long side = width > height ? width : height;
  int octaves = 1;
  for (double wl = (double)side / GEN_FEATURES; wl >= 8.0 && octaves < GEN_MAX_OCTAVES; wl *= 0.5) octaves++;
  const double inv = GEN_FEATURES / (double)side;
  gen_torus torus;
  if (periodic) torus_init(&torus, width, height, inv);

  /* warp nodes every `step` columns: a power of two near 1/64 of the warp's shortest wavelength */
  int step = 1;
  while (step < 64 && (double)(2 * step) * 64.0 <= (double)side / GEN_FEATURES / 4.0) step *= 2;

  float lo = FLT_MAX, hi = -FLT_MAX;
  int nomem = 0;
#pragma omp parallel reduction(min : lo) reduction(max : hi)
  {
    double *nodes = step > 1 ? malloc(sizeof(double) * 2 * (size_t)(width / step + 4)) : NULL;
    int usable = step == 1 || nodes;
    if (!usable) {
#pragma omp atomic write
      nomem = 1;
    }
#pragma omp for schedule(dynamic, 16)
    for (int j = row0; j < row0 + rows; j++) {
      if (!usable) continue;
      generate_row(h + (size_t)(j - row0) * (size_t)width, width, j, inv, step, octaves, &s, periodic ? &torus : NULL,
                   nodes, &lo, &hi);
    }
    free(nodes);
  }
  if (nomem) return db_fail(err, DAYBAKE_E_NOMEM, "generated terrain %d x %d: cannot allocate a row buffer", width, height);
  *lo_out = lo;
  *hi_out = hi;
  return DAYBAKE_OK;
}

daybake_status daybake_heightmap_generate(int width, int height, uint64_t seed,
                                          const daybake_terrain_options *opt,
                                          daybake_heightmap *out, daybake_error *err) {
  if (!out) return db_fail(err, DAYBAKE_E_INVALID, "terrain: no heightmap to generate into");
  memset(out, 0, sizeof *out);
  terrain_resolved r;
  daybake_status st = terrain_resolve_options(opt, 1, &r, err);
  if (st != DAYBAKE_OK) return db_fail_prefix(err, st, "generated terrain: ");
  st = terrain_check_size(width, height, "generated terrain", err);
  if (st != DAYBAKE_OK) return st;
  /* the loaders' image size limit, so a size typed by mistake is refused, not 16 GiB allocated */
  const long long limit = opt && opt->max_samples > 0 ? opt->max_samples : DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
  if ((long long)width * (long long)height > limit)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "terrain: generated terrain of %d x %d samples is more than the image size limit of %lld "
                   "(raise it with --max-image-samples)", width, height, limit);
  const int periodic = opt ? opt->periodic : 0;
  if (periodic != 0 && periodic != 1)
    return db_fail(err, DAYBAKE_E_INVALID, "generated terrain: periodic %d must be 0 or 1", periodic);
  size_t n = (size_t)width * (size_t)height;
  float *h = db_alloc(n, sizeof(float), err);
  if (!h) return db_fail_prefix(err, DAYBAKE_E_NOMEM, "generated terrain %d x %d: ", width, height);
  float lo, hi;
  if ((st = terrain_generate_raw(width, height, seed, periodic, 0, height, h, &lo, &hi, err)) != DAYBAKE_OK) {
    free(h);
    return st;
  }

  /* stored = (raw - min) / (max - min) spans [0, 1] exactly, so height_scale is the relief */
  const double raw_lo = lo, raw_span = (double)hi - (double)lo;
  const double scale = r.scale, offset = r.offset;
  const double base = terrain_generated_base(scale, offset);
  float fmax = 0.0f;
  long long nn = (long long)n;
#pragma omp parallel for reduction(max : fmax) schedule(static)
  for (long long k = 0; k < nn; k++) {
    float v = terrain_generated_height(h[k], raw_lo, raw_span, scale, offset, base);
    h[k] = v;
    fmax = v > fmax ? v : fmax;
  }
  out->width = width;
  out->height = height;
  out->dx = r.dx;
  out->dy = r.dy;
  out->base = base;
  out->h = h;
  out->hmin = 0.0f;
  out->hmax = fmax;
  out->holes = 0;
  return DAYBAKE_OK;
}
