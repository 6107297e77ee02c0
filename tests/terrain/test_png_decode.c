/* A PNG heightmap is decoded once, by libpng in daybake's own pass (src/core/png_check.c), not
 * again by OpenImageIO: that pass must give OIIO's first channel exactly, for every kind of PNG
 * (bit depths 1-16, grey, grey+alpha, RGB, RGBA, palette with and without tRNS, interlaced).
 * Each fixture is written here with libpng and read both ways. */
#include <png.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal.h"
#include "daybake/terrain.h"
#include "terrain/oiio_heightmap.h"
#include "test.h"

typedef struct png_kind {
  const char *name;
  int color_type, bit_depth, interlace, trns;
} png_kind;

/* A w x h PNG of the kind, with values that use every bit of each sample. */
static int write_png(const char *path, const png_kind *k, int w, int h) {
  FILE *f = fopen(path, "wb");
  if (!f) return -1;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
  png_infop info = png ? png_create_info_struct(png) : NULL;
  unsigned char *img = NULL;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    free(img);
    fclose(f);
    return -1;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, k->bit_depth, k->color_type,
               k->interlace ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (k->color_type == PNG_COLOR_TYPE_PALETTE) {
    png_color pal[256];
    png_byte alpha[256];
    for (int i = 0; i < 256; i++) {
      pal[i].red = (png_byte)(255 - i);
      pal[i].green = (png_byte)(i * 7);
      pal[i].blue = (png_byte)(i * 13);
      alpha[i] = (png_byte)(i * 3);
    }
    png_set_PLTE(png, info, pal, 1 << k->bit_depth);
    if (k->trns) png_set_tRNS(png, info, alpha, 1 << k->bit_depth, NULL);
  } else if (k->trns) {
    png_color_16 t = {0};
    t.gray = t.red = 1;
    png_set_tRNS(png, info, NULL, 0, &t);
  }
  png_write_info(png, info);
  size_t rowbytes = png_get_rowbytes(png, info);
  img = calloc((size_t)h, rowbytes);
  png_bytep *rows = calloc((size_t)h, sizeof *rows);
  if (!img || !rows) png_error(png, "out of memory");
  for (int j = 0; j < h; j++) {
    rows[j] = img + (size_t)j * rowbytes;
    for (size_t b = 0; b < rowbytes; b++) rows[j][b] = (unsigned char)((j * 131 + (int)b * 29 + (int)b * b) ^ (j << 3));
  }
  png_write_image(png, rows);
  png_write_end(png, NULL);
  png_destroy_write_struct(&png, &info);
  free(rows);
  free(img);
  return fclose(f);
}

int main(void) {
  const png_kind kinds[] = {
    {"g1", PNG_COLOR_TYPE_GRAY, 1, 0, 0},        {"g2", PNG_COLOR_TYPE_GRAY, 2, 0, 0},
    {"g4", PNG_COLOR_TYPE_GRAY, 4, 0, 0},        {"g8", PNG_COLOR_TYPE_GRAY, 8, 0, 0},
    {"g16", PNG_COLOR_TYPE_GRAY, 16, 0, 0},      {"g8trns", PNG_COLOR_TYPE_GRAY, 8, 0, 1},
    {"g16i", PNG_COLOR_TYPE_GRAY, 16, 1, 0},     {"ga8", PNG_COLOR_TYPE_GRAY_ALPHA, 8, 0, 0},
    {"ga16", PNG_COLOR_TYPE_GRAY_ALPHA, 16, 0, 0}, {"rgb8", PNG_COLOR_TYPE_RGB, 8, 0, 0},
    {"rgb16", PNG_COLOR_TYPE_RGB, 16, 0, 0},     {"rgb8i", PNG_COLOR_TYPE_RGB, 8, 1, 0},
    {"rgba8", PNG_COLOR_TYPE_RGB_ALPHA, 8, 0, 0}, {"rgba16", PNG_COLOR_TYPE_RGB_ALPHA, 16, 0, 0},
    {"p2", PNG_COLOR_TYPE_PALETTE, 2, 0, 0},     {"p4trns", PNG_COLOR_TYPE_PALETTE, 4, 0, 1},
    {"p8", PNG_COLOR_TYPE_PALETTE, 8, 0, 0},     {"p8trnsi", PNG_COLOR_TYPE_PALETTE, 8, 1, 1},
  };
  const char *dir = test_tmpdir("terrain_png_decode");
  daybake_error err;
  for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
    const png_kind *k = &kinds[i];
    char path[4200];
    snprintf(path, sizeof path, "%s/%s.png", dir, k->name);
    const int w = 37, h = 23; /* odd sizes: partial bytes at low bit depths, every Adam7 pass */
    CHECK_MSG(write_png(path, k, w, h) == 0, "cannot write %s", path);
    db_png_image p;
    terrain_image o;
    CHECK_OK(db_png_read_first_channel(path, 0, &p, &err), &err);
    CHECK_OK(terrain_image_read_first_channel(path, 0, &o, &err), &err);
    if (!p.data || !o.data) { CHECK(0); free(p.data); terrain_image_free(&o); continue; }
    size_t bytes = (size_t)w * h * (size_t)p.bytes;
    CHECK_MSG(p.width == o.width && p.height == o.height && p.channels == o.channels &&
              (p.bytes == 2 ? o.type == TERRAIN_SAMPLE_U16 : o.type == TERRAIN_SAMPLE_U8),
              "%s: %d x %d x %d (%d bytes) against OIIO's %d x %d x %d", k->name, p.width, p.height, p.channels,
              p.bytes, o.width, o.height, o.channels);
    CHECK_MSG(terrain_sample_size(o.type) == (size_t)p.bytes && memcmp(p.data, o.data, bytes) == 0,
              "%s: the samples differ from OIIO's", k->name);
    /* not constant: the comparison means something */
    int varied = 0;
    for (size_t b = 1; b < bytes; b++) varied |= ((unsigned char *)p.data)[b] != ((unsigned char *)p.data)[0];
    CHECK_MSG(varied, "%s: a constant fixture", k->name);
    free(p.data);
    terrain_image_free(&o);
    /* and the loader takes that pass's samples */
    daybake_heightmap hm;
    CHECK_OK(daybake_heightmap_load(path, NULL, &hm, &err), &err);
    CHECK(hm.width == w && hm.height == h);
    daybake_heightmap_free(&hm);
  }
  /* Not a PNG: no samples, no error (another reader decides). */
  char path[4200];
  snprintf(path, sizeof path, "%s/not.png", dir);
  FILE *f = fopen(path, "wb");
  if (f) { fputs("not a png at all\n", f); fclose(f); }
  db_png_image p;
  CHECK_OK(db_png_read_first_channel(path, 0, &p, &err), &err);
  CHECK(p.data == NULL);
  /* Over the size limit: refused before any sample is decoded. */
  snprintf(path, sizeof path, "%s/g8.png", dir);
  CHECK(db_png_read_first_channel(path, 37 * 23 - 1, &p, &err) == DAYBAKE_E_INVALID && p.data == NULL);
  return test_done();
}
