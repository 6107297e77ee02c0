/* Helpers shared by the generated-terrain tests: a host-independent hash of the heights, byte
 * equality of two maps, generation with the options the tests vary, and the statistics a
 * mountain range must have. */
#ifndef TERRAIN_TEST_UTIL_H
#define TERRAIN_TEST_UTIL_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "daybake/terrain.h"
#include "test.h"

/* FNV-1a over the float bit patterns, byte order fixed so the value is the same on every host. */
static inline uint64_t hash_heights(const daybake_heightmap *hm) {
  uint64_t h = 1469598103934665603ull;
  size_t n = (size_t)hm->width * hm->height;
  for (size_t k = 0; k < n; k++) {
    uint32_t b;
    memcpy(&b, &hm->h[k], 4);
    for (int s = 0; s < 32; s += 8) {
      h ^= (b >> s) & 0xffu;
      h *= 1099511628211ull;
    }
  }
  return h;
}

static inline daybake_heightmap generate_map(int w, int h, uint64_t seed, int periodic, double scale,
                                             double offset) {
  daybake_terrain_options o;
  daybake_terrain_options_default(&o);
  o.height_scale = scale;
  o.height_offset = offset;
  o.periodic = periodic;
  daybake_heightmap hm;
  daybake_error err;
  CHECK_OK(daybake_heightmap_generate(w, h, seed, &o, &hm, &err), &err);
  return hm;
}

static inline int same_bytes(const daybake_heightmap *a, const daybake_heightmap *b) {
  return a->h && b->h && a->width == b->width && a->height == b->height && a->base == b->base &&
         memcmp(a->h, b->h, sizeof(float) * (size_t)a->width * a->height) == 0;
}

/* Statistics of a mountain range, not of noise or a plane, on a map of `relief` metres and `cell`
 * metre cells: heights spread over the relief; slopes mostly moderate with some steep flanks;
 * neighbours strongly correlated (smooth at the sample scale); valleys (low third) flatter than
 * the summits (high third). wrap: the map is periodic, so neighbours are taken over the wrap and
 * every sample counts; otherwise the interior. `label` names the map in the printed summary. */
static inline void check_mountain_statistics(const char *label, const daybake_heightmap *hm, double relief,
                                             double cell, int wrap) {
  const int W = hm->width, H = hm->height;
  const size_t n = (size_t)W * H;
  double sum = 0.0, sum2 = 0.0;
  for (size_t k = 0; k < n; k++) {
    sum += hm->h[k];
    sum2 += (double)hm->h[k] * hm->h[k];
  }
  double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
  CHECK_MSG(sd > 0.08 * relief && sd < 0.4 * relief, "height std dev %.1f m of %.0f m relief", sd, relief);
  double slope_sum = 0.0, steep = 0.0, low_slope = 0.0, high_slope = 0.0, corr_num = 0.0;
  size_t cells = 0, low = 0, high = 0;
  const int m = wrap ? 0 : 1;
  for (int j = m; j < H - m; j++)
    for (int i = m; i < W - m; i++) {
      size_t k = (size_t)j * W + i;
      size_t e = (size_t)j * W + (i + 1) % W, wv = (size_t)j * W + (i + W - 1) % W;
      size_t s = (size_t)((j + 1) % H) * W + i, nv = (size_t)((j + H - 1) % H) * W + i;
      double gx = (hm->h[e] - hm->h[wv]) / (2 * cell), gz = (hm->h[s] - hm->h[nv]) / (2 * cell);
      double deg = atan(sqrt(gx * gx + gz * gz)) * 180.0 / 3.14159265358979;
      slope_sum += deg;
      steep += deg > 30.0;
      if (hm->h[k] < relief / 3) { low_slope += deg; low++; }
      if (hm->h[k] > relief * 2 / 3) { high_slope += deg; high++; }
      corr_num += (hm->h[k] - mean) * (hm->h[e] - mean);
      cells++;
    }
  double mean_slope = slope_sum / cells, steep_frac = steep / cells;
  double lag1 = corr_num / cells / (sd * sd);
  fprintf(stderr, "%s: sd %.0f m, mean slope %.1f deg, >30 deg %.1f%%, lag-1 corr %.4f, slope low/high third %.1f/%.1f deg\n",
          label, sd, mean_slope, 100 * steep_frac, lag1, low ? low_slope / low : 0, high ? high_slope / high : 0);
  CHECK(mean_slope > 5.0 && mean_slope < 45.0);
  CHECK(steep_frac > 0.01 && steep_frac < 0.6);
  CHECK(lag1 > 0.95);
  CHECK(low > 0 && high > 0 && low_slope / low < high_slope / high);
}

#endif
