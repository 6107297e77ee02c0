/* Loader on fixtures made here with oiiotool: 8/16-bit PNG, 16-bit/float/int16 TIFF, half EXR;
 * integer samples must arrive as the stored integers (not normalised), floats as they are. */
#include <stdint.h>
#include <string.h>

#include "daybake/terrain.h"
#include "test.h"

#define W 5
#define H 3

static char dir[2048];

/* Writes a little-endian greyscale PFM (rows bottom to top, as the format wants). */
static void write_pfm(const char *path, const float *v, int w, int h) {
  FILE *f = fopen(path, "wb");
  if (!f) { fprintf(stderr, "cannot write %s\n", path); exit(1); }
  fprintf(f, "Pf\n%d %d\n-1.0\n", w, h);
  for (int j = h - 1; j >= 0; j--) fwrite(v + (size_t)j * w, sizeof(float), (size_t)w, f);
  fclose(f);
}

/* All fixtures come from one oiiotool run (each start of oiiotool costs a second on a busy
 * machine): fixture() writes dir/name.pfm and queues `name.pfm -o:datatype=type name`. OIIO
 * converts float to an integer type as round(f * max), so integer k is written as k / max. */
static char batch[16384];

static const char *fixture(const char *name, const float *v, const char *type) {
  static char outs[8][2300];
  static int next = 0;
  char *out = outs[next++ % 8];
  char pfm[2300];
  snprintf(pfm, sizeof pfm, "%s/%s.pfm", dir, name);
  snprintf(out, 2300, "%s/%s", dir, name);
  write_pfm(pfm, v, W, H);
  size_t len = strlen(batch);
  snprintf(batch + len, sizeof batch - len, " '%s' -o:datatype=%s '%s'", pfm, type, out);
  return out;
}

static void run_batch(void) {
  char cmd[17000];
  snprintf(cmd, sizeof cmd, "oiiotool%s > /dev/null 2>&1", batch);
  if (system(cmd) != 0) { fprintf(stderr, "failed: %s\n", cmd); exit(1); }
}

/* Loads `path` with scale 1, offset 0 and checks base + h == expected stored values exactly. */
static void check_exact(const char *path, const double *expect, const daybake_terrain_options *opt) {
  daybake_heightmap hm;
  daybake_error err;
  daybake_terrain_options def;
  if (!opt) { daybake_terrain_options_default(&def); opt = &def; }
  CHECK_OK(daybake_heightmap_load(path, opt, &hm, &err), &err);
  if (!hm.h) return;
  CHECK(hm.width == W && hm.height == H);
  double lo = expect[0];
  for (int k = 1; k < W * H; k++) lo = expect[k] < lo ? expect[k] : lo;
  CHECK_MSG(hm.base == lo, "%s: base %.17g, expected %.17g", path, hm.base, lo);
  for (int k = 0; k < W * H; k++)
    CHECK_MSG(hm.base + (double)hm.h[k] == expect[k], "%s: sample %d is %.17g, expected %.17g", path, k,
              hm.base + (double)hm.h[k], expect[k]);
  CHECK(hm.holes == 0);
  CHECK(hm.hmin == 0.0f);
  daybake_heightmap_free(&hm);
}

/* A PNG whose tEXt chunk declares 256 MiB in a file of a few hundred bytes (found by
 * tests/fuzz/fuzz_heightmap): refused from the chunk table, before libpng allocates the length. */
