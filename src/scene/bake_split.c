/* A whole-map bake under terrain.memory_budget (README "Tiled bakes"): when the whole map's plan
 * is more than the budget, the bake splits itself into the fewest row strips whose every part's
 * plan fits (frame_plan_tiles, the planning `daybake plan` uses), bakes the parts one after the
 * other in this process into OUT/tiled_staging with the one overview it made, merges them with
 * daybake_merge into OUT (the bytes of a whole-map bake where the tiles are exact) and removes
 * the staging. A failure or Ctrl-C keeps the parts written so far, each with its manifest. */
#define _XOPEN_SOURCE 700 /* nftw */
#include <ftw.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <omp.h>

#include "core/internal.h"
#include "daybake/plan.h"
#include "scene/bake_internal.h"
#include "scene/bake_split.h"
#include "scene/frame_internal.h"
#include "scene/plan_internal.h"
#include "scene/scene_internal.h"

#define STAGING_NAME "tiled_staging"

int bake_split_wanted(const daybake_scene *scene, const daybake_bake_options *opt) {
  if (!scene || !(scene->terrain.memory_budget > 0)) return 0;
  return !opt || (opt->tile_count <= 1 && !opt->stage);
}

typedef struct split_ctx {
  const daybake_bake_options *opt;
  int part, parts, per_part;
} split_ctx;

/* The whole bake's progress: frames of the parts before this one, plus this one's. */
static void split_progress(void *user, const daybake_bake_progress *p) {
  const split_ctx *c = user;
  if (!c->opt->progress) return;
  daybake_bake_progress q = *p;
  q.done = c->part * c->per_part + p->done;
  q.total = c->parts * c->per_part;
  c->opt->progress(c->opt->user, &q);
}

/* The first part says what every part decides (models, tracer); later parts only their tile. */
static void split_notice(void *user, const char *text) {
  const split_ctx *c = user;
  if (!c->opt->notice) return;
  if (c->part == 0 || !strncmp(text, "tile ", 5) || !strncmp(text, "warning", 7)) c->opt->notice(c->opt->user, text);
}


static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
  (void)st; (void)ftw;
  return flag == FTW_DP ? rmdir(path) : unlink(path);
}

