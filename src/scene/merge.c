/* daybake_merge: the parts of a planned bake (frame ranges x row strips, each baked with --stage)
 * joined into one bake. Everything is checked before anything is written: the parts belong to one
 * scene, version and set of models; for every strip the ranges are disjoint and cover the day;
 * every part is complete and every frame file decodes to its checksum. A part that is missing,
 * failed or damaged is named with the command that bakes it again, and nothing is written.
 * Then the image sequence is copied (whole frames) or stitched by appending the strips' rows to
 * the open frame file, and the outputs made from the whole day (video, texture arrays, sun hours)
 * are made by the bake's own sinks from the staged float32 lightmaps, fed in rows strip by strip,
 * and the sun-hours sums, which hold exactly what a single-process bake hands them, so they come
 * out the same bytes. The merge holds a strip at a time, not a frame. */
#define _XOPEN_SOURCE 700 /* realpath, opendir, fdopen */
#include <dirent.h>
#include <errno.h>
#include <stdarg.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/internal.h"
#include "daybake/color.h"
#include "daybake/encode.h"
#include "daybake/plan.h"
#include "encode/encode_internal.h"
#include "manifest/checksum.h"
#include "manifest/json_reader.h"
#include "encode/oiio_image.h"
#include "scene/bake_internal.h"
#include "scene/plan_internal.h"
#include "scene/sun_hours.h"
#include "scene/tile.h"

#define PART_MANIFEST_MAX_BYTES (256ll << 20)
#define MAX_DAY_SINKS 8

typedef struct part {
  char folder[DAYBAKE_PATH_MAX * 2];
  char manifest[DAYBAKE_PATH_MAX * 2 + 300];
  db_json *m;
  const db_json *frames;          /* the manifest's frames, indexed by frame - first */
  int tile, tiles, row0, rows, width, height, first, last;
  const char *command;            /* the plan's command for it, or NULL */
  const char *staged;             /* its staged lightmaps' pattern (one %d), or NULL */
  const char *staged_sun_hours;   /* its staged sun-hours sums, or NULL */
} part;

typedef struct merge_ctx {
  const daybake_scene *sc;        /* with the heightmap's declared values */
  const daybake_merge_options *opt;
  daybake_merge_result *res;
  char dir[PATH_MAX];
  db_json *plan;
  char plan_dir[DAYBAKE_PATH_MAX];
  part *parts;
  int nparts, cap;
  int nframes, tiles, width, height, channels, deferred;
  db_json *want_scene;
  size_t problems_len;
  int nproblems;
} merge_ctx;

static void problem(merge_ctx *c, const char *what, const char *command, const char *fmt, ...) DB_PRINTF(4, 5);
static void problem(merge_ctx *c, const char *what, const char *command, const char *fmt, ...) {
  char why[2048];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(why, sizeof why, fmt, ap);
  va_end(ap);
  char line[8192];
  int n = snprintf(line, sizeof line, "%s: %s\n  rerun: %s\n", what, why, command);
  if (n < 0) return;
  c->nproblems++;
  size_t room = sizeof c->res->problems - c->problems_len;
  if ((size_t)n < room - 5) {
    memcpy(c->res->problems + c->problems_len, line, (size_t)n + 1);
    c->problems_len += (size_t)n;
  } else if (room > 5 && strcmp(c->res->problems + c->problems_len - (c->problems_len >= 4 ? 4 : 0), "...\n")) {
    memcpy(c->res->problems + c->problems_len, "...\n", 5);
    c->problems_len += 4;
  }
}

/* "PARTS/f0000-0011 (frames 0:11)" or with the strip: what a message calls a part. */
static void part_name(char *dst, size_t size, const char *folder, int tile, int tiles, int first, int last) {
  if (tiles > 1) snprintf(dst, size, "%s (tile %d/%d, frames %d:%d)", folder, tile, tiles, first, last);
  else snprintf(dst, size, "%s (frames %d:%d)", folder, first, last);
}

