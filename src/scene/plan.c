/* daybake_plan_make: a bake as independent jobs, row strips (tiles) x frame ranges, each a
 * `daybake bake --frames A:B [--tile I/N] --stage --out PARTS/...` command, so any scheduler that
 * runs shell lines (Slurm job arrays, GNU parallel, a for loop) can run it; the plan is kept as
 * plan.json beside the parts for daybake_merge. Commands start with `cd CWD &&` so that the
 * relative paths of the preset and the --set overrides mean the same on every node of a cluster
 * with a shared file system. */
#define _XOPEN_SOURCE 700 /* realpath, getcwd */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <omp.h>

#include "core/internal.h"
#include "daybake/plan.h"
#include "manifest/json_reader.h"
#include "scene/bake_internal.h"
#include "scene/frame_internal.h"
#include "scene/plan_internal.h"
#include "scene/tile.h"

struct daybake_plan {
  char dir[DAYBAKE_PATH_MAX];
  int njobs;
  char *json, *commands, *merge;
  terrain_overview ov;          /* tiles > 1: the whole map's, written as DIR/overview.bin */
  char *identity;               /* what it was made from (tile_overview_identity) */
};

/* One shell word: single-quoted unless it is plainly safe, ' written as '\''. */
static void shell_word(db_buf *b, const char *s) {
  int plain = *s != 0;
  for (const char *p = s; *p; p++)
    if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=:,+@%", *p)) plain = 0;
  if (plain) { db_buf_puts(b, s); return; }
  db_buf_puts(b, "'");
  for (const char *p = s; *p; p++) {
    if (*p == '\'') db_buf_puts(b, "'\\''");
    else db_buf_printf(b, "%c", *p);
  }
  db_buf_puts(b, "'");
}

static daybake_status absolute(char *dst, size_t size, const char *cwd, const char *path, daybake_error *err) {
  int n = path[0] == '/' ? snprintf(dst, size, "%s", path) : snprintf(dst, size, "%.*s/%s", (int)(size / 2), cwd, path);
  if (n < 0 || (size_t)n >= size) return db_fail(err, DAYBAKE_E_INVALID, "plan: %s: path too long", path);
  return DAYBAKE_OK;
}

void plan_part_folder(char *dst, size_t size, const char *dir, int tile, int tiles, int first, int last) {
  if (tiles > 1) snprintf(dst, size, "%s/parts/t%04d_f%04d-%04d", dir, tile, first, last);
  else snprintf(dst, size, "%s/parts/f%04d-%04d", dir, first, last);
}

/* The argv of one job (or of the merge, job NULL) into an array and a shell line. */
typedef struct plan_job { int index, tile, first, last; char out[DAYBAKE_PATH_MAX + 64]; } plan_job;

static void job_argv(const daybake_plan_options *o, const char *preset_abs, const char *dir, int tiles,
                     const plan_job *j, db_buf *json, db_buf *line, const char *cwd) {
  const char *words[64 + 18];
  char frames[32], tile[32], maxf[32], threads[32], overview[DAYBAKE_PATH_MAX + 32];
  int n = 0;
  words[n++] = o->program && *o->program ? o->program : "daybake";
  if (!j) {
    words[n++] = "merge";
    words[n++] = dir;
  } else {
    words[n++] = "bake";
    if (preset_abs[0]) words[n++] = preset_abs;
    for (int i = 0; i < o->nsets && n < 64; i++) { words[n++] = "--set"; words[n++] = o->sets[i]; }
    snprintf(frames, sizeof frames, "%d:%d", j->first, j->last);
    words[n++] = "--frames";
    words[n++] = frames;
    if (tiles > 1) {
      snprintf(tile, sizeof tile, "%d/%d", j->tile, tiles);
      words[n++] = "--tile";
      words[n++] = tile;
      snprintf(overview, sizeof overview, "%s/" TILE_OVERVIEW_FILE, dir);
      words[n++] = "--overview";
      words[n++] = overview;
    }
    if (o->max_frames > 0) {
      snprintf(maxf, sizeof maxf, "%d", o->max_frames);
      words[n++] = "--max-frames";
      words[n++] = maxf;
    }
    if (o->threads > 0) {
      snprintf(threads, sizeof threads, "%d", o->threads);
      words[n++] = "--threads";
      words[n++] = threads;
    }
    words[n++] = "--stage";
    words[n++] = "--out";
    words[n++] = j->out;
    words[n++] = "--quiet";
  }
  db_buf_puts(line, "cd ");
  shell_word(line, cwd);
  db_buf_puts(line, " &&");
  db_buf_puts(json, "[");
  for (int i = 0; i < n; i++) {
    db_buf_puts(json, i ? ", " : "");
    db_buf_json_string(json, words[i]);
    db_buf_puts(line, " ");
    shell_word(line, words[i]);
  }
  db_buf_puts(json, "]");
}

