/* Video sink: every container decodes back with libavcodec at the right frame count and size; FFV1
 * is bit-exact; ffprobe reports the colour tags; odd sizes are padded; abort keeps N frames or
 * leaves nothing; the overlay touches only the video's copy. (PSNR: test_video_psnr.c.) */
#include "test_video_common.h"

/* Sanitizer builds: libx265 3.5 leaks its frame-filter buffers in x265_encoder_close itself. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libx265.so\n"; }

/* ---- tests ---- */

static void test_ffv1_bitexact(const char *dir, int channels) {
  char path[2300];
  snprintf(path, sizeof path, "%s/lossless_%d.mkv", dir, channels);
  const int w = 101, h = 77, n = 5; /* odd on purpose: FFV1 needs no padding */
  daybake_video_options o = options(path);
  daybake_error err = {0};
  CHECK_OK(write_video(&o, w, h, channels, n, 1, &err), &err);
  decoded d;
  CHECK(decode_file(path, channels == 1 ? AV_PIX_FMT_GRAY16 : AV_PIX_FMT_RGB48, &d) == 0);
  CHECK(d.frames == n && d.width == w && d.height == h);
  CHECK(d.pix_fmt == (channels == 1 ? AV_PIX_FMT_GRAY16 : AV_PIX_FMT_GBRP16));
  int mismatched = 0;
  for (int k = 0; k < d.frames && k < n; k++) {
    float *px = make_lightmap(w, h, channels, k, n);
    float *e = expected_float(px, (size_t)w * h, channels, DAYBAKE_CS_VIDEO);
    const uint16_t *got = (const uint16_t *)d.data[k];
    for (size_t i = 0; i < (size_t)w * h * channels; i++) mismatched += got[i] != db_quantize_u16_one(e[i]);
    free(px);
    free(e);
  }
  CHECK_MSG(mismatched == 0, "FFV1 %d-channel: %d samples differ from the quantised source", channels, mismatched);
  decoded_free(&d);
  check_tags(path, "bt709", "bt709", channels == 1 ? "bt709" : "gbr", "pc");
}

static void test_srgb_tags(const char *dir) {
  char path[2300];
  snprintf(path, sizeof path, "%s/srgb.mp4", dir);
  daybake_video_options o = options(path);
  o.colorspace = DAYBAKE_CS_SRGB;
  o.preset = "ultrafast";
  daybake_error err = {0};
  CHECK_OK(write_video(&o, 64, 64, 3, 2, 1, &err), &err);
  check_tags(path, "bt709", "iec61966-2-1", "bt709", "tv");
}

static void test_prores(const char *dir) {
  char path[2300];
  snprintf(path, sizeof path, "%s/preview.mov", dir);
  daybake_video_options o = options(path);
  o.fps = 30;
  daybake_error err = {0};
  CHECK_OK(write_video(&o, 128, 96, 3, 4, 1, &err), &err);
  decoded d;
  CHECK(decode_file(path, AV_PIX_FMT_RGB24, &d) == 0);
  CHECK(d.frames == 4 && d.width == 128 && d.height == 96);
  CHECK(d.pix_fmt == AV_PIX_FMT_YUV422P10);
  /* ProRes HQ is near-transparent: decoded back through BT.709/limited range, frame 0 matches the
   * colour-managed source (a wrong matrix or range would cost >10 dB). */
  if (d.frames == 4 && d.width == 128) {
    float *px = make_lightmap(128, 96, 3, 0, 4);
    float *e = expected_float(px, 128 * 96, 3, DAYBAKE_CS_VIDEO);
    double sse = 0;
    for (int i = 0; i < 128 * 96 * 3; i++) {
      double diff = d.data[0][i] - (double)db_quantize_u8_one(e[i]);
      sse += diff * diff;
    }
    double p = psnr_of(sse / (128 * 96 * 3));
    CHECK_MSG(p > 45, "ProRes PSNR %.2f dB", p);
    free(px);
    free(e);
  }
  decoded_free(&d);
  char prof[64];
  probe(path, "profile", prof, sizeof prof);
  CHECK_MSG(strcmp(prof, "HQ") == 0, "ProRes profile '%s'", prof);
  check_tags(path, "bt709", "bt709", "bt709", "tv");
}

/* Saturated patches expose the YUV matrix and range (grey frames cannot): decoded with BT.709 and the
 * tagged range, each patch's centre must come back within 3 code values in H.264 and ProRes. */