static void generic_command(char *dst, size_t size, const char *folder, int tile, int tiles, int first, int last) {
  char t[48] = "";
  if (tiles > 1) snprintf(t, sizeof t, " --tile %d/%d", tile, tiles);
  snprintf(dst, size, "daybake bake PRESET [--set ...] --frames %d:%d%s --stage --out %s", first, last, t, folder);
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* The manifest_*.json files of folder, sorted; *count of them. */
static char **list_manifests(const char *folder, int *count) {
  *count = 0;
  DIR *d = opendir(folder);
  if (!d) return NULL;
  char **names = NULL;
  int n = 0, cap = 0;
  struct dirent *e;
  while ((e = readdir(d))) {
    size_t len = strlen(e->d_name);
    if (strncmp(e->d_name, "manifest_", 9) || len < 14 || strcmp(e->d_name + len - 5, ".json")) continue;
    if (n == cap) {
      char **g = realloc(names, sizeof *names * (size_t)(cap = cap ? 2 * cap : 8));
      if (!g) break;
      names = g;
    }
    if (!(names[n] = strdup(e->d_name))) break;
    n++;
  }
  closedir(d);
  if (n) qsort(names, (size_t)n, sizeof *names, cmp_str);
  *count = n;
  return names;
}

static void free_names(char **names, int n) {
  for (int i = 0; i < n; i++) free(names[i]);
  free(names);
}

static int json_int(const db_json *obj, const char *key, int def) {
  int v;
  return db_json_int(db_json_member(obj, key), -1, 1 << 30, &v) == 0 ? v : def;
}

static const char *json_str(const db_json *obj, const char *key) {
  const db_json *v = db_json_member(obj, key);
  return v && v->type == DB_JSON_STRING ? v->string : NULL;
}

/* The first "section.key" at which two scene objects differ, for the message. */
static void scene_diff(const db_json *a, const db_json *b, char *out, size_t size) {
  snprintf(out, size, "the scene");
  for (size_t i = 0; a && i < a->count; i++) {
    const db_json *bv = db_json_member(b, a->keys[i]);
    if (db_json_equal(&a->items[i], bv)) continue;
    if (a->items[i].type == DB_JSON_OBJECT && bv && bv->type == DB_JSON_OBJECT) {
      for (size_t k = 0; k < a->items[i].count; k++)
        if (!db_json_equal(&a->items[i].items[k], db_json_member(bv, a->items[i].keys[k]))) {
          snprintf(out, size, "%s.%s", a->keys[i], a->items[i].keys[k]);
          return;
        }
    }
    snprintf(out, size, "%s", a->keys[i]);
    return;
  }
}

/* Opens one part manifest and checks it on its own (scene, version, range, strip, frames, files);
 * a part that fails is reported and not kept. */
static void add_part(merge_ctx *c, const char *folder, const char *manifest, const char *command,
                     int want_tile, int want_first, int want_last) {
  char name[DAYBAKE_PATH_MAX * 3];
  char generic[DAYBAKE_PATH_MAX * 5];
  part p;
  memset(&p, 0, sizeof p);
  snprintf(p.folder, sizeof p.folder, "%s", folder);
  snprintf(p.manifest, sizeof p.manifest, "%s/%s", folder, manifest);
  daybake_error e = {0};
  if (db_json_load_file(p.manifest, PART_MANIFEST_MAX_BYTES, &p.m, &e) != DAYBAKE_OK || p.m->type != DB_JSON_OBJECT) {
    if (want_first >= 0) {
      part_name(name, sizeof name, folder, want_tile, c->tiles, want_first, want_last);
      generic_command(generic, sizeof generic, folder, want_tile, c->tiles, want_first, want_last);
    } else {
      snprintf(name, sizeof name, "%s", p.manifest);
      snprintf(generic, sizeof generic, "the bake that wrote %.*s", (int)sizeof generic - 32, p.manifest);
    }
    problem(c, name, command ? command : generic, "unreadable manifest (%s)", e.message[0] ? e.message : "not a JSON object");
    db_json_free(p.m);
    return;
  }
  const db_json *range = db_json_member(p.m, "frames_range"), *tile = db_json_member(p.m, "tile");
  const db_json *terrain = db_json_member(p.m, "terrain");
  p.first = json_int(range, "first", -1);
  p.last = json_int(range, "last", -1);
  p.width = json_int(terrain, "width", -1);
  p.height = json_int(terrain, "height", -1);
  p.tile = 0;
  p.tiles = 1;
  p.row0 = 0;
  p.rows = p.height;
  if (tile) {
    p.tile = json_int(tile, "index", -1);
    p.tiles = json_int(tile, "count", -1);
    p.row0 = json_int(tile, "row0", -1);
    p.rows = json_int(tile, "rows", -1);
    p.width = json_int(tile, "width", p.width);
    p.height = json_int(tile, "height", p.height);
  }
  p.command = command;
  part_name(name, sizeof name, folder, p.tile, p.tiles, p.first, p.last);
  generic_command(generic, sizeof generic, folder, p.tile, p.tiles, p.first, p.last);
  const char *cmd = command ? command : generic;
  const char *version = json_str(p.m, "version");
  char diff[256];
  const db_json *complete = db_json_member(p.m, "complete");
  p.frames = db_json_member(p.m, "frames");
  int listed = p.frames && p.frames->type == DB_JSON_ARRAY ? (int)p.frames->count : 0;
  if (!version || strcmp(version, daybake_version())) {
    problem(c, name, cmd, "made by daybake %s, this is %s: bake every part with one version", version ? version : "?",
            daybake_version());
  } else if (!db_json_equal(db_json_member(p.m, "scene"), c->want_scene)) {
    scene_diff(c->want_scene, db_json_member(p.m, "scene"), diff, sizeof diff);
    problem(c, name, cmd, "baked from another scene (%s differs from the plan's)", diff);
  } else if (p.first < 0 || p.last < p.first || json_int(range, "day_frames", -1) != c->nframes) {
    problem(c, name, cmd, "its frame range is not one of this day's %d frames", c->nframes);
  } else if (p.tiles < 1 || p.tile < 0 || p.tile >= p.tiles || p.width < 1 || p.height < 1 || p.rows < 1 ||
             p.row0 != (int)((long long)p.tile * p.height / p.tiles) ||
             p.row0 + p.rows != (int)((long long)(p.tile + 1) * p.height / p.tiles)) {
    problem(c, name, cmd, "its \"tile\" is not a row strip of the map (rows [floor(I*H/N), floor((I+1)*H/N)))");
  } else if (!complete || complete->type != DB_JSON_TRUE) {
    problem(c, name, cmd, "incomplete: %d of %d frames listed (the job failed, was stopped or is still running)", listed,
            p.last - p.first + 1);
  } else if (listed != p.last - p.first + 1) {
    problem(c, name, cmd, "lists %d frames for %d:%d", listed, p.first, p.last);
  } else if (c->deferred && !(p.staged = json_str(db_json_member(p.m, "staging"), "pattern"))) {
    problem(c, name, cmd, "not staged (baked without --stage), so its video, texture arrays and sun hours cannot be merged");
  } else if (p.staged && (strncmp(p.staged, "staging/", 8) || db_has_dotdot(p.staged) || !strstr(p.staged, "%04d") ||
                          strchr(strstr(p.staged, "%04d") + 1, '%'))) {
    problem(c, name, cmd, "its staging pattern '%s' is not a staging/ file pattern with one %%04d", p.staged);
  } else if (want_first >= 0 && (p.first != want_first || p.last != want_last || p.tile != want_tile || p.tiles != c->tiles)) {
    problem(c, name, cmd, "the plan wants tile %d/%d, frames %d:%d here", want_tile, c->tiles, want_first, want_last);
  } else {
    /* Every frame: listed in order, its file decoding to its checksum, its staged lightmap there. */
    for (int k = 0; k < listed; k++) {
      const db_json *f = &p.frames->items[k];
      const char *file = json_str(f, "file"), *sum = json_str(f, "checksum");
      if (json_int(f, "index", -1) != p.first + k) {
        problem(c, name, cmd, "frame %d is not listed in order", p.first + k);
        break;
      }
      char path[DAYBAKE_PATH_MAX * 3], hex[33];
      if (c->sc->output.images[0]) {
        if (!file || !sum || db_has_dotdot(file) || file[0] == '/') {
          problem(c, name, cmd, "frame %d has no file and checksum inside the part", p.first + k);
          break;
        }
        snprintf(path, sizeof path, "%s/%s", folder, file);
        daybake_error fe = {0};
        if (db_checksum_image_file(path, 1, c->opt->max_image_samples, hex, &fe) != DAYBAKE_OK) {
          problem(c, name, cmd, "frame %d: %s", p.first + k, fe.message);
          break;
        }
        if (strcmp(hex, sum)) {
          problem(c, name, cmd, "frame %d: %s does not decode to its checksum (damaged)", p.first + k, file);
          break;
        }
      }
      if (c->deferred) {
        char rel[DAYBAKE_PATH_MAX];
        snprintf(rel, sizeof rel, p.staged, p.first + k);
        snprintf(path, sizeof path, "%s/%s", folder, rel);
        if (!db_file_readable(path)) {
          problem(c, name, cmd, "frame %d: the staged lightmap %s is missing", p.first + k, rel);
          break;
        }
      }
    }
    if (c->deferred && (c->sc->output.sun_hours[0] || c->sc->output.irradiation[0])) {
      const char *sh = p.staged_sun_hours = json_str(p.m, "staging_sun_hours");
      char path[DAYBAKE_PATH_MAX * 3];
      snprintf(path, sizeof path, "%s/%s", folder, sh ? sh : "");
      if (!sh || db_has_dotdot(sh) || !db_file_readable(path)) problem(c, name, cmd, "its staged sun hours are missing");
    }
  }
  if (c->nparts == c->cap) {
    part *g = realloc(c->parts, sizeof *g * (size_t)(c->cap = c->cap ? 2 * c->cap : 16));
    if (!g) { db_json_free(p.m); problem(c, name, cmd, "out of memory"); return; }
    c->parts = g;
  }
  c->parts[c->nparts++] = p;
}

/* The plan's jobs: each folder must hold its part. Folders are taken relative to the plan's dir,
 * so a bake folder moved as a whole still merges. */
static void find_planned_parts(merge_ctx *c) {
  const db_json *jobs = db_json_member(c->plan, "jobs");
  const char *pdir = json_str(c->plan, "dir");
  snprintf(c->plan_dir, sizeof c->plan_dir, "%s", pdir ? pdir : "");
  c->tiles = json_int(c->plan, "tiles", 1);
  for (size_t i = 0; jobs && jobs->type == DB_JSON_ARRAY && i < jobs->count; i++) {
    const db_json *j = &jobs->items[i];
    const char *out = json_str(j, "out"), *cmd = json_str(j, "command");
    int t = json_int(db_json_member(j, "tile"), "index", 0);
    int first = json_int(db_json_member(j, "frames"), "first", -1), last = json_int(db_json_member(j, "frames"), "last", -1);
    if (!out || !cmd) continue;
    char folder[DAYBAKE_PATH_MAX * 2];
    size_t pl = strlen(c->plan_dir);
    int fl = pl && !strncmp(out, c->plan_dir, pl) && out[pl] == '/' ? snprintf(folder, sizeof folder, "%s%s", c->dir, out + pl)
                                                                    : snprintf(folder, sizeof folder, "%s", out);
    if (fl < 0 || (size_t)fl >= sizeof folder) {
      problem(c, out, cmd, "the part's folder name is too long");
      continue;
    }
    int n;
    char **names = list_manifests(folder, &n);
    char name[DAYBAKE_PATH_MAX * 3];
    part_name(name, sizeof name, folder, t, c->tiles, first, last);
    if (n == 0) problem(c, name, cmd, "no manifest: the job has not run, or failed before its first frame");
    else if (n > 1) problem(c, name, cmd, "%d manifests where the plan puts one part: remove the stray ones", n);
    else add_part(c, folder, names[0], cmd, t, first, last);
    free_names(names, n);
  }
}

/* Without a plan: every part manifest in DIR and in DIR/parts/'s folders. */
static void find_parts(merge_ctx *c) {
  char folder[PATH_MAX + 300];
  int n;
  char **names = list_manifests(c->dir, &n);
  for (int i = 0; i < n; i++) add_part(c, c->dir, names[i], NULL, 0, -1, -1);
  free_names(names, n);
  snprintf(folder, sizeof folder, "%s/parts", c->dir);
  DIR *d = opendir(folder);
  if (!d) return;
  char **subs = NULL;
  int ns = 0, cap = 0;
  struct dirent *e;
  while ((e = readdir(d))) {
    if (e->d_name[0] == '.') continue;
    if (ns == cap) {
      char **g = realloc(subs, sizeof *subs * (size_t)(cap = cap ? 2 * cap : 16));
      if (!g) break;
      subs = g;
    }
    if (!(subs[ns] = strdup(e->d_name))) break;
    ns++;
  }
  closedir(d);
  if (ns) qsort(subs, (size_t)ns, sizeof *subs, cmp_str);
  for (int s = 0; s < ns; s++) {
    char sub[PATH_MAX + 600];
    snprintf(sub, sizeof sub, "%s/%s", folder, subs[s]);
    names = list_manifests(sub, &n);
    for (int i = 0; i < n; i++) add_part(c, sub, names[i], NULL, 0, -1, -1);
    free_names(names, n);
  }
  free_names(subs, ns);
}

/* Every strip's frames covered exactly once, and the parts agreeing on the map and the models. */
static void check_cover(merge_ctx *c) {
  if (c->nparts == 0) {
    if (!c->nproblems) problem(c, c->dir, "daybake plan PRESET --out DIR, then its jobs", "no part manifests (manifest_*.json) found");
    return;
  }
  const part *p0 = &c->parts[0];
  if (!c->plan) c->tiles = p0->tiles;
  c->width = p0->width;
  c->height = p0->height;
  const db_json *models0 = db_json_member(p0->m, "models");
  c->channels = json_int(models0, "channels", 0);
  char name[DAYBAKE_PATH_MAX * 3], generic[DAYBAKE_PATH_MAX * 5];
  int *owner = calloc((size_t)c->tiles * (size_t)c->nframes, sizeof *owner);
  if (!owner) { problem(c, c->dir, "daybake merge again", "out of memory"); return; }
  for (int i = 0; i < c->nparts; i++) {
    const part *p = &c->parts[i];
    part_name(name, sizeof name, p->folder, p->tile, p->tiles, p->first, p->last);
    generic_command(generic, sizeof generic, p->folder, p->tile, p->tiles, p->first, p->last);
    const char *cmd = p->command ? p->command : generic;
    if (p->tiles != c->tiles || p->width != c->width || p->height != c->height) {
      problem(c, name, cmd, "a %d x %d map in %d strips, where %s has %d x %d in %d", p->width, p->height, p->tiles,
              p0->folder, c->width, c->height, c->tiles);
      continue;
    }
    if (!db_json_equal(db_json_member(p->m, "models"), models0)) {
      problem(c, name, cmd, "its models (\"models\") differ from %s's: the parts were baked with other settings", p0->folder);
      continue;
    }
    for (int f = p->first; f <= p->last && f < c->nframes; f++) {
      int *o = &owner[(size_t)p->tile * c->nframes + f];
      if (*o) {
        problem(c, name, cmd, "frame %d of tile %d is also in %s: remove one of the two", f, p->tile, c->parts[*o - 1].folder);
        break;
      }
      *o = i + 1;
    }
  }
  /* Gaps a plan's missing jobs do not already explain. */
  if (!c->plan)
    for (int t = 0; t < c->tiles; t++)
      for (int f = 0; f < c->nframes; f++) {
        if (owner[(size_t)t * c->nframes + f]) continue;
        int g = f;
        while (g + 1 < c->nframes && !owner[(size_t)t * c->nframes + g + 1]) g++;
        part_name(name, sizeof name, "(no part)", t, c->tiles, f, g);
        char folder[PATH_MAX + 64];
        snprintf(folder, sizeof folder, "%s/parts/f%04d-%04d", c->dir, f, g);
        generic_command(generic, sizeof generic, folder, t, c->tiles, f, g);
        problem(c, name, generic, "no part holds these frames");
        f = g;
      }
  free(owner);
}

/* Which part holds (tile, frame): found by the cover check. */
static const part *part_of(const merge_ctx *c, int tile, int frame) {
  for (int i = 0; i < c->nparts; i++) {
    const part *p = &c->parts[i];
    if (p->tile == tile && frame >= p->first && frame <= p->last) return p;
  }
  return NULL;
}

/* A byte-for-byte copy to a temp file beside dst, renamed over it when complete. */
static daybake_status copy_file(const char *src, const char *dst, daybake_error *err) {
  int in;
  long long size;
  daybake_status s = db_open_regular(src, 1, 0, &in, &size, err);
  if (s != DAYBAKE_OK) return s;
  if ((s = db_mkdir_parents(dst, err)) != DAYBAKE_OK) { close(in); return s; }
  db_tempfile t;
  if ((s = db_temp_open(dst, &t, err)) != DAYBAKE_OK) { close(in); return s; }
  char buf[1 << 16];
  for (;;) {
    ssize_t r = read(in, buf, sizeof buf);
    if (r == 0) break;
    if (r < 0 && errno == EINTR) continue;
    ssize_t w = 0;
    while (r > 0 && w < r) {
      ssize_t k = write(t.fd, buf + w, (size_t)(r - w));
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) { r = -1; break; }
      w += k;
    }
    if (r < 0) {
      int e = errno;
      close(in);
      db_temp_discard(&t);
      return db_fail(err, DAYBAKE_E_IO, "%s: cannot copy to %s: %s", src, dst, strerror(e));
    }
  }
  close(in);
  return db_temp_commit(&t, dst, err);
}