static void png_chunk_longer_than_file(void) {
  char src[4096], path[4096];
  snprintf(src, sizeof src, "%s/tests/fuzz/corpus/heightmap/h8.png", DAYBAKE_SOURCE_DIR);
  unsigned char buf[4096];
  FILE *f = fopen(src, "rb");
  CHECK(f != NULL);
  if (!f) return;
  size_t n = fread(buf, 1, sizeof buf, f);
  fclose(f);
  unsigned char *text = NULL;
  for (size_t i = 12; i + 4 <= n && !text; i++)
    if (!memcmp(buf + i, "tEXt", 4)) text = buf + i;
  CHECK(text != NULL);
  if (!text) return;
  text[-4] = 0x10; /* length 0x1000004c or so: the first byte of the big-endian length */
  snprintf(path, sizeof path, "%s/long_chunk.png", dir);
  f = fopen(path, "wb");
  fwrite(buf, 1, n, f);
  fclose(f);
  daybake_heightmap hm;
  daybake_error err = {0};
  CHECK(daybake_heightmap_load(path, NULL, &hm, &err) == DAYBAKE_E_FORMAT);
  CHECK_MSG(strstr(err.message, "long_chunk.png") && strstr(err.message, "chunk 'tEXt'") &&
            strstr(err.message, "declares"), "%s", err.message);
}

