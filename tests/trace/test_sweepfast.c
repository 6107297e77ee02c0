/* Method sweepfast against the exact reference: both real DEMs (cropped to keep the test fast)
 * at low and high sun, on and off the axes, soft shadows, curvature, clamp/wrap edges, and the
 * same bytes whatever the thread count or vector width (SSE2, AVX2, AVX-512). Bounds: <= 0.3% of
 * sun-facing samples on the crops (measured <= 0.11% on the full DEMs, 2..70 deg, README tables). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <omp.h>
#include <time.h>

#include "trace_scenes.h"
#include "trace/trace_internal.h"

/* Generated terrain of w x h samples, 30 m cells, `relief` metres. */
static daybake_heightmap generated(int w, int h, int seed, double relief) {
  daybake_terrain_options to;
  daybake_terrain_options_default(&to);
  to.cell_size = 30.0;
  to.height_scale = relief;
  daybake_heightmap hm;
  daybake_error err;
  CHECK_OK(daybake_heightmap_generate(w, h, seed, &to, &hm, &err), &err);
  return hm;
}

/* Every kernel width the CPU has gives the SSE2 kernel's bytes: generated relief at low and high,
 * on- and off-axis suns (walks included), under each edge mode. */
static void check_vector_widths(void) {
  daybake_heightmap hm = generated(301, 257, 7, 2000.0);
  const size_t n = (size_t)hm.width * (size_t)hm.height;
  float *base = malloc(n * sizeof(float)), *wide = malloc(n * sizeof(float));
  const double azs[] = {90, 135, 213.7, 290, 17}, els[] = {2, 10, 45};
  const daybake_edge edges[] = {DAYBAKE_EDGE_OPEN, DAYBAKE_EDGE_CLAMP, DAYBAKE_EDGE_WRAP};
  int compared = 0;
  for (int level = 2; level <= 3; level++) {
    if (level == 2 && !__builtin_cpu_supports("avx2")) continue;
    if (level == 3 && !__builtin_cpu_supports("avx512f")) continue;
    for (int ie = 0; ie < 3; ie++)
      for (int ia = 0; ia < 5; ia++)
        for (int ee = 0; ee < 3; ee++) {
          daybake_trace_options o = scene_options(DAYBAKE_METHOD_SWEEPFAST, edges[ee]);
          o.max_isa = 1;
          CHECK(scene_trace(&hm, &o, azs[ia], els[ie], base) == DAYBAKE_OK);
          o.max_isa = level;
          CHECK(scene_trace(&hm, &o, azs[ia], els[ie], wide) == DAYBAKE_OK);
          if (memcmp(base, wide, n * sizeof(float)) != 0) {
            fprintf(stderr, "kernel level %d differs from SSE2 at az %g el %g edge %d\n", level, azs[ia], els[ie], (int)edges[ee]);
            CHECK(0);
          }
          compared++;
        }
  }
  if (!compared) printf("note: this CPU has neither AVX2 nor AVX-512: only the SSE2 kernel runs\n");
  free(base);
  free(wide);
  daybake_heightmap_free(&hm);
}

/* The hand-over to one thread (other work on the machine) from the first line, a line inside the
 * first column block, and later lines, with 2-4 threads, on x-major and y-major frames and every
 * edge mode: the bytes of one thread. */
