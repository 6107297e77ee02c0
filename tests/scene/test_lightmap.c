/* lightmap_compose: the vectorised path of a lit grey frame without holes (in place over the slope
 * term, as the bake calls it, and into another buffer) gives the general loop's bits, values that
 * clamp included (below 0, above 1, rounding to 1), with and without a sky-view factor. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "scene/lightmap.h"
#include "test.h"

static float ref_clamp01(double v) { return v <= 0 ? 0.0f : v >= 1 ? 1.0f : (float)v; }

int main(void) {
  enum { N = 4099 };
  static float vis[N], slope[N], sky[N], out[N], inplace[N];
  unsigned seed = 7;
  for (int i = 0; i < N; i++) {
    seed = seed * 1103515245u + 12345u;
    vis[i] = (seed >> 9) % 5 ? 1.0f : (float)((seed >> 12) % 100) / 100.0f;
    slope[i] = (float)((seed >> 16) % 10001) / 10000.0f;
    sky[i] = (float)((seed >> 4) % 1000) / 999.0f;
  }
  slope[1] = 1.0f - 1e-9f; /* rounds to 1 */
  int differ = 0;
  const double ambients[] = {0.2, 0.0, 1.0, 0.35};
  const double suns[] = {1.0, 2.5, 0.7, -0.5}; /* above 1 and below 0: both clamps */
  for (int q = 0; q < 4; q++)
    for (int use_sky = 0; use_sky < 2; use_sky++) {
      lightmap_light light = {.ambient = ambients[q], .sun_rgb = {suns[q]}, .shadow_rgb = {q == 2 ? 1.5 : 0.9},
                              .channels = 1};
      const float *s = use_sky ? sky : NULL;
      lightmap_compose(&light, vis, slope, s, NULL, N, 2, out);
      memcpy(inplace, slope, sizeof inplace);
      lightmap_compose(&light, vis, inplace, s, NULL, N, 1, inplace);
      for (int i = 0; i < N; i++) {
        double sv = s ? s[i] : 1.0, d = (double)vis[i] * slope[i];
        float want = ref_clamp01(light.ambient * sv * light.shadow_rgb[0] + (1.0 - light.ambient) * d * light.sun_rgb[0]);
        differ += memcmp(&want, &out[i], sizeof want) != 0;
        differ += memcmp(&want, &inplace[i], sizeof want) != 0;
      }
    }
  CHECK_MSG(differ == 0, "%d composed samples differ from the formula", differ);
  return test_done();
}
