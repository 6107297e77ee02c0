/* The block check of TIFF files: before a reader allocates a TIFF's image, each strip or tile it
 * will decode must lie within the file and hold, stored, what it declares decoded (see
 * tiff_check.c for the bounds). In core because two stages use it: terrain (GDAL's heightmap
 * reader on its open dataset, OpenImageIO's through a GDAL open of the same file) and encode's
 * image reader, which decodes the frames verify and merge check (db_tiff_check_file, declared in
 * core/internal.h without GDAL's types). */
#ifndef DAYBAKE_CORE_TIFF_CHECK_H
#define DAYBAKE_CORE_TIFF_CHECK_H

#include <gdal.h>

#include "daybake/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Checks the blocks of band `band` (1-based) of ds that rows row0 .. row0 + rows - 1 touch (rows
 * < 0: all); oiio: as OpenImageIO reads the file (every band's blocks when the bands are stored
 * apart, and an absent block, byte count 0, refused); DAYBAKE_OK for a dataset that is not a
 * GTiff. DAYBAKE_E_FORMAT naming the file ("WHAT 'PATH': ...", what e.g. "terrain: heightmap"),
 * the block and the declared vs stored sizes when a block lies past the end of the file or
 * cannot decode to its declared size; DAYBAKE_E_INVALID when the rows span more blocks than the
 * check visits (one per 256 samples of max_samples, 0 = the default, and at least 2^20). The
 * file's size is that of the name ds was opened by. Call inside db_gdal_begin/db_gdal_end. */
daybake_status db_tiff_check_blocks(GDALDatasetH ds, const char *what, const char *path, int band, int oiio, int row0,
                                    int rows, long long max_samples, daybake_error *err);

#ifdef __cplusplus
}
#endif
#endif
