/* The generated default terrain: same seed -> same bytes (any thread count, and a recorded hash
 * for every machine), different seed -> different map, stored values in [0, 1], relief that
 * looks like mountains by simple statistics, large maps without trouble. */
#include <omp.h>
#include <stdint.h>

#include "daybake/terrain.h"
#include "terrain_test_util.h"

static daybake_heightmap generate(int w, int h, uint64_t seed, double scale, double offset) {
  return generate_map(w, h, seed, 0, scale, offset);
}

static void check_determinism(void) {
  /* 2600 x 300 interpolates the domain warp between nodes (step 2): cover that path too */
  const int sizes[2][2] = {{257, 129}, {2600, 300}};
  for (int s = 0; s < 2; s++) {
    int w = sizes[s][0], h = sizes[s][1];
    omp_set_num_threads(1);
    daybake_heightmap one = generate(w, h, 7, 1500.0, 200.0);
    omp_set_num_threads(2);
    daybake_heightmap two = generate(w, h, 7, 1500.0, 200.0);
    omp_set_num_threads(3); /* more threads than cores changes the schedule once more */
    daybake_heightmap three = generate(w, h, 7, 1500.0, 200.0);
    CHECK_MSG(same_bytes(&one, &two) && same_bytes(&one, &three), "%d x %d differs between thread counts", w, h);
    daybake_heightmap other = generate(w, h, 8, 1500.0, 200.0);
    CHECK(!same_bytes(&one, &other));
    if (one.h && other.h) {
      size_t differ = 0, n = (size_t)w * h;
      for (size_t k = 0; k < n; k++) differ += one.h[k] != other.h[k];
      CHECK_MSG(differ > n * 9 / 10, "seeds 7 and 8 share %zu of %zu samples", n - differ, n);
    }
    daybake_heightmap_free(&one);
    daybake_heightmap_free(&two);
    daybake_heightmap_free(&three);
    daybake_heightmap_free(&other);
  }
  omp_set_num_threads(2);
  /* Same bytes on every machine: integer hashing and IEEE + - * / only, no libm. This hash was
   * recorded when the generator was written; a change to the generator must update it (and say
   * so, since every baked default scene changes with it). */
  daybake_heightmap g = generate(257, 129, 42, 1000.0, 0.0);
  uint64_t hh = g.h ? hash_heights(&g) : 0;
  CHECK_MSG(hh == 0x3cdc99003ba65a71ull, "hash of generated 257 x 129 seed 42 is 0x%016llxull", (unsigned long long)hh);
  daybake_heightmap_free(&g);
}

static void check_range_and_shape(void) {
  const int W = 512, H = 512;
  const double relief = 2000.0, cell = 30.0;
  daybake_heightmap hm = generate(W, H, 1, relief, 150.0);
  if (!hm.h) return;
  CHECK(hm.dx == 30.0 && hm.dy == 30.0); /* cell_size 30 default */
  CHECK(hm.base == 150.0);
  CHECK(hm.hmin == 0.0f);
  CHECK(hm.hmax == (float)relief); /* stored spans [0, 1] exactly: height_scale is the relief */
  CHECK(hm.holes == 0);
  size_t n = (size_t)W * H, out_of_range = 0;
  for (size_t k = 0; k < n; k++)
    if (!(hm.h[k] >= 0.0f && hm.h[k] <= (float)relief)) out_of_range++;
  CHECK(out_of_range == 0);
  check_mountain_statistics("generated 512^2 (30 m, 2000 m relief)", &hm, relief, cell, 0);
  daybake_heightmap_free(&hm);

  /* negative scale: inverted, still [0, |scale|] above the base */
  daybake_heightmap inv = generate(64, 64, 1, -100.0, 0.0);
  daybake_heightmap pos = generate(64, 64, 1, 100.0, 0.0);
  if (inv.h && pos.h) {
    CHECK(inv.base == -100.0 && inv.hmax == 100.0f);
    CHECK_NEAR(inv.h[100], 100.0 - pos.h[100], 1e-4);
  }
  daybake_heightmap_free(&inv);
  daybake_heightmap_free(&pos);
}

