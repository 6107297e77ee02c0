/* A program outside daybake's tree that uses the installed library through its public headers
 * only: one shaded frame of a generated terrain, then a two-frame bake of the built-in scene,
 * verified. Built by tests/lib/install.sh with pkg-config and with find_package; the README's
 * "Library API" section shows it. Usage: example OUTPUT_FOLDER */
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

  /* One frame: cast shadow times the slope term, for a sun in the south-east at 20 degrees. */
  daybake_terrain_options topt;
  daybake_terrain_options_default(&topt);
  topt.cell_size = 10;
  topt.height_scale = 400;
  daybake_heightmap hm;
  if (daybake_heightmap_generate(128, 128, 7, &topt, &hm, &err) != DAYBAKE_OK) return fail("terrain", &err);
  daybake_trace_options opt;
  daybake_trace_options_default(&opt);
  daybake_tracer *tracer;
  if (daybake_tracer_create(&hm, &opt, &tracer, &err) != DAYBAKE_OK) return fail("tracer", &err);
  size_t n = (size_t)hm.width * (size_t)hm.height;
  float *vis = malloc(n * sizeof *vis), *slope = malloc(n * sizeof *slope);
  if (!vis || !slope) return 1;
  if (daybake_tracer_shadow(tracer, 135.0, 20.0, vis, &err) != DAYBAKE_OK) return fail("shadow", &err);
  if (daybake_slope(&hm, DAYBAKE_NORMAL_CENTRAL, opt.edge, 135.0, 20.0, slope, &err) != DAYBAKE_OK)
    return fail("slope", &err);
  size_t shadowed = 0;
  double light = 0;
  for (size_t k = 0; k < n; k++) {
    shadowed += vis[k] == 0.0f;
    light += vis[k] * slope[k];
  }
  printf("frame: %zu of %zu samples in cast shadow, mean direct light %.4f\n", shadowed, n, light / n);
  free(vis);
  free(slope);
  daybake_tracer_destroy(tracer);
  daybake_heightmap_free(&hm);

  /* Two frames of the built-in scene on a small map, written to OUTPUT_FOLDER and verified. */
  daybake_scene *scene = malloc(sizeof *scene);
  if (!scene) return 1;
  const char *sets[] = {"terrain.size=64", "sun.start=10:00", "sun.end=12:00", "sun.step=120",
                        "output.video=", "output.texture_array="};
  if (daybake_scene_default(scene, &err) != DAYBAKE_OK) return fail("scene", &err);
  for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++)
    if (daybake_scene_set(scene, sets[i], &err) != DAYBAKE_OK) return fail(sets[i], &err);
  daybake_bake_options bopt;
  daybake_bake_options_default(&bopt);
  bopt.out_dir = argv[1];
  daybake_bake_result result;
  if (daybake_bake(scene, &bopt, &result, &err) != DAYBAKE_OK) return fail("bake", &err);
  daybake_verify_report *report = malloc(sizeof *report);
  if (!report) return 1;
  if (daybake_verify(result.manifest, report, &err) != DAYBAKE_OK) return fail("verify", &err);
  printf("bake: %d frames written, %d verified (%s)\n", result.frames_written, report->checked, result.manifest);
  free(report);
  free(scene);
  return result.frames_written == 2 ? 0 : 1;
}
