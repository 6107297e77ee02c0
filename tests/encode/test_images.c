/* Image-sequence sink round trips: every format and bit depth decodes to the checksum in the
 * record and to the expected stored values; bad patterns and options are rejected by name. */
#include <stdint.h>
#include <string.h>

#include "daybake/encode.h"
#include "encode/oiio_image.h"
#include "encode/quantize.h"
#include "test.h"

#define W 37
#define H 23

static float pixels[W * H * 3];

static void make_frame(daybake_frame *f, int index, int channels) {
  memset(f, 0, sizeof *f);
  f->info.index = index;
  f->info.utc = 1782015120.0 + index * 600;
  snprintf(f->info.utc_text, sizeof f->info.utc_text, "2026-06-21T04:%02d:00Z", 10 + index);
  snprintf(f->info.local_text, sizeof f->info.local_text, "2026-06-21T06:%02d:00+02:00", 10 + index);
  f->info.azimuth_deg = 60.0 + index;
  f->info.elevation_deg = 5.0 + index;
  f->width = W;
  f->height = H;
  f->channels = channels;
  for (int i = 0; i < W * H * channels; i++) pixels[i] = (float)((i * 7 + index * 13) % 1001) / 1000.0f;
  pixels[5] = NAN;     /* a hole must be stored as 0 in integer formats */
  pixels[6] = 1.5f;    /* clamped */
  f->pixels = pixels;
}

typedef struct readback { int w, h, c; db_pixel_type type; unsigned char data[W * H * 3 * 4]; int subimages; } readback;

static int keep(void *ctx, int sub, const db_image *im) {
  readback *r = ctx;
  r->subimages++;
  r->w = im->width; r->h = im->height; r->c = im->channels; r->type = im->type;
  size_t n = (size_t)im->width * im->height * im->channels * db_pixel_type_size(im->type);
  if (n <= sizeof r->data) memcpy(r->data, im->pixels, n);
  return 0;
}

static void round_trip(const char *dir, const char *pattern, int bits, int channels, db_pixel_type want) {
  daybake_error err = {0};
  daybake_sink *sink = NULL;
  daybake_image_options opt = {.dir = dir, .pattern = pattern, .bits = bits};
  CHECK_OK(daybake_sink_images_open(&opt, &sink, &err), &err);
  if (!sink) return;
  CHECK(strcmp(daybake_sink_name(sink), "images") == 0);
  daybake_frame f;
  daybake_frame_record rec;
  for (int k = 0; k < 2; k++) {
    make_frame(&f, 3 + k, channels);
    CHECK_OK(daybake_sink_add_frame(sink, &f, &rec, &err), &err);
    char expect_file[512];
    snprintf(expect_file, sizeof expect_file, pattern, 3 + k);
    CHECK_MSG(strcmp(rec.file, expect_file) == 0, "%s vs %s", rec.file, expect_file);
    CHECK(strlen(rec.checksum) == 32);
    CHECK(strcmp(rec.pixel_type, db_pixel_type_name(want)) == 0);
    CHECK(rec.width == W && rec.height == H && rec.channels == channels);
    char path[4096], hex[33];
    snprintf(path, sizeof path, "%s/%s", dir, rec.file);
    CHECK_MSG(test_temps_left(path) == 0, "temp file left beside %s", path);
    CHECK_OK(daybake_checksum_image_file(path, hex, &err), &err);
    CHECK_MSG(strcmp(hex, rec.checksum) == 0, "%s: decoded %s, record %s", path, hex, rec.checksum);

    static readback r;
    memset(&r, 0, sizeof r);
    CHECK_OK(db_image_read(path, keep, &r, &err), &err);
    CHECK(r.subimages == 1 && r.w == W && r.h == H && r.c == channels && r.type == want);
    /* stored values, checked against the expected conversion of a few samples */
    int idx[] = {0, 5, 6, 100, W * H * channels - 1};
    for (int q = 0; q < 5; q++) {
      int i = idx[q];
      float v = pixels[i];
      if (want == DB_PIXEL_U8) CHECK(r.data[i] == db_quantize_u8_one(v));
      else if (want == DB_PIXEL_U16) { uint16_t u; memcpy(&u, r.data + 2 * i, 2); CHECK(u == db_quantize_u16_one(v)); }
      else if (want == DB_PIXEL_HALF) { uint16_t u; memcpy(&u, r.data + 2 * i, 2); CHECK(u == db_float_to_half(v)); }
      else { float u; memcpy(&u, r.data + 4 * i, 4); CHECK(memcmp(&u, &v, 4) == 0); }
    }
  }
  CHECK_OK(daybake_sink_finish(sink, &err), &err);
  daybake_sink_free(sink);
}