static void test_matrix(const char *dir) {
  static const float patch[4][3] = {{0.8f, 0.05f, 0.05f}, {0.05f, 0.7f, 0.1f}, {0.1f, 0.1f, 0.9f}, {0.5f, 0.4f, 0.1f}};
  const int w = 64, h = 64;
  float *px = malloc((size_t)w * h * 3 * sizeof *px);
  for (int y = 0; y < h; y++)
    for (int x = 0; x < w; x++)
      for (int c = 0; c < 3; c++) px[((size_t)y * w + x) * 3 + c] = patch[(y >= h / 2) * 2 + (x >= w / 2)][c];
  float *e = expected_float(px, (size_t)w * h, 3, DAYBAKE_CS_VIDEO);
  const char *names[2] = {"matrix.mp4", "matrix.mov"};
  for (int k = 0; k < 2; k++) {
    char path[2300];
    snprintf(path, sizeof path, "%s/%s", dir, names[k]);
    daybake_video_options o = options(path);
    daybake_error err = {0};
    daybake_sink *sink = NULL;
    CHECK_OK(daybake_sink_video_open(&o, &sink, &err), &err);
    daybake_frame f = frame_of(px, w, h, 3, 0);
    if (sink) {
      CHECK_OK(daybake_sink_add_frame(sink, &f, NULL, &err), &err);
      CHECK_OK(daybake_sink_finish(sink, &err), &err);
      daybake_sink_free(sink);
    }
    decoded d;
    CHECK(decode_file(path, AV_PIX_FMT_RGB24, &d) == 0);
    if (d.frames != 1 || d.width != w) { CHECK(0); continue; }
    for (int q = 0; q < 4; q++) {
      int cx = (q % 2) * w / 2 + w / 4, cy = (q / 2) * h / 2 + h / 4;
      for (int c = 0; c < 3; c++) {
        size_t i = ((size_t)cy * w + cx) * 3 + c;
        CHECK_MSG(abs((int)d.data[0][i] - (int)db_quantize_u8_one(e[i])) <= 3, "%s patch %d channel %d: %d, expected %d",
                  names[k], q, c, d.data[0][i], db_quantize_u8_one(e[i]));
      }
    }
    decoded_free(&d);
  }
  free(px);
  free(e);
}

static void test_hevc(const char *dir) {
  char path[2300];
  snprintf(path, sizeof path, "%s/hevc.mp4", dir);
  daybake_video_options o = options(path);
  o.codec = "hevc";
  o.preset = "ultrafast";
  daybake_error err = {0};
  daybake_status s = write_video(&o, 64, 48, 1, 3, 1, &err);
  if (!avcodec_find_encoder_by_name("libx265")) {
    CHECK(s == DAYBAKE_E_UNSUPPORTED);
    CHECK_MSG(strstr(err.message, "libx265") != NULL, "%s", err.message);
    return;
  }
  CHECK_OK(s, &err);
  decoded d;
  CHECK(decode_file(path, AV_PIX_FMT_NONE, &d) == 0);
  CHECK(d.frames == 3 && d.width == 64 && d.height == 48);
  char tag[64];
  probe(path, "codec_tag_string", tag, sizeof tag);
  CHECK_MSG(strcmp(tag, "hvc1") == 0, "HEVC tag '%s'", tag);
}

static void test_odd_size(const char *dir) {
  char path[2300];
  snprintf(path, sizeof path, "%s/odd.mp4", dir);
  daybake_video_options o = options(path);
  o.preset = "ultrafast";
  o.bitrate = 500000;
  daybake_error err = {0};
  CHECK_OK(write_video(&o, 101, 77, 1, 3, 1, &err), &err);
  decoded d;
  CHECK(decode_file(path, AV_PIX_FMT_RGB24, &d) == 0);
  CHECK_MSG(d.frames == 3 && d.width == 102 && d.height == 78, "%d frames %dx%d", d.frames, d.width, d.height);
  /* The padding repeats the edge: the extra column matches the last real one closely. */
  if (d.frames > 0 && d.width == 102) {
    double diff = 0;
    for (int y = 0; y < 77; y++) diff += fabs((double)d.data[0][(y * 102 + 101) * 3] - d.data[0][(y * 102 + 100) * 3]);
    CHECK_MSG(diff / 77 < 6, "padding column differs from the edge by %.1f on average", diff / 77);
  }
  decoded_free(&d);
  char pad[128];
  probe(path, "width", pad, sizeof pad);
  CHECK(strcmp(pad, "102") == 0);
  /* The container says what was padded. */
  char cmd[4096];
  snprintf(cmd, sizeof cmd, "ffprobe -v error -show_entries format_tags=comment -of default=nw=1:nk=1 '%s' | grep -q 'source 101x77 (padded to 102x78'", path);
  CHECK(system(cmd) == 0);
  /* ProRes pads the width only. */
  snprintf(path, sizeof path, "%s/odd.mov", dir);
  o = options(path);
  CHECK_OK(write_video(&o, 101, 77, 3, 2, 1, &err), &err);
  CHECK(decode_file(path, AV_PIX_FMT_NONE, &d) == 0);
  CHECK_MSG(d.frames == 2 && d.width == 102 && d.height == 77, "%d frames %dx%d", d.frames, d.width, d.height);
}