/* A part's strip, decoded: either copied into its rows of a whole frame (dst), or handed to `take`
 * as it is (the reader's buffer), so a merge holds one strip, not a frame. */
typedef daybake_status (*strip_take)(void *ctx, const void *pixels, int rows, daybake_error *err);

typedef struct strip_read {
  void *dst;                /* the whole frame, or NULL: take */
  size_t row_bytes;
  int row0, rows, width, channels;
  db_pixel_type type;
  int seen;
  const char *path;
  daybake_error *err;
  int bad;
  strip_take take;
  void *take_ctx;
  daybake_status taken;
} strip_read;

static int strip_visit(void *ctx, int subimage, const db_image *im) {
  strip_read *r = ctx;
  if (subimage > 0) return 1;
  r->seen = 1;
  if (im->width != r->width || im->height != r->rows || im->channels != r->channels || im->type != r->type) {
    db_fail(r->err, DAYBAKE_E_FORMAT, "%s: %d x %d x %d %s, where the strip is %d x %d x %d %s", r->path, im->width,
            im->height, im->channels, db_pixel_type_name(im->type), r->width, r->rows, r->channels,
            db_pixel_type_name(r->type));
    r->bad = 1;
    return 1;
  }
  if (r->dst) memcpy((char *)r->dst + (size_t)r->row0 * r->row_bytes, im->pixels, (size_t)r->rows * r->row_bytes);
  else if ((r->taken = r->take(r->take_ctx, im->pixels, r->rows, r->err)) != DAYBAKE_OK) return 1;
  return 0;
}

