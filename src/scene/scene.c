/* Scene presets: the key table (types, defaults, units, docs), INI parsing through inih, and
 * `--set section.key=value` overrides. One table drives parsing, validation messages, the
 * `daybake bake --keys` reference and the manifest's scene summary, so they cannot drift apart. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <ini.h>

#include "core/internal.h"
#include "daybake/scene.h"
#include "scene/scene_internal.h"
#include "scene/default_scene.h"

typedef enum key_type {
  K_STR, K_PATH_PRESET, K_PATH_OUT, K_DOUBLE, K_INT, K_U64, K_BOOL, K_SWITCH, K_COLOR,
  K_METHOD, K_EDGE, K_NORMALS, K_SUNMODE, K_SKY, K_NODATA, K_NODATA_MODE, K_NUM_AUTO, K_I64,
  K_INT_FULL /* an int, or `full` for 0 */
} key_type;

/* The text half of daybake_scene_key; its bounds come from min and max below. */
typedef struct key_text { const char *section, *key, *type, *default_value, *unit, *doc; } key_text;

typedef struct key_def {
  key_text pub;
  key_type type;
  size_t offset, size; /* field in daybake_scene */
  double min, max;     /* numeric bounds (inclusive) */
} key_def;

#define F(field) offsetof(daybake_scene, field), sizeof(((daybake_scene *)0)->field)
#define INF_ HUGE_VAL

