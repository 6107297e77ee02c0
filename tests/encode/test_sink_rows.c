/* Frames sent in rows (daybake_sink_add_rows, what a merge does strip by strip) give the bytes of
 * the same frames sent whole, for every sink that takes rows: the scaled colour video (swscale
 * slices), KTX2 with and without mipmaps (sRGB and linear), the atlas and the multi-part EXR,
 * with uneven row splits (1 row, odd counts, the rest). Rows out of order are refused. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "daybake/encode.h"
#include "daybake/video.h"
#include "test.h"

#define W 150
#define H 97
#define FRAMES 3

static float px[FRAMES][W * H * 3];

static void fill(int ch) {
  for (int k = 0; k < FRAMES; k++)
    for (int i = 0; i < W * H * ch; i++) px[k][i] = (float)((i * 7 + k * 13 + (i / (W * ch)) * 3) % 101) / 100.0f;
}

static daybake_frame frame(int k, int ch) {
  daybake_frame f;
  memset(&f, 0, sizeof f);
  f.width = W;
  f.height = H;
  f.channels = ch;
  f.pixels = px[k];
  f.info.index = k;
  snprintf(f.info.utc_text, sizeof f.info.utc_text, "2026-06-21T%02d:00:00Z", 6 + k);
  snprintf(f.info.local_text, sizeof f.info.local_text, "2026-06-21T%02d:00:00+02:00", 8 + k);
  f.info.elevation_deg = 10.0 + k;
  return f;
}

typedef enum kind { K_VIDEO, K_KTX2_MIP, K_KTX2, K_ATLAS, K_EXR } kind;

static daybake_sink *open_sink(kind k, const char *path, const daybake_color_config *cfg, int ch, daybake_error *err) {
  daybake_sink *s = NULL;
  daybake_status st = DAYBAKE_E_INTERNAL;
  if (k == K_VIDEO) {
    daybake_video_options o = {.path = path, .crf = -1, .color = cfg, .max_size = 64, .width = W, .height = H, .channels = ch};
    st = daybake_sink_video_open(&o, &s, err);
  } else if (k == K_KTX2_MIP || k == K_KTX2) {
    daybake_ktx2_options o = {.path = path, .format = k == K_KTX2_MIP ? DAYBAKE_KTX2_R8G8B8A8_SRGB : DAYBAKE_KTX2_R16_SFLOAT,
                              .mipmaps = k == K_KTX2_MIP, .layers = FRAMES, .color = cfg};
    st = daybake_sink_ktx2_open(&o, &s, err);
  } else {
    daybake_stack_options o = {.path = path, .frames = FRAMES, .color = cfg};
    int c, r;
    st = k == K_ATLAS ? daybake_sink_atlas_open(&o, &s, &c, &r, err) : daybake_sink_exr_layers_open(&o, &s, err);
  }
  return st == DAYBAKE_OK ? s : NULL;
}

/* The whole file, or NULL; *size its length. */
static unsigned char *slurp(const char *path, long *size) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  *size = ftell(f);
  fseek(f, 0, SEEK_SET);
  unsigned char *b = malloc((size_t)*size + 1);
  if (b && fread(b, 1, (size_t)*size, f) != (size_t)*size) { free(b); b = NULL; }
  fclose(f);
  return b;
}

/* Writes the day once whole and once in rows; the two files must be equal. */
static void same_bytes(kind k, const char *dir, const char *name, const daybake_color_config *cfg, int ch) {
  char whole[4096], rows[4096];
  snprintf(whole, sizeof whole, "%s/whole_%s", dir, name);
  snprintf(rows, sizeof rows, "%s/rows_%s", dir, name);
  daybake_error err = {0};
  fill(ch);
  daybake_sink *a = open_sink(k, whole, cfg, ch, &err), *b = open_sink(k, rows, cfg, ch, &err);
  CHECK_MSG(a && b, "%s: %s", name, err.message);
  if (!a || !b) { daybake_sink_free(a); daybake_sink_free(b); return; }
  CHECK(daybake_sink_takes_rows(b));
  static const int split[] = {1, 13, 40}; /* then the rest */
  for (int f = 0; f < FRAMES; f++) {
    daybake_frame fr = frame(f, ch);
    daybake_frame_record rec;
    CHECK_OK(daybake_sink_add_frame(a, &fr, &rec, &err), &err);
    int y = 0;
    for (int i = 0; i <= 3; i++) {
      int n = i < 3 ? split[(i + f) % 3] : H - y;
      CHECK_OK(daybake_sink_add_rows(b, &fr, y, n, px[f] + (size_t)y * W * ch, &err), &err);
      y += n;
    }
  }
  CHECK_OK(daybake_sink_finish(a, &err), &err);
  CHECK_OK(daybake_sink_finish(b, &err), &err);
  daybake_sink_free(a);
  daybake_sink_free(b);
  long na = 0, nb = 0;
  unsigned char *da = slurp(whole, &na), *db = slurp(rows, &nb);
  CHECK_MSG(da && db && na > 0 && na == nb && !memcmp(da, db, (size_t)na), "%s: rows give other bytes (%ld, %ld)", name,
            na, nb);
  free(da);
  free(db);
}

int main(void) {
  const char *dir = test_tmpdir("encode_sink_rows");
  daybake_error err = {0};
  daybake_color_config *cfg = NULL;
  CHECK_OK(daybake_color_config_open(NULL, &cfg, &err), &err);
  same_bytes(K_VIDEO, dir, "v.mp4", cfg, 3);
  same_bytes(K_VIDEO, dir, "g.mp4", cfg, 1);
  same_bytes(K_KTX2_MIP, dir, "m.ktx2", cfg, 3);
  same_bytes(K_KTX2, dir, "l.ktx2", cfg, 1);
  same_bytes(K_ATLAS, dir, "a.atlas.png", cfg, 3);
  same_bytes(K_EXR, dir, "s.exr", cfg, 1);

  /* Rows must come in order, from row 0. */
  char path[4096];
  snprintf(path, sizeof path, "%s/order.ktx2", dir);
  fill(1);
  daybake_sink *s = open_sink(K_KTX2, path, cfg, 1, &err);
  CHECK(s != NULL);
  if (s) {
    daybake_frame fr = frame(0, 1);
    CHECK(daybake_sink_add_rows(s, &fr, 5, 3, px[0], &err) == DAYBAKE_E_INVALID);
    CHECK(strstr(err.message, "row 0 is next") != NULL);
    daybake_sink_abort(s);
    daybake_sink_free(s);
  }
  daybake_color_config_free(cfg);
  return test_done();
}