static daybake_status read_strip_to(const part *p, const char *rel, void *dst, strip_take take, void *take_ctx,
                                    db_pixel_type type, int channels, daybake_error *err) {
  char path[DAYBAKE_PATH_MAX * 3];
  snprintf(path, sizeof path, "%s/%s", p->folder, rel);
  strip_read r = {dst, (size_t)p->width * (size_t)channels * db_pixel_type_size(type), p->row0, p->rows, p->width,
                  channels, type, 0, path, err, 0, take, take_ctx, DAYBAKE_OK};
  daybake_status s = db_image_read(path, strip_visit, &r, err);
  if (s != DAYBAKE_OK) return s;
  if (r.taken != DAYBAKE_OK) return r.taken;
  if (r.bad) return err ? err->status : DAYBAKE_E_FORMAT;
  if (!r.seen) return db_fail(err, DAYBAKE_E_FORMAT, "%s: no image", path);
  return DAYBAKE_OK;
}

/* Reads the strip of frame `index` at path (pattern relative to the part) into its rows of dst. */
static daybake_status read_strip(const part *p, const char *rel, void *dst, db_pixel_type type, int channels,
                                 daybake_error *err) {
  return read_strip_to(p, rel, dst, NULL, NULL, type, channels, err);
}

/* Hands a strip to `take` (NULL dst): the reader's buffer is the only copy. */
static daybake_status stream_strip(const part *p, const char *rel, strip_take take, void *ctx, db_pixel_type type,
                                   int channels, daybake_error *err) {
  return read_strip_to(p, rel, NULL, take, ctx, type, channels, err);
}

static int pixel_type_of(const char *name, db_pixel_type *t) {
  for (int i = DB_PIXEL_U8; i <= DB_PIXEL_FLOAT; i++)
    if (name && !strcmp(name, db_pixel_type_name((db_pixel_type)i))) { *t = (db_pixel_type)i; return 0; }
  return -1;
}

/* One stitched frame file being written: each part's strip is checked against its part's checksum
 * (the file may have changed since the checks), then appended to the file and to the frame's
 * checksum. */
typedef struct image_out {
  db_image_stream *out;
  db_checksum_stream *sum;
  size_t elem, row_count;
  char name[DAYBAKE_PATH_MAX * 3];
  const char *want;
} image_out;

static daybake_status image_take(void *ctx, const void *pixels, int rows, daybake_error *err) {
  image_out *o = ctx;
  char hex[33];
  size_t count = (size_t)rows * o->row_count;
  db_checksum_pixels(pixels, count, o->elem, hex);
  if (!o->want || strcmp(hex, o->want)) return db_fail(err, DAYBAKE_E_MISMATCH, "%s: changed since it was checked", o->name);
  db_checksum_stream_add(o->sum, pixels, count, o->elem);
  return db_image_stream_rows(o->out, pixels, rows, err);
}

