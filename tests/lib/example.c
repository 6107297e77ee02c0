/* A program outside daybake's tree that uses the installed library through its public headers
 * only: one frame of a scene rendered with the frame path (the bake's own), then a two-frame bake
 * of the same scene, verified. Built by tests/lib/install.sh with pkg-config and with
 * find_package; the README's "Library API" section shows it. Usage: example OUTPUT_FOLDER */
#include <daybake/daybake.h>
#include <stdio.h>
#include <stdlib.h>

static int fail(const char *what, const daybake_error *err) {
  fprintf(stderr, "example: %s: %s\n", what, err->message);
  return 1;
}

int main(int argc, char **argv) {
  if (argc != 2) { fprintf(stderr, "usage: example OUTPUT_FOLDER\n"); return 2; }
  daybake_error err;
  printf("daybake %s (headers %s)\n", daybake_version(), DAYBAKE_VERSION_TEXT);

  /* The built-in scene on a small generated map, two frames, no video or texture array. */
  daybake_scene *scene = daybake_scene_create();
  if (!scene) return 1;
  const char *sets[] = {"terrain.size=64", "sun.start=10:00", "sun.end=12:00", "sun.step=120",
                        "output.video=", "output.texture_array="};
  if (daybake_scene_default(scene, &err) != DAYBAKE_OK) return fail("scene", &err);
  for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++)
    if (daybake_scene_set(scene, sets[i], &err) != DAYBAKE_OK) return fail(sets[i], &err);
  char method[32];
  if (daybake_scene_get(scene, "light.method", method, sizeof method, &err) != DAYBAKE_OK) return fail("get", &err);

  /* One frame: the scene's terrain, models and tracer, rendered for the sun at 11:00 local. */
  daybake_frame_context *ctx;
  if (daybake_frame_context_create(scene, NULL, &ctx, &err) != DAYBAKE_OK) return fail("frame context", &err);
  int count;
  const daybake_sun_frame *day = daybake_frame_context_frames(ctx, &count);
  size_t n = (size_t)daybake_frame_context_width(ctx) * (size_t)daybake_frame_context_height(ctx);
  int channels = daybake_frame_context_channels(ctx);
  float *lightmap = malloc(n * (size_t)channels * sizeof *lightmap), *vis = malloc(n * sizeof *vis);
  if (!lightmap || !vis) return 1;
  daybake_sun_position sun;
  if (daybake_frame_context_sun_at(ctx, day[0].utc + 3600, &sun, &err) != DAYBAKE_OK) return fail("sun", &err);
  daybake_frame_buffers buf = {lightmap, vis, NULL};
  if (daybake_frame_render(ctx, &sun, &buf, NULL, &err) != DAYBAKE_OK) return fail("render", &err);
  size_t shadowed = 0;
  double light = 0;
  for (size_t k = 0; k < n; k++) {
    shadowed += vis[k] == 0.0f;
    light += lightmap[k * (size_t)channels];
  }
  printf("frame (%s, sun at %.1f deg): %zu of %zu samples in cast shadow, mean light %.4f\n", method,
         sun.elevation_deg, shadowed, n, light / n);
  free(lightmap);
  free(vis);
  daybake_frame_context_free(ctx);

  /* The two frames baked to OUTPUT_FOLDER and verified. */
  daybake_bake_options bopt;
  daybake_bake_options_default(&bopt);
  bopt.out_dir = argv[1];
  daybake_bake_result result;
  if (daybake_bake(scene, &bopt, &result, &err) != DAYBAKE_OK) return fail("bake", &err);
  daybake_verify_report *report = daybake_verify_report_create();
  if (!report) return 1;
  if (daybake_verify(result.manifest, report, &err) != DAYBAKE_OK) return fail("verify", &err);
  printf("bake: %d frames written, %d verified (%s)\n", result.frames_written, daybake_verify_report_checked(report),
         result.manifest);
  daybake_verify_report_free(report);
  daybake_scene_free(scene);
  return result.frames_written == 2 ? 0 : 1;
}
