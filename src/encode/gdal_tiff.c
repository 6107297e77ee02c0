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

static daybake_status write_tiff(GDALDriverH drv, const char *path, const db_image *im, db_gdal_msgs *m,
                                 daybake_error *err) {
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
  daybake_status st = DAYBAKE_OK;
  const daybake_raster_geo *g = im->geo;
  if (g && g->has_transform) {
    double t[6];
    memcpy(t, g->transform, sizeof t);
    if (GDALSetGeoTransform(ds, t) != CE_None) st = db_fail(err, DAYBAKE_E_IO, "%s: cannot set the geotransform: %s", path, db_gdal_text(m));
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
  if (st == DAYBAKE_OK) {
    size_t elem = db_pixel_type_size(im->type);
    int c = im->channels;
    CPLErr e = GDALDatasetRasterIO(ds, GF_Write, 0, 0, im->width, im->height, (void *)im->pixels, im->width, im->height, type,
                                   c, NULL, (int)(elem * c), (GSpacing)(elem * c * im->width), (int)elem);
    if (e != CE_None) st = db_fail(err, DAYBAKE_E_IO, "%s: write failed: %s", path, db_gdal_text(m));
  }
  /* GDAL 3.6's close returns nothing: a failure while flushing shows as a posted error. */
  m->failed = 0;
  GDALClose(ds);
  if (m->failed && st == DAYBAKE_OK) st = db_fail(err, DAYBAKE_E_IO, "%s: close failed: %s", path, db_gdal_text(m));
  return st;
}

daybake_status db_gdal_write_tiff(const char *write_path, const db_image *im, daybake_error *err) {
  db_gdal_msgs m;
  db_gdal_begin(&m);
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  daybake_status st = drv ? write_tiff(drv, write_path, im, &m, err)
                          : db_fail(err, DAYBAKE_E_UNSUPPORTED, "%s: this GDAL has no GTiff driver", write_path);
  db_gdal_end();
  return st;
}