/* Frame f of the image sequence into the output folder; rec gets what the manifest lists. */
static daybake_status merge_image(merge_ctx *c, const char *out, int f, const daybake_frame_info *info,
                                  const scene_geo *geo, daybake_frame_record *rec, daybake_error *err) {
  const part *p = part_of(c, 0, f);
  const db_json *fr = &p->frames->items[f - p->first];
  const char *file = json_str(fr, "file"), *sum = json_str(fr, "checksum");
  char dst[PATH_MAX + DAYBAKE_PATH_MAX + 8], src[DAYBAKE_PATH_MAX * 3];
  snprintf(rec->file, sizeof rec->file, c->sc->output.images, f);
  snprintf(dst, sizeof dst, "%s/%s", out, rec->file);
  snprintf(rec->pixel_type, sizeof rec->pixel_type, "%s", json_str(fr, "pixel_type") ? json_str(fr, "pixel_type") : "");
  rec->channels = json_int(fr, "channels", 0);
  rec->width = c->width;
  rec->height = c->height;
  if (c->tiles == 1) {
    snprintf(rec->checksum, sizeof rec->checksum, "%s", sum);
    snprintf(src, sizeof src, "%s/%s", p->folder, file);
    char a[PATH_MAX], b[PATH_MAX];
    if (realpath(src, a) && realpath(dst, b) && !strcmp(a, b)) return DAYBAKE_OK; /* the part baked it in place */
    return copy_file(src, dst, err);
  }
  db_pixel_type type;
  if (pixel_type_of(rec->pixel_type, &type) != 0 || rec->channels < 1 || rec->channels > 4)
    return db_fail(err, DAYBAKE_E_FORMAT, "%s: frame %d: no pixel type and channels", p->manifest, f);
  /* Strip by strip, in row order, into one open file: the file and the frame's checksum (over the
   * concatenated rows, the same bytes as the whole frame) are the ones a whole-frame write makes. */
  const char *space = c->sc->output.image_colorspace[0] ? c->sc->output.image_colorspace
                      : db_has_ext(rec->file, ".exr") ? "lin_rec709" : "srgb_texture";
  db_image_attr attrs[DB_FRAME_ATTRS];
  daybake_heightmap holes;
  memset(&holes, 0, sizeof holes);
  holes.holes = (size_t)json_int(db_json_member(c->parts[0].m, "terrain"), "holes", 0);
  daybake_raster_geo g;
  db_image im = {.width = c->width, .height = c->height, .channels = rec->channels, .type = type, .pixels = NULL,
                 .attrs = attrs, .geo = scene_raster_geo(geo, &holes, c->sc->terrain.nodata_hole, &g)};
  im.nattrs = db_frame_attrs(info, space, attrs);
  image_out o = {NULL, db_checksum_stream_new(), db_pixel_type_size(type), (size_t)c->width * (size_t)rec->channels, "", NULL};
  if (!o.sum) return db_fail(err, DAYBAKE_E_NOMEM, "frame %d: cannot allocate the hash state", f);
  daybake_status s = db_mkdir_parents(dst, err);
  if (s == DAYBAKE_OK) s = db_image_stream_open(dst, &im, db_has_ext(dst, ".exr") ? "zip" : NULL, &o.out, err);
  for (int t = 0; s == DAYBAKE_OK && t < c->tiles; t++) {
    const part *q = part_of(c, t, f);
    const db_json *qf = &q->frames->items[f - q->first];
    o.want = json_str(qf, "checksum");
    snprintf(o.name, sizeof o.name, "%s/%s", q->folder, json_str(qf, "file"));
    s = stream_strip(q, json_str(qf, "file"), image_take, &o, type, rec->channels, err);
  }
  if (s == DAYBAKE_OK) {
    s = db_image_stream_commit(o.out, err);
    db_checksum_stream_end(o.sum, rec->checksum);
  } else {
    db_image_stream_discard(o.out);
    db_checksum_stream_free(o.sum);
  }
  return s;
}

/* The whole frame's scene-linear lightmap from the parts' staged strips. */
static daybake_status staged_lightmap(merge_ctx *c, int f, float *lm, daybake_error *err) {
  char rel[DAYBAKE_PATH_MAX];
  for (int t = 0; t < c->tiles; t++) {
    const part *p = part_of(c, t, f);
    snprintf(rel, sizeof rel, p->staged, f);
    daybake_status s = read_strip(p, rel, lm, DB_PIXEL_FLOAT, c->channels, err);
    if (s != DAYBAKE_OK) return s;
  }
  return DAYBAKE_OK;
}

static int deferred_outputs(const daybake_scene *sc) {
  const char *v[4] = {sc->output.video, sc->output.texture_array, sc->output.sun_hours, sc->output.irradiation};
  for (int i = 0; i < 4; i++) {
    const char *s = v[i];
    while (*s == ' ' || *s == ',') s++;
    if (*s) return 1;
  }
  return 0;
}

static void free_ctx(merge_ctx *c) {
  for (int i = 0; i < c->nparts; i++) db_json_free(c->parts[i].m);
  free(c->parts);
  db_json_free(c->plan);
  db_json_free(c->want_scene);
}

static void remove_staging(const merge_ctx *c) {
  for (int i = 0; i < c->nparts; i++) {
    const part *p = &c->parts[i];
    char path[DAYBAKE_PATH_MAX * 3];
    for (int f = p->first; p->staged && f <= p->last; f++) {
      char rel[DAYBAKE_PATH_MAX];
      snprintf(rel, sizeof rel, p->staged, f);
      snprintf(path, sizeof path, "%s/%s", p->folder, rel);
      unlink(path);
    }
    if (p->staged_sun_hours) {
      snprintf(path, sizeof path, "%s/%s", p->folder, p->staged_sun_hours);
      unlink(path);
    }
    snprintf(path, sizeof path, "%s/staging", p->folder);
    rmdir(path); /* only when empty */
  }
}

/* The merged bake's manifest members that the parts share, copied from the first part. */
static daybake_status copy_member(daybake_manifest *m, const db_json *from, const char *key, daybake_error *err) {
  const db_json *v = db_json_member(from, key);
  if (!v) return DAYBAKE_OK;
  db_buf b = {0};
  db_json_write(&b, v);
  daybake_status s = b.failed || !b.data ? db_fail(err, DAYBAKE_E_NOMEM, "manifest: out of memory")
                                         : daybake_manifest_set(m, key, b.data, err);
  db_buf_free(&b);
  return s;
}

/* A staged strip handed to every sink that takes rows, in row order. */
typedef struct rows_out {
  daybake_sink **sinks;
  int nsinks, y;
  const daybake_frame *frame;
} rows_out;

static daybake_status rows_take(void *ctx, const void *pixels, int rows, daybake_error *err) {
  rows_out *r = ctx;
  for (int k = 0; k < r->nsinks; k++) {
    daybake_status s = daybake_sink_add_rows(r->sinks[k], r->frame, r->y, rows, pixels, err);
    if (s != DAYBAKE_OK) return db_fail_prefix(err, s, "frame %d: %s: ", r->frame->info.index, daybake_sink_name(r->sinks[k]));
  }
  r->y += rows;
  return DAYBAKE_OK;
}

/* What the merge holds for pixels, the figure it prints as its planned memory: the largest strip
 * as decoded (a stitched frame's stored type; a staged float lightmap), the outputs' own buffers
 * (the video's picture in float, planar and packed copies and YUV frame; KTX2's rows and, with
 * mipmaps, two whole levels; the atlas canvas; the EXR stack's half frame), a whole float frame
 * for a sink that takes only whole frames (none of the bake's), and the sun-hours maps' strip (its
 * int64 sums, one map's row of floats and, with holes, its heights; the overview `hole_ov` they
 * are loaded by). *frame = one frame's bytes as a merge of whole frames held them (the float
 * lightmap and the stitched frame). */
