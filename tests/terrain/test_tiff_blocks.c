/* TIFF heightmaps whose strips or tiles cannot hold the samples they declare are refused before
 * their image is allocated, by the whole-map loader (daybake_heightmap_load) and by the tiled
 * bake's overview and windows (src/terrain/window.c), through GDAL (georeferenced) and OpenImageIO
 * (plain TIFF) alike: the fuzz corpus's 509-byte TIFF declaring 64772 x 4100 samples in 12-byte
 * deflate strips, uncompressed and deflate TIFFs cut short. Valid TIFFs made here with
 * gdal_translate from presets/data/alps-montblanc.tif (striped, tiled, deflate, LZW, PackBits,
 * ZSTD, sparse, with and without georeferencing) still load, with the same heights; a sparse TIFF
 * OpenImageIO would read (no georeferencing) is refused before its image is allocated. */
#include <string.h>
#include <sys/stat.h>

#include "daybake/terrain.h"
#include "terrain/window.h"
#include "test.h"

static char dir[2048];

static const char *at(const char *name) {
  static char paths[4][2300];
  static int next = 0;
  char *p = paths[next++ % 4];
  snprintf(p, 2300, "%s/%s", dir, name);
  return p;
}

static long long file_bytes(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 ? (long long)st.st_size : -1;
}

/* The first `bytes` bytes of src as dst. */
static void cut(const char *src, const char *dst, long long bytes) {
  char cmd[5000];
  snprintf(cmd, sizeof cmd, "head -c %lld '%s' > '%s'", bytes, src, dst);
  if (system(cmd) != 0) { fprintf(stderr, "failed: %s\n", cmd); exit(1); }
}

/* A plain little-endian TIFF of 16 x 16 float samples (k at sample k) in 4 uncompressed strips of
 * 4 rows, the last one's StripByteCounts `last` bytes (256 when right). (libtiff re-estimates the
 * byte count of a file's only uncompressed strip when it looks wrong, so there are several.) */
static void write_float_tiff(const char *path, unsigned last) {
  unsigned char b[2048];
  size_t n = 0;
  const unsigned ifd_end = 8 + 2 + 11 * 12 + 4, offsets_at = ifd_end, counts_at = ifd_end + 16, data_at = ifd_end + 32;
  const unsigned tags[][4] = {{256, 4, 1, 16}, {257, 4, 1, 16}, {258, 3, 1, 32}, {259, 3, 1, 1}, {262, 3, 1, 1},
                              {273, 4, 4, offsets_at}, {277, 3, 1, 1}, {278, 4, 1, 4}, {279, 4, 4, counts_at},
                              {284, 3, 1, 1}, {339, 3, 1, 3}};
#define PUT(v, k) do { for (int q = 0; q < (k); q++) b[n++] = (unsigned char)((unsigned)(v) >> (8 * q)); } while (0)
  memcpy(b, "II*\0", 4);
  n = 4;
  PUT(8, 4);
  PUT(11, 2);
  for (int t = 0; t < 11; t++) {
    PUT(tags[t][0], 2);
    PUT(tags[t][1], 2);
    PUT(tags[t][2], 4);
    PUT(tags[t][3], 4); /* a SHORT's value sits in the low bytes, as little-endian writes it */
  }
  PUT(0, 4);
  for (int k = 0; k < 4; k++) PUT(data_at + 256 * k, 4);
  for (int k = 0; k < 4; k++) PUT(k < 3 ? 256 : last, 4);
  for (int k = 0; k < 256; k++) {
    float f = (float)k;
    unsigned u;
    memcpy(&u, &f, 4);
    PUT(u, 4);
  }
#undef PUT
  FILE *f = fopen(path, "wb");
  if (!f || fwrite(b, 1, n, f) != n) { fprintf(stderr, "cannot write %s\n", path); exit(1); }
  fclose(f);
}

static daybake_terrain_options opts(void) {
  daybake_terrain_options o;
  daybake_terrain_options_default(&o);
  o.cell_size = 30;
  return o;
}

/* Loaded whole; returns the heightmap (the caller frees it). */
static daybake_heightmap load_ok(const char *path) {
  daybake_terrain_options o = opts();
  daybake_heightmap hm;
  daybake_error err = {0};
  CHECK_OK(daybake_heightmap_load(path, &o, &hm, &err), &err);
  return hm;
}

/* Refused whole, by the overview pass and by a window, with DAYBAKE_E_FORMAT and a message naming
 * the file and containing `why`. */
