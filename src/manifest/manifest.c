/* The bake manifest: scene, version, per-frame times, sun angles, files and checksums as JSON,
 * first written with the first frame (a previous bake's manifest stays until then) and
 * rewritten atomically as frames are added so an interrupted bake leaves a valid, honest file.
 * A rewrite costs the whole file, so rewriting after every frame would make a bake's manifest
 * work grow with the square of its frames: a frame triggers a rewrite while the frames list is
 * small (under REWRITE_ALWAYS_BYTES, a few hundred frames), then only when at least
 * REWRITE_PACING times the last rewrite's cost has passed since it, which keeps rewriting under
 * ~1/REWRITE_PACING of the bake's time. An error or interrupt still ends
 * with a full rewrite (close); only a crash (SIGKILL, power loss) can leave the most recent
 * frames written but unlisted, never a listed frame unwritten. */
#define _POSIX_C_SOURCE 200809L /* access, clock_gettime */
#include <math.h>
#include <unistd.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/internal.h"
#include "daybake/encode.h"
#include "manifest/json_reader.h"

typedef struct manifest_member { char *key; char *json; } manifest_member;

struct daybake_manifest {
  char *path;
  char *scene_json;
  manifest_member *members;
  size_t nmembers, cap_members;
  db_buf frames;   /* the frames array's entries, comma-separated, already rendered */
  int nframes;
  double last_end_s, last_cost_s; /* when the last rewrite finished and what it took */
};

#define REWRITE_PACING 8.0
#define REWRITE_ALWAYS_BYTES (64u << 10)

static double mono_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Scene and extra values are parsed before they are embedded, so a bad value is reported where
 * it comes from instead of producing a manifest nobody can read. */
static daybake_status check_json(const char *what, const char *json, int must_be_object, daybake_error *err) {
  db_json *v = NULL;
  daybake_status s = db_json_parse(json, strlen(json), what, &v, err);
  if (s != DAYBAKE_OK) return s;
  int ok = !must_be_object || v->type == DB_JSON_OBJECT;
  db_json_free(v);
  if (!ok) return db_fail(err, DAYBAKE_E_INVALID, "%s: must be a JSON object", what);
  return DAYBAKE_OK;
}

static void put_number(db_buf *b, double v) {
  if (isfinite(v)) db_buf_printf(b, "%.6f", v);
  else db_buf_puts(b, "null"); /* JSON has no NaN or infinity */
}

static daybake_status manifest_write(daybake_manifest *m, int complete, daybake_error *err) {
  db_buf b = {0};
  db_buf_puts(&b, "{\n  \"version\": ");
  db_buf_json_string(&b, daybake_version());
  db_buf_printf(&b, ",\n  \"complete\": %s,\n  \"scene\": %s", complete ? "true" : "false", m->scene_json);
  for (size_t i = 0; i < m->nmembers; i++) {
    db_buf_puts(&b, ",\n  ");
    db_buf_json_string(&b, m->members[i].key);
    db_buf_printf(&b, ": %s", m->members[i].json);
  }
  db_buf_printf(&b, ",\n  \"frame_count\": %d,\n  \"frames\": [", m->nframes);
  if (m->nframes) {
    db_buf_puts(&b, "\n");
    db_buf_puts(&b, m->frames.data);
    db_buf_puts(&b, "\n  ");
  }
  db_buf_puts(&b, "]\n}\n");
  daybake_status s;
  double t0 = mono_s();
  if (b.failed || m->frames.failed) s = db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory building the manifest", m->path);
  else s = db_write_file_atomic(m->path, b.data, b.len, err);
  db_buf_free(&b);
  m->last_end_s = mono_s();
  m->last_cost_s = m->last_end_s - t0;
  return s;
}

static void manifest_free(daybake_manifest *m) {
  if (!m) return;
  for (size_t i = 0; i < m->nmembers; i++) { free(m->members[i].key); free(m->members[i].json); }
  free(m->members);
  free(m->scene_json);
  free(m->path);
  db_buf_free(&m->frames);
  free(m);
}

static char *dup_text(const char *s, daybake_error *err) {
  size_t n = strlen(s) + 1;
  char *d = db_alloc(n, 1, err);
  if (d) memcpy(d, s, n);
  return d;
}

daybake_status daybake_manifest_open(const char *path, const char *scene_json, daybake_manifest **out,
                                     daybake_error *err) {
  *out = NULL;
  if (!path || !*path) return db_fail(err, DAYBAKE_E_INVALID, "manifest: no path given");
  if (!scene_json) scene_json = "{}";
  char what[600];
  snprintf(what, sizeof what, "%s: scene", path);
  daybake_status s = check_json(what, scene_json, 1, err);
  if (s != DAYBAKE_OK) return s;
  daybake_manifest *m = db_calloc(1, sizeof *m, err);
  if (!m) return DAYBAKE_E_NOMEM;
  if (!(m->path = dup_text(path, err)) || !(m->scene_json = dup_text(scene_json, err))) {
    manifest_free(m);
    return DAYBAKE_E_NOMEM;
  }
  /* Nothing is written yet: a bake that fails before its first frame leaves the folder's previous
   * manifest as it was. The folder is checked now, so that is found before any output. */
  if ((s = db_mkdir_parents(path, err)) != DAYBAKE_OK) {
    manifest_free(m);
    return s;
  }
  char folder[4096];
  const char *slash = strrchr(path, '/');
  snprintf(folder, sizeof folder, "%.*s", slash ? (int)(slash - path) : 1, slash ? path : ".");
  if (slash == path) snprintf(folder, sizeof folder, "/");
  if (access(folder, W_OK) != 0) {
    s = db_fail(err, DAYBAKE_E_IO, "%s: cannot write in %s: %s", path, folder, strerror(errno));
    manifest_free(m);
    return s;
  }
  *out = m;
  return DAYBAKE_OK;
}

