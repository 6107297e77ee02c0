/* daybake command-line entry: dispatches to a subcommand. The CLI is a thin layer over the
 * library: it parses arguments, prints errors and progress, and sets the exit code. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "daybake/error.h"
#include "daybake/video.h"

void cli_error(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("daybake: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

const char *cli_program = "daybake";

int cli_parse_double(const char *text, double *out) { return daybake_parse_decimal(text, out); }

int cli_parse_int(const char *text, int *out) {
  if (!text || !*text) return -1;
  char *end;
  errno = 0;
  long v = strtol(text, &end, 10);
  if (*end || errno == ERANGE || v < -2147483647L || v > 2147483647L) return -1;
  *out = (int)v;
  return 0;
}

static void usage(FILE *f) {
  fputs(
    "usage: daybake COMMAND [ARGS]\n"
    "\n"
    "Bakes time-of-day lightmap sequences for heightmap terrain.\n"
    "\n"
    "commands:\n"
    "  bake [PRESET.ini] [--set section.key=value]... [--out DIR] [--frames A:B] [--threads N] [--quiet]\n"
    "                 bake a day of lightmaps (the built-in default scene without a preset)\n"
    "  sun            print sun positions for a place and a time span (CSV or JSON)\n"
    "  shade          bake one frame for one sun direction into an image\n"
    "  plan [PRESET.ini] [--set ...] [--tiles N] [--frames-per-job K | --ranges M] [--out DIR] [--json FILE]\n"
    "                 write the bake as independent jobs (one command per line) for a cluster\n"
    "  merge DIR [--out DIR] [--remove-staging]\n"
    "                 join the finished parts of a plan into one verified bake\n"
    "  verify MANIFEST.json\n"
    "                 recompute every frame's checksum from the files on disk\n"
    "  bench          measure speed and accuracy of the shadow methods\n"
    "\n"
    "  daybake COMMAND --help   options of a command\n"
    "  daybake --version        version\n", f);
}

int main(int argc, char **argv) {
  daybake_ffmpeg_log_capture(1); /* this program owns its process: FFmpeg's log is ours to quote */
  if (argc < 2) { usage(stderr); return 2; }
  const char *c = argv[1];
  if (!strcmp(c, "--help") || !strcmp(c, "-h") || !strcmp(c, "help")) { usage(stdout); return 0; }
  if (!strcmp(c, "--version") || !strcmp(c, "-V")) { printf("daybake %s\n", daybake_version()); return 0; }
  cli_program = argv[0];
  if (!strcmp(c, "plan")) return cmd_plan(argc - 1, argv + 1);
  if (!strcmp(c, "merge")) return cmd_merge(argc - 1, argv + 1);
  if (!strcmp(c, "bake")) return cmd_bake(argc - 1, argv + 1);
  if (!strcmp(c, "sun")) return cmd_sun(argc - 1, argv + 1);
  if (!strcmp(c, "shade")) return cmd_shade(argc - 1, argv + 1);
  if (!strcmp(c, "verify")) return cmd_verify(argc - 1, argv + 1);
  if (!strcmp(c, "bench")) return cmd_bench(argc - 1, argv + 1);
  cli_error("unknown command '%s' (try daybake --help)", c);
  return 2;
}