static const key_def keys[] = {
  {{"terrain", "heightmap", "path", "", "", "heightmap raster: any GDAL raster (GeoTIFF, COG, VRT, SRTM HGT, Esri ASCII grid, ...) or image (PNG/TIFF/EXR); empty = generated terrain. Relative to the preset's folder"}, K_PATH_PRESET, F(terrain.heightmap), 0, 0},
  {{"terrain", "band", "int", "1", "", "band (channel) of the heightmap file to read; bands other than 1 are read through GDAL"}, K_INT, F(terrain.band), 1, 65535},
  {{"terrain", "size", "int", "512", "samples", "generated terrain: samples per side"}, K_INT, F(terrain.size), 1, 65536},
  {{"terrain", "seed", "int", "1", "", "generated terrain: noise seed"}, K_U64, F(terrain.seed), 0, 0},
  {{"terrain", "cell_size", "number", "30", "m", "cell width (east-west); a georeferenced file's own unless set; a file without georeferencing needs it (30 applies to generated terrain)"}, K_DOUBLE, F(terrain.cell_size), 1e-6, 1e9},
  {{"terrain", "cell_size_y", "number", "0", "m", "cell height (north-south); 0 = same as cell_size (a georeferenced file's own unless set)"}, K_DOUBLE, F(terrain.cell_size_y), 0, 1e9},
  {{"terrain", "height_scale", "number", "1", "m per stored unit", "h = stored * height_scale + height_offset; for generated terrain (stored in [0,1]) the relief; unless height_scale or height_offset is set, a file's band scale, offset and unit (ft, US survey foot) give them"}, K_DOUBLE, F(terrain.height_scale), -1e12, 1e12},
  {{"terrain", "height_offset", "number", "0", "m", "added after scaling"}, K_DOUBLE, F(terrain.height_offset), -1e12, 1e12},
  {{"terrain", "edge", "open|clamp|wrap", "open", "", "surface outside the map: absent, edge value continued, or the map repeated (generated terrain is then made to tile)"}, K_EDGE, F(terrain.edge), 0, 0},
  {{"terrain", "nodata", "number|none", "none", "stored units", "stored value that marks missing samples (e.g. -32768 for SRTM); NaN and Inf always do; unless set, the band's NoData"}, K_NODATA, 0, 0, 0, 0},
  {{"terrain", "nodata_mode", "fill|hole", "fill", "", "missing samples are filled from their neighbours, or kept as holes (cast no shadow, bake as 0)"}, K_NODATA_MODE, F(terrain.nodata_hole), 0, 0},
  {{"terrain", "north_offset", "number|auto", "auto", "degrees", "true azimuth of grid-up (clockwise from true north; UTM west of the central meridian: negative); subtracted from the sun azimuth; auto = the file's grid convergence at the map centre, 0 without a CRS"}, K_NUM_AUTO, F(terrain.north_offset), -360, 360},
  {{"terrain", "tile", "int", "0", "rows", "rows per tile when daybake plan splits a bake into tile parts without --tiles (each part a daybake bake --tile I/N); 0 = the plan chooses by terrain.memory_budget, else the whole map"}, K_INT, F(terrain.tile), 0, 1 << 30},
  {{"terrain", "memory_budget", "number", "0", "MiB", "most memory a bake or tile part may plan for its heightmap window, tracer and frame buffers; a whole-map bake over it splits itself into tile parts and merges them, a tile part over it is refused naming the frame and rows; 0 = no limit"}, K_DOUBLE, F(terrain.memory_budget), 0, 1e9},
  {{"terrain", "normals", "central|horn", "central", "", "gradient for the slope term: central differences or Horn's 3x3 (gdaldem -alg Horn)"}, K_NORMALS, F(terrain.normals), 0, 0},

  {{"sun", "mode", "astronomical|keyframes", "astronomical", "", "sun from NREL SPA for a place and date, or from sun.keyframes"}, K_SUNMODE, F(sun.mode), 0, 0},
  {{"sun", "latitude", "number", "45", "degrees", "north positive; unless set, a georeferenced heightmap's centre"}, K_DOUBLE, F(sun.latitude), -90, 90},
  {{"sun", "longitude", "number", "0", "degrees", "east positive; unless set, a georeferenced heightmap's centre"}, K_DOUBLE, F(sun.longitude), -180, 180},
  {{"sun", "site_elevation", "number", "0", "m", "site height above sea level (parallax, air mass)"}, K_DOUBLE, F(sun.site_elevation), -1000, 1e5},
  {{"sun", "timezone", "zone", "UTC", "", "IANA name (Europe/Paris, daylight saving applied) or fixed offset (+02:00)"}, K_STR, F(sun.timezone), 0, 0},
  {{"sun", "date", "YYYY-MM-DD", "2026-06-21", "", "local date of the day to bake (years -2000..6000)"}, K_STR, F(sun.date), 0, 0},
  {{"sun", "start", "time", "sunrise", "", "HH:MM[:SS], sunrise, sunset or noon (solar transit), local time"}, K_STR, F(sun.start), 0, 0},
  {{"sun", "end", "time", "sunset", "", "HH:MM[:SS] (24:00 allowed), sunrise, sunset or noon"}, K_STR, F(sun.end), 0, 0},
  {{"sun", "step", "number", "30", "minutes", "time between frames (frames at start + k*step up to end); ignored when sun.frames > 0"}, K_DOUBLE, F(sun.step), 0, 1440},
  {{"sun", "frames", "int", "0", "", "number of frames evenly spaced from start to end inclusive; > 0 overrides sun.step"}, K_INT, F(sun.frames), 0, 1000000000},
  {{"sun", "pressure", "number", "1013.25", "hPa", "annual mean pressure, for refraction"}, K_DOUBLE, F(sun.pressure), 1, 2000},
  {{"sun", "temperature", "number", "15", "C", "annual mean temperature, for refraction"}, K_DOUBLE, F(sun.temperature), -100, 100},
  {{"sun", "delta_t", "number|auto", "auto", "s", "TT - UT1; auto = Espenak & Meeus model"}, K_NUM_AUTO, F(sun.delta_t), -1e6, 1e6},
  {{"sun", "refraction", "auto|true|false", "auto", "", "atmospheric refraction of the sun's elevation; auto = on for astronomical, off for keyframes"}, K_SWITCH, F(sun.refraction), 0, 0},
  {{"sun", "keyframes", "list", "", "", "keyframes mode: \"HH:MM AZIMUTH ELEVATION; ...\" (local times, degrees), interpolated on the sphere"}, K_STR, F(sun.keyframes), 0, 0},

  {{"light", "method", "reference|march|seed|sweep|horizon|sweepfast", "sweepfast", "", "shadow method (see Speed and accuracy)"}, K_METHOD, F(light.method), 0, 0},
  {{"light", "ambient", "number", "0.2", "", "lightmap = ambient + (1 - ambient) * visibility * max(0, N.L)"}, K_DOUBLE, F(light.ambient), 0, 1},
  {{"light", "sun_color", "r,g,b", "1,1,1", "linear", "colour of direct sun light (scene-linear Rec.709)"}, K_COLOR, F(light.sun_color), 0, 1e6},
  {{"light", "shadow_color", "r,g,b", "1,1,1", "linear", "colour of the ambient (shadow) light"}, K_COLOR, F(light.shadow_color), 0, 1e6},
  {{"light", "soft", "auto|true|false", "auto", "", "soft shadows from the sun's disk; auto = on when the penumbra exceeds one cell"}, K_SWITCH, F(light.soft), 0, 0},
  {{"light", "curvature", "auto|true|false", "auto", "", "Earth curvature with terrestrial refraction for cast shadows; auto = on when the drop across the diagonal exceeds 1% of the relief"}, K_SWITCH, F(light.curvature), 0, 0},
  {{"light", "refraction_coefficient", "number", "0.13", "", "k of the effective Earth radius R / (1 - k)"}, K_DOUBLE, F(light.refraction_coefficient), 0, 0.9},
  {{"light", "atmosphere", "auto|true|false", "auto", "", "sun colour and intensity through the day from air mass; auto = on for astronomical colour lightmaps"}, K_SWITCH, F(light.atmosphere), 0, 0},
  {{"light", "turbidity", "number", "3", "", "Linke turbidity of the clear-sky model (2 very clear .. 6 hazy)"}, K_DOUBLE, F(light.turbidity), 1, 10},
  {{"light", "sky", "constant|svf", "constant", "", "ambient term: constant, or scaled by each sample's sky-view factor"}, K_SKY, F(light.sky), 0, 0},
  {{"light", "horizon_tolerance", "number", "0.5", "degrees", "horizon method: largest azimuth gap between precomputed directions"}, K_DOUBLE, F(light.horizon_tolerance), 0.01, 45},
  {{"light", "march_step", "number", "1", "cells", "march method: step length"}, K_DOUBLE, F(light.march_step), 0.01, 16},

  {{"output", "dir", "path", "output/<preset name>", "", "output folder (relative to the current folder)"}, K_PATH_OUT, F(output.dir), 0, 0},
  {{"output", "images", "pattern", "frames/frame_%04d.exr", "", "image sequence, relative to dir, one %d for the frame index; .exr, .png, .tif; empty = none"}, K_STR, F(output.images), 0, 0},
  {{"output", "image_bits", "int", "0", "bits", "EXR 16 (half) or 32; PNG/TIFF 8 or 16; 0 = format default (EXR 16, PNG/TIFF 8)"}, K_INT, F(output.image_bits), 0, 32},
  {{"output", "image_colorspace", "colorspace", "", "", "OCIO space of the images; empty = lin_rec709 for EXR, srgb_texture for PNG/TIFF"}, K_STR, F(output.image_colorspace), 0, 0},
  {{"output", "video", "file", "", "", "preview video relative to dir: .mp4 (H.264), .mkv (FFV1 lossless), .mov (ProRes 422 HQ); empty = none"}, K_STR, F(output.video), 0, 0},
  {{"output", "video_size", "int|full", "1024", "pixels", "longest side of the preview video, scaled down with an area filter (never up; even sizes for 4:2:0); 0 or full = the map size. Lightmaps are never scaled"}, K_INT_FULL, F(output.video_size), 0, 65536},
  {{"output", "video_codec", "auto|h264|hevc|ffv1|prores", "auto", "", "override the codec chosen by extension"}, K_STR, F(output.video_codec), 0, 0},
  {{"output", "fps", "number", "24", "frames/s", "video frame rate"}, K_DOUBLE, F(output.fps), 0.01, 1000},
  {{"output", "crf", "int", "-1", "", "H.264/HEVC constant rate factor; -1 = default"}, K_INT, F(output.crf), -1, 51},
  {{"output", "bitrate", "int", "0", "bit/s", "target bit rate instead of crf; 0 = use crf"}, K_I64, F(output.bitrate), 0, 1e12},
  {{"output", "video_preset", "name", "medium", "", "x264/x265 preset"}, K_STR, F(output.video_preset), 0, 0},
  {{"output", "video_colorspace", "colorspace", "rec709_video", "", "OCIO space (or DISPLAY/VIEW) of the video"}, K_STR, F(output.video_colorspace), 0, 0},
  {{"output", "overlay", "bool", "false", "", "burn local time and sun elevation into video frames (never into lightmaps)"}, K_BOOL, F(output.overlay), 0, 0},
  {{"output", "texture_array", "files", "", "", "comma-separated: FILE.ktx2 (KTX2 array), FILE.exr (one subimage per frame), FILE.atlas.png (flipbook); relative to dir"}, K_STR, F(output.texture_array), 0, 0},
  {{"output", "texture_format", "auto|r8|rgba8_srgb|r16f|rgba16f", "auto", "", "KTX2 format; auto = r8 for grey, rgba8_srgb for colour"}, K_STR, F(output.texture_format), 0, 0},
  {{"output", "mipmaps", "bool", "false", "", "KTX2: full mip chain"}, K_BOOL, F(output.mipmaps), 0, 0},
  {{"output", "texture_colorspace", "colorspace", "", "", "OCIO space of texture arrays; empty = srgb_texture for RGBA8 sRGB and the atlas, lin_rec709 for R8, half formats and the EXR stack"}, K_STR, F(output.texture_colorspace), 0, 0},
  {{"output", "ocio_config", "path", "", "", "OCIO config; $OCIO wins; empty = the shipped presets/ocio/config.ocio"}, K_PATH_PRESET, F(output.ocio_config), 0, 0},
  {{"output", "sun_hours", "file", "", "", "GeoTIFF (Float32) of hours of direct sun per sample over the baked span, relative to dir; empty = none"}, K_STR, F(output.sun_hours), 0, 0},
  {{"output", "irradiation", "file", "", "", "GeoTIFF (Float32) of the span's clear-sky direct irradiation on the slope, Wh/m^2, relative to dir; empty = none"}, K_STR, F(output.irradiation), 0, 0},
};

