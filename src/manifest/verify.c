/* `daybake verify`: re-decodes every frame file a manifest lists and compares checksums, so a
 * user can tell whether a baked set on disk is still exactly what was baked. */
#define _XOPEN_SOURCE 700 /* realpath, fdopen under -std=c11 */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <limits.h>
#include <unistd.h>

#include "core/internal.h"
#include "daybake/encode.h"
#include "encode/oiio_image.h"
#include "manifest/checksum.h"
#include "manifest/manifest_internal.h"
#include "manifest/json_reader.h"

#define MANIFEST_MAX_BYTES_DEFAULT (256LL << 20)

/* A FIFO or device as the manifest is refused, not waited on; its size is bounded before the
 * buffer is allocated. */
static daybake_status read_text(const char *path, long long max_bytes, char **out, size_t *len, daybake_error *err) {
  int fd = -1;
  long long size = 0;
  daybake_status s = db_open_regular(path, 0, max_bytes, &fd, &size, err);
  if (s != DAYBAKE_OK) {
    if (s == DAYBAKE_E_INVALID) db_fail_prefix(err, s, "manifest size limit (max_manifest_bytes): ");
    return s;
  }
  FILE *f = fdopen(fd, "rb");
  if (!f) { close(fd); return db_fail(err, DAYBAKE_E_IO, "%s: cannot open: %s", path, strerror(errno)); }
  size_t n = (size_t)size;
  char *buf = db_alloc(n + 1, 1, err);
  if (!buf) { fclose(f); return DAYBAKE_E_NOMEM; }
  size_t got = fread(buf, 1, n, f);
  int failed = ferror(f);
  fclose(f);
  if (failed || got != n) { free(buf); return db_fail(err, DAYBAKE_E_IO, "%s: read failed", path); }
  buf[n] = 0;
  *out = buf;
  *len = n;
  return DAYBAKE_OK;
}

static void report_bad(daybake_verify_report *r, int index, const char *file) {
  size_t used = strlen(r->bad);
  char item[600];
  snprintf(item, sizeof item, "%s%d:%s", used ? "," : "", index, file);
  size_t n = strlen(item);
  if (used + n + 4 < sizeof r->bad) memcpy(r->bad + used, item, n + 1);
  else if (used + 4 < sizeof r->bad && (used < 3 || strcmp(r->bad + used - 3, "...") != 0))
    memcpy(r->bad + used, ",...", 5); /* the counts stay exact; only the list is cut */
}

static void report_detail(daybake_verify_report *r, int index, const char *file, const char *why) {
  size_t used = strlen(r->details);
  char line[1600];
  snprintf(line, sizeof line, "%d %s: %s\n", index, file, why);
  size_t n = strlen(line);
  if (used + n + 5 < sizeof r->details) memcpy(r->details + used, line, n + 1);
  else if (used + 5 <= sizeof r->details && (used < 4 || strcmp(r->details + used - 4, "...\n") != 0))
    memcpy(r->details + used, "...\n", 5);
}

static int is_hex32(const char *s) {
  if (strlen(s) != 32) return 0;
  for (int i = 0; i < 32; i++)
    if (!((s[i] >= '0' && s[i] <= '9') || (s[i] >= 'a' && s[i] <= 'f'))) return 0;
  return 1;
}

/* Why verify will not open `file` (a name from the manifest), or NULL: it must stay inside the
 * manifest's folder `base_real` (a resolved path) unless the caller allows more. */
static const char *outside_reason(const char *file, const char *path, const char *base_real) {
  if (file[0] == '/') return "an absolute path (refused; --allow-outside reads it)";
  if (db_has_dotdot(file)) return "a path with '..' (refused; --allow-outside reads it)";
  char real[PATH_MAX];
  if (!realpath(path, real)) return NULL; /* missing: reported as such when opened */
  size_t n = strlen(base_real);
  if (strncmp(real, base_real, n) != 0 || (real[n] != '/' && real[n] != 0))
    return "outside the manifest's folder through a symlink (refused; --allow-outside reads it)";
  return NULL;
}

daybake_status daybake_verify(const char *manifest_path, daybake_verify_report *report, daybake_error *err) {
  return daybake_verify_with(manifest_path, NULL, report, err);
}

