/* daybake bench: parses its arguments into the engine's options (bench_engine.c), runs it and
 * prints its rows as a table, JSON and an SVG/PNG error-vs-time scatter. `--models` hands over to
 * bench_models.c, `--bake` to bench_bake.c. */
#define _POSIX_C_SOURCE 200809L
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_bake.h"
#include "bench_engine.h"
#include "bench_load.h"
#include "bench_models.h"
#include "bench_report.h"
#include "commands.h"
#include "daybake/trace.h"

static void bench_usage(FILE *f) {
  fputs("usage: daybake bench [--heightmap FILE --cell-size M [--cell-size-y M] [--height-scale S]\n"
        "                      [--height-offset O] | --size N [--relief M]] [--methods LIST]\n"
        "                      [--elevations LIST] [--azimuths LIST] [--repeat N] [--soft] [--day]\n"
        "                      [--horizon-tolerances LIST] [--json FILE] [--plot FILE.svg|.png] [--threads N]\n"
        "                      [--ref-rows N] [--load N] [--resample N]\n"
        "       daybake bench --models [...]   (effect of each optional model, see --models --help)\n"
        "       daybake bench --bake [PRESET] [...]   (the whole bake by stage, see --bake --help)\n"
        "Times each tracer method per frame (median of --repeat runs) and compares it with the exact\n"
        "reference measured in the same run: % of sun-facing samples (N.L > 0.05) whose shadow differs,\n"
        "MAE of the lightmap 0.2 + 0.8 * vis * max(0, N.L), MAE of soft visibility (--soft), working\n"
        "bytes per method and the process's peak RSS.\n"
        "  --size N         generated terrain N x N (seed 1, 30 m cells, --relief metres, default 2000)\n"
        "  --methods        comma list of reference,march,seed,sweep,horizon,sweepfast (default all)\n"
        "  --elevations     degrees (default 2,5,10,20,45,70)\n"
        "  --azimuths       degrees, grid space (default 90,135,213.7,290)\n"
        "  --repeat N       timed runs per frame (default 3)\n"
        "  --soft           also soft shadows (sun disk), compared with the soft reference\n"
        "  --day            a whole day (144 frames, 21 June at 45.83 N 6.87 E) per method, horizon\n"
        "                   prepared once for the day; accuracy on every 8th daytime frame\n"
        "  --horizon-tolerances LIST  with --day: the horizon day once per tolerance (degrees,\n"
        "                   e.g. 0,1,2.5,5,10; 0 = every frame's own azimuth), rows named\n"
        "                   \"horizon tol=T K=N own|even (day)\" with N the azimuths precomputed\n"
        "  --ref-rows N     rows the reference runs on for maps over 1024^2 (default 128; 0 = all)\n"
        "  --threads N      OpenMP threads (default: all)\n"
        "  --load N         N busy threads competing for the CPUs while it measures (default 0)\n"
        "  --resample N     with --heightmap: resample it to N x N (Catmull-Rom, corner-aligned;\n"
        "                   cell sizes scaled to keep the extent)\n"
        "  --json FILE      every row as JSON\n"
        "  --plot FILE      error against time per frame (log-log), .svg or .png (860x560)\n", f);
}

/* Splits a comma list and hands each item to `item`; returns the count, -1 on an empty, overlong
 * or rejected item or more than max items. */
static int bench_split_list(const char *text, int max, int (*item)(const char *tok, void *out, int i), void *out) {
  int n = 0;
  const char *p = text;
  while (*p) {
    char buf[64];
    size_t len = strcspn(p, ",");
    if (len == 0 || len >= sizeof buf || n >= max) return -1;
    memcpy(buf, p, len);
    buf[len] = 0;
    if (item(buf, out, n++) != 0) return -1;
    p += len;
    if (*p == ',') p++;
  }
  return n;
}

static int bench_number_item(const char *tok, void *out, int i) { return cli_parse_double(tok, (double *)out + i); }