#define NKEYS ((int)(sizeof keys / sizeof keys[0]))
_Static_assert(sizeof keys / sizeof keys[0] <= 128, "daybake_scene.given holds 128 keys");

const daybake_scene_key *daybake_scene_keys(int *count) {
  static daybake_scene_key pub[sizeof keys / sizeof keys[0]];
  for (int i = 0; i < NKEYS; i++) {
    const key_text *t = &keys[i].pub;
    pub[i] = (daybake_scene_key){t->section, t->key, t->type, t->default_value, t->unit, t->doc, 0, 0, 0};
    pub[i].bounded = keys[i].min != 0 || keys[i].max != 0;
    pub[i].min = keys[i].min;
    pub[i].max = keys[i].max;
  }
  if (count) *count = NKEYS;
  return pub;
}

static const key_def *find_key(const char *section, const char *key) {
  for (int i = 0; i < NKEYS; i++)
    if (!strcmp(keys[i].pub.section, section) && !strcmp(keys[i].pub.key, key)) return &keys[i];
  return NULL;
}

static int section_known(const char *section) {
  for (int i = 0; i < NKEYS; i++)
    if (!strcmp(keys[i].pub.section, section)) return 1;
  return 0;
}

static void trim(char *s) {
  size_t n = strlen(s);
  while (n && isspace((unsigned char)s[n - 1])) s[--n] = 0;
  size_t i = 0;
  while (s[i] && isspace((unsigned char)s[i])) i++;
  if (i) memmove(s, s + i, n - i + 1);
}

static int parse_number(const char *v, double *out) { return db_parse_decimal(v, out); }

/* [+-]digits: integer keys take no fraction or exponent. */
static int parse_integer(const char *v, double *out) {
  const char *p = v + (*v == '+' || *v == '-');
  if (!*p || strspn(p, "0123456789") != strlen(p)) return -1;
  return db_parse_decimal(v, out);
}

static int parse_bool(const char *v, int *out) {
  if (!strcmp(v, "true") || !strcmp(v, "on") || !strcmp(v, "yes") || !strcmp(v, "1")) { *out = 1; return 0; }
  if (!strcmp(v, "false") || !strcmp(v, "off") || !strcmp(v, "no") || !strcmp(v, "0")) { *out = 0; return 0; }
  return -1;
}

static int join_path(char *dst, size_t size, const char *base, const char *rel) {
  if (!*rel || rel[0] == '/' || !base || !*base) {
    if (strlen(rel) >= size) return -1;
    strcpy(dst, rel);
    return 0;
  }
  int n = snprintf(dst, size, "%s/%s", base, rel);
  return (n < 0 || (size_t)n >= size) ? -1 : 0;
}

