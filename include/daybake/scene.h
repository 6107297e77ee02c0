/* Scenes and the bake: a scene (terrain, sun path, light, output) read from an INI preset with
 * `--set section.key=value` overrides, and daybake_bake, which runs the whole pipeline — sun path,
 * tracer, lightmap, colour management and every sink — for all frames or a range of them. */
#ifndef DAYBAKE_SCENE_H
#define DAYBAKE_SCENE_H

#include <stddef.h>
#include <stdint.h>
#include "daybake/error.h"
#include "daybake/sun.h"
#include "daybake/trace.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DAYBAKE_PATH_MAX 1024

/* auto / on / off switches of the optional models (issue "model only what a scene requires"). */
typedef enum daybake_switch { DAYBAKE_AUTO = -1, DAYBAKE_OFF = 0, DAYBAKE_ON = 1 } daybake_switch;

typedef enum daybake_sun_mode { DAYBAKE_SUN_ASTRONOMICAL = 0, DAYBAKE_SUN_KEYFRAMES } daybake_sun_mode;
typedef enum daybake_sky_mode { DAYBAKE_SKY_CONSTANT = 0, DAYBAKE_SKY_SVF } daybake_sky_mode;

/* Opaque: every preset key lives behind daybake_scene_set / daybake_scene_get, so a key added in
 * a later version changes no struct a host compiled against. */
typedef struct daybake_scene daybake_scene;

/* Every key with its type, default, unit and meaning, as printed by `daybake bake --keys` and
 * documented in the README's preset reference. */
typedef struct daybake_scene_key {
  const char *section, *key, *type, *default_value, *unit, *doc;
  int bounded;                        /* 1: a number or int key with the inclusive bounds below */
  double min, max;
} daybake_scene_key;
const daybake_scene_key *daybake_scene_keys(int *count);

/* A scene with every key at its documented default (as daybake_scene_init); NULL when out of
 * memory. Free with daybake_scene_free. */
daybake_scene *daybake_scene_create(void);
void daybake_scene_free(daybake_scene *scene);
/* dst = src, every key and which were given. */
void daybake_scene_copy(daybake_scene *dst, const daybake_scene *src);
/* Key defaults only (no preset applied): every key at its documented default. */
void daybake_scene_init(daybake_scene *scene);
/* The built-in default scene (presets/default.ini, compiled in). */
daybake_status daybake_scene_default(daybake_scene *scene, daybake_error *err);
/* Key defaults, then the preset file. Unknown sections/keys and malformed values are errors
 * naming the file, line and key. Relative paths in the file resolve against its folder. */
daybake_status daybake_scene_load(daybake_scene *scene, const char *path, daybake_error *err);
/* Key defaults, then preset text held in memory (same rules as daybake_scene_load; `label`
 * names it in messages; relative paths stay relative to the current folder). */
daybake_status daybake_scene_parse(daybake_scene *scene, const char *text, const char *label, daybake_error *err);
/* One "section.key=value" override (relative paths resolve against the current folder). */
daybake_status daybake_scene_set(daybake_scene *scene, const char *assignment, daybake_error *err);
/* The value of "section.key" as text, in the form daybake_scene_set takes ("auto", "true",
 * "1,0.97,0.92", "none", a path as resolved against the preset's folder), so that setting it back
 * changes nothing. DAYBAKE_E_INVALID for an unknown key or a value longer than size - 1. */
daybake_status daybake_scene_get(const daybake_scene *scene, const char *key, char *value, size_t size,
                                 daybake_error *err);
/* A number or int key's value (NaN for "auto" and a NoData of "none"); DAYBAKE_E_INVALID for an
 * unknown or non-numeric key. */
daybake_status daybake_scene_get_number(const daybake_scene *scene, const char *key, double *value,
                                        daybake_error *err);
/* The preset file's stem, "default" for the built-in scene ("" for key defaults). */
const char *daybake_scene_name(const daybake_scene *scene);
/* 1 when the preset or an override gave section.key (0 for defaults and unknown keys). */
int daybake_scene_key_given(const daybake_scene *scene, const char *section, const char *key);
/* Cross-key checks (e.g. step and frames both set). */
daybake_status daybake_scene_validate(const daybake_scene *scene, daybake_error *err);
/* The scene as a JSON object (for the manifest), malloc'ed; NULL on allocation failure. */
char *daybake_scene_to_json(const daybake_scene *scene);

