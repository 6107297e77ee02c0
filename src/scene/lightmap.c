/* Lightmap composition: the one formula every frame goes through (see lightmap.h). */
#include <math.h>
#ifdef _OPENMP
#include <omp.h>
#else
static int omp_get_max_threads(void) { return 1; }
#endif

#include "scene/lightmap.h"

static inline float clamp01(double v) { return v <= 0 ? 0.0f : v >= 1 ? 1.0f : (float)v; }

void lightmap_compose(const lightmap_light *light, const float *visibility, const float *slope,
                      const float *sky, const float *heights, size_t n, int threads, float *out) {
  const double a = light->ambient, direct = 1.0 - light->ambient;
  const int c = light->channels;
  #pragma omp parallel for schedule(static) num_threads(threads > 0 ? threads : omp_get_max_threads())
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
