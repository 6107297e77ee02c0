/* A whole-map bake that splits itself under terrain.memory_budget (bake_split.c), and the single
 * bake it runs for the whole map or each part (bake.c). */
#ifndef DAYBAKE_SCENE_BAKE_SPLIT_H
#define DAYBAKE_SCENE_BAKE_SPLIT_H

#include "daybake/scene.h"
#include "terrain/window.h"

/* One bake as the options say; a tile part with shared_ov copies that overview. */
daybake_status bake_one(const daybake_scene *scene, const daybake_bake_options *opt, const terrain_overview *shared_ov,
                        daybake_bake_result *result, daybake_error *err);

/* A bake of the whole map (no tile, no stage) with terrain.memory_budget set. */
int bake_split_wanted(const daybake_scene *scene, const daybake_bake_options *opt);
/* Plans the bake against the budget: the whole map when it fits, else tile parts baked one after
 * the other into OUT/tiled_staging with one shared overview, then merged into OUT. */
daybake_status bake_split(const daybake_scene *scene, const daybake_bake_options *opt, daybake_bake_result *result,
                          daybake_error *err);

#endif