/* Applies one key. `base` is the folder preset-relative paths resolve against (NULL: cwd). */
static daybake_status set_key(daybake_scene *sc, const key_def *k, const char *value_in,
                              const char *base, daybake_error *err) {
  char value[2048];
  if (strlen(value_in) >= sizeof value)
    return db_fail(err, DAYBAKE_E_INVALID, "%s.%s: value is too long", k->pub.section, k->pub.key);
  strcpy(value, value_in);
  trim(value);
  /* Quotes are optional around any value; they let a value keep ';' or leading spaces. */
  size_t n = strlen(value);
  if (n >= 2 && value[0] == '"' && value[n - 1] == '"') { memmove(value, value + 1, n - 2); value[n - 2] = 0; }
  char *field = (char *)sc + k->offset;
  const char *sec = k->pub.section, *key = k->pub.key;
  int ki = (int)(k - keys);
  sc->given[ki / 64] |= (uint64_t)1 << (ki % 64); /* a failed set leaves the scene unusable anyway */
#define BAD(what) db_fail(err, DAYBAKE_E_INVALID, "%s.%s: '%s' is not %s", sec, key, value, what)
  switch (k->type) {
  case K_STR:
    if (strlen(value) >= k->size) return db_fail(err, DAYBAKE_E_INVALID, "%s.%s: value is longer than %zu characters", sec, key, k->size - 1);
    strcpy(field, value);
    return DAYBAKE_OK;
  case K_PATH_PRESET:
  case K_PATH_OUT:
    if (join_path(field, k->size, k->type == K_PATH_PRESET ? base : NULL, value) != 0)
      return db_fail(err, DAYBAKE_E_INVALID, "%s.%s: path is too long", sec, key);
    return DAYBAKE_OK;
  case K_DOUBLE: {
    double d;
    if (parse_number(value, &d) != 0) return BAD("a number");
    if (d < k->min || d > k->max)
      return db_fail(err, DAYBAKE_E_INVALID, "%s.%s: %s is outside [%g, %g]", sec, key, value, k->min, k->max);
    *(double *)field = d;
    return DAYBAKE_OK;
  }
  case K_INT_FULL:
    if (!strcmp(value, "full")) { *(int *)field = 0; return DAYBAKE_OK; }
    /* fall through */
  case K_INT: case K_I64: case K_U64: {
    double d;
    if (parse_integer(value, &d) != 0) return BAD("a decimal integer");
    if (k->type == K_U64) {
      if (d < 0 || d > 1.8e19) return BAD("a non-negative integer");
      char *end;
      *(uint64_t *)field = strtoull(value, &end, 10);
      return DAYBAKE_OK;
    }
    if (d < k->min || d > k->max)
      return db_fail(err, DAYBAKE_E_INVALID, "%s.%s: %s is outside [%g, %g]", sec, key, value, k->min, k->max);
    if (k->type == K_INT || k->type == K_INT_FULL) *(int *)field = (int)d; else *(int64_t *)field = (int64_t)d;
    return DAYBAKE_OK;
  }
  case K_BOOL: {
    int b;
    if (parse_bool(value, &b) != 0) return BAD("true or false");
    *(int *)field = b;
    return DAYBAKE_OK;
  }
  case K_SWITCH: {
    int b;
    if (!strcmp(value, "auto")) { *(daybake_switch *)field = DAYBAKE_AUTO; return DAYBAKE_OK; }
    if (parse_bool(value, &b) != 0) return BAD("auto, true or false");
    *(daybake_switch *)field = b ? DAYBAKE_ON : DAYBAKE_OFF;
    return DAYBAKE_OK;
  }
  case K_COLOR: {
    double c[3];
    char *p = value;
    for (int i = 0; i < 3; i++) {
      char part[64];
      size_t len = i < 2 ? strcspn(p, ",") : strlen(p);
      if ((i < 2 && p[len] != ',') || len >= sizeof part) return BAD("three non-negative numbers r,g,b");
      memcpy(part, p, len);
      part[len] = 0;
      trim(part);
      if (parse_number(part, &c[i]) != 0 || c[i] < 0) return BAD("three non-negative numbers r,g,b");
      p += len + (i < 2);
    }
    memcpy(field, c, sizeof c);
    return DAYBAKE_OK;
  }
  case K_METHOD: {
    daybake_method m;
    if (daybake_method_parse(value, &m) != 0) return BAD("one of reference, march, seed, sweep, horizon, sweepfast");
    *(daybake_method *)field = m;
    return DAYBAKE_OK;
  }
  case K_EDGE: {
    daybake_edge e;
    if (daybake_edge_parse(value, &e) != 0) return BAD("one of open, clamp, wrap");
    *(daybake_edge *)field = e;
    return DAYBAKE_OK;
  }
  case K_NORMALS:
    if (!strcmp(value, "central")) *(daybake_normal_alg *)field = DAYBAKE_NORMAL_CENTRAL;
    else if (!strcmp(value, "horn")) *(daybake_normal_alg *)field = DAYBAKE_NORMAL_HORN;
    else return BAD("central or horn");
    return DAYBAKE_OK;
  case K_SUNMODE:
    if (!strcmp(value, "astronomical")) *(daybake_sun_mode *)field = DAYBAKE_SUN_ASTRONOMICAL;
    else if (!strcmp(value, "keyframes")) *(daybake_sun_mode *)field = DAYBAKE_SUN_KEYFRAMES;
    else return BAD("astronomical or keyframes");
    return DAYBAKE_OK;
  case K_SKY:
    if (!strcmp(value, "constant")) *(daybake_sky_mode *)field = DAYBAKE_SKY_CONSTANT;
    else if (!strcmp(value, "svf")) *(daybake_sky_mode *)field = DAYBAKE_SKY_SVF;
    else return BAD("constant or svf");
    return DAYBAKE_OK;
  case K_NODATA_MODE:
    if (!strcmp(value, "fill")) *(int *)field = 0;
    else if (!strcmp(value, "hole")) *(int *)field = 1;
    else return BAD("fill or hole");
    return DAYBAKE_OK;
  case K_NODATA: {
    if (!strcmp(value, "none") || !*value) { sc->terrain.has_nodata = 0; return DAYBAKE_OK; }
    double d;
    if (parse_number(value, &d) != 0) return BAD("a number or none");
    sc->terrain.has_nodata = 1;
    sc->terrain.nodata = d;
    return DAYBAKE_OK;
  }
  case K_NUM_AUTO: {
    if (!strcmp(value, "auto")) { *(double *)field = NAN; return DAYBAKE_OK; }
    double d;
    if (parse_number(value, &d) != 0) return BAD("a number or auto");
    if (d < k->min || d > k->max)
      return db_fail(err, DAYBAKE_E_INVALID, "%s.%s: %s is outside [%g, %g]", sec, key, value, k->min, k->max);
    *(double *)field = d;
    return DAYBAKE_OK;
  }
  }
#undef BAD
  return db_fail(err, DAYBAKE_E_INTERNAL, "%s.%s: unhandled key type", sec, key);
}

