/* The frame context's insides (frame.c), for the bake, which opens its outputs from what the
 * context loaded and decided and renders its frames through it. */
#ifndef DAYBAKE_SCENE_FRAME_INTERNAL_H
#define DAYBAKE_SCENE_FRAME_INTERNAL_H

#include "daybake/frame.h"
#include "scene/bake_internal.h"

struct daybake_frame_context {
  daybake_scene *sc;            /* the scene with the values its heightmap file declares */
  scene_geo geo;
  daybake_heightmap hm;
  daybake_sun_frame *frames;    /* the whole day */
  int nframes;
  int first, last;              /* the frames the tracer was prepared for */
  scene_models models;
  char *models_json;
  daybake_tracer *tracer;
  float *svf;                   /* NULL: constant sky */
  int render_threads;           /* threads of one render call (0 = OpenMP's default) */
};

/* Threads each render call uses from now on (the bake gives each of the frames it traces at once
 * its share); not while frames are rendered. */
void frame_context_set_render_threads(daybake_frame_context *ctx, int threads);

#endif