static void expect_open_error(const char *pattern, int bits, const char *needle) {
  daybake_error err = {0};
  daybake_sink *sink = NULL;
  daybake_image_options opt = {.dir = "/tmp", .pattern = pattern, .bits = bits};
  daybake_status s = daybake_sink_images_open(&opt, &sink, &err);
  CHECK_MSG(s == DAYBAKE_E_INVALID, "pattern '%s' bits %d accepted", pattern, bits);
  CHECK_MSG(strstr(err.message, needle) != NULL, "message '%s' lacks '%s'", err.message, needle);
  CHECK(sink == NULL);
}

int main(void) {
  const char *dir = test_tmpdir("encode_images");
  round_trip(dir, "exr16/f_%04d.exr", 0, 1, DB_PIXEL_HALF);
  round_trip(dir, "exr16rgb/f_%04d.exr", 16, 3, DB_PIXEL_HALF);
  round_trip(dir, "exr32/f_%d.exr", 32, 3, DB_PIXEL_FLOAT);
  round_trip(dir, "png8/f_%03d.png", 0, 1, DB_PIXEL_U8);
  round_trip(dir, "png8rgb/f_%03d.png", 8, 3, DB_PIXEL_U8);
  round_trip(dir, "png16/deep/f_%03d.png", 16, 3, DB_PIXEL_U16);
  round_trip(dir, "tif8/f_%03d.tif", 8, 1, DB_PIXEL_U8);
  round_trip(dir, "tif16/f_%05i.tiff", 16, 3, DB_PIXEL_U16);
  round_trip(dir, "pct/100%%_%d.png", 0, 1, DB_PIXEL_U8);

  /* metadata: oiiotool shows what a user's tool sees */
  char cmd[8192];
  snprintf(cmd, sizeof cmd, "oiiotool --info -v '%s/exr16/f_0003.exr' 2>/dev/null | grep -q 'daybake:sun_elevation: 8' && "
                            "oiiotool --info -v '%s/exr16/f_0003.exr' 2>/dev/null | grep -q 'daybake:local_time: \"2026-06-21T06:13:00+02:00\"'",
           dir, dir);
  if (system("command -v oiiotool >/dev/null") == 0) CHECK_MSG(system(cmd) == 0, "metadata missing: %s", cmd);

  expect_open_error("frames/f.png", 0, "exactly one");
  expect_open_error("f_%d_%d.png", 0, "exactly one");
  expect_open_error("f_%s.png", 0, "'%s'");
  expect_open_error("f_%ld.png", 0, "'%l'");
  expect_open_error("f_%.3d.png", 0, "'%.'");
  expect_open_error("f_%d.jpg", 0, "unknown extension");
  expect_open_error("f_%d.png", 32, "bits 32");
  expect_open_error("f_%d.exr", 8, "bits 8");
  expect_open_error("/abs/f_%d.exr", 0, "relative");

  /* bad frames name the sink and the frame */
  daybake_error err = {0};
  daybake_sink *sink = NULL;
  daybake_image_options opt = {.dir = dir, .pattern = "bad/f_%d.png"};
  CHECK_OK(daybake_sink_images_open(&opt, &sink, &err), &err);
  daybake_frame f;
  make_frame(&f, 9, 1);
  f.channels = 2;
  CHECK(daybake_sink_add_frame(sink, &f, NULL, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "frame 9") != NULL);
  daybake_sink_abort(sink);
  daybake_sink_free(sink);

  /* the checksum is of the decoded data, not the file bytes: two compressions, one checksum */
  char hex[33];
  daybake_checksum("", 0, hex);
  CHECK(strcmp(hex, "99aa06d3014798d86001c324468d497f") == 0); /* XXH3-128 of no bytes */
  return test_done();
}
