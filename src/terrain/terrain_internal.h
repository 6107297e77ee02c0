/* Internal to the terrain stage: option checking shared by loaded, given and generated maps, and
 * the hole filler. */
#ifndef DAYBAKE_TERRAIN_INTERNAL_H
#define DAYBAKE_TERRAIN_INTERNAL_H

#include "daybake/terrain.h"

/* Options after defaults are applied and every value is checked. */
typedef struct terrain_resolved {
  double dx, dy, scale, offset;
  int has_nodata;
  double nodata;
  daybake_nodata_mode mode;
} terrain_resolved;

/* Applies defaults (NULL opt = daybake_terrain_options_default) and checks every value; a
 * generated map may leave cell_size 0 (-> 30 m). Errors name the key and its value. */
daybake_status terrain_resolve_options(const daybake_terrain_options *opt, int generated,
                                       terrain_resolved *r, daybake_error *err);

/* Checks width and height (>= 1, and width*height samples addressable); `what` names the map. */
daybake_status terrain_check_size(int width, int height, const char *what, daybake_error *err);

/* Replaces every NaN of hm->h by the inverse-square-distance weighted mean of the nearest finite
 * sample along each of the 8 grid directions (rows, columns, diagonals); holes that see no finite
 * sample along any direction are filled in a further round from the samples filled before.
 * Deterministic (fixed order, independent of thread count). Sets hm->holes to 0. */
daybake_status terrain_fill_holes(daybake_heightmap *hm, daybake_error *err);

/* Raw values (before the [0, 1] normalisation) of rows row0 .. row0 + rows - 1 of the generated
 * map (daybake_heightmap_generate), into h (rows x width); *lo and *hi their min and max. */
daybake_status terrain_generate_raw(int width, int height, uint64_t seed, int periodic, int row0, int rows,
                                    float *h, float *lo, float *hi, daybake_error *err);
/* A generated sample's height above base from its raw value and the whole map's raw range. */
static inline double terrain_generated_base(double scale, double offset) { return scale > 0.0 ? offset : offset + scale; }
static inline float terrain_generated_height(float raw, double raw_lo, double raw_span, double scale, double offset,
                                             double base) {
  double stored = raw_span > 0.0 ? ((double)raw - raw_lo) / raw_span : 0.0;
  return (float)(stored * scale + offset - base);
}

/* Sample k of data as build_heights reads it: 1 and *h = stored * scale + offset (metres) when
 * present, 0 for NaN, infinite and nodata samples (and a height that overflows). */
#include "terrain/oiio_heightmap.h"
int terrain_sample_height(const void *data, terrain_sample_type type, size_t k, const terrain_resolved *r, double *h);

/* 1 when path names a FIFO, device or socket (GDAL or libpng opening it would wait on it or read
 * without end); 0 for a regular file, a folder and a name stat cannot see (a GDAL /vsi name). */
int terrain_special_file(const char *path);
/* What every heightmap file goes through before a reader opens it (daybake_heightmap_load and the
 * tiled bake's windows alike): a FIFO, device or socket is refused (GDAL and libpng would wait on
 * it), a PNG is checked and decoded by libpng (db_png_read_first_channel; its samples kept in
 * *png when OpenImageIO would read the file, that is when it is named .png, else png->data is
 * NULL), an EXR's header checked (db_exr_check_header). Errors name the file. */
#include "core/internal.h"
daybake_status terrain_file_precheck(const char *path, long long max_samples, db_png_image *png, daybake_error *err);
/* A file GDAL does not read, as OpenImageIO reads it: *png's samples when the pre-check kept them
 * (taken over: png->data becomes NULL), else through OpenImageIO (whose TIFF blocks are checked
 * first, src/core/tiff_check.c). */
daybake_status terrain_read_whole(const char *path, long long max_samples, db_png_image *png, terrain_image *img,
                                  daybake_error *err);

#endif
