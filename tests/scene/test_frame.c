/* The frame path (daybake/frame.h): a frame rendered through a context is the bake's frame (the
 * float EXR a bake writes holds the same values), the same whatever the thread count or the
 * buffers given or on another context's terrain, ambient only at night, and bad input is an error
 * naming the key. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daybake/daybake.h"
#include "encode/oiio_image.h"
#include "test.h"

static daybake_scene *small_scene(const char *extra) {
  daybake_error err = {0};
  daybake_scene *sc = daybake_scene_create();
  const char *sets[] = {"terrain.size=80", "sun.start=07:00", "sun.end=17:00", "sun.step=300", "output.video=",
                        "output.texture_array=", "output.images=f_%04d.exr", "output.image_bits=32",
                        "output.image_colorspace=lin_rec709", "light.sun_color=1,0.9,0.8", extra};
  CHECK_OK(daybake_scene_default(sc, &err), &err);
  for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++)
    if (sets[i][0]) CHECK_MSG(daybake_scene_set(sc, sets[i], &err) == DAYBAKE_OK, "%s: %s", sets[i], err.message);
  return sc;
}

typedef struct readback { float *px; size_t n; } readback;

static int keep(void *ctx, int sub, const db_image *im) {
  readback *r = ctx;
  r->n = (size_t)im->width * im->height * im->channels;
  if (im->type == DB_PIXEL_FLOAT && (r->px = malloc(r->n * sizeof(float)))) memcpy(r->px, im->pixels, r->n * sizeof(float));
  return 0;
}

int main(void) {
  daybake_error err = {0};
  daybake_scene *sc = small_scene("");
  daybake_frame_context *one = NULL, *three = NULL;
  daybake_frame_options fo;
  daybake_frame_options_default(&fo);
  fo.threads = 1;
  CHECK_OK(daybake_frame_context_create(sc, &fo, &one, &err), &err);
  fo.threads = 3;
  CHECK_OK(daybake_frame_context_create(sc, &fo, &three, &err), &err);
  if (!one || !three) return test_done();
  int count;
  const daybake_sun_frame *day = daybake_frame_context_frames(one, &count);
  const int ch = daybake_frame_context_channels(one);
  CHECK(count == 3 && ch == 3);
  const size_t n = (size_t)daybake_frame_context_width(one) * daybake_frame_context_height(one);
  float *a = malloc(n * ch * sizeof(float)), *b = malloc(n * ch * sizeof(float)), *vis = malloc(n * sizeof(float)),
        *slope = malloc(n * sizeof(float));

  /* Threads and buffers change no byte. */
  daybake_frame_buffers ba = {a, NULL, NULL}, bb = {b, vis, slope};
  daybake_frame_stats st;
  CHECK_OK(daybake_frame_render(one, &day[1].pos, &ba, &st, &err), &err);
  CHECK(st.lit == 1);
  CHECK_OK(daybake_frame_render(three, &day[1].pos, &bb, NULL, &err), &err);
  CHECK(memcmp(a, b, n * ch * sizeof(float)) == 0);
  size_t shadowed = 0;
  for (size_t k = 0; k < n; k++) shadowed += vis[k] < 0.5f;
  CHECK(shadowed > 0 && shadowed < n);

  /* The bake's frame 1 is the rendered one (a float EXR in the working space: no transform). */
  char dir[1024];
  snprintf(dir, sizeof dir, "%s/test_frame", DAYBAKE_TEST_TMP);
  daybake_bake_options bo;
  daybake_bake_options_default(&bo);
  bo.out_dir = dir;
  daybake_bake_result res;
  CHECK_OK(daybake_bake(sc, &bo, &res, &err), &err);
  char path[1100];
  snprintf(path, sizeof path, "%s/f_0001.exr", dir);
  readback rb = {0};
  CHECK_OK(db_image_read(path, keep, &rb, &err), &err);
  CHECK(rb.px && rb.n == n * ch && memcmp(rb.px, a, n * ch * sizeof(float)) == 0);
  free(rb.px);

  /* Night: ambient light only, visibility and slope untouched. */
  daybake_sun_position night = day[1].pos;
  night.elevation_deg = night.elevation_true_deg = -10;
  vis[0] = 42.0f;
  CHECK_OK(daybake_frame_render(one, &night, &bb, &st, &err), &err);
  CHECK(st.lit == 0 && vis[0] == 42.0f);
  double ambient;
  CHECK_OK(daybake_scene_get_number(sc, "light.ambient", &ambient, &err), &err);
  int flat = 1;
  for (size_t k = 0; k < n; k++) flat &= fabsf(b[k * ch] - b[0]) == 0;
  CHECK(flat && b[0] > 0 && b[0] <= ambient + 1e-6);

  /* A context on another's terrain: the same samples (not a copy), the same frame, and the lender
   * freed last; a window or an empty map is refused. */
  daybake_frame_context *shared = NULL;
  const daybake_heightmap *lent = daybake_frame_context_heightmap(one);
  fo.threads = 2;
  CHECK_OK(daybake_frame_context_create_with_heightmap(sc, lent, &fo, &shared, &err), &err);
  if (shared) {
    CHECK(daybake_frame_context_heightmap(shared)->h == lent->h);
    CHECK_OK(daybake_frame_render(shared, &day[1].pos, &bb, NULL, &err), &err);
    CHECK(memcmp(a, b, n * ch * sizeof(float)) == 0);
    daybake_frame_context_free(shared);
  }
  daybake_heightmap window = *lent;
  window.map_height = window.height + 10;
  daybake_frame_context *refused = (daybake_frame_context *)1;
  CHECK(daybake_frame_context_create_with_heightmap(sc, &window, &fo, &refused, &err) == DAYBAKE_E_INVALID &&
        refused == NULL);
  CHECK_MSG(strstr(err.message, "window") != NULL, "%s", err.message);
  refused = (daybake_frame_context *)1;
  CHECK(daybake_frame_context_create_with_heightmap(sc, NULL, &fo, &refused, &err) == DAYBAKE_E_INVALID &&
        refused == NULL);

  /* A slope_only context: no tracer (traced 0), and buf->slope is the full frame's slope term. */
  daybake_frame_context *so = NULL;
  daybake_frame_options_default(&fo);
  fo.slope_only = 1;
  CHECK_OK(daybake_frame_context_create(sc, &fo, &so, &err), &err);
  if (so) {
    float *s2 = malloc(n * sizeof(float));
    daybake_frame_buffers bs = {NULL, NULL, s2};
    CHECK_OK(daybake_frame_render(one, &day[1].pos, &bb, &st, &err), &err);
    CHECK(st.lit == 1 && st.traced == 1);
    CHECK_OK(daybake_frame_render(so, &day[1].pos, &bs, &st, &err), &err);
    CHECK(st.lit == 1 && st.traced == 0);
    CHECK(memcmp(s2, slope, n * sizeof(float)) == 0);
    bs.slope = NULL;
    CHECK(daybake_frame_render(so, &day[1].pos, &bs, NULL, &err) == DAYBAKE_E_INVALID);
    daybake_frame_context_free(so);
    free(s2);
  }
  fo.slope_only = 0;
  fo.threads = 3;

  /* Errors name what is wrong; nothing is returned on failure. */
  daybake_frame_buffers none = {NULL, NULL, NULL};
  CHECK(daybake_frame_render(one, &day[1].pos, &none, NULL, &err) == DAYBAKE_E_INVALID);
  daybake_scene *bad = small_scene("sun.date=2026-02-30");
  daybake_frame_context *ctx = (daybake_frame_context *)1;
  CHECK(daybake_frame_context_create(bad, NULL, &ctx, &err) == DAYBAKE_E_INVALID && ctx == NULL);
  CHECK_MSG(strstr(err.message, "sun.date") != NULL, "%s", err.message);
  fo.first_frame = 2;
  fo.last_frame = 7;
  CHECK(daybake_frame_context_create(sc, &fo, &ctx, &err) == DAYBAKE_E_INVALID && ctx == NULL);

  daybake_scene_free(bad);
  daybake_frame_context_free(one);
  daybake_frame_context_free(three);
  daybake_scene_free(sc);
  free(a); free(b); free(vis); free(slope);
  return test_done();
}
