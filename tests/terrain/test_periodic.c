/* The periodic generated terrain (opt.periodic = 1, for terrain.edge = wrap): continuous across
 * the wrap in both axes (and the plain map is not, so the check can fail), same bytes for any
 * thread count and a recorded hash, [0, 1] span, non-square maps, still mountain-like. */
#include <omp.h>
#include <stdint.h>

#include "daybake/terrain.h"
#include "terrain_test_util.h"

static daybake_heightmap generate(int w, int h, uint64_t seed, int periodic, double scale) {
  return generate_map(w, h, seed, periodic, scale, 0.0);
}

/* Height steps across one axis (columns: rows = 0; rows: rows = 1): the largest |step| between
 * neighbouring columns (rows) inside the map and over the wrap (last to first), and the mean
 * |step| of each neighbouring pair: the largest such mean inside the map and the wrap's. */
typedef struct seam_stats {
  double interior_max, interior_pair_mean_max, seam_max, seam_mean;
} seam_stats;

static seam_stats seam_across(const daybake_heightmap *hm, int rows) {
  const int w = hm->width, h = hm->height;
  const int pairs = rows ? h : w, len = rows ? w : h; /* pair b is line b vs line (b + 1) % pairs */
  seam_stats s = {0, 0, 0, 0};
  for (int b = 0; b < pairs; b++) {
    int c = (b + 1) % pairs;
    double sum = 0.0, mx = 0.0;
    for (int a = 0; a < len; a++) {
      size_t kb = rows ? (size_t)b * w + a : (size_t)a * w + b, kc = rows ? (size_t)c * w + a : (size_t)a * w + c;
      double d = fabs((double)hm->h[kc] - hm->h[kb]);
      sum += d;
      mx = d > mx ? d : mx;
    }
    double mean = sum / len;
    if (c == 0) {
      s.seam_max = mx;
      s.seam_mean = mean;
    } else {
      s.interior_max = mx > s.interior_max ? mx : s.interior_max;
      s.interior_pair_mean_max = mean > s.interior_pair_mean_max ? mean : s.interior_pair_mean_max;
    }
  }
  return s;
}

/* Continuous across the wrap in the given axis: the wrap's largest step is at most 1.5x the
 * largest between neighbouring columns (rows) inside the map, and its mean step at most 1.25x
 * that of the roughest neighbouring pair inside. */
static int tiles_across(const daybake_heightmap *hm, int rows, const char *what) {
  seam_stats s = seam_across(hm, rows);
  fprintf(stderr,
          "%s %d x %d, %s: max step inside %.4f, over the wrap %.4f (%.2fx); mean step of the roughest pair inside "
          "%.4f, over the wrap %.4f (%.2fx)\n",
          what, hm->width, hm->height, rows ? "row H-1 -> row 0      " : "column W-1 -> column 0", s.interior_max,
          s.seam_max, s.seam_max / s.interior_max, s.interior_pair_mean_max, s.seam_mean,
          s.seam_mean / s.interior_pair_mean_max);
  return s.seam_max <= 1.5 * s.interior_max && s.seam_mean <= 1.25 * s.interior_pair_mean_max;
}

static void check_seams(void) {
  /* 2600 x 300 interpolates the domain warp between nodes (step 2), whose node grid does not
   * line up with the wrap: that path must tile too */
  const int sizes[4][2] = {{257, 129}, {256, 256}, {96, 64}, {2600, 300}};
  for (int k = 0; k < 4; k++) {
    int w = sizes[k][0], h = sizes[k][1];
    daybake_heightmap per = generate(w, h, 42, 1, 1.0);
    daybake_heightmap plain = generate(w, h, 42, 0, 1.0);
    for (int rows = 0; rows < 2; rows++) {
      if (per.h) CHECK_MSG(tiles_across(&per, rows, "periodic"), "periodic %d x %d shows a seam (rows %d)", w, h, rows);
      /* the check can fail: the plain map has a step at its wrap */
      if (plain.h)
        CHECK_MSG(!tiles_across(&plain, rows, "plain   "), "plain %d x %d passes the seam check (rows %d)", w, h, rows);
    }
    daybake_heightmap_free(&per);
    daybake_heightmap_free(&plain);
  }
  /* several seeds: the margin is not luck of one landscape */
  for (uint64_t seed = 1; seed <= 6; seed++) {
    daybake_heightmap per = generate(200, 120, seed, 1, 1.0);
    for (int rows = 0; rows < 2; rows++)
      if (per.h)
        CHECK_MSG(tiles_across(&per, rows, "periodic"), "periodic 200 x 120 seed %llu shows a seam (rows %d)",
                  (unsigned long long)seed, rows);
    daybake_heightmap_free(&per);
  }
}