static double planned_bytes(const merge_ctx *c, int by_rows, int nsinks, int cols, int rows, const terrain_overview *hole_ov,
                            double *frame) {
  const daybake_scene *sc = c->sc;
  double W = c->width, H = c->height, ch = c->channels, strip = 0;
  for (int i = 0; i < c->nparts; i++)
    if (c->parts[i].rows > strip) strip = c->parts[i].rows;
  double img = 0, bytes = 0;
  *frame = 0;
  if (sc->output.images[0] && c->nparts && c->parts[0].frames && c->parts[0].frames->count) {
    const db_json *f0 = &c->parts[0].frames->items[0];
    db_pixel_type t;
    int ich = json_int(f0, "channels", 1);
    img = pixel_type_of(json_str(f0, "pixel_type"), &t) == 0 ? (double)db_pixel_type_size(t) * ich : 4.0 * ich;
    bytes += c->tiles > 1 ? strip * W * img : 65536;
    *frame += W * H * img;
  }
  if (nsinks > 0) {
    *frame += W * H * ch * 4;
    bytes += by_rows ? strip * W * ch * 4 : W * H * ch * 4;
    if (sc->output.video[0]) {
      double longest = W > H ? W : H, k = sc->output.video_size > 0 && longest > sc->output.video_size ? sc->output.video_size / longest : 1;
      double pic = (W * k + 2) * (H * k + 2);
      bytes += pic * ch * 4 + pic * 3 * 2 + pic * 2; /* float picture, packed RGB, YUV frame */
      if (k < 1 && ch == 3) bytes += pic * 3 * 4 + (by_rows ? strip : H) * W * 3 * 4; /* planes and slice */
    }
    if (sc->output.texture_array[0]) {
      /* KTX2 (sink_ktx2.c): the rows being encoded (RGBA float and stored); with mipmaps level 0
       * and a level in RGBA float and the largest mip level's copies. An atlas (sink_stack.c): its
       * canvas of every frame in 8 bits; multi-part EXR: one frame in half. */
      if (strstr(sc->output.texture_array, ".ktx2")) {
        bytes += (by_rows ? strip : H) * W * (16 + 8);
        if (sc->output.mipmaps) bytes += W * H * 2 * 16 + W * H / 4 * (16 + 8);
      }
      if (cols > 0) bytes += (double)cols * rows * W * H * ch;
      if (strstr(sc->output.texture_array, ".exr")) bytes += W * H * ch * 2 + (by_rows ? strip : H) * W * ch * 4;
    }
  }
  if (sc->output.sun_hours[0] || sc->output.irradiation[0]) {
    int maps = (sc->output.sun_hours[0] != 0) + (sc->output.irradiation[0] != 0);
    bytes += strip * W * (8.0 * maps + 4); /* an int64 sum a map, and the floats stored */
    if (hole_ov) bytes += strip * W * 4 + (double)terrain_overview_bytes(hole_ov);
  }
  return bytes;
}


/* 1 when the sun-hours maps mark holes (NoData): the map has holes kept as holes, as the parts'
 * manifests say. */
static int sun_hours_holes(const merge_ctx *c) {
  return c->sc->terrain.nodata_hole && c->nparts && json_int(db_json_member(c->parts[0].m, "terrain"), "holes", 0) > 0;
}

/* The map's overview, by which a strip's rows of the heightmap are loaded to find its holes: the
 * plan's (checked against the map's files) or made in one streamed pass. It must describe the map
 * the parts were baked from. */
static daybake_status hole_overview(const merge_ctx *c, terrain_source *src, terrain_overview *ov, daybake_error *err) {
  char file[PATH_MAX + 32] = "";
  if (c->plan) {
    snprintf(file, sizeof file, "%s/" TILE_OVERVIEW_FILE, c->dir);
    if (!db_file_readable(file)) file[0] = 0;
  }
  daybake_status s = tile_overview_make(c->sc, file, NULL, src, ov, err);
  if (s != DAYBAKE_OK) return s;
  size_t holes = (size_t)json_int(db_json_member(c->parts[0].m, "terrain"), "holes", 0);
  if (ov->width != c->width || ov->height != c->height || ov->missing != holes) {
    daybake_status m = db_fail(err, DAYBAKE_E_MISMATCH, "terrain.heightmap: %d x %d samples with %zu holes, where the parts "
                               "were baked from %d x %d with %zu: the map changed since", ov->width, ov->height,
                               ov->missing, c->width, c->height, holes);
    terrain_overview_free(ov);
    return m;
  }
  return DAYBAKE_OK;
}

/* The sun-hours and irradiation maps strip by strip: each strip's sums are the staged sums of the
 * parts that cover it (its frame ranges), converted and appended to both files, with the strip's
 * rows of the heightmap for its holes; only a strip is held. */
static daybake_status write_sun_hours_strips(merge_ctx *c, const char *hours, const char *irradiation,
                                             const daybake_raster_geo *geo, const char *span, const terrain_source *src,
                                             const terrain_overview *hole_ov, daybake_error *err) {
  int strip = 0;
  for (int i = 0; i < c->nparts; i++)
    if (c->parts[i].rows > strip) strip = c->parts[i].rows;
  sun_hours_stream *out;
  daybake_status s = sun_hours_stream_open(hours, irradiation, c->width, c->height, strip, hole_ov != NULL, geo, span,
                                           &out, err);
  if (s != DAYBAKE_OK) return s;
  char path[DAYBAKE_PATH_MAX * 3 + 8];
  for (int t = 0; s == DAYBAKE_OK && t < c->tiles; t++) {
    const part *first = part_of(c, t, 0);
    if (!first) { s = db_fail(err, DAYBAKE_E_INTERNAL, "sun hours: no part holds tile %d", t); break; }
    s = sun_hours_strip_begin(out, first->row0, first->rows, err);
    for (int i = 0; s == DAYBAKE_OK && i < c->nparts; i++) {
      const part *p = &c->parts[i];
      if (p->tile != t) continue;
      snprintf(path, sizeof path, "%s/%s", p->folder, p->staged_sun_hours);
      s = sun_hours_strip_add(out, path, err);
    }
    daybake_heightmap win;
    memset(&win, 0, sizeof win);
    if (s == DAYBAKE_OK && hole_ov &&
        (s = terrain_window_load(src, hole_ov, first->row0, first->rows, c->opt->max_image_samples, &win, err)) != DAYBAKE_OK)
      db_fail_prefix(err, s, "terrain.heightmap: ");
    if (s == DAYBAKE_OK) s = sun_hours_strip_write(out, hole_ov ? win.h : NULL, err);
    daybake_heightmap_free(&win);
  }
  if (s == DAYBAKE_OK) s = sun_hours_stream_commit(out, err);
  sun_hours_stream_free(out);
  return s;
}