static void test_abort(const char *dir) {
  char path[2300];
  daybake_error err = {0};
  /* Abort after 3 frames: a complete, playable file with those 3 frames. */
  snprintf(path, sizeof path, "%s/aborted.mp4", dir);
  daybake_video_options o = options(path);
  o.preset = "ultrafast";
  CHECK_OK(write_video(&o, 64, 64, 1, 3, 0, &err), &err);
  CHECK(file_exists(path) && test_temps_left(path) == 0);
  decoded d;
  CHECK(decode_file(path, AV_PIX_FMT_NONE, &d) == 0);
  CHECK_MSG(d.frames == 3, "aborted video has %d frames", d.frames);
  char nb[64];
  probe(path, "nb_frames", nb, sizeof nb);
  CHECK_MSG(strcmp(nb, "3") == 0, "nb_frames '%s'", nb);
  /* Abort after 0 frames: nothing at all. */
  snprintf(path, sizeof path, "%s/empty.mkv", dir);
  o = options(path);
  CHECK_OK(write_video(&o, 64, 64, 1, 0, 0, &err), &err);
  CHECK(!file_exists(path) && test_temps_left(path) == 0);
  /* Finish with 0 frames is an error and also leaves nothing. */
  CHECK(write_video(&o, 64, 64, 1, 0, 1, &err) == DAYBAKE_E_INVALID);
  CHECK(!file_exists(path) && test_temps_left(path) == 0);
  /* Destroyed mid-way without finish/abort: the partial file goes. */
  daybake_sink *sink = NULL;
  CHECK_OK(daybake_sink_video_open(&o, &sink, &err), &err);
  float *px = make_lightmap(32, 32, 1, 0, 1);
  daybake_frame f = frame_of(px, 32, 32, 1, 0);
  CHECK_OK(daybake_sink_add_frame(sink, &f, NULL, &err), &err);
  /* A frame of another size is rejected. */
  daybake_frame g = frame_of(px, 16, 32, 1, 1);
  CHECK(daybake_sink_add_frame(sink, &g, NULL, &err) == DAYBAKE_E_INVALID);
  daybake_sink_free(sink);
  free(px);
  CHECK(!file_exists(path) && test_temps_left(path) == 0);
}

static void test_open_errors(const char *dir) {
  char path[2300];
  daybake_error err = {0};
  daybake_sink *sink = NULL;
  snprintf(path, sizeof path, "%s/bad.avi", dir);
  daybake_video_options o = options(path);
  CHECK(daybake_sink_video_open(&o, &sink, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "bad.avi") != NULL, "%s", err.message);
  snprintf(path, sizeof path, "%s/bad.mp4", dir);
  o = options(path);
  o.colorspace = "no_such_space";
  CHECK(daybake_sink_video_open(&o, &sink, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "no_such_space") != NULL, "%s", err.message);
  o = options(path);
  o.codec = "vp9";
  CHECK(daybake_sink_video_open(&o, &sink, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "vp9") != NULL, "%s", err.message);
  o = options(path);
  o.codec = "prores"; /* ProRes does not go in MP4 */
  CHECK(daybake_sink_video_open(&o, &sink, &err) == DAYBAKE_E_INVALID);
  o = options(path);
  o.preset = "warp";
  CHECK(daybake_sink_video_open(&o, &sink, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "warp") != NULL, "%s", err.message);
  o = options(path);
  o.fps = -5;
  CHECK(daybake_sink_video_open(&o, &sink, &err) == DAYBAKE_E_INVALID);
  CHECK(!file_exists(path));
  snprintf(path, sizeof path, "%s/bad.mp4", dir);
  CHECK(test_temps_left(path) == 0);
}