static void check_handover(void) {
  daybake_heightmap hm = generated(1030, 800, 3, 1500.0);
  const size_t n = (size_t)hm.width * (size_t)hm.height;
  float *one = malloc(n * sizeof(float)), *many = malloc(n * sizeof(float));
  const double azs[] = {90, 290, 200.5, 17};
  const long lines[] = {0, 1, 7, 300};
  for (int ee = 0; ee < 3; ee++)
    for (int ia = 0; ia < 4; ia++) {
      daybake_trace_options o = scene_options(DAYBAKE_METHOD_SWEEPFAST, (daybake_edge)ee);
      o.threads = 1;
      trace_sweepfast_set_handover_line(-1);
      CHECK(scene_trace(&hm, &o, azs[ia], 6, one) == DAYBAKE_OK);
      for (int th = 2; th <= 4; th++)
        for (int il = 0; il < 4; il++) {
          o.threads = th;
          trace_sweepfast_set_handover_line(lines[il]);
          CHECK(scene_trace(&hm, &o, azs[ia], 6, many) == DAYBAKE_OK);
          CHECK_MSG(memcmp(one, many, n * sizeof(float)) == 0, "hand-over at line %ld, %d threads, az %g, edge %d: bytes differ",
                    lines[il], th, azs[ia], ee);
        }
    }
  trace_sweepfast_set_handover_line(-1);
  free(one);
  free(many);
  daybake_heightmap_free(&hm);
}

/* A map smooth within a cell (generated terrain upsampled 4 x, bilinear: its band is narrowed,
 * sf_band_scale) stays within the bound of the crops at low and high sun off the axes, and gives
 * the same bytes at 1 and 3 threads (the band's scale is summed row by row). */
static void check_smooth_map(void) {
  const int f = 4, n0 = 160;
  daybake_heightmap src = generated(n0, n0, 5, 2000.0);
  const int n = (n0 - 1) * f + 1;
  daybake_heightmap hm = scene_new(n, n, src.dx / f, src.dy / f);
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      const int ci = i / f < n0 - 1 ? i / f : n0 - 2, cj = j / f < n0 - 1 ? j / f : n0 - 2;
      const double u = (double)(i - ci * f) / f, v = (double)(j - cj * f) / f;
      const float *r0 = src.h + (size_t)cj * n0 + ci, *r1 = r0 + n0;
      hm.h[(size_t)j * n + i] = (float)((1 - v) * ((1 - u) * r0[0] + u * r0[1]) + v * ((1 - u) * r1[0] + u * r1[1]));
    }
  scene_finish(&hm);
  daybake_trace_options o = scene_options(DAYBAKE_METHOD_SWEEPFAST, DAYBAKE_EDGE_OPEN);
  const double azs[] = {213.7, 290}, els[] = {5, 20};
  for (int a = 0; a < 2; a++)
    for (int e = 0; e < 2; e++) {
      double d = scene_vs_reference(&hm, o, azs[a], els[e], NULL);
      fprintf(stderr, "sweepfast smooth %dx%d az %5.1f el %2.0f: %.3f%%\n", n, n, azs[a], els[e], d);
      CHECK_MSG(d <= 0.3, "smooth map az %g el %g: %.3f%% > 0.3%%", azs[a], els[e], d);
    }
  const size_t ns = (size_t)n * (size_t)n;
  float *v1 = malloc(ns * sizeof(float)), *v3 = malloc(ns * sizeof(float));
  o.threads = 1;
  CHECK(scene_trace(&hm, &o, 290, 10, v1) == DAYBAKE_OK);
  o.threads = 3;
  CHECK(scene_trace(&hm, &o, 290, 10, v3) == DAYBAKE_OK);
  CHECK_MSG(memcmp(v1, v3, ns * sizeof(float)) == 0, "smooth map: 1 and 3 threads differ");
  free(v1);
  free(v3);
  scene_free(&hm);
  daybake_heightmap_free(&src);
}

int main(void) {
  check_smooth_map();
  check_handover();
  check_vector_widths();
  scene_check_method_on_dems(DAYBAKE_METHOD_SWEEPFAST, 0.3, 0.012);
  /* Working memory: a transposed copy of the heights (4 B per sample) plus a few lines. */
  size_t b = daybake_tracer_bytes(DAYBAKE_METHOD_SWEEPFAST, 4096, 4096, NULL);
  CHECK(b >= (size_t)4096 * 4096 * 4 && b < (size_t)4096 * 4096 * 5);
  return test_done();
}
