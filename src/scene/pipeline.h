/* The bake's frame pipeline (pipeline.c): frames traced several at a time, each output beside
 * them on its own thread, the manifest written in frame order by the calling thread. */
#ifndef DAYBAKE_SCENE_PIPELINE_H
#define DAYBAKE_SCENE_PIPELINE_H

#include "daybake/encode.h"
#include "daybake/scene.h"
#include "scene/frame_internal.h"

typedef struct bake_pipeline {
  const daybake_frame_context *fc;  /* renders each frame, with .render_threads = trace_threads */
  const daybake_sun_frame *frames;  /* the whole day */
  int first, last;
  daybake_sink **sinks;
  int nsinks;
  const daybake_sink *images;       /* also in sinks; its records go to the manifest */
  daybake_manifest *manifest;
  int workers, trace_threads, in_flight;
  const daybake_bake_options *opt;
  daybake_bake_result *result;      /* NULL or frames_written and stats updated */
  struct sun_hours *sunh;           /* NULL, or the day's sun-hours maps each traced frame adds to */
  int day_frames;                   /* frames in the whole day (sun-hours frame weights) */
  int strip_row0, strip_rows;       /* a tile part: the rows of hm the frames carry (0 rows = all) */
} bake_pipeline;

/* Frames traced at once and threads per frame for `threads` and `count` frames: every thread
 * traces its own frame, a frame gets several threads only when there are fewer frames; frames
 * in flight bounded by memory. */
void bake_pipeline_plan(int threads, int count, size_t frame_bytes, int *workers, int *trace_threads,
                        int *in_flight);

/* Bakes frames first..last through every sink and the manifest, then finishes the sinks. On
 * failure or cancel the sinks are left for the caller to abort; *listed is the number of frames
 * the manifest lists (frames whose outputs all completed, in order, then frames whose image file
 * was written before the failure). */
daybake_status bake_pipeline_run(const bake_pipeline *p, int *done, int *listed, daybake_error *err);

#endif