static void refused(const char *path, const char *why) {
  daybake_terrain_options o = opts();
  daybake_heightmap hm;
  daybake_error err = {0};
  CHECK_MSG(daybake_heightmap_load(path, &o, &hm, &err) == DAYBAKE_E_FORMAT, "%s loaded (%s)", path, err.message);
  CHECK_MSG(strstr(err.message, path) && strstr(err.message, why), "%s: '%s' lacks '%s'", path, err.message, why);
  CHECK(hm.h == NULL);
  terrain_source src = {.path = path, .opt = o};
  terrain_overview ov;
  err.message[0] = 0;
  CHECK_MSG(terrain_overview_build(&src, &ov, &err) == DAYBAKE_E_FORMAT, "%s: overview built (%s)", path, err.message);
  CHECK_MSG(strstr(err.message, path) && strstr(err.message, why), "overview of %s: '%s' lacks '%s'", path, err.message, why);
}

/* The overview and every window of 37 rows of a valid file give the whole load's heights. */
static void windows_match(const char *path, const daybake_heightmap *whole) {
  daybake_terrain_options o = opts();
  terrain_source src = {.path = path, .opt = o};
  terrain_overview ov;
  daybake_error err = {0};
  CHECK_OK(terrain_overview_build(&src, &ov, &err), &err);
  if (!ov.bmax) return;
  CHECK(ov.width == whole->width && ov.height == whole->height && ov.base == whole->base);
  for (int r0 = 0; r0 < ov.height; r0 += 37) {
    int rows = r0 + 37 <= ov.height ? 37 : ov.height - r0;
    daybake_heightmap w;
    CHECK_OK(terrain_window_load(&src, &ov, r0, rows, 0, &w, &err), &err);
    if (!w.h) continue;
    CHECK_MSG(!memcmp(w.h, whole->h + (size_t)r0 * whole->width, sizeof(float) * (size_t)rows * whole->width),
              "%s: window at row %d differs from the whole load", path, r0);
    daybake_heightmap_free(&w);
  }
  terrain_overview_free(&ov);
}

