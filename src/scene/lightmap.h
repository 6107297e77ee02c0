/* Lightmap composition shared by `daybake bake` and `daybake shade`:
 * L = ambient * sky * shadow_color + (1 - ambient) * visibility * max(0, N.L) * sun_color. */
#ifndef DAYBAKE_SCENE_LIGHTMAP_H
#define DAYBAKE_SCENE_LIGHTMAP_H

#include <stddef.h>

typedef struct lightmap_light {
  double ambient;          /* [0, 1] */
  double sun_rgb[3];       /* sun colour times its intensity for this frame */
  double shadow_rgb[3];    /* ambient (sky) light colour */
  int channels;            /* 1 (grey: the [0] components are used) or 3 */
} lightmap_light;

/* out has n*channels floats. slope (max(0, N.L)) and visibility may be NULL for a night frame
 * (ambient only); sky (sky-view factor) NULL means 1. Holes (NaN heights) give 0. Values are
 * clamped to [0, 1]. threads: OpenMP threads to use (0 = the calling thread's default); the bytes
 * do not depend on it. */
void lightmap_compose(const lightmap_light *light, const float *visibility, const float *slope,
                      const float *sky, const float *heights, size_t n, int threads, float *out);

#endif
