/* One frame of a scene for one sun position: the call the bake's frame loop, `daybake shade` and
 * `daybake bench --models` all render through, so a host that draws a single frame gets the same
 * models and the same bytes as a bake of the same scene.
 *
 * A frame context is made once from a scene: the terrain loaded (with what a georeferenced file
 * declares), the sun path of the whole day computed, the optional models decided from it (as
 * `daybake bake` prints them), the tracer created and prepared for the frames asked for, and the
 * sky-view factor computed when the scene uses it. Rendering a frame is then trace, slope term and
 * lightmap composition:
 *   L = ambient * sky * shadow_color + (1 - ambient) * visibility * max(0, N.L) * sun_color,
 * the sun colour times the air mass's transmittance when the atmosphere model is on. */
#ifndef DAYBAKE_FRAME_H
#define DAYBAKE_FRAME_H

#include <stddef.h>
#include "daybake/encode.h"
#include "daybake/error.h"
#include "daybake/scene.h"
#include "daybake/sun.h"
#include "daybake/terrain.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Opaque: made by daybake_frame_context_create, freed by daybake_frame_context_free. */
typedef struct daybake_frame_context daybake_frame_context;

/* Fill with daybake_frame_options_default and then set what you need (a zeroed field means the
 * default). */
typedef struct daybake_frame_options {
  int threads;                /* threads of the set-up (sky view, horizon precompute) and of each
                                 render call; 0 = OpenMP's default for the calling thread. The
                                 bytes do not depend on it. */
  int first_frame, last_frame; /* the day's frames the tracer is prepared for (the `horizon`
                                 method precomputes their azimuth range); -1, -1 = all */
  long long max_image_samples; /* 0 = DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT (the heightmap) */
  int max_frames;             /* 0 = DAYBAKE_MAX_FRAMES_DEFAULT (frames of the day) */
  void (*notice)(void *user, const char *text); /* values taken from the heightmap file, the
                                 sun path's warnings, the models chosen and why, the tracer's
                                 note: one line each, for a host to show; NULL = not told */
  void *user;
  int slope_only;             /* 1: only the slope term is wanted (daybake shade --layer slope):
                                 no tracer is made nor the sky-view factor computed, and
                                 daybake_frame_render writes buf->slope alone (required; the
                                 lightmap and visibility are not written, and may be NULL) */
} daybake_frame_options;

void daybake_frame_options_default(daybake_frame_options *opt);

/* Everything a frame needs, from `scene` (copied: the scene may be freed afterwards). Fails, with
 * a message naming the key, on a scene a bake would refuse (bad sun span, unreadable heightmap,
 * a heightmap over the size limit). *out is NULL on failure. */
daybake_status daybake_frame_context_create(const daybake_scene *scene, const daybake_frame_options *opt,
                                            daybake_frame_context **out, daybake_error *err);
/* As daybake_frame_context_create, on terrain already loaded instead of loading the scene's: for
 * several contexts of one terrain that differ in other keys (`daybake bench --models` shares the
 * first context's map, daybake_frame_context_heightmap, among its model sets). `hm` is borrowed,
 * not copied: the context reads its samples and never frees them, so it must stay unchanged until
 * the context is freed (the lender, if a context, freed last). It must be the terrain the scene's
 * terrain.* keys load (the same bytes then follow); the file's georeferencing is still read for
 * the scene's values. A whole map only (map_height 0), within opt's max_image_samples. */
daybake_status daybake_frame_context_create_with_heightmap(const daybake_scene *scene, const daybake_heightmap *hm,
                                                           const daybake_frame_options *opt,
                                                           daybake_frame_context **out, daybake_error *err);
void daybake_frame_context_free(daybake_frame_context *ctx);

/* The map's size and the lightmap's channels (1 grey, 3 RGB: colour light or the atmosphere
 * model), as every rendered frame has them. */
int daybake_frame_context_width(const daybake_frame_context *ctx);
int daybake_frame_context_height(const daybake_frame_context *ctx);
int daybake_frame_context_channels(const daybake_frame_context *ctx);
/* The terrain frames are traced on (heights in metres, holes NaN); valid until the free. */
const daybake_heightmap *daybake_frame_context_heightmap(const daybake_frame_context *ctx);
/* The whole day's sun frames of the scene (index 0 .. *count - 1), as a bake numbers them. */
const daybake_sun_frame *daybake_frame_context_frames(const daybake_frame_context *ctx, int *count);
/* The models chosen, as the manifest's "models" member (a JSON object: each model's "used" and
 * "why", "channels"); valid until the free. */
const char *daybake_frame_context_models_json(const daybake_frame_context *ctx);
/* The sun at a UTC instant seen from the scene's site, with the refraction model the context
 * chose (for frames at times the day's span does not hold). */
daybake_status daybake_frame_context_sun_at(const daybake_frame_context *ctx, double utc, daybake_sun_position *pos,
                                            daybake_error *err);

/* Sunrise, solar transit and sunset of the scene's date at its site, in its time zone (for an
 * astronomical sun; fails naming sun.date or sun.timezone otherwise). */
daybake_status daybake_frame_context_day_events(const daybake_frame_context *ctx, daybake_sun_day *day,
                                                daybake_error *err);

/* The georeferencing an output of this terrain carries (the heightmap's CRS and geotransform;
 * NoData 0 when the scene keeps holes), in *out; NULL when the heightmap has none (generated
 * terrain, plain images). */
const daybake_raster_geo *daybake_frame_context_geo(const daybake_frame_context *ctx, daybake_raster_geo *out);

/* Where a frame goes. Buffers are the caller's, row-major, width * height samples. */
typedef struct daybake_frame_buffers {
  float *lightmap;    /* required: width * height * channels floats, channels interleaved, in
                         [0, 1]; holes 0 */
  float *visibility;  /* optional: the visible fraction of the sun's disk (1 lit, 0 in cast
                         shadow); NULL = a buffer allocated for the call. Pass one to render many
                         frames without an allocation each. */
  float *slope;       /* optional: max(0, N.L); NULL = not kept (a grey frame computes it in the
                         lightmap buffer, a colour frame in a buffer allocated for the call) */
} daybake_frame_buffers;

typedef struct daybake_frame_stats {
  int lit;            /* 0: the sun was below the horizon (soft shadows: its whole disk), the
                         frame is ambient light only and visibility and slope were not written */
  int traced;         /* 1: the tracer ran (0 at night and for a slope_only context) */
  double trace_s;     /* the tracer's time */
  double compose_s;   /* slope term and composition */
} daybake_frame_stats;

/* Renders the frame for `sun` (true-north azimuth, the elevation the tracer uses and the true
 * elevation the atmosphere uses, as daybake_sun_position_at gives them; the scene's north_offset
 * turns the azimuth to the grid). Several threads may render frames at once on one context, each
 * with its own buffers. stats may be NULL. */
daybake_status daybake_frame_render(const daybake_frame_context *ctx, const daybake_sun_position *sun,
                                    const daybake_frame_buffers *buf, daybake_frame_stats *stats, daybake_error *err);

#ifdef __cplusplus
}
#endif
#endif