daybake_status daybake_plan_make(const daybake_scene *scene, const daybake_plan_options *o, daybake_plan **out,
                                 daybake_error *err) {
  *out = NULL;
  daybake_status s = daybake_scene_validate(scene, err);
  if (s != DAYBAKE_OK) return s;
  int tiles = o->tiles > 1 ? o->tiles : 1;
  if (o->tiles < 0 || o->frames_per_job < 0 || o->ranges < 0)
    return db_fail(err, DAYBAKE_E_INVALID, "plan: --tiles, --frames-per-job and --ranges must be positive");
  if (o->frames_per_job > 0 && o->ranges > 0)
    return db_fail(err, DAYBAKE_E_INVALID, "plan: give --frames-per-job or --ranges, not both");
  char cwd[DAYBAKE_PATH_MAX];
  if (o->cwd) snprintf(cwd, sizeof cwd, "%s", o->cwd);
  else if (!getcwd(cwd, sizeof cwd)) return db_fail(err, DAYBAKE_E_IO, "plan: cannot read the current folder");

  /* The checks a bake makes before it writes anything: the heightmap's header, the sun frames. */
  daybake_scene *eff = db_alloc(1, sizeof *eff, err);
  if (!eff) return DAYBAKE_E_NOMEM;
  scene_geo geo;
  daybake_sun_frame *frames = NULL;
  int nframes = 0;
  char warning[512];
  s = scene_resolve_georef(scene, eff, &geo, NULL, NULL, err);
  if (s == DAYBAKE_OK) s = scene_sun_frames(eff, o->max_frames, &frames, &nframes, warning, sizeof warning, err);
  int rows = eff->terrain.heightmap[0] ? geo.g.height : eff->terrain.size;
  free(frames);
  scene_geo_free(&geo);
  if (s == DAYBAKE_OK && nframes < 1) s = db_fail(err, DAYBAKE_E_INVALID, "sun: the span yields no frames");
  /* Without --tiles: terrain.tile rows a tile, else the fewest tiles terrain.memory_budget allows
   * (as a bake that splits itself plans them, for --threads or this node's cores). */
  terrain_overview ov = {0};
  char *identity = NULL;
  if (s == DAYBAKE_OK && o->tiles == 0 && eff->terrain.tile > 0 && rows > 0)
    tiles = (int)(((long long)rows + eff->terrain.tile - 1) / eff->terrain.tile);
  else if (s == DAYBAKE_OK && o->tiles == 0 && eff->terrain.memory_budget > 0) {
    daybake_frame_options fo;
    daybake_frame_options_default(&fo);
    fo.threads = o->threads > 0 ? o->threads : omp_get_max_threads();
    fo.max_frames = o->max_frames;
    frame_tile_plan tp;
    s = frame_plan_tiles(scene, &fo, fo.threads, &tp, err);
    if (s == DAYBAKE_OK) { tiles = tp.tiles; if (tiles > 1) ov = tp.ov; else terrain_overview_free(&tp.ov); }
  }
  if (s == DAYBAKE_OK && rows > 0 && tiles > rows)
    s = db_fail(err, DAYBAKE_E_INVALID, "plan: --tiles %d: the map has only %d rows", tiles, rows);
  if (s == DAYBAKE_OK && tiles > 1) { /* what every tile job would refuse */
    tile_part tp = {0, tiles, 0, 1, 1, rows};
    s = tile_check_scene(eff, &tp, err);
  }
  int per = o->frames_per_job, ranges = o->ranges > 0 ? o->ranges : 1;
  if (s == DAYBAKE_OK && per > 0) ranges = (nframes + per - 1) / per;
  if (s == DAYBAKE_OK && ranges > nframes)
    s = db_fail(err, DAYBAKE_E_INVALID, "plan: --ranges %d: the day has only %d frames", ranges, nframes);
  char dir[DAYBAKE_PATH_MAX];
  if (s == DAYBAKE_OK) {
    const char *d = o->out_dir && *o->out_dir ? o->out_dir : eff->output.dir;
    char def[DAYBAKE_PATH_MAX];
    if (!*d) { snprintf(def, sizeof def, "output/%s", eff->name); d = def; }
    s = absolute(dir, sizeof dir, cwd, d, err);
  }
  /* The overview every tile job shares, made here once (the jobs would each read the whole map
   * for it), with the identity of the map and keys it was made from. */
  if (s == DAYBAKE_OK && tiles > 1) {
    terrain_source src;
    daybake_heightmap stats;
    if (ov.bmax) {
      terrain_overview made = ov;
      memset(&ov, 0, sizeof ov);
      s = tile_overview(eff, NULL, &made, &src, &ov, &stats, err);
      terrain_overview_free(&made);
    } else {
      s = tile_overview(eff, NULL, NULL, &src, &ov, &stats, err);
    }
    if (s == DAYBAKE_OK) s = tile_overview_identity(&src, &identity, err);
  }
  free(eff);
  if (s != DAYBAKE_OK) { terrain_overview_free(&ov); free(identity); return s; }

  char preset_abs[DAYBAKE_PATH_MAX] = "";
  if (o->preset) {
    char *r = realpath(o->preset, NULL);
    if (r) snprintf(preset_abs, sizeof preset_abs, "%s", r);
    else s = absolute(preset_abs, sizeof preset_abs, cwd, o->preset, err);
    free(r);
    if (s != DAYBAKE_OK) { terrain_overview_free(&ov); free(identity); return s; }
  }
  if (o->nsets > 64) {
    terrain_overview_free(&ov);
    free(identity);
    return db_fail(err, DAYBAKE_E_INVALID, "plan: more than 64 --set overrides");
  }

  db_buf j = {0}, lines = {0}, merge = {0}, mj = {0};
  db_buf_printf(&j, "{\n  \"plan_version\": 1,\n  \"daybake_version\": ");
  db_buf_json_string(&j, daybake_version());
  db_buf_puts(&j, ",\n  \"preset\": ");
  db_buf_json_string(&j, preset_abs);
  db_buf_puts(&j, ",\n  \"set\": [");
  for (int i = 0; i < o->nsets; i++) {
    db_buf_puts(&j, i ? ", " : "");
    db_buf_json_string(&j, o->sets[i]);
  }
  db_buf_puts(&j, "],\n  \"cwd\": ");
  db_buf_json_string(&j, cwd);
  db_buf_puts(&j, ",\n  \"dir\": ");
  db_buf_json_string(&j, dir);
  db_buf_printf(&j, ",\n  \"day_frames\": %d,\n  \"tiles\": %d,\n  \"ranges\": %d,\n  \"overview\": ", nframes, tiles, ranges);
  if (tiles > 1) {
    char ovpath[DAYBAKE_PATH_MAX + 32];
    snprintf(ovpath, sizeof ovpath, "%s/" TILE_OVERVIEW_FILE, dir);
    db_buf_json_string(&j, ovpath);
  } else {
    db_buf_puts(&j, "\"\"");
  }
  db_buf_puts(&j, ",\n  \"jobs\": [\n");
  int njobs = 0;
  for (int r = 0; r < ranges; r++) {
    int first = per > 0 ? r * per : (int)((long long)r * nframes / ranges);
    int last = per > 0 ? (first + per < nframes ? first + per : nframes) - 1 : (int)((long long)(r + 1) * nframes / ranges) - 1;
    for (int t = 0; t < tiles; t++) {
      plan_job job = {njobs, t, first, last, ""};
      plan_part_folder(job.out, sizeof job.out, dir, t, tiles, first, last);
      db_buf_printf(&j, "%s    {\"index\": %d, \"tile\": {\"index\": %d, \"count\": %d}, \"frames\": {\"first\": %d, \"last\": %d}, \"out\": ",
                    njobs ? ",\n" : "", njobs, t, tiles, first, last);
      db_buf_json_string(&j, job.out);
      db_buf_puts(&j, ",\n     \"argv\": ");
      db_buf line = {0};
      job_argv(o, preset_abs, dir, tiles, &job, &j, &line, cwd);
      db_buf_puts(&j, ",\n     \"command\": ");
      db_buf_json_string(&j, line.data ? line.data : "");
      db_buf_puts(&j, "}");
      db_buf_printf(&lines, "%s\n", line.data ? line.data : "");
      if (line.failed) lines.failed = 1;
      db_buf_free(&line);
      njobs++;
    }
  }
  job_argv(o, preset_abs, dir, tiles, NULL, &mj, &merge, cwd);
  db_buf_puts(&j, "\n  ],\n  \"merge_argv\": ");
  db_buf_puts(&j, mj.data ? mj.data : "[]");
  db_buf_puts(&j, ",\n  \"merge\": ");
  db_buf_json_string(&j, merge.data ? merge.data : "");
  db_buf_puts(&j, "\n}\n");
  daybake_plan *p = NULL;
  if (!j.failed && !lines.failed && !merge.failed && !mj.failed) p = calloc(1, sizeof *p);
  db_buf_free(&mj);
  if (!p) {
    db_buf_free(&j); db_buf_free(&lines); db_buf_free(&merge);
    terrain_overview_free(&ov);
    free(identity);
    return db_fail(err, DAYBAKE_E_NOMEM, "plan: out of memory");
  }
  p->ov = ov;
  p->identity = identity;
  snprintf(p->dir, sizeof p->dir, "%s", dir);
  p->njobs = njobs;
  p->json = j.data;
  p->commands = lines.data;
  p->merge = merge.data;
  *out = p;
  return DAYBAKE_OK;
}

