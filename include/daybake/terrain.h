/* Heightmaps: loading from image files, the generated default terrain, and holes (NaN/nodata).
 *
 * Conventions (DESIGN.md): W columns x H rows, column i grows east, row j grows south (row 0 is
 * the north edge). Sample (i, j) sits at x = i*dx (east), z = j*dy (south). Height is metres:
 * h = stored * height_scale + height_offset, with `stored` the integer value for integer images
 * (0..65535 for 16-bit PNG, not normalised) and the value itself for float images.
 *
 * Precision: heights are kept as float *relative to a base* (double), so that relief of a
 * millimetre on an 8848 m summit is not lost to float rounding; see daybake_heightmap.base. */
#ifndef DAYBAKE_TERRAIN_H
#define DAYBAKE_TERRAIN_H

#include <stddef.h>
#include <stdint.h>
#include "daybake/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct daybake_heightmap {
  int width, height;  /* samples: columns (east), rows (south); each >= 1 */
  double dx, dy;      /* cell size in metres along east and south; > 0 */
  double base;        /* metres: true height of a sample = base + h[k] */
  float *h;           /* width*height heights in metres above base, row-major, row 0 north;
                         NaN marks a hole (only when holes are kept, see daybake_nodata_mode) */
  float hmin, hmax;   /* min and max of the finite h[] (0 and 0 when every sample is a hole);
                         hmin is 0 for loaded, given and generated maps: base is their lowest
                         finite height */
  size_t holes;       /* number of NaN samples left in h[] */
  /* A window of a taller map (tiled bakes): rows row0 .. row0 + height - 1 of a map of
   * map_height rows, with that map's base. The tracer's walks run in map rows, so their rounding
   * is the whole map's, and end where they leave the window inside the map (the tile's halo
   * makes that exact); map_height 0 (the default) = the map itself, row0 0. */
  int row0, map_height;
} daybake_heightmap;

/* What happens to NaN, +/-Inf and nodata samples. */
typedef enum daybake_nodata_mode {
  DAYBAKE_NODATA_FILL = 0, /* default: filled from their finite neighbours (distance-weighted);
                              a map with no finite sample at all is an error. Each missing sample
                              gets the 1/d^2-weighted mean (d in metres) of the nearest finite
                              sample along each of the 8 grid directions; holes no such line
                              reaches are filled in further rounds from those filled before */
  DAYBAKE_NODATA_HOLE = 1  /* kept as NaN holes: they cast no shadow and bake as 0 */
} daybake_nodata_mode;

typedef struct daybake_terrain_options {
  double cell_size;      /* dx, metres (> 0). 0 is a safe default only for generated terrain (30 m) */
  double cell_size_y;    /* dy, metres; 0 means "same as cell_size" */
  double height_scale;   /* metres per stored unit; 0 means 1 */
  double height_offset;  /* metres added after scaling */
  int has_nodata;        /* 1: stored values equal to `nodata` are holes */
  double nodata;         /* stored value that marks missing data (compared before scaling) */
  daybake_nodata_mode nodata_mode;
  int periodic;          /* generated terrain only (ignored for files and given values): 1 = the
                            map repeats seamlessly with a period of width x height samples, so
                            sample (i + width, j) would equal (i, j) up to rounding: for
                            terrain.edge = wrap.
                            0 (default) = not periodic; its bytes are those of earlier versions */
  int band;              /* files: the band (channel) to read, 1-based; 0 means 1. Bands other
                            than 1 are read through GDAL */
  long long max_samples; /* width x height allowed: for files checked from the header, for
                            generated terrain from the size asked, before any allocation;
                            0 (default) = DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT */
} daybake_terrain_options;

/* Fills defaults: cell_size 30, cell_size_y 0, height_scale 1, height_offset 0, no nodata, FILL,
 * periodic 0. */
void daybake_terrain_options_default(daybake_terrain_options *opt);

/* Loads the first channel of an image file through OpenImageIO (8/16-bit PNG, 16-bit and float
 * TIFF, EXR, ...), any W x H. Errors name the file. Integer samples are read as the integers
 * stored (not normalised), half/float/double as their values; opt NULL = defaults, and cell_size
 * must be > 0 here (0 is a default only for generated terrain). Needs, for the duration of the
 * call, the channel in its own type besides the 4 bytes per sample of the result. */
