/* Heightmaps through GDAL: one band of any raster GDAL opens (GeoTIFF, COG, VRT, SRTM HGT, Esri
 * ASCII grid, ...) in its own sample type, and what the file says about where it lies: cell size
 * in metres, the map centre in WGS84, the grid convergence there, NoData and the height unit.
 * Sources: GDAL's raster data model (geotransform, pixel-is-area), the OGR spatial reference C
 * API (OCTNewCoordinateTransformation with traditional GIS axis order); radii of curvature of the
 * ellipsoid for metres per degree (M = a(1-e^2)/W^3, N = a/W, W = sqrt(1 - e^2 sin^2 phi)). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <gdal.h>
#include <ogr_srs_api.h>

#include "core/gdal_errors.h"
#include "core/internal.h"
#include "terrain/gdal_heightmap.h"
#include "terrain/terrain_internal.h"
#include "core/tiff_check.h"

/* Samples GDAL may hand over in one read: 2^30 (4 GiB of float heights), checked against the
 * size the file declares before anything is allocated. */

/* Image formats OpenImageIO reads itself; GDAL reads them only when georeferenced (a world file
 * or .aux.xml) or for a band other than the first, so plain images keep OpenImageIO's reading. */
static int oiio_format(const char *driver) {
  static const char *const names[] = {"PNG", "GTiff", "EXR", "JPEG", "BMP", "GIF", "PNM", "WEBP"};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
    if (!strcmp(driver, names[i])) return 1;
  return 0;
}

static GDALDatasetH open_raster(const char *path) {
  if (terrain_special_file(path)) return NULL; /* a FIFO would be waited on; the callers refuse it */
  return GDALOpenEx(path, GDAL_OF_RASTER | GDAL_OF_READONLY | GDAL_OF_VERBOSE_ERROR, NULL, NULL, NULL);
}

static int has_georef(GDALDatasetH ds) {
  double t[6];
  return GDALGetGeoTransform(ds, t) == CE_None || GDALGetSpatialRef(ds) != NULL;
}

int terrain_gdal_should_read(const char *path, int band) {
  db_gdal_msgs m;
  db_gdal_begin(&m);
  GDALDatasetH ds = open_raster(path);
  int use = 0;
  if (ds) {
    const char *drv = GDALGetDriverShortName(GDALGetDatasetDriver(ds));
    use = band > 1 || has_georef(ds) || !oiio_format(drv ? drv : "");
    GDALClose(ds);
  }
  db_gdal_end();
  return use;
}

/* Metres per unit of a band's unit text; 0 when it is not a length we know. */
static double unit_metres(const char *u) {
  static const struct { const char *name; double m; } units[] = {
    {"m", 1}, {"metre", 1}, {"meter", 1}, {"metres", 1}, {"meters", 1},
    {"ft", 0.3048}, {"foot", 0.3048}, {"feet", 0.3048}, {"international foot", 0.3048},
    {"us survey foot", 1200.0 / 3937.0}, {"ftus", 1200.0 / 3937.0}, {"us-ft", 1200.0 / 3937.0},
    {"cm", 0.01}, {"mm", 0.001}, {"km", 1000},
  };
  for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
    if (!strcasecmp(u, units[i].name)) return units[i].m;
  return 0;
}

void daybake_georef_free(daybake_georef *g) {
  if (!g) return;
  free(g->crs_wkt);
  memset(g, 0, sizeof *g);
}

/* Map centre to WGS84 and grid convergence: transform the centre, then a point 0.01 degree north
 * of it back to the grid; the angle of that step from grid-up is minus the true azimuth of
 * grid-up. */
