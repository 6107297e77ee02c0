/* The GDAL side of the terrain stage: reading one band of any raster GDAL opens, and the rule
 * that decides whether GDAL or OpenImageIO reads a heightmap file. */
#ifndef DAYBAKE_TERRAIN_GDAL_HEIGHTMAP_H
#define DAYBAKE_TERRAIN_GDAL_HEIGHTMAP_H

#include "daybake/terrain.h"
#include "terrain/oiio_heightmap.h"

/* 1 when GDAL should read `path` (band 0 = 1): GDAL opens it and it is georeferenced, or a band
 * other than 1 is asked for, or OpenImageIO cannot open it (SRTM HGT, Esri ASCII grid, VRT). */
int terrain_gdal_should_read(const char *path, int band);

/* Reads band `band` (1-based) of `path` in its own sample type into img (as
 * terrain_image_read_first_channel does for OpenImageIO). Errors name the file and band. */
/* max_samples: width x height allowed (0 = DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT), checked before allocating;
 * so are a GeoTIFF's blocks (db_tiff_check_blocks: those of the rows read). */
daybake_status terrain_gdal_read_band(const char *path, int band, long long max_samples, terrain_image *img,
                                      daybake_error *err);

/* Rows row0 .. row0 + rows - 1 of the band, full width (a GDAL window: only the file blocks it
 * touches are read); max_samples bounds width x rows. *height is the file's row count; rows 0
 * reads nothing and sets img->width and *height only; rows < 0 reads every row. */
daybake_status terrain_gdal_read_rows(const char *path, int band, long long max_samples, int row0, int rows,
                                      terrain_image *img, int *height, daybake_error *err);

#endif
