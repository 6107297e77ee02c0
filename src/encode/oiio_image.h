/* C interface to the OpenImageIO adapter (oiio_image.cpp): writes frames in a given stored type
 * with metadata, multi-subimage EXR included, and reads images back in their stored type for
 * checksums. Every error names the file. */
#ifndef DAYBAKE_ENCODE_OIIO_IMAGE_H
#define DAYBAKE_ENCODE_OIIO_IMAGE_H

#include <stddef.h>
#include "daybake/encode.h"
#include "daybake/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum db_pixel_type { DB_PIXEL_U8 = 0, DB_PIXEL_U16, DB_PIXEL_HALF, DB_PIXEL_FLOAT } db_pixel_type;

size_t db_pixel_type_size(db_pixel_type t);
/* "uint8", "uint16", "half", "float": the names the manifest uses. */
const char *db_pixel_type_name(db_pixel_type t);

typedef enum db_attr_kind { DB_ATTR_TEXT = 0, DB_ATTR_INT, DB_ATTR_FLOAT } db_attr_kind;
typedef struct db_image_attr {
  const char *name;
  db_attr_kind kind;
  const char *text;
  int ivalue;
  double fvalue;
} db_image_attr;

typedef struct db_image {
  int width, height, channels; /* channels 1 (Y), 3 (RGB) or 4 (RGBA) */
  db_pixel_type type;
  const void *pixels;          /* row-major, interleaved, in `type`; NULL: ask the loader */
  const char *name;            /* subimage name (EXR part name) or NULL */
  const db_image_attr *attrs;
  int nattrs;
  const daybake_raster_geo *geo; /* NULL or georeferencing (written for TIFF, through GDAL) */
} db_image;

/* Supplies the pixels of subimage i in *pixels when db_image.pixels is NULL (multi-subimage files
 * whose frames do not all fit in memory). */
typedef daybake_status (*db_image_loader)(void *ctx, int i, const void **pixels, daybake_error *err);

/* Writes `count` subimages (count > 1 needs a format that holds several, i.e. EXR) to a temp file
 * db_temp_open created beside `path` (OIIO writes through an IOProxy on it, never by name), the
 * format chosen from `path`'s extension, and renames it to `path` when complete: `path` is either
 * the whole new file or untouched. `compression`: NULL or e.g. "zip". A single TIFF goes through GDAL
 * (db_gdal_write_tiff, on the same temp file), the only writer here that stores GeoTIFF keys and
 * arbitrary metadata. */
daybake_status db_image_write_atomic(const char *path, const db_image *images, int count, const char *compression,
                                     db_image_loader loader, void *loader_ctx, daybake_error *err);

/* Called once per subimage while reading back: the pixels in the stored type (uint16, half and
 * float in host byte order), width x height x channels. Return non-zero to stop. */
typedef int (*db_image_visitor)(void *ctx, int subimage, const db_image *image);

/* Reads every subimage of `path` in its stored type and hands it to `visit`; a subimage declaring
 * more than DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT samples is refused before any pixel is allocated,
 * and a TIFF of more than DB_IMAGE_MAX_TIFF_SUBIMAGES pages before its page past the limit. */
#define DB_IMAGE_MAX_TIFF_SUBIMAGES 64
daybake_status db_image_read(const char *path, db_image_visitor visit, void *ctx, daybake_error *err);
/* The same from `fd`, already open on a regular file (db_open_regular): OIIO reads it through
 * /proc/self/fd, so the file checked is the file decoded; the reader is chosen by `path`'s
 * extension. max_samples 0 = DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT. */
daybake_status db_image_read_fd(const char *path, int fd, long long max_samples, db_image_visitor visit, void *ctx,
                                daybake_error *err);
/* The same a band of rows at a time (about DB_IMAGE_READ_BAND_BYTES of stored pixels): `visit`
 * gets each subimage's rows y0 .. y0 + rows - 1 in order (image->pixels holds just those rows),
 * so reading a frame larger than memory holds one band. Return non-zero to stop. */
#define DB_IMAGE_READ_BAND_BYTES (16u << 20)
typedef int (*db_image_rows_visitor)(void *ctx, int subimage, const db_image *image, int y0, int rows);
daybake_status db_image_read_rows_fd(const char *path, int fd, long long max_samples, db_image_rows_visitor visit,
                                    void *ctx, daybake_error *err);

/* One image as a (Geo)TIFF through GDAL's GTiff driver: deflate-compressed pixels in their type,
 * the attrs as GDAL metadata items (TIFFTAG_GDAL_METADATA, ':' in names as '_', since GDAL
 * reads ':' as a separator; "Software" and "DateTime" as the TIFF tags), im->geo's CRS, geotransform and NoData as GeoTIFF keys. */
daybake_status db_gdal_write_tiff(const char *write_path, const db_image *im, daybake_error *err);

/* The same TIFF written by rows: open sets everything but the pixels (im->pixels unused), rows
 * appends the next `rows` full-width rows (top to bottom), close flushes, checks that every row
 * came and frees t (st: the caller's status so far; a failure is kept). Writing all rows in one
 * call is db_gdal_write_tiff, so the bytes do not depend on how the rows are split. */
typedef struct db_gdal_tiff db_gdal_tiff;
daybake_status db_gdal_tiff_open(const char *write_path, const db_image *im, db_gdal_tiff **out, daybake_error *err);
daybake_status db_gdal_tiff_rows(db_gdal_tiff *t, const void *pixels, int rows, daybake_error *err);
daybake_status db_gdal_tiff_close(db_gdal_tiff *t, daybake_status st, daybake_error *err);

/* One image written by rows, as db_image_write_atomic writes it whole (same temp file, IOProxy or
 * GDAL, rename when complete), so that a frame never has to be in memory at once: open takes
 * im's size, type, attributes and georeferencing (im->pixels unused), rows appends the next rows
 * top to bottom (OIIO write_scanlines; GDAL RasterIO windows for TIFF), commit renames the file
 * into place after the last row, discard removes it. Both free s. */
typedef struct db_image_stream db_image_stream;
daybake_status db_image_stream_open(const char *path, const db_image *im, const char *compression,
                                    db_image_stream **out, daybake_error *err);
daybake_status db_image_stream_rows(db_image_stream *s, const void *pixels, int rows, daybake_error *err);
daybake_status db_image_stream_commit(db_image_stream *s, daybake_error *err);
void db_image_stream_discard(db_image_stream *s);

/* 1 when OpenImageIO can write files with this name's extension. */
int db_image_format_supported(const char *path);

#ifdef __cplusplus
}
#endif
#endif