static int bench_method_item(const char *tok, void *out, int i) {
  if (daybake_method_parse(tok, (daybake_method *)out + i) == 0) return 0;
  cli_error("bench: unknown method '%s'", tok);
  return -1;
}

static int bench_parse_list(const char *text, double *out, int max) {
  return bench_split_list(text, max, bench_number_item, out);
}

static int bench_parse_methods(const char *text, daybake_method *out, int max) {
  return bench_split_list(text, max, bench_method_item, out);
}

/* An option and its value into o (or the output paths); 0, or the exit code. */
static int bench_option(const char *a, const char *v, bench_options *o, int *threads, const char **json_path,
                        const char **plot_path) {
#define BAD(...) do { cli_error(__VA_ARGS__); return 2; } while (0)
#define NEED() do { if (!v) BAD("bench: %s needs a value", a); } while (0)
  if (strcmp(a, "--heightmap") == 0) { NEED(); o->heightmap = v; }
  else if (strcmp(a, "--cell-size") == 0) { NEED(); if (cli_parse_double(v, &o->cell) || !(o->cell > 0)) BAD("bench: --cell-size '%s' is not a positive number", v); }
  else if (strcmp(a, "--cell-size-y") == 0) { NEED(); if (cli_parse_double(v, &o->cell_y) || !(o->cell_y > 0)) BAD("bench: --cell-size-y '%s' is not a positive number", v); }
  else if (strcmp(a, "--height-scale") == 0) { NEED(); if (cli_parse_double(v, &o->height_scale) || o->height_scale == 0) BAD("bench: --height-scale '%s' is not a non-zero number", v); }
  else if (strcmp(a, "--height-offset") == 0) { NEED(); if (cli_parse_double(v, &o->height_offset)) BAD("bench: --height-offset '%s' is not a number", v); }
  else if (strcmp(a, "--size") == 0) { NEED(); if (cli_parse_int(v, &o->size) || o->size < 2 || o->size > 16384) BAD("bench: --size '%s' is not in [2, 16384]", v); }
  else if (strcmp(a, "--relief") == 0) { NEED(); if (cli_parse_double(v, &o->relief) || !(o->relief > 0)) BAD("bench: --relief '%s' is not a positive number", v); }
  else if (strcmp(a, "--methods") == 0) { NEED(); if ((o->nmethods = bench_parse_methods(v, o->methods, BENCH_MAX_METHODS)) <= 0) BAD("bench: --methods '%s' is not a list of method names", v); }
  else if (strcmp(a, "--elevations") == 0) { NEED(); if ((o->nel = bench_parse_list(v, o->elevations, BENCH_MAX_LIST)) <= 0) BAD("bench: --elevations '%s' is not a list of numbers", v); }
  else if (strcmp(a, "--azimuths") == 0) { NEED(); if ((o->naz = bench_parse_list(v, o->azimuths, BENCH_MAX_LIST)) <= 0) BAD("bench: --azimuths '%s' is not a list of numbers", v); }
  else if (strcmp(a, "--repeat") == 0) { NEED(); if (cli_parse_int(v, &o->repeat) || o->repeat < 1 || o->repeat > 1000) BAD("bench: --repeat '%s' is not in [1, 1000]", v); }
  else if (strcmp(a, "--threads") == 0) { NEED(); if (cli_parse_int(v, threads) || *threads < 1 || *threads > 1024) BAD("bench: --threads '%s' is not in [1, 1024]", v); }
  else if (strcmp(a, "--load") == 0) { NEED(); if (cli_parse_int(v, &o->load) || o->load < 0 || o->load > BENCH_LOAD_MAX) BAD("bench: --load '%s' is not in [0, %d]", v, BENCH_LOAD_MAX); }
  else if (strcmp(a, "--resample") == 0) { NEED(); if (cli_parse_int(v, &o->resample) || o->resample < 2 || o->resample > 16384) BAD("bench: --resample '%s' is not in [2, 16384]", v); }
  else if (strcmp(a, "--ref-rows") == 0) { NEED(); if (cli_parse_int(v, &o->ref_rows) || o->ref_rows < 0) BAD("bench: --ref-rows '%s' is not a count", v); }
  else if (strcmp(a, "--horizon-tolerances") == 0) { NEED(); if ((o->ntol = bench_parse_list(v, o->tolerances, BENCH_MAX_LIST)) <= 0) BAD("bench: --horizon-tolerances '%s' is not a list of numbers", v); }
  else if (strcmp(a, "--json") == 0) { NEED(); *json_path = v; }
  else if (strcmp(a, "--plot") == 0) { NEED(); if (!bench_report_plot_path_ok(v)) BAD("bench: --plot '%s' must end in .svg or .png", v); *plot_path = v; }
  else BAD("bench: unknown option '%s' (see daybake bench --help)", a);
#undef NEED
#undef BAD
  return 0;
}