static void check_determinism_and_range(void) {
  const int sizes[3][2] = {{257, 129}, {96, 64}, {2600, 300}};
  for (int k = 0; k < 3; k++) {
    int w = sizes[k][0], h = sizes[k][1];
    omp_set_num_threads(1);
    daybake_heightmap one = generate(w, h, 7, 1, 1500.0);
    omp_set_num_threads(2);
    daybake_heightmap two = generate(w, h, 7, 1, 1500.0);
    omp_set_num_threads(3);
    daybake_heightmap three = generate(w, h, 7, 1, 1500.0);
    CHECK_MSG(same_bytes(&one, &two) && same_bytes(&one, &three), "periodic %d x %d differs between thread counts", w,
              h);
    daybake_heightmap plain = generate(w, h, 7, 0, 1500.0);
    CHECK(!same_bytes(&one, &plain));
    if (one.h) {
      size_t n = (size_t)w * h, bad = 0;
      for (size_t i = 0; i < n; i++) bad += !(one.h[i] >= 0.0f && one.h[i] <= 1500.0f);
      CHECK(bad == 0);
      CHECK(one.hmin == 0.0f && one.hmax == 1500.0f); /* stored spans [0, 1] exactly */
      CHECK(one.base == 0.0 && one.holes == 0);
    }
    daybake_heightmap_free(&one);
    daybake_heightmap_free(&two);
    daybake_heightmap_free(&three);
    daybake_heightmap_free(&plain);
  }
  omp_set_num_threads(2);
  /* Same bytes on every machine (integer hashing, + - * / only). Recorded when the periodic
   * generator was written; a change to it must update this value and say so. */
  daybake_heightmap g = generate(256, 128, 42, 1, 1000.0);
  uint64_t hh = g.h ? hash_heights(&g) : 0;
  CHECK_MSG(hh == 0x21fae5e9a1c2d75full, "hash of periodic 256 x 128 seed 42 is 0x%016llxull", (unsigned long long)hh);
  daybake_heightmap_free(&g);

  /* tiny maps: a lattice period of one cell still works */
  const int tiny[4][2] = {{1, 1}, {1, 9}, {9, 1}, {2, 2}};
  for (int k = 0; k < 4; k++) {
    daybake_heightmap hm = generate(tiny[k][0], tiny[k][1], 3, 1, 500.0);
    if (!hm.h) continue;
    size_t n = (size_t)hm.width * hm.height, bad = 0;
    for (size_t i = 0; i < n; i++) bad += !(hm.h[i] >= 0.0f && hm.h[i] <= 500.0f);
    CHECK(bad == 0);
    CHECK(hm.hmax == (n == 1 ? 0.0f : 500.0f)); /* a single sample has no range to spread */
    daybake_heightmap_free(&hm);
  }

  daybake_terrain_options o;
  daybake_terrain_options_default(&o);
  CHECK(o.periodic == 0);
  o.periodic = 2;
  daybake_heightmap hm;
  daybake_error err;
  CHECK(daybake_heightmap_generate(8, 8, 1, &o, &hm, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "periodic 2") != NULL);
}

/* The same statistics of a mountain range as the plain map's test (test_generate.c). */
static void check_shape(void) {
  const int W = 512, H = 512;
  const double relief = 2000.0, cell = 30.0;
  daybake_heightmap hm = generate(W, H, 1, 1, relief);
  if (!hm.h) return;
  check_mountain_statistics("periodic 512^2 (30 m, 2000 m relief)", &hm, relief, cell, 1);
  daybake_heightmap_free(&hm);
}

int main(void) {
  check_seams();
  check_determinism_and_range();
  check_shape();
  return test_done();
}
