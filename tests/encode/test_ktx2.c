/* KTX2 texture arrays checked by an independent reader written here from the KTX 2.0 spec (not
 * the writer's code): header, level index and alignment, DFD fields, sorted NUL-terminated
 * key/value data, and the pixels of a layer and of mip levels, for all four formats. */
#include <dirent.h>
#include <stdint.h>
#include <string.h>

#include "daybake/encode.h"
#include "manifest/json_reader.h"
#include "encode/quantize.h"
#include "test.h"

#define LAYERS 3

static uint32_t rd32(const unsigned char *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }
static uint64_t rd64(const unsigned char *p) { return (uint64_t)rd32(p) | (uint64_t)rd32(p + 4) << 32; }

static float *frames[LAYERS];

static float src_value(int layer, int w, int h, int ch, int x, int y, int c) {
  return frames[layer][((size_t)y * w + x) * ch + c];
}

/* value of format channel c (format with fch channels) at level-0 texel, from a frame with ch channels */
static float level0(int layer, int w, int h, int ch, int fch, int x, int y, int c) {
  if (fch == 4) {
    if (c == 3) return 1.0f;
    return src_value(layer, w, h, ch, x, y, ch == 1 ? 0 : c);
  }
  if (ch == 1) return src_value(layer, w, h, ch, x, y, 0);
  return 0.2126f * src_value(layer, w, h, ch, x, y, 0) + 0.7152f * src_value(layer, w, h, ch, x, y, 1) +
         0.0722f * src_value(layer, w, h, ch, x, y, 2);
}

static float decode(const unsigned char *p, int half) {
  if (half) return db_half_to_float((uint16_t)(p[0] | p[1] << 8));
  return p[0] / 255.0f;
}

static unsigned char *slurp(const char *path, size_t *n) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long len = ftell(f);
  fseek(f, 0, SEEK_SET);
  unsigned char *d = malloc((size_t)len);
  *n = fread(d, 1, (size_t)len, f);
  fclose(f);
  return d;
}