static daybake_status locate(OGRSpatialReferenceH srs_in, double cx, double cy, daybake_georef *g,
                             const char *path, db_gdal_msgs *m, daybake_error *err) {
  OGRSpatialReferenceH grid = OSRClone(srs_in), wgs = OSRNewSpatialReference(NULL);
  OGRCoordinateTransformationH to = NULL, back = NULL;
  daybake_status st = DAYBAKE_OK;
  if (!grid || !wgs || OSRImportFromEPSG(wgs, 4326) != OGRERR_NONE) {
    st = db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s': cannot set up WGS 84: %s", path, db_gdal_text(m));
    goto done;
  }
  OSRSetAxisMappingStrategy(grid, OAMS_TRADITIONAL_GIS_ORDER);
  OSRSetAxisMappingStrategy(wgs, OAMS_TRADITIONAL_GIS_ORDER);
  to = OCTNewCoordinateTransformation(grid, wgs);
  back = OCTNewCoordinateTransformation(wgs, grid);
  double x = cx, y = cy, z = 0;
  if (!to || !back || !OCTTransform(to, 1, &x, &y, &z)) {
    st = db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s': cannot transform the map centre (%.10g, %.10g) of CRS '%s' to WGS 84: %s",
                 path, cx, cy, g->crs_name, db_gdal_text(m));
    goto done;
  }
  g->longitude = x;
  g->latitude = y;
  double nx = x, ny = y + (y > 89.9 ? -0.01 : 0.01), nz = 0;
  if (!OCTTransform(back, 1, &nx, &ny, &nz)) {
    st = db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s': cannot transform a point north of the centre back to the grid: %s",
                 path, db_gdal_text(m));
    goto done;
  }
  double de = nx - cx, dn = ny - cy;
  if (y > 89.9) { de = -de; dn = -dn; }
  /* Angle clockwise from grid-up to true north is atan2(de, dn); grid-up's true azimuth is its
   * negative, the quantity terrain.north_offset holds. */
  g->north_offset_deg = -atan2(de, dn) * 180.0 / DB_PI;
  if (g->north_offset_deg == 0.0) g->north_offset_deg = 0.0; /* no -0 in notices */
done:
  if (to) OCTDestroyCoordinateTransformation(to);
  if (back) OCTDestroyCoordinateTransformation(back);
  if (grid) OSRDestroySpatialReference(grid);
  if (wgs) OSRDestroySpatialReference(wgs);
  return st;
}

