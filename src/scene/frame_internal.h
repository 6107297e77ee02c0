/* The frame context's insides (frame.c), for the bake, which opens its outputs from what the
 * context loaded and decided and renders its frames through it. */
#ifndef DAYBAKE_SCENE_FRAME_INTERNAL_H
#define DAYBAKE_SCENE_FRAME_INTERNAL_H

#include "daybake/frame.h"
#include "scene/bake_internal.h"
#include "scene/tile.h"

struct daybake_frame_context {
  daybake_scene *sc;            /* the scene with the values its heightmap file declares */
  scene_geo geo;
  daybake_heightmap hm;
  int hm_borrowed;              /* 1: hm's samples are the caller's (create_with_heightmap), not freed */
  daybake_sun_frame *frames;    /* the whole day */
  int nframes;
  int first, last;              /* the frames the tracer was prepared for */
  scene_models models;
  char *models_json;
  daybake_tracer *tracer;
  float *svf;                   /* NULL: constant sky */
  int slope_only;               /* daybake_frame_options.slope_only: no tracer, no sky view */
  int render_threads;           /* threads of one render call (0 = OpenMP's default) */
  /* A tile part (tile.count > 0): hm holds the window of rows [w0, w1) of the map, the strip
   * tile.row0 .. + tile.rows among them; `whole` has the whole map's figures (no samples). */
  tile_part tile;
  terrain_source src;
  terrain_overview ov;
  daybake_heightmap whole;
  int w0, w1;
};

/* What makes a context a tile part: part tile_index of tile_count (0 or 1: the whole map), its
 * window sized for the frames first..last of the options, with the frame buffers of
 * `bake_threads` threads (bake_pipeline_plan) counted against terrain.memory_budget; its overview
 * a copy of `overview` when not NULL, else read from `overview_file` (the plan's, checked against
 * the map) when not NULL or "", else made from the map. */
typedef struct frame_part {
  int tile_index, tile_count, bake_threads;
  const char *overview_file;
  const terrain_overview *overview;
} frame_part;
/* daybake_frame_context_create for a part (NULL: the whole map). */
daybake_status frame_context_create_part(const daybake_scene *scene, const daybake_frame_options *opt,
                                         const frame_part *part, daybake_frame_context **out, daybake_error *err);

/* How a bake of frames first..last (opt) with `bake_threads` threads fits terrain.memory_budget:
 * the whole map's planned memory and, when that is more than the budget, the fewest tiles (tried
 * from the ratio up) whose every part's plan fits, with the overview they share. */
typedef struct frame_tile_plan {
  int tiles;                    /* 1: the whole map fits (or there is no budget) */
  int width, height;            /* the map */
  int nframes;                  /* the day's frames */
  double whole_mib, part_mib;   /* the whole map's plan; the largest part's (tiles > 1) */
  int part_index, part_rows;    /* that part and its window's rows */
  terrain_overview ov;          /* the whole map's (free with terrain_overview_free) */
} frame_tile_plan;
daybake_status frame_plan_tiles(const daybake_scene *scene, const daybake_frame_options *opt, int bake_threads,
                                frame_tile_plan *out, daybake_error *err);

/* The whole map's figures: the heightmap itself, or for a tile part `whole` (no samples). */
const daybake_heightmap *frame_context_map(const daybake_frame_context *ctx);

/* Threads each render call uses from now on (the bake gives each of the frames it traces at once
 * its share); not while frames are rendered. */
void frame_context_set_render_threads(daybake_frame_context *ctx, int threads);

#endif
