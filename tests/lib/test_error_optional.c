/* lib: every public call's `err` is optional (daybake/error.h). Each failing path below is called
 * with an error record and again with NULL, and both must return the same failure status: a status
 * derived from the record (DAYBAKE_E_INTERNAL when there was none) is the bug this guards. Only
 * the public headers are used. */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>

#include "daybake/daybake.h"
#include "test.h"

/* Evaluates `call` with E = a record, then with E = NULL. */
#define BOTH(call) do { \
    daybake_error rec_; memset(&rec_, 0, sizeof rec_); \
    daybake_error *E = &rec_; \
    daybake_status with_ = (call); \
    E = NULL; \
    daybake_status without_ = (call); \
    (void)E; \
    CHECK_MSG(with_ != DAYBAKE_OK && with_ == without_ && rec_.status == with_, \
              "%s: %s with a record (\"%s\"), %s without", #call, daybake_status_name(with_), rec_.message, \
              daybake_status_name(without_)); \
  } while (0)

static daybake_terrain_options terrain(double cell) {
  daybake_terrain_options to;
  daybake_terrain_options_default(&to);
  to.cell_size = cell;
  return to;
}

static void write_text(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  if (!f || fputs(text, f) < 0 || fclose(f) != 0) { fprintf(stderr, "cannot write %s\n", path); exit(1); }
}

static void terrain_paths(const char *dir) {
  daybake_heightmap hm;
  daybake_terrain_options bad = terrain(-5), good = terrain(10);
  BOTH(daybake_heightmap_load("x.png", &bad, &hm, E)); /* the case of issue 11 */
  char path[4200];
  snprintf(path, sizeof path, "%s/missing.png", dir);
  BOTH(daybake_heightmap_load(path, &good, &hm, E));
  snprintf(path, sizeof path, "%s/not_an_image.png", dir);
  write_text(path, "not an image\n");
  BOTH(daybake_heightmap_load(path, &good, &hm, E));
  snprintf(path, sizeof path, "%s/not_an_image.tif", dir);
  write_text(path, "not an image\n");
  BOTH(daybake_heightmap_load(path, &good, &hm, E));
  BOTH(daybake_heightmap_load("", &good, &hm, E));
  BOTH(daybake_heightmap_generate(0, 16, 1, &good, &hm, E));
  BOTH(daybake_heightmap_generate(16, 16, 1, &bad, &hm, E));
  BOTH(daybake_heightmap_generate(16385, 16384, 1, &good, &hm, E)); /* over the image size limit */
  daybake_terrain_options small = good;
  small.max_samples = 255;
  BOTH(daybake_heightmap_generate(16, 16, 1, &small, &hm, E));
  const double v[4] = {0, 1, 2, 3};
  BOTH(daybake_heightmap_from_values(v, 2, 2, &bad, &hm, E));
  BOTH(daybake_heightmap_from_values(v, -2, 2, &good, &hm, E));
  daybake_georef g;
  BOTH(daybake_heightmap_georef(DAYBAKE_SOURCE_DIR "/tests/fuzz/corpus/heightmap/hi16.tif", 9, &g, E));
  BOTH(daybake_heightmap_load(DAYBAKE_SOURCE_DIR "/tests/fuzz/corpus/heightmap/hi16.tif", &bad, &hm, E));
}

static void sun_paths(void) {
  daybake_date d;
  daybake_timezone tz;
  daybake_time_spec t;
  double utc;
  BOTH(daybake_date_parse("2026-13-45", &d, E));
  BOTH(daybake_timezone_parse("Nowhere/Atlantis", &tz, E));
  BOTH(daybake_time_spec_parse("25:99", &t, E));
  BOTH(daybake_utc_parse("yesterday", &utc, E));
  daybake_site site;
  daybake_site_default(&site);
  site.latitude_deg = 100;
  daybake_sun_position pos;
  BOTH(daybake_sun_position_at(&site, 0, &pos, E));
  daybake_span span;
  memset(&span, 0, sizeof span);
  daybake_sun_frame *frames = NULL;
  int count = 0;
  char warning[256];
  BOTH(daybake_sun_frames(&site, &span, &frames, &count, warning, sizeof warning, E));
  BOTH(daybake_sun_frames_keyframes("not keyframes", &span, &frames, &count, E));
}