static daybake_status read_georef(GDALDatasetH ds, const char *path, int band, daybake_georef *g,
                                  db_gdal_msgs *m, daybake_error *err) {
  snprintf(g->reader, sizeof g->reader, "gdal");
  const char *drv = GDALGetDriverShortName(GDALGetDatasetDriver(ds));
  snprintf(g->driver, sizeof g->driver, "%s", drv ? drv : "");
  g->bands = GDALGetRasterCount(ds);
  g->width = GDALGetRasterXSize(ds);
  g->height = GDALGetRasterYSize(ds);
  if (band < 1 || band > g->bands)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain.band: %d: heightmap '%s' has %d band(s)", band, path, g->bands);
  int georef = has_georef(ds);
  /* the same rule as terrain_gdal_should_read */
  if (!georef && oiio_format(g->driver) && band == 1) snprintf(g->reader, sizeof g->reader, "oiio");

  GDALRasterBandH b = GDALGetRasterBand(ds, band);
  int ok = 0;
  double nd = GDALGetRasterNoDataValue(b, &ok);
  if (ok && !isnan(nd)) { g->has_nodata = 1; g->nodata = nd; } /* NaN is always missing anyway */
  const char *unit = GDALGetRasterUnitType(b);
  snprintf(g->unit, sizeof g->unit, "%s", unit ? unit : "");
  g->unit_m = g->unit[0] ? unit_metres(g->unit) : 0;
  int has_scale = 0, has_offset = 0;
  g->band_scale = GDALGetRasterScale(b, &has_scale);
  g->band_offset = GDALGetRasterOffset(b, &has_offset);
  if (!has_scale) g->band_scale = 1;
  if (!has_offset) g->band_offset = 0;
  g->has_band_scale = (has_scale && g->band_scale != 1) || (has_offset && g->band_offset != 0);
  g->latitude = g->longitude = g->north_offset_deg = NAN;

  double t[6];
  if (GDALGetGeoTransform(ds, t) == CE_None) {
    if (t[2] != 0 || t[4] != 0)
      return db_fail(err, DAYBAKE_E_FORMAT,
                     "terrain: heightmap '%s': its geotransform is rotated or sheared (%g, %g); daybake needs a north-up grid: "
                     "resample it with gdalwarp (e.g. gdalwarp -t_srs <its CRS> in.tif out.tif)", path, t[2], t[4]);
    if (!(t[1] > 0) || !(t[5] < 0))
      return db_fail(err, DAYBAKE_E_FORMAT,
                     "terrain: heightmap '%s': its geotransform has pixel size %g x %g; daybake needs columns running east and rows "
                     "running south (positive width, negative height): resample it with gdalwarp", path, t[1], t[5]);
    g->has_transform = 1;
    memcpy(g->transform, t, sizeof t);
  }
  OGRSpatialReferenceH srs = GDALGetSpatialRef(ds);
  if (srs) {
    const char *wkt = GDALGetProjectionRef(ds);
    if (wkt && *wkt) {
      if (!(g->crs_wkt = db_strdup(wkt, err))) return db_fail_prefix(err, DAYBAKE_E_NOMEM, "terrain: heightmap '%s': ", path);
    }
    const char *name = OSRGetName(srs);
    snprintf(g->crs_name, sizeof g->crs_name, "%s", name ? name : "unnamed CRS");
    g->geographic = OSRIsGeographic(srs) != 0;
  }
  if (!g->has_transform) {
    if (srs) snprintf(g->note, sizeof g->note, "it has a CRS but no geotransform, so neither the cell size nor the place can be read");
    return DAYBAKE_OK;
  }
  double cx = t[0] + t[1] * g->width / 2.0, cy = t[3] + t[5] * g->height / 2.0;
  if (!srs) {
    g->dx_m = t[1];
    g->dy_m = -t[5];
    snprintf(g->note, sizeof g->note, "it has a geotransform but no CRS: its cell size %.10g x %.10g is taken as metres "
             "and the place is not known (assign a CRS with gdal_edit.py -a_srs, or set terrain.cell_size)", t[1], -t[5]);
    return DAYBAKE_OK;
  }
  daybake_status st = locate(srs, cx, cy, g, path, m, err);
  if (st != DAYBAKE_OK) return st;
  if (g->geographic) {
    OGRErr e1 = OGRERR_NONE, e2 = OGRERR_NONE;
    double a = OSRGetSemiMajor(srs, &e1), inv_f = OSRGetInvFlattening(srs, &e2);
    double f = inv_f > 0 ? 1.0 / inv_f : 0.0, e2sq = f * (2 - f);
    double rad_per_unit = OSRGetAngularUnits(srs, NULL);
    if (e1 != OGRERR_NONE || !(a > 0) || !(rad_per_unit > 0))
      return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s': its geographic CRS '%s' has no usable ellipsoid or angular unit",
                     path, g->crs_name);
    /* Centre latitude in the file's own datum (the grid's y), for its own ellipsoid. */
    double phi = cy * rad_per_unit, s = sin(phi);
    double w = sqrt(1 - e2sq * s * s);
    double m_lat = a * (1 - e2sq) / (w * w * w), n_lon = a / w * cos(phi);
    g->dx_m = t[1] * rad_per_unit * n_lon;
    g->dy_m = -t[5] * rad_per_unit * m_lat;
  } else {
    double u = OSRGetLinearUnits(srs, NULL);
    if (!(u > 0)) return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s': its CRS '%s' has no linear unit", path, g->crs_name);
    g->dx_m = t[1] * u;
    g->dy_m = -t[5] * u;
  }
  return DAYBAKE_OK;
}