void daybake_scene_init(daybake_scene *sc) {
  memset(sc, 0, sizeof *sc);
  strcpy(sc->name, "scene");
  for (int i = 0; i < NKEYS; i++) {
    const key_def *k = &keys[i];
    const char *d = k->pub.default_value;
    if (k->type == K_PATH_OUT) continue; /* "output/<preset name>" is resolved at bake time */
    daybake_status s = set_key(sc, k, d, NULL, NULL);
    (void)s; /* defaults are tested to parse (tests/scene/test_presets.c) */
  }
  memset(sc->given, 0, sizeof sc->given);
}

int daybake_scene_key_given(const daybake_scene *sc, const char *section, const char *key) {
  const key_def *k = find_key(section, key);
  if (!k) return 0;
  int ki = (int)(k - keys);
  return (int)((sc->given[ki / 64] >> (ki % 64)) & 1);
}

/* inih (Debian's build: fixed line buffer, no line numbers in the handler, inline comments only
 * for ';') is fed through ini_parse_stream with this reader, which sees every raw line: it refuses
 * a line longer than inih's buffer (inih would silently parse its tail as a line of its own),
 * checks section headers (inih reports nothing for a header with no keys under it), and keeps
 * the line number and indentation the handler needs for its messages, duplicate keys and
 * continuation lines. */
typedef struct ini_ctx {
  daybake_scene *scene;
  const char *label, *base;
  daybake_error *err;
  daybake_status status;
  int fail_line;      /* line of the error in status */
  const char *rest;   /* text not yet handed to inih */
  int line;           /* number of the line last handed to inih */
  int indented;       /* that line starts with a space or tab */
  int last_key;       /* key of the previous key line in this section, -1 = none */
  int key_line[NKEYS]; /* line that set each key in this text, 0 = not set */
} ini_ctx;

static daybake_status ini_fail_here(ini_ctx *c, daybake_status s) {
  c->status = s;
  c->fail_line = c->line;
  db_fail_prefix(c->err, s, "%s:%d: ", c->label, c->line);
  return s;
}

static daybake_status check_section_line(ini_ctx *c, const char *line, size_t n) {
  const char *q = line;
  while (q < line + n && isspace((unsigned char)*q)) q++;
  if (q == line + n || *q != '[') return DAYBAKE_OK;
  c->last_key = -1;
  const char *close = memchr(q, ']', (size_t)(line + n - q));
  if (!close) return ini_fail_here(c, db_fail(c->err, DAYBAKE_E_INVALID, "malformed section header (no ']')"));
  char name[64];
  size_t m = (size_t)(close - q - 1);
  if (m >= sizeof name) m = sizeof name - 1;
  memcpy(name, q + 1, m);
  name[m] = 0;
  trim(name);
  if (!section_known(name))
    return ini_fail_here(c, db_fail(c->err, DAYBAKE_E_INVALID, "unknown section [%s] (known: terrain, sun, light, output)", name));
  return DAYBAKE_OK;
}

static char *ini_read_line(char *str, int num, void *stream) {
  ini_ctx *c = stream;
  if (c->status != DAYBAKE_OK || !*c->rest) return NULL;
  const char *eol = strchr(c->rest, '\n');
  size_t n = eol ? (size_t)(eol - c->rest) + 1 : strlen(c->rest);
  size_t content = n;
  if (content && c->rest[content - 1] == '\n') content--;
  if (content && c->rest[content - 1] == '\r') content--;
  c->line++;
  /* ini.h: the buffer must hold the longest line plus '\r', '\n' and the terminating NUL. */
  int limit = num - 3;
  if (content > (size_t)(limit > 0 ? limit : 0)) {
    ini_fail_here(c, db_fail(c->err, DAYBAKE_E_INVALID, "line is %zu characters long, more than inih's limit of %d "
                             "(split sun.keyframes over indented lines; shorten comments)", content, limit));
    return NULL;
  }
  if (check_section_line(c, c->rest, content) != DAYBAKE_OK) return NULL;
  memcpy(str, c->rest, n);
  str[n] = 0;
  c->indented = c->rest[0] == ' ' || c->rest[0] == '\t';
  c->rest += n;
  return str;
}

/* '#' and ';' at the start of a value or after whitespace start a comment (inih itself cuts only
 * at ';' after whitespace). */
static void strip_inline_comment(char *v) {
  for (char *p = v; *p; p++)
    if ((*p == '#' || *p == ';') && (p == v || isspace((unsigned char)p[-1]))) { *p = 0; break; }
  trim(v);
}