static void trace_paths(void) {
  daybake_heightmap hm;
  daybake_terrain_options to = terrain(10);
  daybake_error e;
  if (daybake_heightmap_generate(16, 16, 1, &to, &hm, &e) != DAYBAKE_OK) { CHECK(0); return; }
  daybake_trace_options o;
  daybake_trace_options_default(&o);
  o.method = DAYBAKE_METHOD_COUNT;
  daybake_tracer *tr = NULL;
  BOTH(daybake_tracer_create(&hm, &o, &tr, E));
  daybake_trace_options_default(&o);
  o.threads = -3;
  BOTH(daybake_tracer_create(&hm, &o, &tr, E));
  daybake_trace_options_default(&o);
  o.max_isa = 7;
  BOTH(daybake_tracer_create(&hm, &o, &tr, E));
  float out[256];
  BOTH(daybake_sky_view(&hm, DAYBAKE_EDGE_OPEN, -1, out, E));
  BOTH(daybake_slope(NULL, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_OPEN, 90, 45, out, E));
  daybake_heightmap_free(&hm);
}

static void color_encode_paths(const char *dir) {
  daybake_color_config *cfg = NULL;
  BOTH(daybake_color_config_open("/nonexistent/config.ocio", &cfg, E));
  daybake_error e;
  if (daybake_color_config_open(NULL, &cfg, &e) == DAYBAKE_OK) {
    daybake_color_processor *p = NULL;
    BOTH(daybake_color_processor_create(cfg, "lin_rec709", "no_such_space", &p, E));
  }
  daybake_sink *sink = NULL;
  daybake_image_options io = {0};
  io.dir = dir;
  io.pattern = "frame.exr"; /* no %d */
  BOTH(daybake_sink_images_open(&io, &sink, E));
  io.pattern = "frame_%04d.bmp";
  BOTH(daybake_sink_images_open(&io, &sink, E));
  daybake_ktx2_options ko = {0};
  char path[4200];
  snprintf(path, sizeof path, "%s/t.ktx2", dir);
  ko.path = path;
  ko.layers = 0;
  BOTH(daybake_sink_ktx2_open(&ko, &sink, E));
  daybake_stack_options so = {0};
  so.path = path; /* not .exr */
  so.frames = 2;
  BOTH(daybake_sink_exr_layers_open(&so, &sink, E));
  int cols, rows;
  so.frames = 0;
  BOTH(daybake_sink_atlas_open(&so, &sink, &cols, &rows, E));
  daybake_video_options vo = {0};
  snprintf(path, sizeof path, "%s/v.mp4", dir);
  vo.path = path;
  vo.codec = "no_such_codec";
  vo.fps = 24;
  vo.width = vo.height = 16;
  vo.channels = 1;
  vo.color = cfg;
  BOTH(daybake_sink_video_open(&vo, &sink, E));
  vo.codec = NULL;
  vo.colorspace = "no_such_space";
  BOTH(daybake_sink_video_open(&vo, &sink, E));

  /* a sink that is open refuses a bad frame */
  io.pattern = "f_%04d.exr";
  io.color = cfg;
  if (daybake_sink_images_open(&io, &sink, &e) == DAYBAKE_OK) {
    daybake_frame f;
    memset(&f, 0, sizeof f);
    f.width = 4;
    f.height = 4;
    f.channels = 2;
    BOTH(daybake_sink_add_frame(sink, &f, NULL, E));
    daybake_sink_abort(sink);
    daybake_sink_free(sink);
  }

  char hex[33];
  snprintf(path, sizeof path, "%s/missing.exr", dir);
  BOTH(daybake_checksum_image_file(path, hex, E));
  daybake_manifest *m = NULL;
  snprintf(path, sizeof path, "%s/manifest.json", dir);
  BOTH(daybake_manifest_open(path, "{not json", &m, E));
  daybake_verify_report *rep = daybake_verify_report_create();
  snprintf(path, sizeof path, "%s/missing_manifest.json", dir);
  BOTH(daybake_verify(path, rep, E));
  snprintf(path, sizeof path, "%s/bad_manifest.json", dir);
  write_text(path, "{\"frames\": [");
  BOTH(daybake_verify(path, rep, E));
  daybake_verify_report_free(rep);
  daybake_color_config_free(cfg);
}

