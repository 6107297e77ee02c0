/* Manifest JSON (well-formed after every frame, atomic) and verify: passes on a fresh bake, then
 * names the frame whose pixels changed, whose file is corrupt or gone; malformed manifests are
 * input errors naming the file and byte. Runs the CLI too when it has been built. */
#include <stdint.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daybake/encode.h"
#include "manifest/manifest_internal.h"
#include "manifest/json_reader.h"
#include "encode/oiio_image.h"
#include "test.h"

#define W 16
#define H 9
#define FRAMES 3

static db_json *load(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) { CHECK_MSG(0, "cannot open %s", path); return NULL; }
  static char text[1 << 16];
  size_t n = fread(text, 1, sizeof text, f);
  fclose(f);
  db_json *v = NULL;
  daybake_error err = {0};
  CHECK_OK(db_json_parse(text, n, path, &v, &err), &err);
  return v;
}

static void write_text(const char *path, const char *text) {
  FILE *f = fopen(path, "wb");
  fputs(text, f);
  fclose(f);
}

typedef struct copy { db_image im; unsigned char data[W * H * 8]; } copy;
static int keep(void *ctx, int sub, const db_image *im) {
  copy *c = ctx;
  c->im = *im;
  memcpy(c->data, im->pixels, (size_t)im->width * im->height * im->channels * db_pixel_type_size(im->type));
  c->im.pixels = c->data;
  c->im.name = NULL;
  return 0;
}