static void check_sizes_and_options(void) {
  const int shapes[5][2] = {{1, 1}, {1, 9}, {9, 1}, {2, 2}, {300, 100}};
  for (int s = 0; s < 5; s++) {
    daybake_heightmap hm = generate(shapes[s][0], shapes[s][1], 3, 500.0, 0.0);
    if (!hm.h) continue;
    size_t n = (size_t)hm.width * hm.height, bad = 0;
    for (size_t k = 0; k < n; k++) bad += !(hm.h[k] >= 0.0f && hm.h[k] <= 500.0f);
    CHECK(bad == 0 && hm.width == shapes[s][0] && hm.height == shapes[s][1]);
    /* a single sample has no range to spread: stored 0 */
    if (n == 1) CHECK(hm.h[0] == 0.0f && hm.hmax == 0.0f);
    else CHECK(hm.hmax == 500.0f);
    daybake_heightmap_free(&hm);
  }
  daybake_terrain_options o;
  daybake_terrain_options_default(&o);
  daybake_heightmap hm;
  daybake_error err;
  o.cell_size = 0.0; /* "safe default" for generated terrain: 30 m */
  o.cell_size_y = 12.5;
  CHECK_OK(daybake_heightmap_generate(8, 8, 1, &o, &hm, &err), &err);
  CHECK(hm.dx == 30.0 && hm.dy == 12.5);
  daybake_heightmap_free(&hm);
  o.cell_size = -1.0;
  CHECK(daybake_heightmap_generate(8, 8, 1, &o, &hm, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "cell_size -1") != NULL);
  CHECK(daybake_heightmap_generate(0, 8, 1, NULL, &hm, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "0 x 8") != NULL);
  CHECK(daybake_heightmap_generate(8, 8, 1, NULL, &hm, &err) == DAYBAKE_OK);
  daybake_heightmap_free(&hm);
  /* The image size limit: the default (16384^2) refuses 16385 x 16384 from the size alone, naming
   * it; max_samples moves it either way; nothing is allocated or returned. */
  hm.h = (float *)&hm;
  CHECK(daybake_heightmap_generate(16385, 16384, 1, NULL, &hm, &err) == DAYBAKE_E_INVALID && hm.h == NULL);
  CHECK_MSG(strstr(err.message, "16385 x 16384") && strstr(err.message, "268435456"), "%s", err.message);
  CHECK(daybake_heightmap_generate(65536, 65536, 1, NULL, &hm, &err) == DAYBAKE_E_INVALID);
  daybake_terrain_options_default(&o);
  o.max_samples = 99;
  CHECK(daybake_heightmap_generate(10, 10, 1, &o, &hm, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "10 x 10") && strstr(err.message, "limit of 99"), "%s", err.message);
  o.max_samples = 100;
  CHECK_OK(daybake_heightmap_generate(10, 10, 1, &o, &hm, &err), &err);
  daybake_heightmap_free(&hm);
}

/* 4096^2 (16.8 M samples) generates and is sane; no timing asserted here (the lead's e2e test
 * covers the large one-frame bake). */
static void check_large(void) {
  daybake_heightmap hm = generate(4096, 4096, 99, 3000.0, 0.0);
  if (!hm.h) return;
  size_t n = (size_t)4096 * 4096, bad = 0;
  for (size_t k = 0; k < n; k++) bad += !(hm.h[k] >= 0.0f && hm.h[k] <= 3000.0f);
  CHECK(bad == 0);
  CHECK(hm.hmax == 3000.0f);
  CHECK(hm.h[0] != hm.h[n - 1]);
  daybake_heightmap_free(&hm);
}

int main(void) {
  check_determinism();
  check_range_and_shape();
  check_sizes_and_options();
  check_large();
  return test_done();
}