/* The staging folder is the split's own: removed whole (symlinks not followed). */
static int remove_tree(const char *dir) {
  struct stat st;
  if (lstat(dir, &st) != 0) return 0;
  return nftw(dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

static double peak_mib(void) {
  struct rusage ru;
  return getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_maxrss / 1024.0 : 0.0;
}

daybake_status bake_split(const daybake_scene *scene, const daybake_bake_options *opt_in, daybake_bake_result *result,
                          daybake_error *err) {
  if (result) memset(result, 0, sizeof *result);
  daybake_bake_options opt;
  if (opt_in) opt = *opt_in; else daybake_bake_options_default(&opt);
  if (opt.threads < 0) return db_fail(err, DAYBAKE_E_INVALID, "--threads: %d is not a thread count", opt.threads);
  int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  daybake_frame_options fo;
  daybake_frame_options_default(&fo);
  fo.threads = threads;
  fo.first_frame = opt.first_frame;
  fo.last_frame = opt.last_frame;
  fo.max_image_samples = opt.max_image_samples;
  fo.max_frames = opt.max_frames;
  frame_tile_plan tp;
  daybake_status s = frame_plan_tiles(scene, &fo, threads, &tp, err);
  if (s != DAYBAKE_OK) return s;
  double budget = scene->terrain.memory_budget;
  if (tp.tiles == 1) {
    terrain_overview_free(&tp.ov);
    db_notice(opt.notice, opt.user, "terrain.memory_budget: the whole map plans %.1f MiB, within the budget of %.1f MiB: baked whole",
           tp.whole_mib, budget);
    return bake_one(scene, &opt, NULL, result, err);
  }
  if (opt.first_frame >= 0 || opt.last_frame >= 0) {
    terrain_overview_free(&tp.ov);
    return db_fail(err, DAYBAKE_E_INVALID,
                   "terrain.memory_budget: the whole %d x %d map plans %.1f MiB, more than the budget of %.1f MiB; a "
                   "bake splits itself into tiles (%d here) only for the whole day: drop --frames, or run daybake plan "
                   "--tiles %d with frame ranges", tp.width, tp.height, tp.whole_mib, budget, tp.tiles, tp.tiles);
  }
  tile_part probe = {.index = 0, .count = tp.tiles};
  if ((s = tile_check_scene(scene, &probe, err)) != DAYBAKE_OK) {
    terrain_overview_free(&tp.ov);
    return db_fail_prefix(err, s, "terrain.memory_budget: the whole map plans %.1f MiB, more than the budget of %.1f "
                          "MiB, and cannot be split: ", tp.whole_mib, budget);
  }
  db_notice(opt.notice, opt.user, "terrain.memory_budget: the whole %d x %d map plans %.1f MiB, more than the budget of %.1f MiB: baked "
         "as %d tiles of %d..%d rows (the largest part, tile %d, plans %.1f MiB for %d window rows), then merged",
         tp.width, tp.height, tp.whole_mib, budget, tp.tiles, tp.height / tp.tiles, (tp.height + tp.tiles - 1) / tp.tiles,
         tp.part_index, tp.part_mib, tp.part_rows);

  char dir[DAYBAKE_PATH_MAX], staging[DAYBAKE_PATH_MAX + 32], part_dir[DAYBAKE_PATH_MAX + 96];
  if (opt.out_dir && *opt.out_dir) snprintf(dir, sizeof dir, "%s", opt.out_dir);
  else if (scene->output.dir[0]) snprintf(dir, sizeof dir, "%s", scene->output.dir);
  else snprintf(dir, sizeof dir, "output/%s", scene->name);
  snprintf(staging, sizeof staging, "%s/" STAGING_NAME, dir);
  /* The day's frames of OUT are locked while the parts are baked, so that no other bake of OUT
   * (a split one would remove this staging) runs beside it; the merge takes the lock itself. */
  struct stat dst;
  int existed = stat(dir, &dst) == 0, lock_fd = -1;
  if ((s = db_mkdir_p(dir, err)) == DAYBAKE_OK) s = db_folder_lock(dir, 0, tp.nframes - 1, &lock_fd, err);
  /* A staging folder left by an earlier split that failed is of no use to this one (its tiles
   * may differ): start afresh. */
  if (s == DAYBAKE_OK && remove_tree(staging) != 0)
    s = db_fail(err, DAYBAKE_E_IO, "%s: cannot remove the staging an earlier split left", staging);
  if (s != DAYBAKE_OK) {
    if (lock_fd >= 0) db_folder_unlock(dir, lock_fd, 1);
    if (!existed) rmdir(dir); /* only when empty */
    terrain_overview_free(&tp.ov);
    return s;
  }
  split_ctx sc = {&opt, 0, tp.tiles, tp.nframes};
  daybake_bake_result pr;
  for (int i = 0; i < tp.tiles && s == DAYBAKE_OK; i++) {
    daybake_bake_options po = opt;
    plan_part_folder(part_dir, sizeof part_dir, staging, i, tp.tiles, 0, tp.nframes - 1);
    po.tile_index = i;
    po.tile_count = tp.tiles;
    po.stage = 1;
    po.out_dir = part_dir;
    po.overview = NULL;
    po.progress = split_progress;
    po.notice = split_notice;
    po.user = &sc;
    sc.part = i;
    s = bake_one(scene, &po, &tp.ov, &pr, err);
    if (result) {
      result->frames_total = pr.frames_total;
      result->stats = pr.stats;
    }
    if (s != DAYBAKE_OK && result) {
      result->frames_written = pr.frames_written;
      snprintf(result->manifest, sizeof result->manifest, "%s", pr.manifest);
    }
  }
  terrain_overview_free(&tp.ov);
  db_folder_unlock(dir, lock_fd, 1);
  if (s != DAYBAKE_OK && !existed) { rmdir(staging); rmdir(dir); } /* only when empty */
  if (s != DAYBAKE_OK)
    return db_fail_prefix(err, s, "tile %d/%d of the split bake (the parts baked so far are kept in %s): ", sc.part,
                          tp.tiles, staging);

  daybake_merge_options mo = {0};
  mo.out_dir = dir;
  mo.max_image_samples = opt.max_image_samples;
  mo.max_frames = opt.max_frames;
  mo.notice = opt.notice;
  mo.user = opt.user;
  daybake_merge_result *mr = db_alloc(1, sizeof *mr, err);
  if (!mr) return DAYBAKE_E_NOMEM;
  s = daybake_merge(scene, staging, &mo, mr, err);
  if (s != DAYBAKE_OK) {
    if (mr->problems[0]) {
      size_t line = strcspn(mr->problems, "\n");
      db_fail_prefix(err, s, "%.*s: ", (int)(line < 400 ? line : 400), mr->problems);
    }
    free(mr);
    return db_fail_prefix(err, s, "merging the split bake's %d tiles (kept in %s): ", tp.tiles, staging);
  }
  if (result) {
    result->frames_written = mr->frames;
    snprintf(result->manifest, sizeof result->manifest, "%s", mr->manifest);
  }
  free(mr);
  if (remove_tree(staging) != 0) db_notice(opt.notice, opt.user, "warning: %s: could not remove the staging of the split bake", staging);
  db_notice(opt.notice, opt.user, "tiled bake: %d tiles merged into %s; peak memory %.1f MiB (the process's maximum resident set)",
         tp.tiles, dir, peak_mib());
  return DAYBAKE_OK;
}
