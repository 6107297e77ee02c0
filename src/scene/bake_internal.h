/* Pieces of the bake shared with `daybake shade` and `daybake bench --models`: terrain and sun
 * set-up from a scene, and the choice of the optional models with the reason for each. */
#ifndef DAYBAKE_SCENE_BAKE_INTERNAL_H
#define DAYBAKE_SCENE_BAKE_INTERNAL_H

#include "daybake/scene.h"
#include "scene/scene_internal.h"
#include "daybake/encode.h"
#include "daybake/terrain.h"
#include "daybake/color.h"
#include "daybake/sun.h"

/* light.curvature = auto switches curvature on when the target's drop across the map's diagonal,
 * d^2 / (2 R_eff), exceeds this fraction of the relief. */
#define SCENE_CURVATURE_RELIEF_FRACTION 0.01

typedef struct scene_models {
  int refraction, curvature, soft, atmosphere, sky_svf;
  int channels;                 /* 1 grey, 3 colour */
  double earth_radius_eff;      /* metres, R / (1 - k) */
  char refraction_why[256], curvature_why[256], soft_why[256], atmosphere_why[256], sky_why[256];
} scene_models;

/* The heightmap's georeferencing as the bake uses it: what the file declares, and the manifest's
 * "georef" member (NULL for generated terrain). */
typedef struct scene_geo {
  daybake_georef g;
  char *json;
} scene_geo;

/* `out` = `in` with the values a georeferenced heightmap declares for the keys `in` left unset
 * (cell size, NoData, height scale/offset, latitude/longitude, north_offset = auto), each
 * announced through `notice`; north_offset = auto becomes 0 without a CRS. Reads the file's header
 * only. A heightmap with neither a cell size nor a geotransform is an error naming
 * terrain.cell_size. out may be in. */
daybake_status scene_resolve_georef(const daybake_scene *in, daybake_scene *out, scene_geo *geo,
                                    void (*notice)(void *, const char *), void *user, daybake_error *err);
void scene_geo_free(scene_geo *geo);
/* The georeferencing outputs carry (the heightmap's CRS and geotransform; NoData 0 when holes are
 * kept), in *out; NULL when the heightmap has none. */
const daybake_raster_geo *scene_raster_geo(const scene_geo *geo, const daybake_heightmap *hm, int holes_kept,
                                           daybake_raster_geo *out);

/* The terrain options a scene's keys give (no limits, not periodic). */
void scene_terrain_options(const daybake_scene *sc, daybake_terrain_options *to);
/* max_samples, max_frames: the limits (0 = the defaults in daybake/error.h). */
daybake_status scene_load_terrain(const daybake_scene *sc, long long max_samples, daybake_heightmap *hm,
                                  daybake_error *err);
void scene_site(const daybake_scene *sc, daybake_site *site);
daybake_status scene_sun_frames(const daybake_scene *sc, int max_frames, daybake_sun_frame **frames, int *count,
                                char *warning, int warning_size, daybake_error *err);
void scene_decide_models(const daybake_scene *sc, const daybake_heightmap *hm,
                         const daybake_sun_frame *frames, int count, scene_models *m);
char *scene_models_json(const scene_models *m);
/* The outputs a bake makes from the whole day in order (video, texture arrays), opened as the bake
 * opens them, for frames of width x height (daybake_merge); at most DAYBAKE_BAKE_MAX_OUTPUTS. */
daybake_status scene_open_day_outputs(const daybake_scene *sc, const scene_models *m, const char *dir, int width,
                                      int height, int nframes, daybake_color_config *color, daybake_sink **sinks,
                                      int *nsinks, int *atlas_cols, int *atlas_rows, daybake_error *err);
/* What the sinks and the manifest are told about frame `index` of the day. */
void scene_frame_info(const daybake_sun_frame *f, int index, daybake_frame_info *info);
void scene_trace_options(const daybake_scene *sc, const scene_models *m, daybake_trace_options *to);

#endif