static daybake_status write_merged(merge_ctx *c, const char *out, const daybake_sun_frame *frames, const scene_geo *geo,
                                   daybake_error *err) {
  const daybake_scene *sc = c->sc;
  daybake_sink *sinks[MAX_DAY_SINKS];
  int nsinks = 0, cols = 0, rows = 0, lock_fd = -1, listed = 0, by_rows = 1;
  daybake_color_config *color = NULL;
  daybake_manifest *man = NULL;
  float *lm = NULL;
  int sun_maps = sc->output.sun_hours[0] || sc->output.irradiation[0];
  terrain_source tsrc;
  terrain_overview hole_ov;
  memset(&hole_ov, 0, sizeof hole_ov);
  int have_ov = 0;
  scene_models models;
  memset(&models, 0, sizeof models);
  models.channels = c->channels;
  char path[PATH_MAX + DAYBAKE_PATH_MAX + 32];
  const char *shn[2] = {sc->output.sun_hours, sc->output.irradiation};
  char shp[2][PATH_MAX + DAYBAKE_PATH_MAX + 8];
  daybake_status s = db_mkdir_p(out, err);
  if (s == DAYBAKE_OK) s = db_folder_lock(out, 0, c->nframes - 1, &lock_fd, err);
  if (s == DAYBAKE_OK && c->deferred) {
    if ((s = daybake_color_config_open(sc->output.ocio_config[0] ? sc->output.ocio_config : NULL, &color, err)) != DAYBAKE_OK)
      db_fail_prefix(err, s, "output.ocio_config: ");
    else
      s = scene_open_day_outputs(sc, &models, out, c->width, c->height, c->nframes, color, sinks, &nsinks, &cols, &rows, err);
    if (s == DAYBAKE_OK && cols > 0) {
      double samples = (double)cols * c->width * (double)rows * c->height;
      long long limit = c->opt->max_image_samples > 0 ? c->opt->max_image_samples : DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
      if (samples > (double)limit)
        s = db_fail(err, DAYBAKE_E_INVALID, "output.texture_array: the atlas would be %.4g samples, more than the image "
                    "size limit of %lld samples (--max-image-samples)", samples, limit);
    }
    /* Frames go to the sinks strip by strip when every sink takes rows (all of the bake's do); a
     * sink that takes only whole frames gets the whole float frame stacked from the strips. */
    for (int k = 0; k < nsinks; k++)
      if (!daybake_sink_takes_rows(sinks[k])) by_rows = 0;
    if (s == DAYBAKE_OK && nsinks > 0 && !by_rows &&
        !(lm = db_alloc((size_t)c->width * (size_t)c->height * (size_t)c->channels, sizeof(float), err)))
      s = db_fail_prefix(err, DAYBAKE_E_NOMEM, "a %d x %d lightmap: ", c->width, c->height);
  }
  /* Holes get NoData in the sun-hours maps: that needs the heightmap's own samples, a strip's
   * rows at a time. */
  if (s == DAYBAKE_OK && sun_maps && sun_hours_holes(c) && (s = hole_overview(c, &tsrc, &hole_ov, err)) == DAYBAKE_OK)
    have_ov = 1;
  if (s == DAYBAKE_OK) {
    double frame, bytes = planned_bytes(c, by_rows, nsinks, cols, rows, have_ov ? &hole_ov : NULL, &frame);
    c->res->planned_bytes = (long long)bytes;
    c->res->frame_bytes = (long long)frame;
    db_notice(c->opt->notice, c->opt->user, "merge: %d x %d map in %d strip(s); planned memory %.2f MiB (one frame %.2f MiB; %s)", c->width, c->height,
           c->tiles, bytes / 1048576.0, frame / 1048576.0,
           nsinks > 0 && !by_rows ? "whole frames for an output that takes no rows"
           : c->tiles > 1 ? "strip by strip" : "frames copied");
  }
  if (s == DAYBAKE_OK) {
    int n = snprintf(c->res->manifest, sizeof c->res->manifest, "%s/manifest.json", out);
    if (n < 0 || (size_t)n >= sizeof c->res->manifest) s = db_fail(err, DAYBAKE_E_INVALID, "%s: path too long", out);
    snprintf(path, sizeof path, "%s", c->res->manifest);
    char *scene_json = s == DAYBAKE_OK ? daybake_scene_to_json(sc) : NULL;
    if (s == DAYBAKE_OK)
      s = scene_json ? daybake_manifest_open(path, scene_json, &man, err) : db_fail(err, DAYBAKE_E_NOMEM, "manifest: out of memory");
    free(scene_json);
  }
  const db_json *m0 = c->nparts ? c->parts[0].m : NULL;
  if (s == DAYBAKE_OK) s = copy_member(man, m0, "models", err);
  if (s == DAYBAKE_OK) s = copy_member(man, m0, "terrain", err);
  if (s == DAYBAKE_OK) {
    char buf[256];
    const char *method = json_str(db_json_member(m0, "frames_range"), "method");
    snprintf(buf, sizeof buf, "{\"first\": 0, \"last\": %d, \"day_frames\": %d, \"channels\": %d, \"method\": \"%s\"}",
             c->nframes - 1, c->nframes, c->channels, method ? method : "");
    s = daybake_manifest_set(man, "frames_range", buf, err);
  }
  if (s == DAYBAKE_OK) s = copy_member(man, m0, "georef", err);
  if (s == DAYBAKE_OK && cols > 0) {
    char buf[128];
    snprintf(buf, sizeof buf, "{\"columns\": %d, \"rows\": %d}", cols, rows);
    s = daybake_manifest_set(man, "atlas", buf, err);
  }
  if (s == DAYBAKE_OK) {
    char buf[64];
    snprintf(buf, sizeof buf, "{\"parts\": %d, \"tiles\": %d}", c->nparts, c->tiles);
    s = daybake_manifest_set(man, "merged", buf, err);
  }
  for (int f = 0; s == DAYBAKE_OK && f < c->nframes; f++) {
    daybake_frame_info info;
    scene_frame_info(&frames[f], f, &info);
    daybake_frame_record rec;
    memset(&rec, 0, sizeof rec);
    if (sc->output.images[0] && (s = merge_image(c, out, f, &info, geo, &rec, err)) != DAYBAKE_OK) break;
    if (nsinks > 0 && by_rows) {
      daybake_frame fr = {info, c->width, c->height, c->channels, NULL};
      rows_out ro = {sinks, nsinks, 0, &fr};
      for (int t = 0; s == DAYBAKE_OK && t < c->tiles; t++) {
        const part *p = part_of(c, t, f);
        char rel[DAYBAKE_PATH_MAX];
        snprintf(rel, sizeof rel, p->staged, f);
        s = stream_strip(p, rel, rows_take, &ro, DB_PIXEL_FLOAT, c->channels, err);
      }
      if (s != DAYBAKE_OK) break;
    } else if (lm) {
      if ((s = staged_lightmap(c, f, lm, err)) != DAYBAKE_OK) break;
      daybake_frame fr = {info, c->width, c->height, c->channels, lm};
      for (int k = 0; s == DAYBAKE_OK && k < nsinks; k++) {
        daybake_frame_record ignored;
        if ((s = daybake_sink_add_frame(sinks[k], &fr, &ignored, err)) != DAYBAKE_OK)
          db_fail_prefix(err, s, "frame %d: %s: ", f, daybake_sink_name(sinks[k]));
      }
      if (s != DAYBAKE_OK) break;
    }
    if ((s = daybake_manifest_add_frame(man, &info, sc->output.images[0] ? &rec : NULL, err)) != DAYBAKE_OK) break;
    listed++;
  }
  for (int k = 0; s == DAYBAKE_OK && k < nsinks; k++)
    if ((s = daybake_sink_finish(sinks[k], err)) != DAYBAKE_OK) db_fail_prefix(err, s, "%s: ", daybake_sink_name(sinks[k]));
  if (s == DAYBAKE_OK && sun_maps) {
    daybake_raster_geo g;
    char span[128];
    snprintf(span, sizeof span, "%s .. %s (%d frames)", frames[0].utc_text, frames[c->nframes - 1].utc_text, c->nframes);
    daybake_heightmap holes;
    memset(&holes, 0, sizeof holes);
    holes.holes = (size_t)json_int(db_json_member(m0, "terrain"), "holes", 0);
    for (int i = 0; i < 2; i++) snprintf(shp[i], sizeof shp[i], "%s/%s", out, shn[i]);
    s = write_sun_hours_strips(c, shn[0][0] ? shp[0] : NULL, shn[1][0] ? shp[1] : NULL, scene_raster_geo(geo, &holes, 0, &g),
                               span, &tsrc, have_ov ? &hole_ov : NULL, err);
    if (s == DAYBAKE_OK) {
      db_buf j = {0};
      db_buf_puts(&j, "{\"hours\": ");
      db_buf_json_string(&j, shn[0]);
      db_buf_puts(&j, ", \"irradiation\": ");
      db_buf_json_string(&j, shn[1]);
      db_buf_puts(&j, "}");
      s = j.failed ? db_fail(err, DAYBAKE_E_NOMEM, "manifest: out of memory") : daybake_manifest_set(man, "sun_hours", j.data, err);
      db_buf_free(&j);
    }
  }
  if (s != DAYBAKE_OK) {
    for (int k = 0; k < nsinks; k++) daybake_sink_abort(sinks[k]);
    if (man) {
      daybake_error ignored;
      if (listed) daybake_manifest_close(man, 0, &ignored);
      else daybake_manifest_discard(man);
      man = NULL;
    }
  } else if (man) {
    s = daybake_manifest_close(man, 1, err);
    man = NULL;
  }
  for (int k = 0; k < nsinks; k++) daybake_sink_free(sinks[k]);
  daybake_color_config_free(color);
  if (have_ov) terrain_overview_free(&hole_ov);
  free(lm);
  if (lock_fd >= 0) db_folder_unlock(out, lock_fd, 1);
  return s;
}

