/* A scene's values from its heightmap's georeferencing: cell size, NoData, height scale and unit,
 * the site's latitude and longitude, and terrain.north_offset = auto, each taken from the file
 * only when the preset and the overrides left the key unset, announced once as a notice and
 * recorded in the manifest ("georef"). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal.h"
#include "scene/bake_internal.h"

typedef struct taken {
  db_buf json;   /* "key": value, ... of the values taken from the file */
  int n;
  void (*notice)(void *, const char *);
  void *user;
  const char *path;
} taken;

/* "KEY from heightmap 'PATH': ..." for a value taken, "warning: heightmap 'PATH': ..." (which the
 * CLI prints even when --quiet) for a caveat. */
static void vsay(taken *t, const char *key, const char *fmt, va_list ap) {
  if (!t->notice) return;
  char what[900], line[1400];
  vsnprintf(what, sizeof what, fmt, ap);
  if (key) snprintf(line, sizeof line, "%s from heightmap '%s': %s", key, t->path, what);
  else snprintf(line, sizeof line, "warning: heightmap '%s': %s", t->path, what);
  t->notice(t->user, line);
}

static void take(taken *t, const char *key, double value, const char *fmt, ...) DB_PRINTF(4, 5);
static void take(taken *t, const char *key, double value, const char *fmt, ...) {
  db_buf_printf(&t->json, "%s\"%s\": %.17g", t->n++ ? ", " : "", key, value);
  va_list ap;
  va_start(ap, fmt);
  vsay(t, key, fmt, ap);
  va_end(ap);
}

static void warn(taken *t, const char *fmt, ...) DB_PRINTF(2, 3);
static void warn(taken *t, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsay(t, NULL, fmt, ap);
  va_end(ap);
}

void scene_geo_free(scene_geo *geo) {
  if (!geo) return;
  daybake_georef_free(&geo->g);
  free(geo->json);
  memset(geo, 0, sizeof *geo);
}