int main(void) {
  if (system("oiiotool --version > /dev/null 2>&1") != 0) TEST_SKIP("oiiotool (openimageio-tools) not installed");
  snprintf(dir, sizeof dir, "%s", test_tmpdir("terrain_formats"));
  float v[W * H];
  static double e_u8[W * H], e_u16[W * H], e_f32[W * H], e_f16[W * H], e_i16[W * H];

  /* 8-bit PNG: 0..255 as stored, including both ends */
  for (int k = 0; k < W * H; k++) { e_u8[k] = k == 0 ? 0 : (k == 1 ? 255 : 17 * k); v[k] = (float)(e_u8[k] / 255.0); }
  const char *u8_png = fixture("u8.png", v, "uint8");
  /* 16-bit PNG and TIFF: 0..65535 as stored, not normalised */
  for (int k = 0; k < W * H; k++) { e_u16[k] = k == 3 ? 65535 : (k == 4 ? 0 : 4321 * k + 7); v[k] = (float)(e_u16[k] / 65535.0); }
  const char *u16_png = fixture("u16.png", v, "uint16");
  const char *u16_tif = fixture("u16.tif", v, "uint16");
  /* float TIFF: values as stored, negative and fractional */
  for (int k = 0; k < W * H; k++) { v[k] = (float)(k * 123.25 - 700.5); e_f32[k] = v[k]; }
  const char *f32_tif = fixture("f32.tif", v, "float");
  /* float TIFF with GDAL's nodata -FLT_MAX at sample 4 */
  for (int k = 0; k < W * H; k++) v[k] = k == 4 ? -3.4028234663852886e38f : (float)(10 * k);
  const char *f32_nodata = fixture("f32_nodata.tif", v, "float");
  /* half EXR: values that half holds exactly */
  static const float halfs[W * H] = {1000.5f, -3.25f, 0.125f, 2048.0f, 65504.0f, -65504.0f, 0.0f, 1.0f,
                                     -1.0f, 511.75f, 3.0f, 12.5f, 100.0f, -0.5f, 7.0f};
  for (int k = 0; k < W * H; k++) { v[k] = halfs[k]; e_f16[k] = halfs[k]; }
  const char *f16_exr = fixture("f16.exr", v, "half");
  /* int16 TIFF as SRTM stores it, -32768 = void */
  for (int k = 0; k < W * H; k++) { e_i16[k] = k == 7 ? -32768 : (k * 1000 - 5000); v[k] = (float)(e_i16[k] / 32767.0); }
  const char *srtm = fixture("i16.tif", v, "int16");
  /* grey+alpha PNG with partial alpha */
  char ya_png[2300];
  snprintf(ya_png, sizeof ya_png, "%s/ya.png", dir);
  size_t len = strlen(batch);
  snprintf(batch + len, sizeof batch - len,
           " --pattern constant:color=0.2,0.5 %dx%d 2 --chnames Y,A -o:datatype=uint16 '%s'", W, H, ya_png);
  run_batch();

  check_exact(u8_png, e_u8, NULL);
  check_exact(u16_png, e_u16, NULL);
  check_exact(u16_tif, e_u16, NULL);
  check_exact(f32_tif, e_f32, NULL);
  check_exact(f16_exr, e_f16, NULL);

  /* nodata given as users write it (-3.4028235e38, which as a double is not -FLT_MAX): matched
   * after rounding to the file's float */
  {
    daybake_terrain_options opt;
    daybake_terrain_options_default(&opt);
    opt.has_nodata = 1;
    opt.nodata = -3.4028235e38;
    CHECK(opt.nodata != (double)-3.4028234663852886e38f);
    opt.nodata_mode = DAYBAKE_NODATA_HOLE;
    daybake_heightmap hm;
    daybake_error err;
    CHECK_OK(daybake_heightmap_load(f32_nodata, &opt, &hm, &err), &err);
    if (hm.h) CHECK(hm.holes == 1 && isnan(hm.h[4]) && hm.base == 0.0 && hm.hmax == 140.0f);
    daybake_heightmap_free(&hm);
  }

  {
    /* without nodata, -32768 is a height like any other */
    check_exact(srtm, e_i16, NULL);
    daybake_terrain_options opt;
    daybake_terrain_options_default(&opt);
    opt.has_nodata = 1;
    opt.nodata = -32768;
    opt.nodata_mode = DAYBAKE_NODATA_HOLE;
    daybake_heightmap hm;
    daybake_error err;
    CHECK_OK(daybake_heightmap_load(srtm, &opt, &hm, &err), &err);
    if (hm.h) {
      CHECK(hm.holes == 1);
      CHECK(isnan(hm.h[7]));
      CHECK(hm.base == -5000.0);
      CHECK(hm.base + hm.hmax == 9000.0);
      CHECK(hm.base + hm.h[8] == 3000.0);
    }
    daybake_heightmap_free(&hm);
    /* FILL: sample 7 is (2, 1); its row/column/diagonal neighbours are finite, the fill lies
     * between them */
    opt.nodata_mode = DAYBAKE_NODATA_FILL;
    CHECK_OK(daybake_heightmap_load(srtm, &opt, &hm, &err), &err);
    if (hm.h) {
      CHECK(hm.holes == 0);
      double f = hm.base + hm.h[7];
      CHECK_MSG(isfinite(f) && f >= -5000.0 && f <= 9000.0, "filled value %g", f);
      /* symmetric neighbours around (2,1) on a linear ramp: the weighted mean is the ramp value */
      CHECK_NEAR(f, 2000.0, 1e-3);
    }
    daybake_heightmap_free(&hm);
  }

  /* A grey+alpha PNG: the height channel must arrive as stored, not multiplied by alpha (OIIO
   * associates alpha by default). FFmpeg's PNG decoder, independent of OIIO, says what is stored. */
  if (system("ffmpeg -version > /dev/null 2>&1") == 0) {
    char cmd[8000], raw[2300];
    snprintf(raw, sizeof raw, "%s/ya.raw", dir);
    snprintf(cmd, sizeof cmd, "ffmpeg -v error -y -i '%s' -f rawvideo -pix_fmt ya16le '%s'", ya_png, raw);
    CHECK(system(cmd) == 0);
    uint16_t ya[2 * W * H];
    FILE *f = fopen(raw, "rb");
    CHECK(f && fread(ya, sizeof ya, 1, f) == 1);
    if (f) fclose(f);
    daybake_heightmap hm;
    daybake_error err;
    CHECK_OK(daybake_heightmap_load(ya_png, NULL, &hm, &err), &err);
    /* little-endian host assumed for the raw words, as on every machine this builds for */
    if (hm.h) {
      CHECK_MSG(hm.base == (double)ya[0] && hm.hmax == 0.0f, "grey+alpha: base %g, ffmpeg says %u", hm.base, ya[0]);
      CHECK(ya[1] != 65535); /* the fixture really has partial alpha */
    }
    daybake_heightmap_free(&hm);
  }
  png_chunk_longer_than_file();
  return test_done();
}
