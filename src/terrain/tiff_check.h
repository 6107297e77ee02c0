/* The block check of TIFF heightmaps: before a reader allocates a TIFF's image, each strip or tile
 * it will decode must lie within the file and hold, stored, what it declares decoded (see
 * tiff_check.c for the bounds). Both readers use it: GDAL's on its open dataset, OpenImageIO's
 * through a GDAL open of the same file. */
#ifndef DAYBAKE_TERRAIN_TIFF_CHECK_H
#define DAYBAKE_TERRAIN_TIFF_CHECK_H

#include <gdal.h>

#include "daybake/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Checks the blocks of band `band` (1-based) of ds that rows row0 .. row0 + rows - 1 touch (rows
 * < 0: all); oiio: as OpenImageIO reads the file (every band's blocks when the bands are stored
 * apart, and an absent block, byte count 0, refused); DAYBAKE_OK for a dataset that is not a
 * GTiff. DAYBAKE_E_FORMAT naming the file, the block and the declared vs stored sizes when a
 * block lies past the end of the file or cannot decode to its declared size; DAYBAKE_E_INVALID
 * when the rows span more blocks than the check visits (one per 256 samples of max_samples, 0 =
 * the default, and at least 2^20). Call inside db_gdal_begin/db_gdal_end. */
daybake_status terrain_tiff_check_blocks(GDALDatasetH ds, const char *path, int band, int oiio, int row0, int rows,
                                         long long max_samples, daybake_error *err);

/* The same for every row of the file at `path` when it starts as a TIFF (classic or BigTIFF,
 * either byte order), opened here with GDAL's GTiff driver alone; a TIFF GDAL cannot open is
 * refused (DAYBAKE_E_FORMAT, with GDAL's reason), any other file passes. For the OpenImageIO
 * reader (oiio = 1 above). */
daybake_status terrain_tiff_check_file(const char *path, long long max_samples, daybake_error *err);

#ifdef __cplusplus
}
#endif
#endif