static void test_overlay(const char *dir) {
  char plain[2300], burnt[2300];
  snprintf(plain, sizeof plain, "%s/plain.mkv", dir);
  snprintf(burnt, sizeof burnt, "%s/overlay.mkv", dir);
  const int w = 256, h = 128;
  float *px = make_lightmap(w, h, 1, 3, 10);
  float *copy = malloc((size_t)w * h * sizeof *copy);
  memcpy(copy, px, (size_t)w * h * sizeof *copy);
  daybake_error err = {0};
  for (int pass = 0; pass < 2; pass++) {
    daybake_video_options o = options(pass ? burnt : plain);
    o.overlay = pass;
    daybake_sink *sink = NULL;
    CHECK_OK(daybake_sink_video_open(&o, &sink, &err), &err);
    daybake_frame f = frame_of(px, w, h, 1, 3);
    CHECK_OK(daybake_sink_add_frame(sink, &f, NULL, &err), &err);
    CHECK_OK(daybake_sink_finish(sink, &err), &err);
    daybake_sink_free(sink);
  }
  /* The caller's frame (the lightmap) is untouched. */
  CHECK(memcmp(px, copy, (size_t)w * h * sizeof *copy) == 0);
  decoded a, b;
  CHECK(decode_file(plain, AV_PIX_FMT_GRAY16, &a) == 0 && decode_file(burnt, AV_PIX_FMT_GRAY16, &b) == 0);
  if (a.frames == 1 && b.frames == 1) {
    const uint16_t *pa = (const uint16_t *)a.data[0], *pb = (const uint16_t *)b.data[0];
    int top_diff = 0, bottom_diff = 0, white = 0;
    for (int y = 0; y < h; y++)
      for (int x = 0; x < w; x++) {
        int d = pa[y * w + x] != pb[y * w + x];
        if (y < 12) { top_diff += d; white += pb[y * w + x] == 65535; }
        else bottom_diff += d;
      }
    CHECK_MSG(top_diff > 500, "caption changed only %d pixels", top_diff);
    CHECK_MSG(white > 100, "caption has only %d white pixels", white);
    CHECK_MSG(bottom_diff == 0, "overlay changed %d pixels below the caption", bottom_diff);
  } else {
    CHECK(0);
  }
  decoded_free(&a);
  decoded_free(&b);
  free(px);
  free(copy);
  daybake_frame_info info;
  memset(&info, 0, sizeof info);
  snprintf(info.local_text, sizeof info.local_text, "2026-06-21T06:12:00+02:00");
  info.elevation_deg = 12.34;
  char cap[128];
  db_overlay_caption(&info, 0, cap, sizeof cap);
  CHECK_MSG(strcmp(cap, "2026-06-21T06:12:00+02:00  ELEV +12.3\xC2\xB0") == 0, "%s", cap);
  db_overlay_caption(&info, 1, cap, sizeof cap);
  CHECK_MSG(strcmp(cap, "06:12:00+02:00  ELEV +12.3\xC2\xB0") == 0, "%s", cap);
  info.elevation_deg = -0.04;
  db_overlay_caption(&info, 2, cap, sizeof cap);
  CHECK_MSG(strcmp(cap, "06:12 -0.0\xC2\xB0") == 0, "%s", cap);
  /* A frame smaller than the caption is clipped, not overrun (ASan builds catch an overrun). */
  float tiny[4 * 3 * 3] = {0};
  db_overlay_draw(tiny, 4, 3, 3, &info);
  CHECK(tiny[0] >= 0 && tiny[0] <= 1);
}

int main(void) {
  unsetenv("OCIO");
  daybake_error err = {0};
  CHECK_OK(daybake_color_config_open(NULL, &cfg, &err), &err);
  if (!cfg) return test_done();
  const char *dir = test_tmpdir("encode_video");
  test_open_errors(dir);
  test_ffv1_bitexact(dir, 1);
  test_ffv1_bitexact(dir, 3);
  test_srgb_tags(dir);
  test_prores(dir);
  test_hevc(dir);
  test_matrix(dir);
  test_odd_size(dir);
  test_abort(dir);
  test_overlay(dir);
  daybake_color_config_free(cfg);
  return test_done();
}
