/* TIFF images through GDAL's GTiff driver, so that frames, `shade` output and the sun-hours maps
 * carry GeoTIFF georeferencing (CRS, geotransform, NoData) and their daybake:* metadata, which
 * OpenImageIO's TIFF writer cannot store. Pixels are written in their type as given, so the
 * checksums (of decoded pixels) are those of any other lossless writer. */
#include <stdio.h>
#include <string.h>

#include <cpl_string.h>
#include <gdal.h>

#include "core/gdal_errors.h"
#include "core/internal.h"
#include "encode/oiio_image.h"

static GDALDataType gdal_type(db_pixel_type t) {
  switch (t) {
  case DB_PIXEL_U8: return GDT_Byte;
  case DB_PIXEL_U16: return GDT_UInt16;
  case DB_PIXEL_HALF: return GDT_Unknown; /* GDAL 3.6 has no half type */
  case DB_PIXEL_FLOAT: return GDT_Float32;
  }
  return GDT_Unknown;
}

struct db_gdal_tiff {
  GDALDatasetH ds;
  GDALDataType type;
  int width, height, channels, y;
  size_t elem;
  char path[1024];
  db_gdal_msgs m;
};

/* Creates the dataset and sets everything but the pixels. */
static daybake_status tiff_create(GDALDriverH drv, const char *path, const db_image *im, db_gdal_tiff *t,
                                  daybake_error *err) {
  db_gdal_msgs *m = &t->m;
  GDALDataType type = gdal_type(im->type);
  if (type == GDT_Unknown)
    return db_fail(err, DAYBAKE_E_UNSUPPORTED, "%s: TIFF output of %s pixels is not supported", path, db_pixel_type_name(im->type));
  char **co = NULL;
  co = CSLSetNameValue(co, "COMPRESS", "DEFLATE");
  co = CSLSetNameValue(co, "PREDICTOR", type == GDT_Float32 ? "3" : "2");
  co = CSLSetNameValue(co, "INTERLEAVE", "PIXEL");
  if (im->channels == 3) co = CSLSetNameValue(co, "PHOTOMETRIC", "RGB");
  /* No .aux.xml beside the file: everything goes into TIFF tags. */
  co = CSLSetNameValue(co, "PROFILE", "GDALGeoTIFF");
  GDALDatasetH ds = GDALCreate(drv, path, im->width, im->height, im->channels, type, co);
  CSLDestroy(co);
  if (!ds) return db_fail(err, DAYBAKE_E_IO, "%s: cannot open for writing: %s", path, db_gdal_text(m));
  t->ds = ds;
  t->type = type;
  t->width = im->width;
  t->height = im->height;
  t->channels = im->channels;
  t->elem = db_pixel_type_size(im->type);
  daybake_status st = DAYBAKE_OK;
  const daybake_raster_geo *g = im->geo;
  if (g && g->has_transform) {
    double tr[6];
    memcpy(tr, g->transform, sizeof tr);
    if (GDALSetGeoTransform(ds, tr) != CE_None) st = db_fail(err, DAYBAKE_E_IO, "%s: cannot set the geotransform: %s", path, db_gdal_text(m));
  }
  if (st == DAYBAKE_OK && g && g->crs_wkt && GDALSetProjection(ds, g->crs_wkt) != CE_None)
    st = db_fail(err, DAYBAKE_E_IO, "%s: cannot set the CRS: %s", path, db_gdal_text(m));
  for (int b = 1; st == DAYBAKE_OK && g && g->has_nodata && b <= im->channels; b++)
    if (GDALSetRasterNoDataValue(GDALGetRasterBand(ds, b), g->nodata) != CE_None)
      st = db_fail(err, DAYBAKE_E_IO, "%s: cannot set NoData: %s", path, db_gdal_text(m));
  for (int a = 0; st == DAYBAKE_OK && a < im->nattrs; a++) {
    const db_image_attr *at = &im->attrs[a];
    char text[512];
    if (at->kind == DB_ATTR_TEXT) snprintf(text, sizeof text, "%s", at->text ? at->text : "");
    else if (at->kind == DB_ATTR_INT) snprintf(text, sizeof text, "%d", at->ivalue);
    else snprintf(text, sizeof text, "%.6f", at->fvalue);
    const char *name = at->name;
    if (!strcmp(name, "Software")) name = "TIFFTAG_SOFTWARE";
    else if (!strcmp(name, "DateTime")) name = "TIFFTAG_DATETIME";
    else if (!strncmp(name, "oiio:", 5)) continue; /* OpenImageIO's own; daybake:colorspace says it */
    /* GDAL reads ':' in an item name as the name/value separator: daybake:utc is daybake_utc. */
    char item[128];
    snprintf(item, sizeof item, "%s", name);
    for (char *p = item; *p; p++)
      if (*p == ':') *p = '_';
    GDALSetMetadataItem(ds, item, text, NULL);
  }
  return st;
}