/* The options checked against each other; 0, or the exit code. */
static int bench_check(const bench_options *o) {
  for (int k = 0; k < o->nel; k++)
    if (!(o->elevations[k] > 0 && o->elevations[k] <= 90)) { cli_error("bench: elevation %g is outside (0, 90]", o->elevations[k]); return 2; }
  for (int k = 0; k < o->ntol; k++)
    if (!(o->tolerances[k] >= 0 && o->tolerances[k] <= 45)) { cli_error("bench: horizon tolerance %g deg is outside [0, 45]", o->tolerances[k]); return 2; }
  if (o->ntol && !o->day) { cli_error("bench: --horizon-tolerances needs --day (it sets the day's precompute)"); return 2; }
  if (o->heightmap && o->size) { cli_error("bench: give --heightmap or --size, not both"); return 2; }
  if (o->resample && !o->heightmap) { cli_error("bench: --resample needs --heightmap"); return 2; }
  if (o->heightmap && !(o->cell > 0)) { cli_error("bench: --heightmap %s needs --cell-size (metres)", o->heightmap); return 2; }
  return 0;
}

static void bench_print_line(void *user, int error, const char *line) {
  (void)user;
  if (error) cli_error("bench: %s", line);
  else printf("%s\n", line);
}

int cmd_bench(int argc, char **argv) {
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--models") == 0) return bench_models(argc, argv);
    if (strcmp(argv[i], "--bake") == 0) return bench_bake(argc, argv);
  }
  bench_options o;
  bench_options_default(&o);
  const char *json_path = NULL, *plot_path = NULL;
  int threads = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) { bench_usage(stdout); return 0; }
    if (strcmp(a, "--soft") == 0) { o.soft = 1; continue; }
    if (strcmp(a, "--day") == 0) { o.day = 1; continue; }
    int rc = bench_option(a, i + 1 < argc ? argv[i + 1] : NULL, &o, &threads, &json_path, &plot_path);
    if (rc) return rc;
    i++;
  }
  int rc = bench_check(&o);
  if (rc) return rc;
  if (threads) omp_set_num_threads(threads); /* the program's own setting; the library never sets it */

  bench_report rep;
  int status = bench_run(&o, &rep, bench_print_line, NULL);
  if (status == 2) { bench_report_free(&rep); return 2; }
  if (rep.n) {
    bench_report_print(&rep, stdout);
    if (o.day)
      printf("day: time is per frame averaged over all 144 (night frames included, prepare included);"
             " disagreement is the worst, MAE the mean, over every 8th daytime frame\n");
  }
  daybake_error err = {0};
  if (json_path && bench_report_json(&rep, json_path, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); status = 1; }
  if (plot_path && bench_report_plot(&rep, plot_path, &err) != DAYBAKE_OK) { cli_error("bench: %s", err.message); status = 1; }
  bench_report_free(&rep);
  return status;
}