daybake_status daybake_merge(const daybake_scene *scene, const char *dir, const daybake_merge_options *opt_in,
                             daybake_merge_result *res_in, daybake_error *err) {
  daybake_merge_options opt;
  if (opt_in) opt = *opt_in; else memset(&opt, 0, sizeof opt);
  daybake_merge_result local, *res = res_in ? res_in : &local;
  memset(res, 0, sizeof *res);
  daybake_status s = daybake_scene_validate(scene, err);
  if (s != DAYBAKE_OK) return s;
  merge_ctx c;
  memset(&c, 0, sizeof c);
  c.opt = &opt;
  c.res = res;
  if (!realpath(dir, c.dir)) return db_fail(err, DAYBAKE_E_IO, "%s: %s", dir, strerror(errno));
  daybake_scene *eff = db_alloc(1, sizeof *eff, err);
  if (!eff) return DAYBAKE_E_NOMEM;
  scene_geo geo;
  daybake_sun_frame *frames = NULL;
  char warning[512];
  s = scene_resolve_georef(scene, eff, &geo, opt.notice, opt.user, err);
  if (s == DAYBAKE_OK) s = scene_sun_frames(eff, opt.max_frames, &frames, &c.nframes, warning, sizeof warning, err);
  if (s == DAYBAKE_OK && c.nframes < 1) s = db_fail(err, DAYBAKE_E_INVALID, "sun: the span yields no frames");
  char *want = s == DAYBAKE_OK ? daybake_scene_to_json(eff) : NULL;
  if (s == DAYBAKE_OK && !want) s = db_fail(err, DAYBAKE_E_NOMEM, "scene: out of memory");
  if (s == DAYBAKE_OK) s = db_json_parse(want, strlen(want), "the scene", &c.want_scene, err);
  free(want);
  c.sc = eff;
  c.deferred = deferred_outputs(eff);
  c.tiles = 1;
  if (s == DAYBAKE_OK) {
    char pp[PATH_MAX + 16];
    struct stat sb;
    snprintf(pp, sizeof pp, "%s/plan.json", c.dir);
    if (lstat(pp, &sb) != 0) find_parts(&c);
    else if ((s = plan_load(c.dir, &c.plan, err)) == DAYBAKE_OK) find_planned_parts(&c);
  }
  if (s == DAYBAKE_OK) check_cover(&c);
  res->parts = c.nparts;
  res->frames = c.nframes;
  res->tiles = c.tiles;
  if (s == DAYBAKE_OK && c.nproblems)
    s = db_fail(err, DAYBAKE_E_MISMATCH, "%s: %d problem(s) with the parts; nothing was written", c.dir, c.nproblems);
  char out[PATH_MAX + 8];
  snprintf(out, sizeof out, "%s", opt.out_dir && *opt.out_dir ? opt.out_dir : c.dir);
  long long limit = opt.max_image_samples > 0 ? opt.max_image_samples : DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
  if (s == DAYBAKE_OK && (double)c.width * (double)c.height > (double)limit) /* before anything is written */
    s = db_fail(err, DAYBAKE_E_INVALID, "%s: the merged frames would be %d x %d samples, more than the image size "
                "limit of %lld (--max-image-samples; frames are streamed, so the limit bounds time, not memory)",
                c.dir, c.width, c.height, limit);
  if (s == DAYBAKE_OK) s = write_merged(&c, out, frames, &geo, err);
  if (s == DAYBAKE_OK) {
    daybake_verify_report *vr = daybake_verify_report_create();
    daybake_verify_options vo = {0};
    vo.max_image_samples = opt.max_image_samples; /* the frames this merge was allowed to write */
    daybake_status vs = vr ? daybake_verify_with(res->manifest, &vo, vr, err)
                           : db_fail(err, DAYBAKE_E_NOMEM, "verify: out of memory");
    daybake_verify_report_free(vr);
    if (vs != DAYBAKE_OK) s = db_fail_prefix(err, vs, "the merged manifest does not verify: ");
  }
  if (s == DAYBAKE_OK && opt.remove_staging) remove_staging(&c);
  struct rusage ru;
  if (s == DAYBAKE_OK && getrusage(RUSAGE_SELF, &ru) == 0) {
    res->peak_bytes = (long long)ru.ru_maxrss * 1024;
    db_notice(c.opt->notice, c.opt->user, "merge: peak memory %.1f MiB (the process's maximum resident set)", ru.ru_maxrss / 1024.0);
  }
  free(frames);
  scene_geo_free(&geo);
  free_ctx(&c);
  free(eff);
  return s;
}