static daybake_status tiff_window(db_gdal_tiff *t, const void *pixels, int rows, daybake_error *err) {
  int c = t->channels;
  size_t elem = t->elem;
  CPLErr e = rows ? GDALDatasetRasterIO(t->ds, GF_Write, 0, t->y, t->width, rows, (void *)pixels, t->width, rows, t->type, c,
                                        NULL, (int)(elem * c), (GSpacing)(elem * c * t->width), (int)elem)
                  : CE_None;
  if (e != CE_None) return db_fail(err, DAYBAKE_E_IO, "%s: write failed: %s", t->path, db_gdal_text(&t->m));
  t->y += rows;
  return DAYBAKE_OK;
}

/* Windows of whole rows, in order. The rows up to the last TIFF strip they complete are written,
 * then the bands' complete strips flushed from GDAL's block cache (compressed and appended in
 * order, as a whole-image write appends them), so at most one incomplete strip stays cached; the
 * rest of the rows wait in the cache for the next window. */
static daybake_status tiff_rows(db_gdal_tiff *t, const void *pixels, int rows, daybake_error *err) {
  if (rows < 0 || t->y + rows > t->height)
    return db_fail(err, DAYBAKE_E_INTERNAL, "%s: rows %d..%d of a %d-row image", t->path, t->y, t->y + rows, t->height);
  int bx = 0, by = 0;
  GDALGetBlockSize(GDALGetRasterBand(t->ds, 1), &bx, &by);
  int end = t->y + rows, full = by > 0 ? end / by * by : end;
  if (end == t->height || full <= t->y) full = end == t->height ? end : t->y;
  int first = full - t->y;
  daybake_status st = tiff_window(t, pixels, first, err);
  if (st == DAYBAKE_OK && first > 0 && end < t->height)
    for (int b = 1; b <= t->channels; b++)
      if (GDALFlushRasterCache(GDALGetRasterBand(t->ds, b)) != CE_None)
        return db_fail(err, DAYBAKE_E_IO, "%s: write failed: %s", t->path, db_gdal_text(&t->m));
  size_t row_bytes = t->elem * (size_t)t->channels * (size_t)t->width;
  if (st == DAYBAKE_OK) st = tiff_window(t, (const char *)pixels + (size_t)first * row_bytes, rows - first, err);
  return st;
}

/* GDAL 3.6's close returns nothing: a failure while flushing shows as a posted error. */
static daybake_status tiff_close(db_gdal_tiff *t, daybake_status st, daybake_error *err) {
  if (!t->ds) return st;
  t->m.failed = 0;
  GDALClose(t->ds);
  t->ds = NULL;
  if (t->m.failed && st == DAYBAKE_OK) st = db_fail(err, DAYBAKE_E_IO, "%s: close failed: %s", t->path, db_gdal_text(&t->m));
  return st;
}

daybake_status db_gdal_write_tiff(const char *write_path, const db_image *im, daybake_error *err) {
  db_gdal_tiff *t = NULL;
  daybake_status st = db_gdal_tiff_open(write_path, im, &t, err);
  if (st == DAYBAKE_OK) st = db_gdal_tiff_rows(t, im->pixels, im->height, err);
  return db_gdal_tiff_close(t, st, err);
}

daybake_status db_gdal_tiff_open(const char *write_path, const db_image *im, db_gdal_tiff **out, daybake_error *err) {
  *out = NULL;
  db_gdal_tiff *t = db_calloc(1, sizeof *t, err);
  if (!t) return DAYBAKE_E_NOMEM;
  snprintf(t->path, sizeof t->path, "%s", write_path);
  db_gdal_begin(&t->m);
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  daybake_status st = drv ? tiff_create(drv, write_path, im, t, err)
                          : db_fail(err, DAYBAKE_E_UNSUPPORTED, "%s: this GDAL has no GTiff driver", write_path);
  db_gdal_end();
  if (st != DAYBAKE_OK) {
    db_gdal_begin(&t->m);
    tiff_close(t, st, NULL);
    db_gdal_end();
    free(t);
    return st;
  }
  *out = t;
  return DAYBAKE_OK;
}

daybake_status db_gdal_tiff_rows(db_gdal_tiff *t, const void *pixels, int rows, daybake_error *err) {
  db_gdal_begin(&t->m);
  daybake_status st = tiff_rows(t, pixels, rows, err);
  db_gdal_end();
  return st;
}

daybake_status db_gdal_tiff_close(db_gdal_tiff *t, daybake_status st, daybake_error *err) {
  if (!t) return st;
  db_gdal_begin(&t->m);
  if (st == DAYBAKE_OK && t->y != t->height)
    st = db_fail(err, DAYBAKE_E_INTERNAL, "%s: %d of %d rows written", t->path, t->y, t->height);
  st = tiff_close(t, st, err);
  db_gdal_end();
  free(t);
  return st;
}