static void check_file(const char *path, daybake_ktx2_format format, int mip, int w, int h, int ch) {
  static const uint32_t vk[] = {0, 9, 43, 76, 97};
  int fch = (format == DAYBAKE_KTX2_R8_UNORM || format == DAYBAKE_KTX2_R16_SFLOAT) ? 1 : 4;
  int half = format >= DAYBAKE_KTX2_R16_SFLOAT;
  int srgb = format == DAYBAKE_KTX2_R8G8B8A8_SRGB;
  size_t texel = (size_t)fch * (half ? 2 : 1);
  size_t align = texel % 4 == 0 ? texel : 4;
  size_t n = 0;
  unsigned char *d = slurp(path, &n);
  CHECK_MSG(d != NULL, "%s missing", path);
  if (!d) return;
  static const unsigned char id[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n'};
  CHECK(n > 80 && memcmp(d, id, 12) == 0);
  CHECK(rd32(d + 12) == vk[format]);
  CHECK(rd32(d + 16) == (half ? 2u : 1u));                /* typeSize */
  CHECK(rd32(d + 20) == (uint32_t)w && rd32(d + 24) == (uint32_t)h);
  CHECK(rd32(d + 28) == 0);                               /* pixelDepth: 2D */
  CHECK(rd32(d + 32) == LAYERS);                          /* layerCount */
  CHECK(rd32(d + 36) == 1);                               /* faceCount */
  int levels = 1;
  if (mip) { int m = w > h ? w : h; levels = 0; while (m) { levels++; m >>= 1; } }
  CHECK_MSG(rd32(d + 40) == (uint32_t)levels, "levelCount %u, want %d", rd32(d + 40), levels);
  CHECK(rd32(d + 44) == 0);                               /* supercompressionScheme */
  uint32_t dfd_off = rd32(d + 48), dfd_len = rd32(d + 52), kvd_off = rd32(d + 56), kvd_len = rd32(d + 60);
  CHECK(rd64(d + 64) == 0 && rd64(d + 72) == 0);          /* no sgd */
  CHECK(dfd_off == 80 + 24u * (uint32_t)levels && dfd_off % 4 == 0);
  CHECK(kvd_off == dfd_off + dfd_len && kvd_off % 4 == 0);

  /* level index */
  uint64_t prev_off = 0, data_start = kvd_off + kvd_len;
  uint64_t off[20], len[20];
  for (int l = 0; l < levels; l++) {
    const unsigned char *li = d + 80 + 24 * l;
    off[l] = rd64(li);
    len[l] = rd64(li + 8);
    int lw = w >> l ? w >> l : 1, lh = h >> l ? h >> l : 1;
    CHECK(len[l] == (uint64_t)lw * lh * texel * LAYERS);
    CHECK(rd64(li + 16) == len[l]);                       /* uncompressedByteLength */
    CHECK_MSG(off[l] % align == 0, "level %d offset %llu not aligned to %zu", l, (unsigned long long)off[l], align);
    CHECK(off[l] + len[l] <= n);
    if (l > 0) CHECK(off[l] + len[l] <= prev_off);        /* smaller levels stored before larger */
    prev_off = off[l];
  }
  CHECK(off[levels - 1] >= data_start && off[levels - 1] - data_start < align); /* only alignment padding */
  CHECK(off[0] + len[0] == n);                            /* level 0 last, nothing after it */
  for (int l = levels - 1; l > 0; l--) CHECK(off[l - 1] - (off[l] + len[l]) < align);

  /* DFD */
  const unsigned char *df = d + dfd_off;
  CHECK(rd32(df) == dfd_len);
  CHECK(dfd_len == 4 + 24 + 16u * (uint32_t)fch);
  CHECK(rd32(df + 4) == 0);                               /* Khronos vendor, basic descriptor */
  CHECK((rd32(df + 8) & 0xffff) == 2 && (rd32(df + 8) >> 16) == 24 + 16u * (uint32_t)fch);
  uint32_t w2 = rd32(df + 12);
  CHECK((w2 & 0xff) == 1);                                /* colorModel RGBSDA */
  CHECK(((w2 >> 8) & 0xff) == 1);                         /* primaries BT.709 */
  CHECK_MSG(((w2 >> 16) & 0xff) == (srgb ? 2u : 1u), "transfer %u", (w2 >> 16) & 0xff);
  CHECK((w2 >> 24) == 0);                                 /* straight alpha */
  CHECK(rd32(df + 16) == 0);                              /* 1x1x1x1 texel block */
  CHECK(rd32(df + 20) == texel && rd32(df + 24) == 0);    /* bytesPlane0 */
  static const unsigned ids[4] = {0, 1, 2, 15};
  int bits = half ? 16 : 8;
  for (int s = 0; s < fch; s++) {
    const unsigned char *sp = df + 28 + 16 * s;
    uint32_t s0 = rd32(sp);
    CHECK((s0 & 0xffff) == (uint32_t)(s * bits));        /* bitOffset */
    CHECK(((s0 >> 16) & 0xff) == (uint32_t)(bits - 1));   /* bitLength - 1 */
    CHECK(((s0 >> 24) & 0x0f) == ids[s]);
    unsigned q = (s0 >> 28) & 0xf;                        /* qualifiers: linear 1, exponent 2, signed 4, float 8 */
    if (half) CHECK(q == 0xc);
    else if (srgb && s == 3) CHECK(q == 0x1);
    else CHECK(q == 0);
    CHECK(rd32(sp + 4) == 0);
    CHECK(rd32(sp + 8) == (half ? 0xBF800000u : 0u));
    CHECK(rd32(sp + 12) == (half ? 0x3F800000u : 255u));
  }

  /* key/value data */
  const unsigned char *kp = d + kvd_off, *kend = kp + kvd_len;
  char prev_key[128] = "";
  int have_writer = 0, have_frames = 0, entries = 0;
  while (kp < kend) {
    uint32_t kvlen = rd32(kp);
    CHECK(kp + 4 + kvlen <= kend);
    const char *key = (const char *)kp + 4;
    const char *nul = memchr(key, 0, kvlen);
    size_t klen = nul ? (size_t)(nul - key) : kvlen;
    CHECK_MSG(klen < kvlen, "key not NUL-terminated");
    CHECK_MSG(entries == 0 || strcmp(prev_key, key) < 0, "keys not sorted: '%s' after '%s'", key, prev_key);
    snprintf(prev_key, sizeof prev_key, "%s", key);
    const char *value = key + klen + 1;
    size_t vlen = kvlen - klen - 1;
    CHECK(vlen > 0 && value[vlen - 1] == 0);              /* text values NUL-terminated */
    if (!strcmp(key, "KTXwriter")) { have_writer = 1; CHECK(strncmp(value, "daybake ", 8) == 0); }
    if (!strcmp(key, "KTXorientation")) CHECK(strcmp(value, "rd") == 0);
    if (!strcmp(key, "daybake.colorspace")) CHECK(strlen(value) > 0);
    if (!strcmp(key, "daybake.frames")) {
      have_frames = 1;
      db_json *v = NULL;
      daybake_error err = {0};
      CHECK_OK(db_json_parse(value, vlen - 1, "daybake.frames", &v, &err), &err);
      CHECK(v && v->type == DB_JSON_ARRAY && v->count == LAYERS);
      if (v && v->count == LAYERS) {
        CHECK(db_json_member(&v->items[1], "layer")->number == 1);
        CHECK(db_json_member(&v->items[1], "index")->number == 21);
        CHECK_NEAR(db_json_member(&v->items[2], "elevation")->number, 12.5, 1e-9);
        CHECK(strcmp(db_json_member(&v->items[0], "utc")->string, "2026-06-21T05:00:00Z") == 0);
      }
      db_json_free(v);
    }
    size_t padded = (kvlen + 3) & ~3u;
    for (size_t k = kvlen; k < padded; k++) CHECK(kp[4 + k] == 0);
    kp += 4 + padded;
    entries++;
  }
  CHECK(kp == kend && have_writer && have_frames && entries == 4);

  /* pixels: layer 1 at level 0 (exact stored value), every level's first texel of layer 2 against a
   * box filter computed here, the last level is the mean of the whole layer */
  double tol = half ? 2e-3 : 0.5 / 255.0 + 1e-6;
  int bad = 0;
  for (int y = 0; y < h; y++)
    for (int x = 0; x < w; x++)
      for (int c = 0; c < fch; c++) {
        const unsigned char *p = d + off[0] + texel * ((size_t)1 * w * h + (size_t)y * w + x) + (size_t)c * (half ? 2 : 1);
        float want = level0(1, w, h, ch, fch, x, y, c);
        if (half) { if ((uint16_t)(p[0] | p[1] << 8) != db_float_to_half(want)) bad++; }
        else if (p[0] != db_quantize_u8_one(want)) bad++;
      }
  CHECK_MSG(bad == 0, "%s: %d stored values of layer 1 differ", path, bad);
  for (int l = 1; l < levels; l++) {
    int lw = w >> l ? w >> l : 1, lh = h >> l ? h >> l : 1;
    /* texel (0,0) of level l covers source [0, w/lw) x [0, h/lh) with fractional edge weights */
    double sx = (double)w / lw, sy = (double)h / lh;
    for (int c = 0; c < fch; c++) {
      double acc = 0, area = 0;
      for (int y = 0; y < (int)ceil(sy); y++)
        for (int x = 0; x < (int)ceil(sx); x++) {
          double wx = fmin(sx, x + 1.0) - x, wy = fmin(sy, y + 1.0) - y;
          acc += wx * wy * level0(2, w, h, ch, fch, x, y, c);
          area += wx * wy;
        }
      const unsigned char *p = d + off[l] + texel * ((size_t)2 * lw * lh) + (size_t)c * (half ? 2 : 1);
      CHECK_MSG(fabs(decode(p, half) - acc / area) <= tol, "%s level %d channel %d: %g vs %g", path, l, c,
                decode(p, half), acc / area);
    }
  }
  if (levels > 1) {
    double mean = 0;
    for (int y = 0; y < h; y++)
      for (int x = 0; x < w; x++) mean += level0(0, w, h, ch, fch, x, y, 0);
    mean /= (double)w * h;
    const unsigned char *p = d + off[levels - 1]; /* layer 0 of the 1x1 level */
    CHECK_NEAR(decode(p, half), mean, tol);
  }
  free(d);
}

static void bake(const char *path, daybake_ktx2_format format, int mip, int w, int h, int ch) {
  daybake_ktx2_options opt = {.path = path, .format = format, .mipmaps = mip, .layers = LAYERS};
  daybake_sink *sink = NULL;
  daybake_error err = {0};
  CHECK_OK(daybake_sink_ktx2_open(&opt, &sink, &err), &err);
  if (!sink) return;
  for (int k = 0; k < LAYERS; k++) {
    frames[k] = malloc(sizeof(float) * w * h * ch);
    for (int i = 0; i < w * h * ch; i++) frames[k][i] = (float)((i * 37 + k * 101) % 256) / 255.0f * 0.9f + 0.05f;
    daybake_frame f = {.width = w, .height = h, .channels = ch, .pixels = frames[k]};
    f.info.index = 20 + k;
    snprintf(f.info.utc_text, sizeof f.info.utc_text, "2026-06-21T05:%02d:00Z", 10 * k);
    snprintf(f.info.local_text, sizeof f.info.local_text, "2026-06-21T07:%02d:00+02:00", 10 * k);
    f.info.azimuth_deg = 70 + k;
    f.info.elevation_deg = 2.5 + 5 * k;
    daybake_frame_record rec;
    CHECK_OK(daybake_sink_add_frame(sink, &f, &rec, &err), &err);
  }
  CHECK_OK(daybake_sink_finish(sink, &err), &err);
  daybake_sink_free(sink);
  if (format == DAYBAKE_KTX2_AUTO) format = ch == 1 ? DAYBAKE_KTX2_R8_UNORM : DAYBAKE_KTX2_R8G8B8A8_SRGB;
  check_file(path, format, mip, w, h, ch);
  for (int k = 0; k < LAYERS; k++) free(frames[k]);
}

static int count_files(const char *dir) {
  DIR *d = opendir(dir);
  int n = 0;
  struct dirent *e;
  while ((e = readdir(d))) if (e->d_name[0] != '.') n++;
  closedir(d);
  return n;
}

int main(void) {
  const char *dir = test_tmpdir("encode_ktx2");
  char path[4096];
  static const char *names[] = {"auto", "r8", "rgba8srgb", "r16f", "rgba16f"};
  for (int f = DAYBAKE_KTX2_R8_UNORM; f <= DAYBAKE_KTX2_R16G16B16A16_SFLOAT; f++)
    for (int mip = 0; mip <= 1; mip++) {
      snprintf(path, sizeof path, "%s/%s_mip%d.ktx2", dir, names[f], mip);
      bake(path, (daybake_ktx2_format)f, mip, 8, 4, 3);
      snprintf(path, sizeof path, "%s/%s_mip%d_odd.ktx2", dir, names[f], mip);
      bake(path, (daybake_ktx2_format)f, mip, 5, 3, 1);
    }
  snprintf(path, sizeof path, "%s/auto_grey.ktx2", dir);
  bake(path, DAYBAKE_KTX2_AUTO, 1, 6, 6, 1);
  snprintf(path, sizeof path, "%s/auto_rgb.ktx2", dir);
  bake(path, DAYBAKE_KTX2_AUTO, 0, 4, 7, 3);
  int files = count_files(dir);
  CHECK_MSG(files == 18, "%d files in %s (temp files left?)", files, dir);

  /* abort leaves nothing; wrong sizes and counts are errors naming the file */
  const char *adir = test_tmpdir("encode_ktx2_abort");
  snprintf(path, sizeof path, "%s/a.ktx2", adir);
  daybake_ktx2_options opt = {.path = path, .format = DAYBAKE_KTX2_R16_SFLOAT, .mipmaps = 1, .layers = 2};
  daybake_sink *sink = NULL;
  daybake_error err = {0};
  CHECK_OK(daybake_sink_ktx2_open(&opt, &sink, &err), &err);
  float px[16 * 16] = {0};
  daybake_frame f = {.width = 16, .height = 16, .channels = 1, .pixels = px};
  CHECK_OK(daybake_sink_add_frame(sink, &f, NULL, &err), &err);
  CHECK(count_files(adir) == 0); /* the staged levels are nameless scratch files */
  f.width = 8;
  CHECK(daybake_sink_add_frame(sink, &f, NULL, &err) == DAYBAKE_E_INVALID && strstr(err.message, "a.ktx2"));
  daybake_sink_abort(sink);
  daybake_sink_free(sink);
  CHECK_MSG(count_files(adir) == 0, "abort left files in %s", adir);
  CHECK_OK(daybake_sink_ktx2_open(&opt, &sink, &err), &err);
  f.width = 16;
  CHECK_OK(daybake_sink_add_frame(sink, &f, NULL, &err), &err);
  CHECK(daybake_sink_finish(sink, &err) == DAYBAKE_E_INVALID && strstr(err.message, "2 layers announced, 1"));
  daybake_sink_free(sink);
  CHECK(count_files(adir) == 0);
  opt.layers = 0;
  CHECK(daybake_sink_ktx2_open(&opt, &sink, &err) == DAYBAKE_E_INVALID);
  return test_done();
}