static const char *reserved_keys[] = {"version", "complete", "scene", "frame_count", "frames"};

daybake_status daybake_manifest_set(daybake_manifest *m, const char *key, const char *json_value, daybake_error *err) {
  if (!key || !*key) return db_fail(err, DAYBAKE_E_INVALID, "%s: manifest member with an empty name", m->path);
  for (size_t i = 0; i < sizeof reserved_keys / sizeof *reserved_keys; i++)
    if (!strcmp(key, reserved_keys[i]))
      return db_fail(err, DAYBAKE_E_INVALID, "%s: manifest member '%s' is written by daybake itself", m->path, key);
  char what[700];
  snprintf(what, sizeof what, "%s: member '%s'", m->path, key);
  daybake_status s = check_json(what, json_value ? json_value : "", 0, err);
  if (s != DAYBAKE_OK) return s;
  char *json = dup_text(json_value, err);
  if (!json) return DAYBAKE_E_NOMEM;
  for (size_t i = 0; i < m->nmembers; i++) {
    if (!strcmp(m->members[i].key, key)) { /* replaced in place: the order of members stays stable */
      free(m->members[i].json);
      m->members[i].json = json;
      return DAYBAKE_OK;
    }
  }
  if (m->nmembers == m->cap_members) {
    size_t nc = m->cap_members ? m->cap_members * 2 : 4;
    manifest_member *p = realloc(m->members, nc * sizeof *p);
    if (!p) { free(json); return db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory", m->path); }
    m->members = p;
    m->cap_members = nc;
  }
  char *k = dup_text(key, err);
  if (!k) { free(json); return DAYBAKE_E_NOMEM; }
  m->members[m->nmembers++] = (manifest_member){k, json};
  return DAYBAKE_OK;
}

static int known_pixel_type(const char *t) {
  return !strcmp(t, "uint8") || !strcmp(t, "uint16") || !strcmp(t, "half") || !strcmp(t, "float");
}

daybake_status daybake_manifest_add_frame(daybake_manifest *m, const daybake_frame_info *info,
                                          const daybake_frame_record *record, daybake_error *err) {
  db_buf *b = &m->frames;
  if (m->nframes) db_buf_puts(b, ",\n");
  db_buf_printf(b, "    {\"index\": %d, \"utc\": ", info->index);
  db_buf_json_string(b, info->utc_text);
  db_buf_puts(b, ", \"utc_seconds\": ");
  if (isfinite(info->utc)) db_buf_printf(b, "%.3f", info->utc);
  else db_buf_puts(b, "null");
  db_buf_puts(b, ", \"local\": ");
  db_buf_json_string(b, info->local_text);
  db_buf_puts(b, ", \"azimuth\": ");
  put_number(b, info->azimuth_deg);
  db_buf_puts(b, ", \"elevation\": ");
  put_number(b, info->elevation_deg);
  if (record && record->file[0]) {
    db_buf_puts(b, ", \"file\": ");
    db_buf_json_string(b, record->file);
  }
  if (record && record->checksum[0]) {
    db_buf_puts(b, ", \"checksum\": ");
    db_buf_json_string(b, record->checksum);
    db_buf_puts(b, ", \"checksum_type\": \"xxh3-128\"");
    /* records from sinks that predate these fields may carry anything there */
    char type[sizeof record->pixel_type + 1];
    memcpy(type, record->pixel_type, sizeof record->pixel_type);
    type[sizeof record->pixel_type] = 0;
    if (known_pixel_type(type) && record->width > 0 && record->height > 0 && record->channels > 0)
      db_buf_printf(b, ", \"pixel_type\": \"%s\", \"channels\": %d, \"width\": %d, \"height\": %d", type,
                    record->channels, record->width, record->height);
  }
  db_buf_puts(b, "}");
  m->nframes++;
  if (b->len < REWRITE_ALWAYS_BYTES || mono_s() - m->last_end_s >= REWRITE_PACING * m->last_cost_s)
    return manifest_write(m, 0, err);
  return b->failed ? db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory building the manifest", m->path) : DAYBAKE_OK;
}

void daybake_manifest_discard(daybake_manifest *m) { manifest_free(m); }

daybake_status daybake_manifest_close(daybake_manifest *m, int complete, daybake_error *err) {
  if (!m) return DAYBAKE_OK;
  daybake_status s = manifest_write(m, complete, err);
  manifest_free(m);
  return s;
}
