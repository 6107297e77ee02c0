/* Pieces of the bake shared with `daybake shade` and `daybake bench --models`: terrain and sun
 * set-up from a scene, and the choice of the optional models with the reason for each. */
#ifndef DAYBAKE_SCENE_BAKE_INTERNAL_H
#define DAYBAKE_SCENE_BAKE_INTERNAL_H

#include "daybake/scene.h"

/* light.curvature = auto switches curvature on when the target's drop across the map's diagonal,
 * d^2 / (2 R_eff), exceeds this fraction of the relief. */
#define SCENE_CURVATURE_RELIEF_FRACTION 0.01

typedef struct scene_models {
  int refraction, curvature, soft, atmosphere, sky_svf;
  int channels;                 /* 1 grey, 3 colour */
  double earth_radius_eff;      /* metres, R / (1 - k) */
  char refraction_why[256], curvature_why[256], soft_why[256], atmosphere_why[256], sky_why[256];
} scene_models;

/* max_samples, max_frames: the limits (0 = the defaults in daybake/error.h). */
daybake_status scene_load_terrain(const daybake_scene *sc, long long max_samples, daybake_heightmap *hm,
                                  daybake_error *err);
void scene_site(const daybake_scene *sc, daybake_site *site);
daybake_status scene_sun_frames(const daybake_scene *sc, int max_frames, daybake_sun_frame **frames, int *count,
                                char *warning, int warning_size, daybake_error *err);
void scene_decide_models(const daybake_scene *sc, const daybake_heightmap *hm,
                         const daybake_sun_frame *frames, int count, scene_models *m);
char *scene_models_json(const scene_models *m);
void scene_trace_options(const daybake_scene *sc, const scene_models *m, daybake_trace_options *to);

#endif
