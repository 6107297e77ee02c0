/* Method horizon: per-frame horizons against the exact reference on the Mont Blanc DEM (crop)
 * within its documented bound, the day plan (K from the tolerance and the day's azimuth arc
 * only, wrap-around arcs, the memory cap and its fallback), interpolation between precomputed
 * azimuths, soft shadows from the horizon angle, and curvature refused with a clear message. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <time.h>

#include "trace/horizon_plan.h"
#include "trace_scenes.h"

static double diff_pct(const daybake_heightmap *hm, const float *a, const float *b) {
  return scene_disagreement(hm, a, b, NULL);
}

int main(void) {
  /* Plan: 401 azimuths 0.4 deg apart over 100..260: at 0.5 deg tolerance -> 321 evenly spaced;
   * at 2 deg -> 81; 33 azimuths 5 deg apart: their own 33 (fewer than 321). */
  static double dense[401];
  for (int i = 0; i <= 400; i++) dense[i] = 100 + 0.4 * i;
  horizon_plan p;
  horizon_plan_make(dense, 401, 0.5, 256, 256, &p);
  CHECK_NEAR(p.span_deg, 160, 1e-9);
  CHECK(p.count == 321 && !p.own_azimuths);
  CHECK(p.step_deg <= 0.5 + 1e-12);
  CHECK_NEAR(p.az_start_deg, 100, 1e-9);
  horizon_plan_make(dense, 401, 2.0, 256, 256, &p);
  CHECK(p.count == 81);
  CHECK(p.bytes == (size_t)81 * 256 * 256 * 2);
  double day[33];
  for (int i = 0; i <= 32; i++) day[i] = 100 + 5 * i;
  horizon_plan_make(day, 33, 0.5, 256, 256, &p);
  CHECK(p.count == 33 && p.own_azimuths);
  /* An arc across north: 350..10 deg is 20 deg wide, not 340. */
  double north[] = {350, 355, 0, 5, 10};
  horizon_plan_make(north, 5, 0.5, 64, 64, &p);
  CHECK_NEAR(p.span_deg, 20, 1e-9);
  CHECK_NEAR(p.az_start_deg, 350, 1e-9);
  CHECK(p.count == 5); /* their own five */
  /* At 10 degrees: 350, 0 and 10 of their own (as few as 3 evenly spaced ones, and exact). */
  horizon_plan_make(north, 5, 10.0, 64, 64, &p);
  CHECK(p.count == 3 && p.own_azimuths);
  /* A tolerance forces fewer than the frames: 94 azimuths 2.5 deg apart at 6 deg: every other one
   * of their own would be 48, evenly spaced ceil(232.5 / 6) + 1 = 40, so 40 evenly spaced. */
  static double fr[94];
  for (int i = 0; i < 94; i++) fr[i] = 60 + 2.5 * i;
  horizon_plan_make(fr, 94, 6.0, 64, 64, &p);
  CHECK(p.count == 40 && !p.own_azimuths);
  /* Uneven (dense mornings and evenings, sparse noon, as a real day): 20 frames 1 deg apart, 10
   * frames 8 deg apart, 20 frames 1 deg apart; at 3 deg: 90, 93, ..., 108, 109, the ten sparse
   * ones, 192, ..., 207, 209 = 25 of their own (no frame lies in a gap of 8), against
   * ceil(119 / 3) + 1 = 41 evenly spaced. */
  static double un[50];
  int nu = 0;
  for (int i = 0; i < 20; i++) un[nu++] = 90 + i;
  for (int i = 1; i <= 10; i++) un[nu++] = 109 + 8 * i;
  for (int i = 1; i <= 20; i++) un[nu++] = 189 + i;
  horizon_plan_make(un, nu, 3.0, 64, 64, &p);
  fprintf(stderr, "uneven day at 3 deg: K %d (own %d)\n", p.count, p.own_azimuths);
  CHECK(p.own_azimuths && p.count == 25);
  horizon_plan_make(un, nu, 1e-6, 64, 64, &p);
  CHECK(p.own_azimuths && p.count == nu);
  /* Over the cap: falls back with a reason. */
  horizon_plan_make(dense, 401, 0.5, 16384, 16384, &p);
  CHECK(p.count == 0);
  CHECK(strstr(p.reason, "cap") != NULL);

  if (!scene_dem_available(0)) return test_done();
  daybake_heightmap full = scene_load_dem(0);
  daybake_heightmap hm = scene_crop(&full, 200, 180, 200, 200);
  size_t n = (size_t)hm.width * (size_t)hm.height;
  float *a = malloc(n * 4), *b = malloc(n * 4), *s = malloc(n * 4), *c = malloc(n * 4);
  daybake_error err;
  memset(&err, 0, sizeof err);
  daybake_trace_options oh = scene_options(DAYBAKE_METHOD_HORIZON, DAYBAKE_EDGE_OPEN);
  daybake_trace_options orf = scene_options(DAYBAKE_METHOD_REFERENCE, DAYBAKE_EDGE_OPEN);
  const double azs[] = {90, 213.7, 23.7};
  const double els[] = {2, 5, 20, 45};
  for (int i = 0; i < 3; i++)
    for (int e = 0; e < 4; e++) {
      CHECK(scene_trace(&hm, &oh, azs[i], els[e], a) == DAYBAKE_OK);
      CHECK(scene_trace(&hm, &orf, azs[i], els[e], b) == DAYBAKE_OK);
      CHECK_OK(daybake_slope(&hm, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_OPEN, azs[i], els[e], s, &err), &err);
      double d = scene_disagreement(&hm, a, b, s);
      fprintf(stderr, "horizon az %5.1f el %2.0f: %.3f%%\n", azs[i], els[e], d);
      /* measured at most 0.51% (az 23.7 el 2; 1-2% before the lines got sub-lines, an exact
       * second step and the patch slope at the sample) */
      CHECK_MSG(d <= 0.8, "az %g el %g: %.3f%% > 0.8%%", azs[i], els[e], d);
    }
  /* Soft: exact circular segment above the horizon angle. */
  oh.soft = orf.soft = 1;
  CHECK(scene_trace(&hm, &oh, 213.7, 5, a) == DAYBAKE_OK);
  CHECK(scene_trace(&hm, &orf, 213.7, 5, b) == DAYBAKE_OK);
  double mae = 0;
  for (size_t k = 0; k < n; k++) mae += fabs((double)a[k] - (double)b[k]);
  mae /= (double)n;
  fprintf(stderr, "horizon soft MAE %.5f\n", mae);
  CHECK(mae <= 0.006); /* measured 0.0027 */
  oh.soft = orf.soft = 0;

  /* Precompute over 200..230 deg: a frame on a precomputed azimuth matches the per-frame answer
   * up to the 16-bit angles; one between two of them up to the interpolation. */
  daybake_tracer *t = NULL;
  CHECK_OK(daybake_tracer_create(&hm, &oh, &t, &err), &err);
  /* A day's frames 0.1 deg apart over 200..230: 61 of them, 0.5 deg apart (as few as evenly spaced). */
  static double arc[301];
  for (int i = 0; i <= 300; i++) arc[i] = 200 + 0.1 * i;
  CHECK_OK(daybake_tracer_prepare(t, arc, 301, &err), &err);
  CHECK_OK(daybake_tracer_shadow(t, 210.0, 8, a, &err), &err);
  CHECK(scene_trace(&hm, &oh, 210.0, 8, b) == DAYBAKE_OK);
  double d_on = diff_pct(&hm, a, b);
  CHECK_OK(daybake_tracer_shadow(t, 213.25, 8, a, &err), &err);
  CHECK(scene_trace(&hm, &oh, 213.25, 8, b) == DAYBAKE_OK);
  CHECK(scene_trace(&hm, &orf, 213.25, 8, c) == DAYBAKE_OK);
  double d_mid = diff_pct(&hm, a, b), d_mid_ref = diff_pct(&hm, a, c), d_frame_ref = diff_pct(&hm, b, c);
  fprintf(stderr, "precompute: on-azimuth %.3f%%, between %.3f%% vs per frame; vs reference %.3f%% (per frame %.3f%%)\n",
          d_on, d_mid, d_mid_ref, d_frame_ref);
  CHECK(d_on <= 0.05);
  CHECK(d_mid <= 1.0);
  CHECK(d_mid_ref <= d_frame_ref + 1.0);
  /* Outside the prepared arc: per frame, the same answer as an unprepared tracer. */
  CHECK_OK(daybake_tracer_shadow(t, 90.0, 8, a, &err), &err);
  CHECK(scene_trace(&hm, &oh, 90.0, 8, b) == DAYBAKE_OK);
  CHECK(memcmp(a, b, n * 4) == 0);
  daybake_tracer_destroy(t);
  /* Few frames: their own azimuths are precomputed, so each of them is the per-frame answer. */
  t = NULL;
  CHECK_OK(daybake_tracer_create(&hm, &oh, &t, &err), &err);
  double few[] = {200, 213.7, 230};
  CHECK(strcmp(daybake_tracer_note(t), "") == 0); /* nothing prepared yet */
  CHECK_OK(daybake_tracer_prepare(t, few, 3, &err), &err);
  /* The plan is told: 3 of the day's own azimuths over the 30 degrees they span. */
  fprintf(stderr, "note: %s\n", daybake_tracer_note(t));
  CHECK(strstr(daybake_tracer_note(t), "3 directions precomputed over 30.0 deg") != NULL);
  CHECK(strstr(daybake_tracer_note(t), "own azimuths") != NULL);
  CHECK_OK(daybake_tracer_shadow(t, 213.7, 8, a, &err), &err);
  CHECK(scene_trace(&hm, &oh, 213.7, 8, b) == DAYBAKE_OK);
  CHECK(diff_pct(&hm, a, b) <= 0.05);
  daybake_tracer_destroy(t);

  /* Over the 1 GiB cap (2049 x 2049 x 2 bytes x 180 directions): per-frame horizons, and the note
   * says why. The map is flat: only the plan is looked at. */
  {
    daybake_heightmap big = scene_new(2049, 2049, 30, 30);
    scene_finish(&big);
    daybake_tracer *tb = NULL;
    CHECK_OK(daybake_tracer_create(&big, &oh, &tb, &err), &err);
    static double wide[180];
    for (int i = 0; i < 180; i++) wide[i] = 2.0 * i;
    CHECK_OK(daybake_tracer_prepare(tb, wide, 180, &err), &err);
    fprintf(stderr, "note: %s\n", daybake_tracer_note(tb));
    CHECK(strstr(daybake_tracer_note(tb), "per-frame horizons") != NULL);
    CHECK(strstr(daybake_tracer_note(tb), "cap") != NULL);
    daybake_tracer_destroy(tb);
    scene_free(&big);
    /* Methods with nothing to prepare say nothing. */
    daybake_trace_options of = scene_options(DAYBAKE_METHOD_SWEEPFAST, DAYBAKE_EDGE_OPEN);
    CHECK_OK(daybake_tracer_create(&hm, &of, &tb, &err), &err);
    CHECK_OK(daybake_tracer_prepare(tb, few, 3, &err), &err);
    CHECK(strcmp(daybake_tracer_note(tb), "") == 0);
    daybake_tracer_destroy(tb);
  }

  /* Curvature is refused by name. */
  oh.earth_radius_eff_m = 8.5e6;
  t = NULL;
  CHECK(daybake_tracer_create(&hm, &oh, &t, &err) == DAYBAKE_E_UNSUPPORTED);
  CHECK(strstr(err.message, "curvature") != NULL);
  free(a); free(b); free(s); free(c);
  scene_free(&hm);
  daybake_heightmap_free(&full);
  return test_done();
}