int daybake_plan_job_count(const daybake_plan *p) { return p->njobs; }
const char *daybake_plan_json(const daybake_plan *p) { return p->json; }
const char *daybake_plan_commands(const daybake_plan *p) { return p->commands; }
const char *daybake_plan_merge_command(const daybake_plan *p) { return p->merge; }
const char *daybake_plan_dir(const daybake_plan *p) { return p->dir; }

daybake_status daybake_plan_write(const daybake_plan *p, const char *json_copy, daybake_error *err) {
  char path[DAYBAKE_PATH_MAX + 32];
  daybake_status s = db_mkdir_p(p->dir, err);
  /* the overview first: no job line names a file that is not there */
  snprintf(path, sizeof path, "%s/" TILE_OVERVIEW_FILE, p->dir);
  if (s == DAYBAKE_OK && p->ov.bmax) s = tile_overview_save(path, &p->ov, p->identity, err);
  snprintf(path, sizeof path, "%s/plan.json", p->dir);
  if (s == DAYBAKE_OK) s = db_write_file_atomic(path, p->json, strlen(p->json), err);
  snprintf(path, sizeof path, "%s/jobs.txt", p->dir);
  if (s == DAYBAKE_OK) s = db_write_file_atomic(path, p->commands, strlen(p->commands), err);
  if (s == DAYBAKE_OK && json_copy && *json_copy) {
    if ((s = db_mkdir_parents(json_copy, err)) == DAYBAKE_OK)
      s = db_write_file_atomic(json_copy, p->json, strlen(p->json), err);
  }
  return s;
}

