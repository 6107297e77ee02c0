/* daybake bake: parse the preset and overrides, run daybake_bake, print notices and progress.
 * The progress line is hand-written (a dozen lines): no dependency in the allowed set offers one. */
#define _POSIX_C_SOURCE 200809L /* POSIX calls (strtok_r, clock_gettime, isatty) under -std=c11 */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "commands.h"
#include "daybake/daybake.h"

static volatile int bake_cancel = 0;

static void on_sigint(int sig) {
  (void)sig;
  bake_cancel = 1;
  signal(SIGINT, SIG_DFL); /* a second Ctrl-C ends the process at once */
}

typedef struct progress_ctx {
  int quiet, tty, every;
  int printed;
} progress_ctx;

static void fmt_duration(double s, char *buf, size_t size) {
  if (!isfinite(s) || s < 0) { snprintf(buf, size, "?"); return; }
  long t = (long)(s + 0.5);
  if (t >= 3600) snprintf(buf, size, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  else snprintf(buf, size, "%ld:%02ld", t / 60, t % 60);
}

static void on_progress(void *user, const daybake_bake_progress *p) {
  progress_ctx *c = user;
  if (c->quiet) return;
  double rate = p->elapsed_s > 0 ? p->done / p->elapsed_s : 0;
  double eta = rate > 0 ? (p->total - p->done) / rate : NAN;
  char e[32];
  fmt_duration(eta, e, sizeof e);
  /* Without a terminal, about ten plain lines per bake. */
  if (c->every == 0) c->every = p->total / 10 > 1 ? p->total / 10 : 1;
  if (c->tty) {
    fprintf(stderr, "\rframes %d/%d  %.2f frames/s  ETA %s   ", p->done, p->total, rate, e);
    if (p->done == p->total) fputc('\n', stderr);
    c->printed = 1;
  } else if (p->done % c->every == 0 || p->done == p->total) {
    fprintf(stderr, "daybake: baked %d/%d frames (frame %d), %.2f frames/s, ETA %s\n", p->done, p->total,
            p->frame_index, rate, e);
  }
}

static void on_notice(void *user, const char *text) {
  progress_ctx *c = user;
  if (c->quiet && strncmp(text, "warning", 7) != 0) return;
  fprintf(stderr, "daybake: %s\n", text);
}

static void bake_usage(FILE *f) {
  fputs("usage: daybake bake [PRESET.ini] [--set section.key=value]... [--out DIR] [--frames A:B]\n"
        "                    [--tile I/N [--overview FILE]] [--stage] [--threads N] [--max-image-samples N]\n"
        "                    [--max-frames N] [--quiet]\n"
        "       daybake bake --keys\n"
        "\n"
        "Bakes a day of lightmaps. Without a preset, bakes the built-in default scene\n"
        "(presets/default.ini) into output/default/.\n"
        "\n"
        "  --set section.key=value  override one preset key (repeatable; see --keys)\n"
        "  --out DIR                output folder (overrides output.dir)\n"
        "  --frames A:B             bake only frame indices A to B inclusive; the manifest,\n"
        "                           video and texture arrays get the suffix _AAAA-BBBB\n"
        "  --tile I/N               bake tile I of N (0 <= I < N): rows floor(I*H/N) up to\n"
        "                           floor((I+1)*H/N) of the H-row map, full width, as a part\n"
        "                           for daybake merge (manifest_tIIII-of-NNNN[_AAAA-BBBB].json)\n"
        "  --overview FILE          with --tile: the whole map's overview `daybake plan` made\n"
        "                           (DIR/overview.bin), instead of reading the whole map\n"
        "  --stage                  a part for `daybake merge`: keep float32 lightmaps in staging/\n"
        "                           instead of writing the video, texture arrays and sun hours\n"
        "  --threads N              worker threads (default: all cores)\n"
        "  --max-image-samples N    largest heightmap or atlas, width x height (default 268435456)\n"
        "  --max-frames N           most frames a day may have (default 100000)\n"
        "  --quiet                  print nothing but errors and warnings\n"
        "  --keys                   print every preset key with its type, default and unit\n", f);
}

/* Markdown cell text: '|' would end the cell. */
static void print_cell(const char *s) {
  for (; *s; s++) {
    if (*s == '|') fputs("\\|", stdout);
    else putchar(*s);
  }
}

static void print_keys(void) {
  int n;
  const daybake_scene_key *k = daybake_scene_keys(&n);
  printf("| key | type | default | unit | meaning |\n|---|---|---|---|---|\n");
  for (int i = 0; i < n; i++) {
    printf("| `%s.%s` | ", k[i].section, k[i].key);
    print_cell(k[i].type);
    printf(" | `%s` | ", k[i].default_value);
    print_cell(k[i].unit);
    fputs(" | ", stdout);
    print_cell(k[i].doc);
    fputs(" |\n", stdout);
  }
}

static int exit_code(daybake_status s) {
  switch (s) {
  case DAYBAKE_OK: return 0;
  case DAYBAKE_E_INVALID: case DAYBAKE_E_FORMAT: return 2;
  case DAYBAKE_E_INTERRUPTED: return 130;
  default: return 1;
  }
}

int cmd_bake(int argc, char **argv) {
  const char *preset = NULL, *out = NULL, *overview = NULL;
  int first = -1, last = -1, threads = 0, quiet = 0, max_frames = 0, tile_i = 0, tile_n = 0, stage = 0;
  double max_samples = 0;
  const char **sets = calloc((size_t)argc + 1, sizeof *sets);
  int nsets = 0;
  if (!sets) { cli_error("out of memory"); return 1; }
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *val = (i + 1 < argc) ? argv[i + 1] : NULL;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) { bake_usage(stdout); free(sets); return 0; }
    else if (!strcmp(a, "--keys")) { print_keys(); free(sets); return 0; }
    else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) quiet = 1;
    else if (!strcmp(a, "--stage")) stage = 1;
    else if (!strcmp(a, "--max-image-samples") || !strcmp(a, "--max-frames")) {
      int bad = !val || (a[6] == 'i' ? cli_parse_double(val, &max_samples) != 0 || max_samples < 1 || max_samples > 1e15
                                     : cli_parse_int(val, &max_frames) != 0 || max_frames < 1);
      if (bad) { cli_error("bake: %s: '%s' is not a positive count", a, val ? val : ""); free(sets); return 2; }
      i++;
    } else if (!strcmp(a, "--set") || !strcmp(a, "--out") || !strcmp(a, "--frames") || !strcmp(a, "--threads") ||
               !strcmp(a, "--tile") || !strcmp(a, "--overview")) {
      if (!val) { cli_error("bake: %s needs a value", a); free(sets); return 2; }
      i++;
      if (!strcmp(a, "--set")) sets[nsets++] = val;
      else if (!strcmp(a, "--out")) out = val;
      else if (!strcmp(a, "--overview")) overview = val;
      else if (!strcmp(a, "--tile")) {
        char extra;
        if (sscanf(val, "%d/%d%c", &tile_i, &tile_n, &extra) != 2 || tile_n < 1 || tile_i < 0 || tile_i >= tile_n) {
          cli_error("bake: --tile: '%s' is not a tile I/N with 0 <= I < N", val);
          free(sets);
          return 2;
        }
      }
      else if (!strcmp(a, "--threads")) {
        if (cli_parse_int(val, &threads) != 0 || threads < 1 || threads > 4096) {
          cli_error("bake: --threads: '%s' is not a thread count (1..4096)", val);
          free(sets);
          return 2;
        }
      } else {
        char extra;
        if (sscanf(val, "%d:%d%c", &first, &last, &extra) != 2 || first < 0 || last < first) {
          cli_error("bake: --frames: '%s' is not a range A:B of frame indices with 0 <= A <= B", val);
          free(sets);
          return 2;
        }
      }
    } else if (!strncmp(a, "--set=", 6)) sets[nsets++] = a + 6;
    else if (a[0] == '-' && a[1]) { cli_error("bake: unknown option '%s' (try daybake bake --help)", a); free(sets); return 2; }
    else if (!preset) preset = a;
    else { cli_error("bake: more than one preset given ('%s' and '%s')", preset, a); free(sets); return 2; }
  }

  daybake_error err = {0};
  daybake_scene *scene = daybake_scene_create();
  if (!scene) { cli_error("out of memory"); free(sets); return 1; }
  daybake_status s = preset ? daybake_scene_load(scene, preset, &err) : daybake_scene_default(scene, &err);
  for (int i = 0; s == DAYBAKE_OK && i < nsets; i++) s = daybake_scene_set(scene, sets[i], &err);
  free(sets);
  if (s != DAYBAKE_OK) {
    cli_error("%s", err.message);
    daybake_scene_free(scene);
    return 2;
  }

  progress_ctx pc = {quiet, isatty(2), 0, 0};
  daybake_bake_options opt;
  daybake_bake_options_default(&opt);
  opt.first_frame = first;
  opt.last_frame = last;
  opt.threads = threads;
  opt.max_image_samples = (long long)max_samples;
  opt.max_frames = max_frames;
  opt.tile_index = tile_i;
  opt.tile_count = tile_n;
  opt.out_dir = out;
  opt.stage = stage;
  opt.overview = overview;
  opt.cancel = &bake_cancel;
  opt.progress = on_progress;
  opt.notice = on_notice;
  opt.user = &pc;

  signal(SIGINT, on_sigint);
  signal(SIGTERM, on_sigint);
  daybake_bake_result res;
  s = daybake_bake(scene, &opt, &res, &err);
  daybake_scene_free(scene);
  if (pc.printed && s != DAYBAKE_OK) fputc('\n', stderr);
  if (s != DAYBAKE_OK) {
    cli_error("%s", err.message);
    if (res.frames_written > 0)
      cli_error("%d frame(s) written before the failure are kept; %s lists them", res.frames_written, res.manifest);
    return exit_code(s);
  }
  if (!quiet) fprintf(stderr, "daybake: baked %d frame(s) of %d; manifest %s\n", res.frames_written, res.frames_total, res.manifest);
  return 0;
}
