/* Lightmap composition: the one formula every frame goes through (see lightmap.h). */
#include <math.h>
#include <stdint.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#else
static int omp_get_max_threads(void) { return 1; }
#endif

#include "scene/lightmap.h"

static inline float clamp01(double v) { return v <= 0 ? 0.0f : v >= 1 ? 1.0f : (float)v; }

/* clamp01 without a branch: the float of v, its bits clamped as integers (positive floats order as
 * their bits do): a set sign (v <= 0, -0 included) gives +0, 1 and above give 1, NaN stays the NaN
 * (float)v is, as clamp01 gives; a v that rounds to 1 or to 0 is 1 or 0 in both. */
static inline float clamp01_bits(double v) {
  float f = (float)v;
  uint32_t x;
  memcpy(&x, &f, sizeof x);
  uint32_t nan = 0u - (uint32_t)((x & 0x7fffffffu) > 0x7f800000u);
  uint32_t c = (x < 0x3f800000u ? x : 0x3f800000u) & (0u - (uint32_t)(x < 0x80000000u));
  x = (x & nan) | (c & ~nan);
  memcpy(&f, &x, sizeof f);
  return f;
}

/* A lit grey frame of a map without holes, the common case: the formula of the general loop
 * below, term for term, in a loop the compiler vectorises. A grey frame composes in place over its
 * slope term: that loop reads the slope from out, so that the vectoriser's overlap check (out
 * against the other inputs) passes. */
static void compose_grey_lit(double a, double direct, double shadow, double sun, const float *visibility,
                             const float *slope, const float *sky, size_t n, int threads, float *out) {
  if (slope == out) {
    #pragma omp parallel for schedule(static) num_threads(threads)
    for (long long ii = 0; ii < (long long)n; ii++) {
      size_t i = (size_t)ii;
      double s = sky ? sky[i] : 1.0;
      double d = (double)visibility[i] * out[i];
      out[i] = clamp01_bits(a * s * shadow + direct * d * sun);
    }
    return;
  }
  #pragma omp parallel for schedule(static) num_threads(threads)
  for (long long ii = 0; ii < (long long)n; ii++) {
    size_t i = (size_t)ii;
    double s = sky ? sky[i] : 1.0;
    double d = (double)visibility[i] * slope[i];
    out[i] = clamp01_bits(a * s * shadow + direct * d * sun);
  }
}

void lightmap_compose(const lightmap_light *light, const float *visibility, const float *slope,
                      const float *sky, const float *heights, size_t n, int threads, float *out) {
  const double a = light->ambient, direct = 1.0 - light->ambient;
  const int c = light->channels;
  if (threads <= 0) threads = omp_get_max_threads();
  if (!heights && c == 1 && visibility && slope) {
    compose_grey_lit(a, direct, light->shadow_rgb[0], light->sun_rgb[0], visibility, slope, sky, n, threads, out);
    return;
  }
  #pragma omp parallel for schedule(static) num_threads(threads)
  for (long long ii = 0; ii < (long long)n; ii++) {
    size_t i = (size_t)ii;
    if (heights && isnan(heights[i])) {
      for (int k = 0; k < c; k++) out[i * c + k] = 0.0f;
      continue;
    }
    double s = sky ? sky[i] : 1.0;
    double d = (visibility && slope) ? (double)visibility[i] * slope[i] : 0.0;
    for (int k = 0; k < c; k++)
      out[i * c + k] = clamp01(a * s * light->shadow_rgb[k] + direct * d * light->sun_rgb[k]);
  }
}
