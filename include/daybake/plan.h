/* A bake beyond one process: daybake_plan_make splits a scene's bake into independent jobs (row
 * strips x frame ranges), each a normal `daybake bake ... --stage` run into a folder of its own,
 * and daybake_merge joins the finished parts into one bake: the image sequence, the video, the
 * texture arrays, the sun-hours maps and one manifest, with the checksums a single-process bake
 * gives. The plan is kept as DIR/plan.json (and DIR/jobs.txt, one shell command per line), so a
 * merge knows every part it needs and the command that makes each. */
#ifndef DAYBAKE_PLAN_H
#define DAYBAKE_PLAN_H

#include "daybake/error.h"
#include "daybake/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct daybake_plan_options {
  const char *program;         /* the daybake program the commands start (NULL: "daybake") */
  const char *preset;          /* the preset file as given; NULL: the built-in default scene */
  const char *const *sets;     /* the --set overrides, in order */
  int nsets;
  int tiles;                   /* row strips (1: whole frames; 0: terrain.tile rows each, else
                                  the fewest terrain.memory_budget allows, else whole frames).
                                  With strips, the plan makes the whole map's overview once
                                  (DIR/overview.bin) and every job reads it (--overview) */
  int frames_per_job;          /* frames in each range (0: from ranges) */
  int ranges;                  /* frame ranges when frames_per_job is 0 (0: 1) */
  const char *out_dir;         /* the bake's folder (NULL: the scene's output.dir) */
  const char *cwd;             /* the folder relative paths are relative to (NULL: the current one) */
  int max_frames;              /* as daybake_bake_options.max_frames */
  int threads;                 /* each job's --threads (0: the bake's default, all cores) */
} daybake_plan_options;

typedef struct daybake_plan daybake_plan;

/* Checks the scene (the sun frames it yields included) and splits its bake into jobs. Nothing is
 * written. */
daybake_status daybake_plan_make(const daybake_scene *scene, const daybake_plan_options *opt, daybake_plan **out,
                                 daybake_error *err);
int daybake_plan_job_count(const daybake_plan *p);
/* The plan as JSON (README "Beyond one machine" documents its fields). */
const char *daybake_plan_json(const daybake_plan *p);
/* One shell command per job, in job order, each ending in '\n'. */
const char *daybake_plan_commands(const daybake_plan *p);
/* The command that merges the parts once every job has finished. */
const char *daybake_plan_merge_command(const daybake_plan *p);
/* The bake's folder (absolute). */
const char *daybake_plan_dir(const daybake_plan *p);
/* Writes DIR/plan.json and DIR/jobs.txt (safely: temp file, then rename), and the JSON also to
 * json_copy when not NULL. */
daybake_status daybake_plan_write(const daybake_plan *p, const char *json_copy, daybake_error *err);
void daybake_plan_free(daybake_plan *p);

/* What DIR/plan.json says the scene is: the preset (absolute, "" for the built-in scene), the
 * --set overrides and the folder they are relative to, for a caller to load the scene with
 * daybake_scene_load/daybake_scene_set from that folder. */
typedef struct daybake_plan_scene {
  char preset[DAYBAKE_PATH_MAX];
  char cwd[DAYBAKE_PATH_MAX];
  int nsets;
  char **sets;
} daybake_plan_scene;
/* DAYBAKE_E_IO when DIR has no plan.json. */
daybake_status daybake_plan_read_scene(const char *dir, daybake_plan_scene *out, daybake_error *err);
void daybake_plan_scene_free(daybake_plan_scene *s);

typedef struct daybake_merge_options {
  const char *out_dir;         /* NULL: DIR itself */
  int remove_staging;          /* 1: delete the parts' staging/ folders after a successful merge */
  long long max_image_samples; /* 0: DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT */
  int max_frames;              /* 0: DAYBAKE_MAX_FRAMES_DEFAULT */
  void (*notice)(void *user, const char *text);
  void *user;
} daybake_merge_options;

typedef struct daybake_merge_result {
  int parts;                   /* part manifests found */
  int frames;                  /* frames of the merged bake */
  int tiles;                   /* row strips each frame was baked in */
  char manifest[DAYBAKE_PATH_MAX * 2 + 32];
  /* When the parts do not make a whole bake: one line per problem, each naming the part (its
   * folder, tile and frames) and what is wrong, then "  rerun: COMMAND". */
  char problems[16384];
  /* What the merge holds for pixels (it prints it as its planned memory), one frame's size as a
   * merge that held whole frames held it, and the process's peak resident set at the end. */
  long long planned_bytes, frame_bytes, peak_bytes;
} daybake_merge_result;

/* Joins the parts of `scene`'s bake found in DIR (the parts a plan.json there lists, else every
 * manifest_*.json in DIR and in DIR/parts/ * /). Every part is checked first (one scene, version and
 * set of models; frame ranges disjoint and covering the day for every strip; each part complete;
 * every frame file decoding to its checksum; the staged lightmaps present): any failure returns
 * DAYBAKE_E_MISMATCH with result->problems filled and writes nothing. Then writes into the output
 * folder the image sequence (copied, or stitched from the strips), the video, texture arrays and
 * sun-hours maps (made by the bake's own sinks from the staged lightmaps) and manifest.json. */
daybake_status daybake_merge(const daybake_scene *scene, const char *dir, const daybake_merge_options *opt,
                             daybake_merge_result *result, daybake_error *err);

#ifdef __cplusplus
}
#endif
#endif