daybake_status daybake_heightmap_georef(const char *path, int band, daybake_georef *g, daybake_error *err) {
  if (!g) return db_fail(err, DAYBAKE_E_INVALID, "terrain: no georef to fill for '%s'", path ? path : "(null)");
  memset(g, 0, sizeof *g);
  g->latitude = g->longitude = g->north_offset_deg = NAN;
  g->band_scale = 1;
  snprintf(g->reader, sizeof g->reader, "oiio");
  if (!path || !*path) return db_fail(err, DAYBAKE_E_INVALID, "terrain: heightmap path is empty");
  if (band == 0) band = 1;
  g->band = band;
  if (terrain_special_file(path))
    return db_fail(err, DAYBAKE_E_IO, "terrain: heightmap '%s': not a regular file (a FIFO, device or socket: refused)", path);
  db_gdal_msgs m;
  db_gdal_begin(&m);
  GDALDatasetH ds = open_raster(path);
  daybake_status st = DAYBAKE_OK;
  if (ds) {
    st = read_georef(ds, path, band, g, &m, err);
    GDALClose(ds);
  } else if (band > 1) {
    st = db_fail(err, DAYBAKE_E_FORMAT, "terrain.band: %d: heightmap '%s' is not a raster GDAL can open (%s)", band, path,
                 db_gdal_text(&m));
  }
  db_gdal_end();
  if (st != DAYBAKE_OK) {
    daybake_georef_free(g);
    g->latitude = g->longitude = g->north_offset_deg = NAN;
  }
  return st;
}

static int sample_type(GDALDataType t, GDALRasterBandH b, terrain_sample_type *out) {
  switch (t) {
  case GDT_Byte: {
    /* GDAL 3.6 marks signed bytes in the band's IMAGE_STRUCTURE metadata. */
    const char *pt = GDALGetMetadataItem(b, "PIXELTYPE", "IMAGE_STRUCTURE");
    *out = pt && !strcmp(pt, "SIGNEDBYTE") ? TERRAIN_SAMPLE_I8 : TERRAIN_SAMPLE_U8;
    return 1;
  }
  case GDT_UInt16: *out = TERRAIN_SAMPLE_U16; return 1;
  case GDT_Int16: *out = TERRAIN_SAMPLE_I16; return 1;
  case GDT_UInt32: *out = TERRAIN_SAMPLE_U32; return 1;
  case GDT_Int32: *out = TERRAIN_SAMPLE_I32; return 1;
  case GDT_UInt64: *out = TERRAIN_SAMPLE_U64; return 1;
  case GDT_Int64: *out = TERRAIN_SAMPLE_I64; return 1;
  case GDT_Float32: *out = TERRAIN_SAMPLE_F32; return 1;
  case GDT_Float64: *out = TERRAIN_SAMPLE_F64; return 1;
  default: return 0;
  }
}

static GDALDataType gdal_type(terrain_sample_type t) {
  switch (t) {
  case TERRAIN_SAMPLE_U8: case TERRAIN_SAMPLE_I8: return GDT_Byte;
  case TERRAIN_SAMPLE_U16: return GDT_UInt16;
  case TERRAIN_SAMPLE_I16: return GDT_Int16;
  case TERRAIN_SAMPLE_U32: return GDT_UInt32;
  case TERRAIN_SAMPLE_I32: return GDT_Int32;
  case TERRAIN_SAMPLE_U64: return GDT_UInt64;
  case TERRAIN_SAMPLE_I64: return GDT_Int64;
  case TERRAIN_SAMPLE_F32: return GDT_Float32;
  case TERRAIN_SAMPLE_F64: return GDT_Float64;
  }
  return GDT_Float64;
}

/* Rows row0 .. row0 + rows - 1 of band `band` (rows < 0: all of them), read through one RasterIO
 * of that window: GDAL reads only the blocks (COG tiles, VRT sources) the window touches. */
static daybake_status read_band_rows(GDALDatasetH ds, const char *path, int band, long long max_samples, int row0,
                                     int rows, terrain_image *img, db_gdal_msgs *m, daybake_error *err);