static int scene_ini_handler(void *user, const char *section, const char *name, const char *value_in) {
  ini_ctx *c = user;
  if (c->status != DAYBAKE_OK) return 0;
  if (!*section) {
    ini_fail_here(c, db_fail(c->err, DAYBAKE_E_INVALID, "key '%s' is outside any section", name));
    return 0;
  }
  if (!section_known(section)) { /* e.g. "[ sun ]": inih keeps the spaces */
    ini_fail_here(c, db_fail(c->err, DAYBAKE_E_INVALID, "unknown section [%s] (known: terrain, sun, light, output)", section));
    return 0;
  }
  const key_def *k = find_key(section, name);
  if (!k) {
    ini_fail_here(c, db_fail(c->err, DAYBAKE_E_INVALID, "unknown key %s.%s", section, name));
    return 0;
  }
  int ki = (int)(k - keys);
  char value[2048];
  if (snprintf(value, sizeof value, "%s", value_in) >= (int)sizeof value) {
    ini_fail_here(c, db_fail(c->err, DAYBAKE_E_INVALID, "%s.%s: value is too long", section, name));
    return 0;
  }
  strip_inline_comment(value);
  /* inih hands an indented line after a key line to the handler as that key again. */
  int continuation = c->indented && c->last_key == ki;
  daybake_status s;
  if (continuation) {
    if (k->type != K_STR || strcmp(section, "sun") || strcmp(name, "keyframes")) {
      ini_fail_here(c, db_fail(c->err, DAYBAKE_E_INVALID, "indented line continues %s.%s, which takes one line "
                               "(only sun.keyframes continues; remove the indentation for a new key)", section, name));
      return 0;
    }
    if (!*value) return 1;
    char joined[sizeof c->scene->sun.keyframes];
    int n = c->scene->sun.keyframes[0]
                ? snprintf(joined, sizeof joined, "%s; %s", c->scene->sun.keyframes, value)
                : snprintf(joined, sizeof joined, "%s", value);
    if (n < 0 || (size_t)n >= sizeof joined) s = db_fail(c->err, DAYBAKE_E_INVALID, "sun.keyframes: value is too long");
    else s = set_key(c->scene, k, joined, c->base, c->err);
  } else if (c->key_line[ki]) {
    s = db_fail(c->err, DAYBAKE_E_INVALID, "%s.%s is set twice (first on line %d); each key once per file",
                section, name, c->key_line[ki]);
  } else {
    c->key_line[ki] = c->line;
    s = set_key(c->scene, k, value, c->base, c->err);
  }
  c->last_key = ki;
  if (s != DAYBAKE_OK) { ini_fail_here(c, s); return 0; }
  return 1;
}

static daybake_status parse_ini_string(daybake_scene *sc, const char *text, const char *label,
                                       const char *base, daybake_error *err) {
  ini_ctx c = {.scene = sc, .label = label, .base = base, .err = err, .status = DAYBAKE_OK,
               .rest = text, .last_key = -1};
  int r = ini_parse_stream(ini_read_line, &c, scene_ini_handler, &c);
  /* inih returns its first failing line: a malformed line before ours comes first. */
  if (c.status != DAYBAKE_OK && !(r > 0 && r < c.fail_line)) return c.status;
  if (r > 0) return db_fail(err, DAYBAKE_E_INVALID, "%s:%d: malformed line (expected [section] or key = value)", label, r);
  if (r < 0) return db_fail(err, DAYBAKE_E_NOMEM, "%s: cannot parse (out of memory)", label);
  return DAYBAKE_OK;
}

daybake_status daybake_scene_default(daybake_scene *sc, daybake_error *err) {
  daybake_scene_init(sc);
  daybake_status s = parse_ini_string(sc, daybake_default_scene_ini, "built-in default scene", NULL, err);
  strcpy(sc->name, "default");
  memset(sc->given, 0, sizeof sc->given);
  return s;
}