static int run_cli(const char *args) {
  const char *bin = getenv("DAYBAKE_BIN");
  char cmd[8192];
  snprintf(cmd, sizeof cmd, "'%s' verify %s >/dev/null 2>&1", bin, args);
  int rc = system(cmd);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

int main(void) {
  const char *dir = test_tmpdir("encode_manifest");
  char manifest[4096];
  snprintf(manifest, sizeof manifest, "%s/manifest.json", dir);
  daybake_error err = {0};

  daybake_manifest *m = NULL;
  CHECK(daybake_manifest_open(manifest, "{\"name\": ", &m, &err) == DAYBAKE_E_FORMAT && m == NULL);
  CHECK(strstr(err.message, "scene") != NULL);
  CHECK(daybake_manifest_open(manifest, "[1]", &m, &err) == DAYBAKE_E_INVALID);
  CHECK_OK(daybake_manifest_open(manifest, "{\"name\": \"test \\\"scene\\\"\", \"frames\": 3}", &m, &err), &err);
  if (!m) return test_done();
  /* Nothing on disk until the first frame: a bake that fails before it keeps a previous manifest. */
  CHECK(access(manifest, F_OK) != 0);
  db_json *v;
  CHECK(daybake_manifest_set(m, "atlas", "{\"columns\": 2,", &err) == DAYBAKE_E_FORMAT);
  CHECK(daybake_manifest_set(m, "frames", "[]", &err) == DAYBAKE_E_INVALID);
  CHECK_OK(daybake_manifest_set(m, "atlas", "{\"columns\": 1}", &err), &err);
  CHECK_OK(daybake_manifest_set(m, "atlas", "{\"columns\": 2, \"rows\": 2}", &err), &err);
  CHECK_OK(daybake_manifest_set(m, "models", "[\"sweep\"]", &err), &err);

  daybake_image_options opt = {.dir = dir, .pattern = "frames/f_%03d.png"};
  daybake_sink *sink = NULL;
  CHECK_OK(daybake_sink_images_open(&opt, &sink, &err), &err);
  static float px[W * H];
  for (int k = 0; k < FRAMES && sink; k++) {
    for (int i = 0; i < W * H; i++) px[i] = (float)((i + 5 * k) % 17) / 16.0f;
    daybake_frame f = {.width = W, .height = H, .channels = 1, .pixels = px};
    f.info.index = 10 + k;
    f.info.utc = 1782015120.0 + 600 * k;
    snprintf(f.info.utc_text, sizeof f.info.utc_text, "2026-06-21T04:%02d:00Z", 12 + 10 * k);
    snprintf(f.info.local_text, sizeof f.info.local_text, "2026-06-21T06:%02d:00+02:00", 12 + 10 * k);
    f.info.azimuth_deg = 61.25 + k;
    f.info.elevation_deg = k == 2 ? NAN : 3.5 * k;
    daybake_frame_record rec;
    CHECK_OK(daybake_sink_add_frame(sink, &f, &rec, &err), &err);
    CHECK_OK(daybake_manifest_add_frame(m, &f.info, &rec, &err), &err);
    /* after every frame: complete = false, well-formed, the frames so far, no temp file */
    v = load(manifest);
    const db_json *frames = v ? db_json_member(v, "frames") : NULL;
    CHECK(frames && frames->type == DB_JSON_ARRAY && (int)frames->count == k + 1);
    CHECK(v && db_json_member(v, "complete")->type == DB_JSON_FALSE);
    db_json_free(v);
    CHECK(test_temps_left(manifest) == 0);
  }
  /* a frame without a file (e.g. only in a video) is listed without a checksum */
  daybake_frame_info only_video = {.index = 99, .utc_text = "2026-06-21T20:00:00Z"};
  daybake_frame_record none;
  memset(&none, 0, sizeof none);
  CHECK_OK(daybake_manifest_add_frame(m, &only_video, &none, &err), &err);
  CHECK_OK(daybake_sink_finish(sink, &err), &err);
  daybake_sink_free(sink);

  /* atomic: when the rewrite cannot happen (a non-empty folder stands at its name), the error
   * names the file and no temp file is left */
  char kept[4200], inside[4300];
  snprintf(kept, sizeof kept, "%s.kept", manifest);
  snprintf(inside, sizeof inside, "%s/x", manifest);
  CHECK(rename(manifest, kept) == 0 && mkdir(manifest, 0777) == 0 && mkdir(inside, 0777) == 0);
  daybake_frame_info extra = {.index = 100};
  CHECK(daybake_manifest_add_frame(m, &extra, &none, &err) == DAYBAKE_E_IO);
  CHECK(strstr(err.message, "manifest.json") != NULL);
  CHECK(test_temps_left(manifest) == 0);
  CHECK(rmdir(inside) == 0 && rmdir(manifest) == 0 && rename(kept, manifest) == 0);
  v = load(manifest);
  CHECK(v && db_json_member(v, "frames")->count == FRAMES + 1); /* the state before the failed rewrite */
  db_json_free(v);

  CHECK_OK(daybake_manifest_close(m, 1, &err), &err);

  v = load(manifest);
  if (v) {
    CHECK(db_json_member(v, "complete")->type == DB_JSON_TRUE);
    CHECK(strcmp(db_json_member(v, "version")->string, daybake_version()) == 0);
    const db_json *scene = db_json_member(v, "scene");
    CHECK(scene && strcmp(db_json_member(scene, "name")->string, "test \"scene\"") == 0);
    const db_json *atlas = db_json_member(v, "atlas");
    CHECK(atlas && db_json_member(atlas, "columns")->number == 2);
    CHECK(db_json_member(v, "models") && db_json_member(v, "models")->type == DB_JSON_ARRAY);
    CHECK(db_json_member(v, "frame_count")->number == FRAMES + 2);
    const db_json *frames = db_json_member(v, "frames");
    CHECK(frames->count == FRAMES + 2); /* the failed rewrite's frame is written with the next one */
    const db_json *f1 = &frames->items[1];
    CHECK(db_json_member(f1, "index")->number == 11);
    CHECK(strcmp(db_json_member(f1, "utc")->string, "2026-06-21T04:22:00Z") == 0);
    CHECK(strcmp(db_json_member(f1, "local")->string, "2026-06-21T06:22:00+02:00") == 0);
    CHECK_NEAR(db_json_member(f1, "azimuth")->number, 62.25, 1e-9);
    CHECK_NEAR(db_json_member(f1, "elevation")->number, 3.5, 1e-9);
    CHECK(strcmp(db_json_member(f1, "file")->string, "frames/f_011.png") == 0);
    CHECK(strlen(db_json_member(f1, "checksum")->string) == 32);
    CHECK(strcmp(db_json_member(f1, "checksum_type")->string, "xxh3-128") == 0);
    CHECK(strcmp(db_json_member(f1, "pixel_type")->string, "uint8") == 0);
    CHECK(db_json_member(f1, "width")->number == W && db_json_member(f1, "height")->number == H);
    CHECK(db_json_member(f1, "channels")->number == 1);
    CHECK(db_json_member(&frames->items[2], "elevation")->type == DB_JSON_NULL); /* NaN */
    CHECK(db_json_member(&frames->items[3], "checksum") == NULL);
  }
  db_json_free(v);

  daybake_verify_report rep;
  CHECK_OK(daybake_verify(manifest, &rep, &err), &err);
  CHECK(rep.frames == FRAMES + 2 && rep.checked == FRAMES && rep.mismatched == 0 && rep.missing == 0 && rep.bad[0] == 0);
  int have_cli = getenv("DAYBAKE_BIN") && access(getenv("DAYBAKE_BIN"), X_OK) == 0;
  char args[8192];
  snprintf(args, sizeof args, "'%s'", manifest);
  if (have_cli) CHECK(run_cli(args) == 0);

  /* one pixel of frame 11 changed, file rewritten as a valid PNG */
  char path[4200];
  snprintf(path, sizeof path, "%s/frames/f_011.png", dir);
  static copy c;
  CHECK_OK(db_image_read(path, keep, &c, &err), &err);
  c.data[7] ^= 1;
  CHECK_OK(db_image_write_atomic(path, &c.im, 1, NULL, NULL, NULL, &err), &err);
  CHECK(daybake_verify(manifest, &rep, &err) == DAYBAKE_E_MISMATCH);
  CHECK(rep.mismatched == 1 && rep.missing == 0);
  CHECK_MSG(strcmp(rep.bad, "11:frames/f_011.png") == 0, "bad = '%s'", rep.bad);
  CHECK_MSG(strcmp(rep.details, "11 frames/f_011.png: checksum differs\n") == 0, "details = '%s'", rep.details);
  if (have_cli) CHECK(run_cli(args) == 1);
  c.data[7] ^= 1; /* back as it was: verify passes again, so it was that byte */
  CHECK_OK(db_image_write_atomic(path, &c.im, 1, NULL, NULL, NULL, &err), &err);
  CHECK_OK(daybake_verify(manifest, &rep, &err), &err);

  /* a corrupt file (bytes overwritten in the middle) and a missing one */
  snprintf(path, sizeof path, "%s/frames/f_012.png", dir);
  FILE *f = fopen(path, "r+b");
  fseek(f, 0, SEEK_END);
  long size = ftell(f);
  fseek(f, size - 12 - 16, SEEK_SET); /* inside the last IDAT chunk, before IEND (12 bytes) */
  fwrite("garbage-garbage-", 1, 16, f);
  fclose(f);
  snprintf(path, sizeof path, "%s/frames/f_010.png", dir);
  remove(path);
  CHECK(daybake_verify(manifest, &rep, &err) == DAYBAKE_E_MISMATCH);
  CHECK(rep.mismatched + rep.missing == 2);
  CHECK(rep.missing >= 1);
  CHECK_MSG(strcmp(rep.bad, "10:frames/f_010.png,12:frames/f_012.png") == 0, "bad = '%s'", rep.bad);
  CHECK(strncmp(rep.details, "10 frames/f_010.png: missing or unreadable (", 44) == 0);
  CHECK(strstr(rep.details, "\n12 frames/f_012.png: missing or unreadable (") != NULL);
  CHECK(strstr(err.message, manifest) != NULL);
  if (have_cli) CHECK(run_cli(args) == 1);

  /* malformed and unreadable manifests */
  char badm[4200];
  snprintf(badm, sizeof badm, "%s/bad.json", dir);
  write_text(badm, "{\"frames\": [ {\"index\": 1, } ]}");
  CHECK(daybake_verify(badm, &rep, &err) == DAYBAKE_E_FORMAT);
  CHECK_MSG(strstr(err.message, badm) && strstr(err.message, "byte 26"), "%s", err.message);
  snprintf(args, sizeof args, "'%s'", badm);
  if (have_cli) CHECK(run_cli(args) == 2);
  write_text(badm, "{\"frames\": [ {\"index\": 1, \"file\": \"x.png\", \"checksum\": \"abc\"} ]}");
  CHECK(daybake_verify(badm, &rep, &err) == DAYBAKE_E_FORMAT);
  CHECK(strstr(err.message, "frames[0]") != NULL);
  write_text(badm, "[1, 2]");
  CHECK(daybake_verify(badm, &rep, &err) == DAYBAKE_E_FORMAT);
  snprintf(badm, sizeof badm, "%s/nonexistent.json", dir);
  CHECK(daybake_verify(badm, &rep, &err) == DAYBAKE_E_IO);
  CHECK(strstr(err.message, "nonexistent.json") != NULL);
  snprintf(args, sizeof args, "'%s'", badm);
  if (have_cli) {
    CHECK(run_cli(args) == 2);
    CHECK(run_cli("--help") == 0);
    CHECK(run_cli("") == 2);
    CHECK(run_cli("--bogus x.json") == 2);
  } else {
    fprintf(stderr, "note: %s not built, CLI exit codes not checked\n", getenv("DAYBAKE_BIN") ? getenv("DAYBAKE_BIN") : "daybake");
  }
  return test_done();
}