static daybake_status read_band_rows(GDALDatasetH ds, const char *path, int band, long long max_samples, int row0,
                                     int rows, terrain_image *img, db_gdal_msgs *m, daybake_error *err) {
  int nb = GDALGetRasterCount(ds);
  if (band < 1 || band > nb)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain.band: %d: heightmap '%s' has %d band(s)", band, path, nb);
  int w = GDALGetRasterXSize(ds), h = GDALGetRasterYSize(ds);
  if (w <= 0 || h <= 0)
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s' has no samples (%d x %d)", path, w, h);
  if (rows > 0) {
    if (row0 < 0 || row0 + rows > h)
      return db_fail(err, DAYBAKE_E_INVALID, "terrain: heightmap '%s' has %d rows, not rows %d..%d", path, h, row0,
                     row0 + rows - 1);
    h = rows;
  }
  long long limit = max_samples > 0 ? max_samples : DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
  if ((double)w * (double)h > (double)limit)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "terrain: heightmap '%s' declares %d x %d samples, more than the image size limit of %lld "
                   "(raise it with --max-image-samples)", path, w, h, limit);
  GDALRasterBandH b = GDALGetRasterBand(ds, band);
  GDALDataType dt = GDALGetRasterDataType(b);
  terrain_sample_type type;
  if (!sample_type(dt, b, &type))
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s' band %d has samples of type %s, which cannot be read as heights",
                   path, band, GDALGetDataTypeName(dt));
  /* the file's blocks for these rows, before their samples are allocated */
  daybake_status st = db_tiff_check_blocks(ds, "terrain: heightmap", path, band, 0, rows > 0 ? row0 : 0, h, max_samples, err);
  if (st != DAYBAKE_OK) return st;
  size_t n = (size_t)w * (size_t)h, elem = terrain_sample_size(type);
  void *data = db_alloc(n, elem, err);
  if (!data) return db_fail_prefix(err, DAYBAKE_E_NOMEM, "terrain: heightmap '%s': ", path);
  if (GDALRasterIO(b, GF_Read, 0, rows > 0 ? row0 : 0, w, h, data, w, h, gdal_type(type), 0, 0) != CE_None) {
    free(data);
    return db_fail(err, DAYBAKE_E_FORMAT, "terrain: cannot read the samples of heightmap '%s' band %d: %s", path, band,
                   db_gdal_text(m));
  }
  img->width = w;
  img->height = h;
  img->channels = nb;
  img->type = type;
  img->data = data;
  const char *drv = GDALGetDriverShortName(GDALGetDatasetDriver(ds));
  snprintf(img->format, sizeof img->format, "%s", drv ? drv : "gdal");
  snprintf(img->type_name, sizeof img->type_name, "%s", GDALGetDataTypeName(dt));
  return DAYBAKE_OK;
}

daybake_status terrain_gdal_read_band(const char *path, int band, long long max_samples, terrain_image *img,
                                      daybake_error *err) {
  int height;
  return terrain_gdal_read_rows(path, band, max_samples, 0, -1, img, &height, err);
}

daybake_status terrain_gdal_read_rows(const char *path, int band, long long max_samples, int row0, int rows,
                                      terrain_image *img, int *height, daybake_error *err) {
  memset(img, 0, sizeof *img);
  db_gdal_msgs m;
  db_gdal_begin(&m);
  GDALDatasetH ds = open_raster(path);
  daybake_status st;
  if (!ds) {
    st = db_fail(err, DAYBAKE_E_FORMAT, "terrain: heightmap '%s' is not a raster GDAL can open: %s", path, db_gdal_text(&m));
  } else {
    *height = GDALGetRasterYSize(ds);
    st = rows != 0 ? read_band_rows(ds, path, band, max_samples, row0, rows, img, &m, err) : DAYBAKE_OK;
    if (rows == 0) img->width = GDALGetRasterXSize(ds);
    GDALClose(ds);
  }
  db_gdal_end();
  return st;
}