daybake_status scene_resolve_georef(const daybake_scene *in, daybake_scene *out, scene_geo *geo,
                                    void (*notice)(void *, const char *), void *user, daybake_error *err) {
  if (out != in) *out = *in;
  memset(geo, 0, sizeof *geo);
  geo->g.latitude = geo->g.longitude = geo->g.north_offset_deg = NAN;
  if (!in->terrain.heightmap[0]) {
    if (isnan(out->terrain.north_offset)) out->terrain.north_offset = 0;
    return DAYBAKE_OK;
  }
  const char *path = in->terrain.heightmap;
  daybake_status s = daybake_heightmap_georef(path, in->terrain.band, &geo->g, err);
  if (s != DAYBAKE_OK) return db_fail_prefix(err, s, "terrain.heightmap: ");
  const daybake_georef *g = &geo->g;
#define GIVEN(sec, key) daybake_scene_key_given(in, sec, key)
  taken t = {{0}, 0, notice, user, path};

  if (!GIVEN("terrain", "cell_size")) {
    if (g->note[0]) warn(&t, "%s", g->note);
    FILE *probe = g->driver[0] ? NULL : fopen(path, "rb");
    if (!g->driver[0] && !probe) /* the loader's own message, before one about georeferencing */
      return db_fail(err, DAYBAKE_E_IO, "terrain.heightmap: terrain: cannot open heightmap '%s': %s", path, strerror(errno));
    if (probe) fclose(probe);
    if (!(g->dx_m > 0))
      return db_fail(err, DAYBAKE_E_INVALID,
                     "terrain.cell_size: heightmap '%s' has no georeferencing (no geotransform), so its cell size is not known: "
                     "set terrain.cell_size (and terrain.cell_size_y when the cells are not square)", path);
    out->terrain.cell_size = g->dx_m;
    if (!GIVEN("terrain", "cell_size_y")) out->terrain.cell_size_y = g->dy_m;
    if (g->geographic) {
      /* metres per degree of longitude change with cos(latitude) across the map */
      double half = fabs(g->transform[5]) * g->height / 2.0;
      double lat = g->latitude, c0 = cos(db_rad(lat)), lo = cos(db_rad(fabs(lat) + half));
      take(&t, "cell_size", g->dx_m,
           "%.6g m east-west x %.6g m north-south: metres per degree at the centre latitude %.5f of the geographic CRS '%s' "
           "(cells of %.6g x %.6g degrees; the east-west size varies by up to %.2g%% across the map)",
           g->dx_m, g->dy_m, lat, g->crs_name, g->transform[1], -g->transform[5], c0 > 0 ? 100 * (1 - lo / c0) : 0.0);
    } else {
      take(&t, "cell_size", g->dx_m, "%.10g m x %.10g m (geotransform%s%s)", g->dx_m, g->dy_m, g->crs_name[0] ? " in " : "",
           g->crs_name);
    }
    if (!GIVEN("terrain", "cell_size_y")) db_buf_printf(&t.json, ", \"cell_size_y\": %.17g", g->dy_m);
  } else if (g->dx_m > 0 && g->crs_wkt && (in->terrain.cell_size > 3 * g->dx_m || in->terrain.cell_size < g->dx_m / 3))
    /* e.g. a geographic grid's degrees given as metres: the bake would be almost all shadow */
    warn(&t, "terrain.cell_size %g m is far from its cells' %.6g m (%s CRS '%s'); the value set is used", in->terrain.cell_size,
         g->dx_m, g->geographic ? "geographic" : "projected", g->crs_name);
  if (!GIVEN("terrain", "nodata") && g->has_nodata) {
    out->terrain.has_nodata = 1;
    out->terrain.nodata = g->nodata;
    take(&t, "nodata", g->nodata, "%.17g (the band's NoData)", g->nodata);
  }
  if (!GIVEN("terrain", "height_scale") && !GIVEN("terrain", "height_offset")) {
    /* Unset means the file's (1 and 0 when it declares nothing), never a scale meant for
     * generated terrain such as the built-in scene's relief. */
    double u = g->unit_m > 0 ? g->unit_m : 1.0;
    out->terrain.height_scale = g->band_scale * u;
    out->terrain.height_offset = g->band_offset * u;
    if (g->has_band_scale || u != 1.0) {
      take(&t, "height_scale", out->terrain.height_scale, "%.12g m per stored unit (band scale %.12g%s%s)",
           out->terrain.height_scale, g->band_scale, g->unit[0] ? ", unit " : "", g->unit);
      take(&t, "height_offset", out->terrain.height_offset, "%.12g m (band offset %.12g)", out->terrain.height_offset,
           g->band_offset);
    }
    if (g->unit[0] && g->unit_m > 0) db_buf_printf(&t.json, ", \"vertical_unit\": \"%s\"", g->unit_m == 1 ? "m" : g->unit);
    if (g->unit[0] && !(g->unit_m > 0))
      warn(&t, "its height unit '%s' is not one daybake knows (m, ft, US survey foot, ...): heights are taken as "
              "metres; set terrain.height_scale", g->unit);
  }
  if (in->sun.mode == DAYBAKE_SUN_ASTRONOMICAL && !isnan(g->latitude)) {
    if (!GIVEN("sun", "latitude")) {
      out->sun.latitude = g->latitude;
      take(&t, "latitude", g->latitude, "%.6f (the map centre in WGS 84)", g->latitude);
    }
    if (!GIVEN("sun", "longitude")) {
      out->sun.longitude = g->longitude;
      take(&t, "longitude", g->longitude, "%.6f (the map centre in WGS 84)", g->longitude);
    }
  }
  if (isnan(out->terrain.north_offset)) {
    if (!isnan(g->north_offset_deg)) {
      out->terrain.north_offset = g->north_offset_deg;
      take(&t, "north_offset", g->north_offset_deg,
           "%.4f degrees (grid convergence at the map centre: grid-up points %.4f degrees %s of true north)",
           g->north_offset_deg, fabs(g->north_offset_deg), g->north_offset_deg < 0 ? "west" : "east");
    } else {
      out->terrain.north_offset = 0;
    }
  }
#undef GIVEN

  db_buf j = {0};
  db_buf_puts(&j, "{\"reader\": ");
  db_buf_json_string(&j, g->reader);
  db_buf_puts(&j, ", \"driver\": ");
  db_buf_json_string(&j, g->driver);
  db_buf_printf(&j, ", \"band\": %d, \"bands\": %d, \"crs\": ", g->band, g->bands);
  if (g->crs_wkt) db_buf_json_string(&j, g->crs_name);
  else db_buf_puts(&j, "null");
  if (g->has_transform) {
    db_buf_puts(&j, ", \"geotransform\": [");
    for (int i = 0; i < 6; i++) db_buf_printf(&j, "%s%.17g", i ? ", " : "", g->transform[i]);
    db_buf_puts(&j, "]");
  }
  db_buf_puts(&j, ", \"taken\": {");
  db_buf_puts(&j, t.json.data ? t.json.data : "");
  db_buf_puts(&j, "}}");
  int failed = t.json.failed || j.failed;
  db_buf_free(&t.json);
  if (failed) {
    db_buf_free(&j);
    return db_fail(err, DAYBAKE_E_NOMEM, "terrain.heightmap: out of memory");
  }
  geo->json = j.data;
  return DAYBAKE_OK;
}

const daybake_raster_geo *scene_raster_geo(const scene_geo *geo, const daybake_heightmap *hm, int holes_kept,
                                           daybake_raster_geo *out) {
  memset(out, 0, sizeof *out);
  if (!geo->g.has_transform && !geo->g.crs_wkt) return NULL;
  out->crs_wkt = geo->g.crs_wkt;
  out->has_transform = geo->g.has_transform;
  memcpy(out->transform, geo->g.transform, sizeof out->transform);
  /* Holes bake as 0, so 0 is the outputs' NoData when holes are kept (as in gdaldem's outputs);
   * filled maps have a value everywhere and declare none. */
  out->has_nodata = holes_kept && hm->holes > 0;
  out->nodata = 0;
  return out;
}
