/* Tiled bakes' terrain: a coarse overview of the whole map made in one streamed pass (block
 * maxima and minima, the map's base and relief), and a window of rows loaded on its own with the
 * whole map's base, so that its heights are the whole map's bytes. */
#ifndef DAYBAKE_TERRAIN_WINDOW_H
#define DAYBAKE_TERRAIN_WINDOW_H

#include <stddef.h>
#include <stdint.h>
#include "daybake/terrain.h"

typedef struct terrain_source {
  const char *path;             /* heightmap file; NULL or "" = generated terrain */
  int size;                     /* generated: samples per side */
  uint64_t seed;
  daybake_terrain_options opt;
} terrain_source;

typedef struct terrain_overview {
  int width, height;            /* the whole map */
  double dx, dy;
  double base;                  /* metres: the whole map's lowest finite height */
  float hmax;                   /* highest sample above base */
  size_t missing;               /* NaN / infinite / nodata samples in the whole map */
  int block;                    /* samples per block side */
  int nbx, nbz;
  float *bmax, *bmin;           /* nbz x nbx: max and min height above base of each block's finite
                                   samples (-Inf / +Inf where it has none) */
  double raw_lo, raw_span;      /* generated: the raw range its normalisation divides by */
  char reader[64];              /* how the map was read: "GDAL windows", "OpenImageIO (whole file)" */
} terrain_overview;

/* One pass over the whole map, `chunk` rows at a time for files GDAL reads (other files are read
 * whole, once) and generated terrain. Errors name the file. */
daybake_status terrain_overview_build(const terrain_source *src, terrain_overview *ov, daybake_error *err);
void terrain_overview_free(terrain_overview *ov);
size_t terrain_overview_bytes(const terrain_overview *ov);

/* Rows row0 .. row0 + rows - 1 of the map as a window heightmap (daybake_heightmap.row0,
 * map_height), heights above the overview's base; holes stay NaN (the caller refuses fill mode on
 * a map with holes). max_samples bounds width x rows. */
daybake_status terrain_window_load(const terrain_source *src, const terrain_overview *ov, int row0, int rows,
                                   long long max_samples, daybake_heightmap *out, daybake_error *err);

/* What the overview depends on, as text lines appended to *b (the caller checks b->failed): the
 * keys that change heights (cell sizes, height scale and offset, nodata, band) and, for a file,
 * every file GDAL names for the dataset (or the file itself) with its absolute path, size and
 * modification time; for generated terrain its size and seed. */
struct db_buf;
daybake_status terrain_source_identity(const terrain_source *src, struct db_buf *b, daybake_error *err);

#endif