daybake_status daybake_verify_with(const char *manifest_path, const daybake_verify_options *opt,
                                   daybake_verify_report *report, daybake_error *err) {
  daybake_verify_options o = {0};
  if (opt) o = *opt;
  memset(report, 0, sizeof *report);
  char *text = NULL;
  size_t len = 0;
  daybake_status s = read_text(manifest_path, o.max_manifest_bytes > 0 ? o.max_manifest_bytes : MANIFEST_MAX_BYTES_DEFAULT,
                               &text, &len, err);
  if (s != DAYBAKE_OK) return s;
  db_json *root = NULL;
  s = db_json_parse(text, len, manifest_path, &root, err);
  free(text);
  if (s != DAYBAKE_OK) return s;

  const db_json *frames = db_json_member(root, "frames");
  if (root->type != DB_JSON_OBJECT || !frames || frames->type != DB_JSON_ARRAY) {
    db_json_free(root);
    return db_fail(err, DAYBAKE_E_FORMAT, "%s: not a daybake manifest (no \"frames\" array)", manifest_path);
  }
  /* frame files are relative to the manifest's folder */
  char base[4096] = "";
  const char *slash = strrchr(manifest_path, '/');
  if (slash) {
    size_t n = (size_t)(slash - manifest_path) + 1;
    if (n >= sizeof base) { db_json_free(root); return db_fail(err, DAYBAKE_E_INVALID, "%s: path too long", manifest_path); }
    memcpy(base, manifest_path, n);
    base[n] = 0;
  }
  char base_real[PATH_MAX];
  if (!realpath(base[0] ? base : ".", base_real)) {
    db_json_free(root);
    return db_fail(err, DAYBAKE_E_IO, "%s: cannot resolve its folder: %s", manifest_path, strerror(errno));
  }
  const db_json *complete = db_json_member(root, "complete");
  report->complete = complete && complete->type == DB_JSON_TRUE;
  /* the whole manifest is checked before any file is decoded, so a malformed entry is an input
   * error (exit 2) and not a half-done verification */
  for (size_t i = 0; i < frames->count; i++) {
    const db_json *fr = &frames->items[i];
    const db_json *index = db_json_member(fr, "index"), *file = db_json_member(fr, "file");
    const db_json *sum = db_json_member(fr, "checksum"), *type = db_json_member(fr, "checksum_type");
    const char *problem = NULL;
    int ix;
    if (fr->type != DB_JSON_OBJECT) problem = "is not an object";
    else if (db_json_int(index, 0, INT_MAX, &ix) != 0)
      problem = "has no \"index\" that is an integer in 0 .. 2147483647";
    else if (file && file->type != DB_JSON_STRING) problem = "has a \"file\" that is not a string";
    else if (sum && (sum->type != DB_JSON_STRING || !is_hex32(sum->string)))
      problem = "has a \"checksum\" that is not 32 lowercase hex digits";
    else if (sum && !file) problem = "has a \"checksum\" but no \"file\"";
    else if (type && (type->type != DB_JSON_STRING || strcmp(type->string, "xxh3-128") != 0))
      problem = "has a \"checksum_type\" other than \"xxh3-128\"";
    if (problem) {
      size_t at = fr->offset;
      db_json_free(root);
      return db_fail(err, DAYBAKE_E_FORMAT, "%s: frames[%zu] (byte %zu) %s", manifest_path, i, at, problem);
    }
  }
  for (size_t i = 0; i < frames->count; i++) {
    const db_json *fr = &frames->items[i];
    const db_json *file = db_json_member(fr, "file"), *sum = db_json_member(fr, "checksum");
    int index = 0;
    db_json_int(db_json_member(fr, "index"), 0, INT_MAX, &index); /* checked above */
    report->frames++;
    if (!sum) continue; /* a frame only a video or texture array holds: nothing to decode here */
    report->checked++;
    char path[8192];
    if (file->string[0] == '/') snprintf(path, sizeof path, "%s", file->string);
    else snprintf(path, sizeof path, "%s%s", base, file->string);
    char hex[33];
    daybake_error ferr = {0};
    const char *refused = o.allow_outside ? NULL : outside_reason(file->string, path, base_real);
    if (refused) db_fail(&ferr, DAYBAKE_E_IO, "%s", refused);
    if (refused || db_checksum_image_file(path, !o.allow_outside, o.max_image_samples, hex, &ferr) != DAYBAKE_OK) {
      report->missing++;
      report_bad(report, index, file->string);
      char why[1200];
      snprintf(why, sizeof why, "missing or unreadable (%s)", ferr.message);
      for (char *c = why; *c; c++) if (*c == '\n') *c = ' ';
      report_detail(report, index, file->string, why);
    } else if (strcmp(hex, sum->string) != 0) {
      report->mismatched++;
      report_bad(report, index, file->string);
      report_detail(report, index, file->string, "checksum differs");
    }
  }
  db_json_free(root);
  if (report->mismatched || report->missing)
    return db_fail(err, DAYBAKE_E_MISMATCH, "%s: %d of %d frames differ, %d missing or unreadable", manifest_path,
                   report->mismatched, report->frames, report->missing);
  return DAYBAKE_OK;
}

daybake_verify_report *daybake_verify_report_create(void) { return calloc(1, sizeof(daybake_verify_report)); }
void daybake_verify_report_free(daybake_verify_report *report) { free(report); }
int daybake_verify_report_frames(const daybake_verify_report *r) { return r->frames; }
int daybake_verify_report_checked(const daybake_verify_report *r) { return r->checked; }
int daybake_verify_report_mismatched(const daybake_verify_report *r) { return r->mismatched; }
int daybake_verify_report_missing(const daybake_verify_report *r) { return r->missing; }
int daybake_verify_report_complete(const daybake_verify_report *r) { return r->complete; }
const char *daybake_verify_report_bad(const daybake_verify_report *r) { return r->bad; }
const char *daybake_verify_report_details(const daybake_verify_report *r) { return r->details; }