daybake_status daybake_heightmap_load(const char *path, const daybake_terrain_options *opt,
                                      daybake_heightmap *out, daybake_error *err);

/* What a raster file says about where it lies (read through GDAL, gdal_heightmap.c). Values a
 * file does not declare are 0 / NAN / "" as noted. */
typedef struct daybake_georef {
  char reader[8];            /* "gdal" or "oiio": the library daybake_heightmap_load reads the
                                samples with (the rule is in the README's Terrain section) */
  char driver[32];           /* GDAL's driver ("GTiff", "VRT", "SRTMHGT", "AAIGrid"); "" when
                                GDAL cannot open the file */
  int band, bands;           /* the band asked for and the number the file has */
  int width, height;
  int has_transform;         /* 1: the file has a geotransform (north-up, not rotated) */
  double transform[6];       /* GDAL's geotransform: x = t0 + col*t1, y = t3 + row*t5 */
  char *crs_wkt;             /* malloc'd WKT of the CRS, NULL when the file has none */
  char crs_name[128];        /* e.g. "WGS 84 / UTM zone 32N" */
  int geographic;            /* 1: the CRS is geographic (cells in degrees) */
  double dx_m, dy_m;         /* cell size in metres (geographic: at the centre latitude, from the
                                CRS's ellipsoid); 0 when unknown */
  double latitude, longitude;/* WGS84 degrees of the map's centre; NAN without a CRS */
  double north_offset_deg;   /* grid convergence at the centre: true azimuth of grid-up (the
                                value terrain.north_offset takes); NAN without a CRS */
  int has_nodata;
  double nodata;             /* the band's NoData (stored units) */
  double unit_m;             /* metres per height unit from the band's unit ("m" 1, "ft" 0.3048,
                                "US survey foot" 1200/3937); 0 when the band declares none */
  char unit[32];             /* the band's unit text as the file has it */
  double band_scale, band_offset; /* the band's own scale/offset (1 and 0 unless declared) */
  int has_band_scale;        /* 1: the band declares a scale or offset */
  char note[256];            /* a caveat for the user (e.g. a geotransform without CRS); "" none */
} daybake_georef;

/* Opens `path` through GDAL (when it can) and fills `g` without reading samples; band 0 means 1.
 * Errors name the file: a rotated or sheared geotransform, rows running south to north, a band
 * out of range. A file GDAL cannot open is not an error here: g->reader is then "oiio" and the
 * rest empty. Free with daybake_georef_free. */
daybake_status daybake_heightmap_georef(const char *path, int band, daybake_georef *g, daybake_error *err);
void daybake_georef_free(daybake_georef *g);

/* Builds a heightmap from `stored` values (row-major, row 0 north) with the same scale/offset,
 * nodata and hole rules as a loaded file. For API users and tests. */
daybake_status daybake_heightmap_from_values(const double *stored, int width, int height,
                                             const daybake_terrain_options *opt,
                                             daybake_heightmap *out, daybake_error *err);

/* The built-in default terrain: deterministic for a given seed (same bytes on every machine and
 * thread count), mountain-like (ridged fractal noise with domain warping). `stored` values lie in
 * [0, 1] before height_scale/height_offset are applied, so height_scale is the relief in metres.
 * The stored values span [0, 1] exactly (a 1 x 1 map is 0); features scale with the longer side,
 * so a seed gives the same landscape at every resolution. cell_size 0 means 30 m. Memory: the
 * 4 bytes per sample of the result and one row buffer per thread; width x height above
 * opt->max_samples (0: DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT) is refused (DAYBAKE_E_INVALID).
 * opt->periodic = 1: every noise octave (and the domain warp) is lattice noise whose lattice
 * wraps, with a whole number of lattice periods across each side, so the map tiles seamlessly;
 * per axis, so a non-square map is stretched by at most half a lattice cell per side at the
 * coarsest octave. Same look and [0, 1] span; a different landscape from periodic = 0. */
daybake_status daybake_heightmap_generate(int width, int height, uint64_t seed,
                                          const daybake_terrain_options *opt,
                                          daybake_heightmap *out, daybake_error *err);

/* Frees h and zeroes the struct. Safe on a zeroed struct. */
void daybake_heightmap_free(daybake_heightmap *hm);

/* Bytes a heightmap of width x height needs (for the README's memory table and early checks). */
size_t daybake_heightmap_bytes(int width, int height);

#ifdef __cplusplus
}
#endif
#endif