void daybake_plan_free(daybake_plan *p) {
  if (!p) return;
  free(p->json);
  free(p->commands);
  free(p->merge);
  terrain_overview_free(&p->ov);
  free(p->identity);
  free(p);
}

daybake_status plan_load(const char *dir, db_json **out, daybake_error *err) {
  char path[DAYBAKE_PATH_MAX + 32];
  snprintf(path, sizeof path, "%s/plan.json", dir);
  daybake_status s = db_json_load_file(path, 64ll << 20, out, err);
  if (s == DAYBAKE_OK && (*out)->type != DB_JSON_OBJECT) {
    db_json_free(*out);
    *out = NULL;
    s = db_fail(err, DAYBAKE_E_FORMAT, "%s: not a plan (a JSON object)", path);
  }
  return s;
}

daybake_status daybake_plan_read_scene(const char *dir, daybake_plan_scene *o, daybake_error *err) {
  memset(o, 0, sizeof *o);
  db_json *pl;
  daybake_status s = plan_load(dir, &pl, err);
  if (s != DAYBAKE_OK) return s;
  const db_json *pre = db_json_member(pl, "preset"), *cwd = db_json_member(pl, "cwd"), *sets = db_json_member(pl, "set");
  if (!pre || pre->type != DB_JSON_STRING || !cwd || cwd->type != DB_JSON_STRING || !sets || sets->type != DB_JSON_ARRAY) {
    db_json_free(pl);
    return db_fail(err, DAYBAKE_E_FORMAT, "%s/plan.json: no \"preset\", \"cwd\" or \"set\"", dir);
  }
  snprintf(o->preset, sizeof o->preset, "%s", pre->string);
  snprintf(o->cwd, sizeof o->cwd, "%s", cwd->string);
  o->sets = calloc(sets->count + 1, sizeof *o->sets);
  for (size_t i = 0; o->sets && i < sets->count; i++) {
    if (sets->items[i].type != DB_JSON_STRING || !(o->sets[o->nsets] = strdup(sets->items[i].string))) break;
    o->nsets++;
  }
  int ok = o->sets && (size_t)o->nsets == sets->count;
  db_json_free(pl);
  if (!ok) {
    daybake_plan_scene_free(o);
    return db_fail(err, DAYBAKE_E_FORMAT, "%s/plan.json: \"set\" must be a list of strings", dir);
  }
  return DAYBAKE_OK;
}

void daybake_plan_scene_free(daybake_plan_scene *s) {
  for (int i = 0; s->sets && i < s->nsets; i++) free(s->sets[i]);
  free(s->sets);
  s->sets = NULL;
  s->nsets = 0;
}