daybake_status daybake_scene_load(daybake_scene *sc, const char *path, daybake_error *err) {
  daybake_scene_init(sc);
  FILE *f = fopen(path, "rb");
  if (!f) return db_fail(err, DAYBAKE_E_IO, "%s: cannot open preset: %s", path, strerror(errno));
  db_buf text = {0};
  char chunk[4096];
  size_t got;
  while ((got = fread(chunk, 1, sizeof chunk - 1, f)) > 0) {
    chunk[got] = 0;
    if (memchr(chunk, 0, got)) { fclose(f); db_buf_free(&text); return db_fail(err, DAYBAKE_E_FORMAT, "%s: not a text file", path); }
    db_buf_puts(&text, chunk);
  }
  int bad = ferror(f);
  fclose(f);
  if (bad) { db_buf_free(&text); return db_fail(err, DAYBAKE_E_IO, "%s: read error", path); }
  if (text.failed) { db_buf_free(&text); return db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory", path); }

  char base[DAYBAKE_PATH_MAX] = ".";
  const char *slash = strrchr(path, '/');
  if (slash) {
    size_t n = (size_t)(slash - path);
    if (n == 0) n = 1;
    if (n >= sizeof base) { db_buf_free(&text); return db_fail(err, DAYBAKE_E_INVALID, "%s: path too long", path); }
    memcpy(base, path, n);
    base[n] = 0;
  }
  strcpy(sc->base_dir, base);
  const char *stem = slash ? slash + 1 : path;
  snprintf(sc->name, sizeof sc->name, "%s", stem);
  char *dot = strrchr(sc->name, '.');
  if (dot && dot != sc->name) *dot = 0;

  daybake_status s = parse_ini_string(sc, text.data ? text.data : "", path, base, err);
  db_buf_free(&text);
  return s;
}

daybake_status daybake_scene_parse(daybake_scene *sc, const char *text, const char *label, daybake_error *err) {
  daybake_scene_init(sc);
  return parse_ini_string(sc, text ? text : "", label && *label ? label : "preset", NULL, err);
}

daybake_status daybake_scene_set(daybake_scene *sc, const char *assignment, daybake_error *err) {
  const char *eq = strchr(assignment, '=');
  const char *dot = strchr(assignment, '.');
  if (!eq || !dot || dot > eq)
    return db_fail(err, DAYBAKE_E_INVALID, "--set '%s': expected section.key=value", assignment);
  char section[64], key[64];
  size_t ns = (size_t)(dot - assignment), nk = (size_t)(eq - dot - 1);
  if (ns == 0 || ns >= sizeof section || nk == 0 || nk >= sizeof key)
    return db_fail(err, DAYBAKE_E_INVALID, "--set '%s': expected section.key=value", assignment);
  memcpy(section, assignment, ns);
  section[ns] = 0;
  memcpy(key, dot + 1, nk);
  key[nk] = 0;
  trim(section);
  trim(key);
  if (!section_known(section))
    return db_fail(err, DAYBAKE_E_INVALID, "--set %s.%s: unknown section [%s] (known: terrain, sun, light, output)", section, key, section);
  const key_def *k = find_key(section, key);
  if (!k) return db_fail(err, DAYBAKE_E_INVALID, "--set: unknown key %s.%s", section, key);
  daybake_status s = set_key(sc, k, eq + 1, NULL, err);
  if (s != DAYBAKE_OK) db_fail_prefix(err, s, "--set ");
  return s;
}

static int color_is_grey(const double c[3]) { return c[0] == c[1] && c[1] == c[2]; }

daybake_status daybake_scene_validate(const daybake_scene *sc, daybake_error *err) {
  if (sc->sun.step <= 0 && sc->sun.frames <= 0)
    return db_fail(err, DAYBAKE_E_INVALID, "sun.step is 0 and sun.frames is 0: set one of them");
  if (sc->sun.mode == DAYBAKE_SUN_KEYFRAMES && !sc->sun.keyframes[0])
    return db_fail(err, DAYBAKE_E_INVALID, "sun.mode = keyframes needs sun.keyframes");
  if (sc->light.soft == DAYBAKE_ON && sc->light.method == DAYBAKE_METHOD_SEED)
    return db_fail(err, DAYBAKE_E_INVALID, "light.soft = true: light.method = seed casts hard shadows only "
                   "(use another method or light.soft = auto/false)");
  if (sc->terrain.height_scale == 0)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain.height_scale: 0 flattens the terrain; use a non-zero scale");
  if (!sc->terrain.heightmap[0] && sc->terrain.size < 1)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain.size: %d is not a positive size", sc->terrain.size);
  if (sc->output.images[0]) {
    const char *ext = strrchr(sc->output.images, '.');
    if (!ext || (strcasecmp(ext, ".exr") && strcasecmp(ext, ".png") && strcasecmp(ext, ".tif") && strcasecmp(ext, ".tiff")))
      return db_fail(err, DAYBAKE_E_INVALID, "output.images: '%s' must end in .exr, .png, .tif or .tiff", sc->output.images);
  }
  const char *maps[2][2] = {{"output.sun_hours", sc->output.sun_hours}, {"output.irradiation", sc->output.irradiation}};
  for (int i = 0; i < 2; i++) {
    const char *ext = strrchr(maps[i][1], '.');
    if (maps[i][1][0] && (!ext || (strcmp(ext, ".tif") && strcmp(ext, ".tiff"))))
      return db_fail(err, DAYBAKE_E_INVALID, "%s: '%s' must end in .tif or .tiff (a GeoTIFF)", maps[i][0], maps[i][1]);
  }
  const char *fmts[] = {"auto", "r8", "rgba8_srgb", "r16f", "rgba16f"};
  int ok = 0;
  for (int i = 0; i < 5; i++) ok |= !strcmp(sc->output.texture_format, fmts[i]);
  if (!ok)
    return db_fail(err, DAYBAKE_E_INVALID, "output.texture_format: '%s' is not one of auto, r8, rgba8_srgb, r16f, rgba16f",
                   sc->output.texture_format);
  const char *codecs[] = {"auto", "", "h264", "hevc", "ffv1", "prores"};
  ok = 0;
  for (int i = 0; i < 6; i++) ok |= !strcmp(sc->output.video_codec, codecs[i]);
  if (!ok)
    return db_fail(err, DAYBAKE_E_INVALID, "output.video_codec: '%s' is not one of auto, h264, hevc, ffv1, prores",
                   sc->output.video_codec);
  if (!strcmp(sc->output.texture_format, "r8") || !strcmp(sc->output.texture_format, "r16f")) {
    if (!color_is_grey(sc->light.sun_color) || !color_is_grey(sc->light.shadow_color) || sc->light.atmosphere == DAYBAKE_ON)
      return db_fail(err, DAYBAKE_E_INVALID, "output.texture_format: '%s' is single-channel but the light is coloured "
                     "(light.sun_color, light.shadow_color or light.atmosphere)", sc->output.texture_format);
  }
  return DAYBAKE_OK;
}

/* A symbol: quoted in JSON, bare in the text daybake_scene_set takes. */
static void put_symbol(db_buf *b, int json, const char *v) {
  if (json) db_buf_json_string(b, v);
  else db_buf_puts(b, v);
}

/* Key k's value, as a JSON value (the manifest's scene) or as --set text (daybake_scene_get). */
static void put_value(db_buf *b, const daybake_scene *sc, const key_def *k, int json) {
  const char *field = (const char *)sc + k->offset;
  char tmp[64];
  switch (k->type) {
  case K_STR: case K_PATH_PRESET: case K_PATH_OUT: put_symbol(b, json, field); break;
  case K_DOUBLE:
    db_buf_printf(b, "%.17g", *(const double *)field);
    break;
  case K_NUM_AUTO:
    if (isnan(*(const double *)field)) put_symbol(b, json, "auto");
    else db_buf_printf(b, "%.17g", *(const double *)field);
    break;
  case K_INT: case K_INT_FULL: case K_BOOL: case K_NODATA_MODE:
    if (k->type == K_BOOL) db_buf_puts(b, *(const int *)field ? "true" : "false");
    else if (k->type == K_NODATA_MODE) put_symbol(b, json, *(const int *)field ? "hole" : "fill");
    else db_buf_printf(b, "%d", *(const int *)field);
    break;
  case K_I64: db_buf_printf(b, "%lld", (long long)*(const int64_t *)field); break;
  case K_U64: db_buf_printf(b, "%llu", (unsigned long long)*(const uint64_t *)field); break;
  case K_SWITCH: {
    daybake_switch v = *(const daybake_switch *)field;
    if (v == DAYBAKE_AUTO) put_symbol(b, json, "auto");
    else db_buf_puts(b, v == DAYBAKE_ON ? "true" : "false");
    break;
  }
  case K_COLOR: {
    const double *c = (const double *)field;
    if (json) db_buf_printf(b, "[%.9g, %.9g, %.9g]", c[0], c[1], c[2]);
    else db_buf_printf(b, "%.17g,%.17g,%.17g", c[0], c[1], c[2]);
    break;
  }
  case K_METHOD: put_symbol(b, json, daybake_method_name(*(const daybake_method *)field)); break;
  case K_EDGE: put_symbol(b, json, daybake_edge_name(*(const daybake_edge *)field)); break;
  case K_NORMALS: put_symbol(b, json, *(const daybake_normal_alg *)field == DAYBAKE_NORMAL_HORN ? "horn" : "central"); break;
  case K_SUNMODE: put_symbol(b, json, *(const daybake_sun_mode *)field == DAYBAKE_SUN_KEYFRAMES ? "keyframes" : "astronomical"); break;
  case K_SKY: put_symbol(b, json, *(const daybake_sky_mode *)field == DAYBAKE_SKY_SVF ? "svf" : "constant"); break;
  case K_NODATA:
    if (sc->terrain.has_nodata) { snprintf(tmp, sizeof tmp, "%.17g", sc->terrain.nodata); db_buf_puts(b, tmp); }
    else put_symbol(b, json, "none");
    break;
  }
}

char *daybake_scene_to_json(const daybake_scene *sc) {
  db_buf b = {0};
  db_buf_puts(&b, "{");
  db_buf_puts(&b, "\"name\": ");
  db_buf_json_string(&b, sc->name);
  const char *cur = "";
  for (int i = 0; i < NKEYS; i++) {
    const key_def *k = &keys[i];
    if (strcmp(cur, k->pub.section)) {
      db_buf_printf(&b, "%s, \"%s\": {", *cur ? "}" : "", k->pub.section);
      cur = k->pub.section;
    } else {
      db_buf_puts(&b, ", ");
    }
    db_buf_printf(&b, "\"%s\": ", k->pub.key);
    put_value(&b, sc, k, 1);
  }
  db_buf_puts(&b, "}}");
  if (b.failed) { db_buf_free(&b); return NULL; }
  return b.data;
}

daybake_scene *daybake_scene_create(void) {
  daybake_scene *sc = malloc(sizeof *sc);
  if (sc) daybake_scene_init(sc);
  return sc;
}

void daybake_scene_free(daybake_scene *scene) { free(scene); }

void daybake_scene_copy(daybake_scene *dst, const daybake_scene *src) { *dst = *src; }

const char *daybake_scene_name(const daybake_scene *scene) { return scene->name; }

/* "section.key" split and looked up; NULL with err filled for an unknown key. */
static const key_def *find_dotted(const char *name, daybake_error *err) {
  const char *dot = name ? strchr(name, '.') : NULL;
  char section[64];
  if (!dot || (size_t)(dot - name) >= sizeof section) {
    db_fail(err, DAYBAKE_E_INVALID, "'%s' is not section.key", name ? name : "(null)");
    return NULL;
  }
  memcpy(section, name, (size_t)(dot - name));
  section[dot - name] = 0;
  const key_def *k = find_key(section, dot + 1);
  if (!k) db_fail(err, DAYBAKE_E_INVALID, "%s: unknown key (daybake bake --keys lists them)", name);
  return k;
}

daybake_status daybake_scene_get(const daybake_scene *scene, const char *key, char *value, size_t size,
                                 daybake_error *err) {
  if (value && size) value[0] = 0;
  const key_def *k = find_dotted(key, err);
  if (!k) return DAYBAKE_E_INVALID;
  db_buf b = {0};
  put_value(&b, scene, k, 0);
  if (b.failed) { db_buf_free(&b); return db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory", key); }
  const char *text = b.data ? b.data : "";
  size_t n = strlen(text);
  daybake_status s = DAYBAKE_OK;
  if (!value || n >= size) s = db_fail(err, DAYBAKE_E_INVALID, "%s: its value is %zu bytes, more than %zu", key, n, size ? size - 1 : 0);
  else memcpy(value, text, n + 1);
  db_buf_free(&b);
  return s;
}

daybake_status daybake_scene_get_number(const daybake_scene *scene, const char *key, double *value,
                                        daybake_error *err) {
  const key_def *k = find_dotted(key, err);
  if (!k) return DAYBAKE_E_INVALID;
  const char *field = (const char *)scene + k->offset;
  switch (k->type) {
  case K_DOUBLE: case K_NUM_AUTO: *value = *(const double *)field; return DAYBAKE_OK;
  case K_INT: case K_INT_FULL: *value = *(const int *)field; return DAYBAKE_OK;
  case K_I64: *value = (double)*(const int64_t *)field; return DAYBAKE_OK;
  case K_U64: *value = (double)*(const uint64_t *)field; return DAYBAKE_OK;
  case K_NODATA: *value = scene->terrain.has_nodata ? scene->terrain.nodata : NAN; return DAYBAKE_OK;
  default: return db_fail(err, DAYBAKE_E_INVALID, "%s: not a number key (%s)", key, k->pub.type);
  }
}