typedef struct daybake_bake_progress {
  int done, total;                    /* frames baked so far in this run / to bake in this run */
  int frame_index;                    /* the frame just finished */
  double elapsed_s;
} daybake_bake_progress;

typedef struct daybake_bake_options {
  int first_frame, last_frame;        /* inclusive range of frame indices; -1, -1 = all */
  int threads;                        /* 0 = OpenMP default (omp_get_max_threads()). Frames are
                                         traced this many at a time, one thread each (a frame
                                         gets the share of threads left when there are fewer
                                         frames); the outputs run beside them on their own
                                         threads. The bytes written do not depend on it. */
  const char *out_dir;                /* NULL = scene->output.dir */
  volatile int *cancel;               /* raised by the caller (e.g. on SIGINT): stop after the
                                         frame in progress, finalise what is written */
  void (*progress)(void *user, const daybake_bake_progress *p);
  void (*notice)(void *user, const char *text); /* models chosen, warnings: for the CLI to print */
  void *user;
  long long max_image_samples;        /* 0 = DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT (heightmap, atlas) */
  int max_frames;                     /* 0 = DAYBAKE_MAX_FRAMES_DEFAULT (frames of the day) */
  int tile_index, tile_count;         /* a tile part (README "Tiled bakes"): rows
                                         [floor(I*H/N), floor((I+1)*H/N)) of the H-row map, full
                                         width; tile_count 0 or 1 = the whole map */
  int stage;                          /* 1: a part for daybake_merge (`--stage`): the outputs made
                                         from the whole day (video, texture arrays, sun hours,
                                         irradiation) are not written; the part keeps instead its
                                         scene-linear float32 lightmaps (staging/lightmap_%04d.exr)
                                         and its sun-hours sums, listed in the manifest under
                                         "staging" (the outputs under "deferred"). A scene with
                                         none of those outputs stages nothing. */
  const char *overview;               /* a tile part: the whole map's overview made by `daybake
                                         plan` (DIR/overview.bin, `--overview`), read instead of
                                         the whole map; refused when it was made from another map
                                         or terrain settings. NULL: the part makes its own. */
} daybake_bake_options;

void daybake_bake_options_default(daybake_bake_options *opt);

/* Where a bake's time went (`daybake bench --bake`). The stages run at the same time (several
 * frames are traced at once while the outputs of earlier frames are written), so each stage's
 * figure is the time it spent working, summed over the threads that ran it, and the stages add up
 * to more than wall_s. */
#define DAYBAKE_BAKE_MAX_OUTPUTS 8
typedef struct daybake_bake_stage_output {
  char name[32];                      /* the sink: images, video, ktx2, exr_layers, atlas */
  double seconds;                     /* its frames and its finish, colour conversion included */
  double color_s;                     /* of which colour conversion */
} daybake_bake_stage_output;

typedef struct daybake_bake_stats {
  double wall_s;                      /* the whole call */
  double load_s;                      /* sun path, terrain, tracer set-up, sky view, opening outputs */
  double trace_s;                     /* the tracer */
  double compose_s;                   /* slope term and lightmap composition */
  double color_s;                     /* colour conversion, all outputs together */
  double manifest_s;                  /* manifest rewrites */
  double pipeline_s;                  /* from the first frame started to the last output finished */
  int outputs;
  daybake_bake_stage_output output[DAYBAKE_BAKE_MAX_OUTPUTS];
  int threads;                        /* the bake's thread count */
  int workers;                        /* frames traced at once */
  int trace_threads;                  /* threads each of those frames is traced with */
  int in_flight;                      /* frames held in memory at once, at most */
} daybake_bake_stats;

typedef struct daybake_bake_result {
  int frames_total;                   /* frames in the whole day */
  int frames_written;                 /* frames baked by this run */
  char manifest[DAYBAKE_PATH_MAX * 2 + 32];
  daybake_bake_stats stats;           /* filled on success and on failure */
} daybake_bake_result;

/* Bakes the scene. A whole-map bake (no tile, no stage) with terrain.memory_budget set first plans
 * the whole map against the budget; when it does not fit, the bake splits itself into the fewest
 * tile parts that do, bakes them one after the other into OUT/tiled_staging and merges them into
 * OUT (README "Tiled bakes"). */
daybake_status daybake_bake(const daybake_scene *scene, const daybake_bake_options *opt,
                            daybake_bake_result *result, daybake_error *err);

#ifdef __cplusplus
}
#endif
#endif