int main(void) {
  if (system("gdal_translate --version > /dev/null 2>&1") != 0) TEST_SKIP("gdal_translate (Debian gdal-bin) not installed");
  snprintf(dir, sizeof dir, "%s", test_tmpdir("terrain_tiff_blocks"));
  /* A 200 x 150 corner of the shipped DEM as Float32 metres, in each layout; PROFILE=BASELINE and
   * no .aux.xml: no georeferencing, so OpenImageIO reads it. Sparse: the corner shifted by 64
   * samples, its outside NoData (0), whose all-NoData 32 x 32 tiles GDAL leaves unwritten. */
  char cmd[16384];
  snprintf(cmd, sizeof cmd,
           "cd '%s' && s='%s/presets/data/alps-montblanc.tif' && g='gdal_translate -q -srcwin 0 0 200 150 -ot Float32 -unscale' && "
           "$g \"$s\" geo_strips.tif && "
           "$g -co TILED=YES -co BLOCKXSIZE=64 -co BLOCKYSIZE=64 \"$s\" geo_tiles.tif && "
           "$g -co TILED=YES -co COMPRESS=DEFLATE -co PREDICTOR=3 \"$s\" geo_tiles_deflate.tif && "
           "$g -co COMPRESS=LZW -co BLOCKYSIZE=16 \"$s\" geo_strips_lzw.tif && "
           "$g -co COMPRESS=PACKBITS \"$s\" geo_strips_packbits.tif && "
           "$g -co PROFILE=BASELINE \"$s\" plain_strips.tif && "
           "$g -co PROFILE=BASELINE -co TILED=YES -co BLOCKXSIZE=32 -co BLOCKYSIZE=32 -co COMPRESS=DEFLATE \"$s\" plain_tiles_deflate.tif && "
           "rm -f *.aux.xml && "
           "gdal_translate -q -srcwin -64 -64 200 150 -ot Float32 -unscale -a_nodata 0 -co TILED=YES -co BLOCKXSIZE=32 "
           "-co BLOCKYSIZE=32 -co SPARSE_OK=TRUE -co COMPRESS=DEFLATE \"$s\" geo_sparse.tif 2>/dev/null && "
           "gdal_translate -q -srcwin -64 -64 200 150 -ot Float32 -unscale -a_nodata 0 -co PROFILE=BASELINE -co TILED=YES "
           "-co BLOCKXSIZE=32 -co BLOCKYSIZE=32 -co SPARSE_OK=TRUE \"$s\" plain_sparse.tif 2>/dev/null && rm -f *.aux.xml && "
           "(gdal_translate -q -srcwin 0 0 200 150 -ot Float32 -unscale -co COMPRESS=ZSTD \"$s\" geo_strips_zstd.tif || true)",
           dir, DAYBAKE_SOURCE_DIR);
  if (system(cmd) != 0) { fprintf(stderr, "failed: %s\n", cmd); return 1; }

  /* valid files load, every layout to the same heights, and their windows agree */
  daybake_heightmap ref = load_ok(at("geo_strips.tif"));
  if (!ref.h) return test_done();
  CHECK(ref.width == 200 && ref.height == 150);
  const char *valid[] = {"geo_tiles.tif", "geo_tiles_deflate.tif", "geo_strips_lzw.tif", "geo_strips_packbits.tif",
                         "plain_strips.tif", "plain_tiles_deflate.tif", "geo_strips_zstd.tif"};
  for (size_t i = 0; i < sizeof valid / sizeof valid[0]; i++) {
    if (file_bytes(at(valid[i])) < 0) { fprintf(stderr, "(no %s: this GDAL cannot write it)\n", valid[i]); continue; }
    daybake_heightmap hm = load_ok(at(valid[i]));
    if (!hm.h) continue;
    CHECK_MSG(hm.width == ref.width && hm.height == ref.height && hm.base == ref.base &&
              !memcmp(hm.h, ref.h, sizeof(float) * (size_t)ref.width * ref.height), "%s: other heights", valid[i]);
    windows_match(at(valid[i]), &hm);
    daybake_heightmap_free(&hm);
  }
  windows_match(at("geo_strips.tif"), &ref);
  /* sparse: the absent tiles are NoData, filled; the written part is the DEM's corner */
  daybake_heightmap sp = load_ok(at("geo_sparse.tif"));
  if (sp.h) {
    CHECK(sp.width == 200 && sp.height == 150);
    CHECK_NEAR(sp.base + sp.h[(size_t)64 * 200 + 64], ref.base + ref.h[0], 1e-3);
    daybake_heightmap_free(&sp);
  }

  /* sparse without georeferencing: OpenImageIO's libtiff refuses absent tiles (after allocating
   * the image), so they are refused first */
  refused(at("plain_sparse.tif"), "TIFF block (0, 0) of band 1 is absent (byte count 0");

  /* two bands stored apart, each one uncompressed strip of 12 MB: GDAL reads such a band as
   * blocks of one row ("split band") whose metadata does not name its strip; checked as one strip */
  snprintf(cmd, sizeof cmd, "cd '%s' && gdal_create -q -of GTiff -outsize 4000 3000 -bands 2 -ot Byte -burn 7 -co BLOCKYSIZE=3000 "
           "-co INTERLEAVE=BAND -co PROFILE=BASELINE split.tif && rm -f *.aux.xml", dir);
  if (system(cmd) == 0) {
    daybake_heightmap hm = load_ok(at("split.tif"));
    CHECK(hm.h && hm.width == 4000 && hm.height == 3000 && hm.base == 7.0 && hm.hmax == 0.0f);
    daybake_heightmap_free(&hm);
    cut(at("split.tif"), at("cut_split.tif"), 6000000);
    refused(at("cut_split.tif"), "the TIFF strip of band 1 declares 12000000 bytes at byte");
    remove(at("split.tif"));
    remove(at("cut_split.tif"));
  }

  /* hand-made: valid; its last strip declaring 4 bytes fewer than its samples take; the valid
   * one cut a byte short */
  write_float_tiff(at("hand.tif"), 256);
  daybake_heightmap hand = load_ok(at("hand.tif"));
  if (hand.h) {
    CHECK(hand.width == 16 && hand.height == 16 && hand.base == 0.0);
    for (int k = 0; k < 256; k++) CHECK_MSG(hand.h[k] == (float)k, "hand.tif sample %d is %g", k, hand.h[k]);
    daybake_heightmap_free(&hand);
  }
  write_float_tiff(at("hand_short.tif"), 252);
  refused(at("hand_short.tif"), "block (0, 3) of band 1 stores 252 bytes, less than the 256 bytes of its 16 x 4 samples");
  cut(at("hand.tif"), at("hand_cut.tif"), file_bytes(at("hand.tif")) - 1);
  refused(at("hand_cut.tif"), "block (0, 3) of band 1 declares 256 bytes at byte 946, past the end of the 1201-byte file");

  /* the fuzz corpus's TIFF: 64772 x 4100 UInt32 samples, one 12-byte deflate strip of 32 rows
   * (8290816 bytes decoded, ~690000:1) and 128 absent ones; plain, so OpenImageIO's reader */
  refused(DAYBAKE_SOURCE_DIR "/tests/fuzz/corpus/heightmap/heightmap_tiff_declares_265m_samples.tif",
          "maximum expansion of 1032:1");
  /* cut short: uncompressed through GDAL and OpenImageIO, deflate tiles through both */
  const char *cuts[][3] = {{"geo_strips.tif", "cut_geo_strips.tif", "past the end"},
                           {"plain_strips.tif", "cut_plain_strips.tif", "past the end"},
                           {"geo_tiles_deflate.tif", "cut_geo_tiles_deflate.tif", "past the end"},
                           {"plain_tiles_deflate.tif", "cut_plain_tiles_deflate.tif", "past the end"}};
  for (size_t i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
    cut(at(cuts[i][0]), at(cuts[i][1]), file_bytes(at(cuts[i][0])) / 2);
    refused(at(cuts[i][1]), cuts[i][2]);
  }
  daybake_heightmap_free(&ref);
  return test_done();
}
