/* Scenes and the bake: a scene (terrain, sun path, light, output) read from an INI preset with
 * `--set section.key=value` overrides, and daybake_bake, which runs the whole pipeline — sun path,
 * tracer, lightmap, colour management and every sink — for all frames or a range of them. */
#ifndef DAYBAKE_SCENE_H
#define DAYBAKE_SCENE_H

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

typedef struct daybake_scene {
  char name[128];                     /* preset file stem, "default" for the built-in scene */
  char base_dir[DAYBAKE_PATH_MAX];    /* folder relative paths in the preset resolve against */

  struct {
    char heightmap[DAYBAKE_PATH_MAX]; /* "" = generated terrain */
    int size;                         /* generated terrain: samples per side */
    uint64_t seed;
    double cell_size, cell_size_y;    /* metres; cell_size_y 0 = same as cell_size */
    double height_scale, height_offset;
    daybake_edge edge;
    int has_nodata;
    double nodata;
    int nodata_hole;                  /* 1: holes (no shadow, bake as 0); 0: fill (default) */
    double north_offset;              /* degrees: true azimuth of grid-up (subtracted from the sun
                                         azimuth); NAN = auto (the file's grid convergence, else 0) */
    int band;                         /* band (channel) of the heightmap file, 1-based */
    daybake_normal_alg normals;
    int tile;                         /* rows per tile of a tiled bake (daybake plan); 0 = whole */
    double memory_budget;             /* MiB a bake's window and frame buffers may take; 0 = none */
  } terrain;

  struct {
    daybake_sun_mode mode;
    double latitude, longitude, site_elevation;
    char timezone[64];
    char date[32];
    char start[32], end[32];
    double step;                      /* minutes; 0 when frames is used */
    int frames;
    double pressure, temperature;
    double delta_t;                   /* NaN = model */
    daybake_switch refraction;        /* auto: on for astronomical, off for keyframes */
    char keyframes[2048];
  } sun;

  struct {
    daybake_method method;
    double ambient;
    double sun_color[3], shadow_color[3];
    daybake_switch soft;
    daybake_switch curvature;
    double refraction_coefficient;    /* k of R_eff = R / (1 - k) */
    daybake_switch atmosphere;        /* sun colour and intensity from air mass */
    double turbidity;
    daybake_sky_mode sky;
    double horizon_tolerance;         /* degrees */
    double march_step;                /* cells */
  } light;

  struct {
    char dir[DAYBAKE_PATH_MAX];
    char images[DAYBAKE_PATH_MAX];    /* pattern relative to dir; "" = no image sequence */
    int image_bits;                   /* 0 = format default */
    char image_colorspace[64];
    char video[DAYBAKE_PATH_MAX];     /* relative to dir; "" = none */
    int video_size;                   /* longest side of the video in pixels; 0 = map size */
    char video_codec[16];
    double fps;
    int crf;                          /* -1 = encoder default */
    int64_t bitrate;                  /* 0 = use crf */
    char video_preset[32];
    char video_colorspace[64];
    int overlay;
    char texture_array[DAYBAKE_PATH_MAX]; /* comma-separated: *.ktx2, *.exr (stack), *.atlas.png */
    char texture_format[16];          /* auto, r8, rgba8_srgb, r16f, rgba16f */
    int mipmaps;
    char texture_colorspace[64];
    char ocio_config[DAYBAKE_PATH_MAX];
    char sun_hours[DAYBAKE_PATH_MAX];   /* GeoTIFF of hours of direct sun, relative to dir; "" none */
    char irradiation[DAYBAKE_PATH_MAX]; /* GeoTIFF of clear-sky direct irradiation, Wh/m^2; "" none */
  } output;

  /* Which keys a preset or --set gave (bit i = key i of daybake_scene_keys), so that values a
   * heightmap file declares are used unless the user set them. The built-in default scene's own
   * values count as not given. */
  uint64_t given[2];
} daybake_scene;

/* Every key with its type, default, unit and meaning, as printed by `daybake bake --keys` and
 * documented in the README's preset reference. */
typedef struct daybake_scene_key {
  const char *section, *key, *type, *default_value, *unit, *doc;
} daybake_scene_key;
const daybake_scene_key *daybake_scene_keys(int *count);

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

daybake_status daybake_bake(const daybake_scene *scene, const daybake_bake_options *opt,
                            daybake_bake_result *result, daybake_error *err);

#ifdef __cplusplus
}
#endif
#endif