static void scene_paths(const char *dir) {
  daybake_scene *sc = daybake_scene_create();
  daybake_error e;
  char path[4200];
  snprintf(path, sizeof path, "%s/missing.ini", dir);
  BOTH(daybake_scene_load(sc, path, E));
  BOTH(daybake_scene_parse(sc, "[terrain]\ncell_size = -5\n", "t.ini", E));
  BOTH(daybake_scene_parse(sc, "[nowhere]\nx = 1\n", "t.ini", E));
  CHECK_OK(daybake_scene_default(sc, &e), &e);
  BOTH(daybake_scene_set(sc, "terrain.no_such_key=1", E));
  BOTH(daybake_scene_set(sc, "terrain.size=-1", E));
  BOTH(daybake_scene_set(sc, "sun.frames=many", E));

  /* bakes that fail before any output, each through a different step of the bake */
  daybake_bake_options bo;
  daybake_bake_options_default(&bo);
  snprintf(path, sizeof path, "%s/bake_out", dir);
  bo.out_dir = path;
  bo.threads = 1;
  const char *bad[] = {
    "terrain.heightmap=/nonexistent/terrain.png",
    "sun.timezone=Nowhere/Atlantis",
    "output.video_codec=no_such_codec",
    "output.texture_array=t.bmp",
    "output.ocio_config=/nonexistent/config.ocio",
    "output.images=same.exr",
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    CHECK_OK(daybake_scene_default(sc, &e), &e);
    CHECK_OK(daybake_scene_set(sc, "terrain.size=32", &e), &e);
    CHECK_OK(daybake_scene_set(sc, "sun.frames=2", &e), &e);
    daybake_status s = daybake_scene_set(sc, bad[i], &e);
    if (s != DAYBAKE_OK) { /* refused by the scene already: that path is the one above */
      BOTH(daybake_scene_set(sc, bad[i], E));
      continue;
    }
    BOTH(daybake_bake(sc, &bo, NULL, E));
  }
  CHECK_OK(daybake_scene_default(sc, &e), &e);
  bo.first_frame = 5;
  bo.last_frame = 2;
  BOTH(daybake_bake(sc, &bo, NULL, E));
  bo.first_frame = bo.last_frame = -1;
  bo.threads = -1;
  BOTH(daybake_bake(sc, &bo, NULL, E));
  /* a frame context on a heightmap given: none, or a window of a taller map */
  CHECK_OK(daybake_scene_default(sc, &e), &e);
  CHECK_OK(daybake_scene_set(sc, "terrain.size=32", &e), &e);
  daybake_frame_context *fc = NULL;
  BOTH(daybake_frame_context_create_with_heightmap(sc, NULL, NULL, &fc, E));
  daybake_heightmap hm;
  daybake_terrain_options to = terrain(10);
  if (daybake_heightmap_generate(32, 32, 1, &to, &hm, &e) == DAYBAKE_OK) {
    hm.map_height = 64;
    BOTH(daybake_frame_context_create_with_heightmap(sc, &hm, NULL, &fc, E));
    daybake_heightmap_free(&hm);
  } else CHECK(0);
  daybake_scene_free(sc);
  CHECK(access(path, F_OK) != 0); /* nothing was written */
}

int main(void) {
  const char *dir = test_tmpdir("lib_error_optional");
  terrain_paths(dir);
  sun_paths();
  trace_paths();
  color_encode_paths(dir);
  scene_paths(dir);
  return test_done();
}
