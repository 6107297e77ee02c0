/* The engine of `daybake bench` (bench_engine.c), apart from its argument parsing (cmd_bench.c):
 * options in, the report's rows out, as zstd's benchzstd.c is to zstdcli.c. */
#ifndef DAYBAKE_CLI_BENCH_ENGINE_H
#define DAYBAKE_CLI_BENCH_ENGINE_H

#include "bench_report.h"
#include "daybake/trace.h"

#define BENCH_MAX_LIST 64
#define BENCH_MAX_METHODS 16

typedef struct bench_options {
  const char *heightmap;             /* NULL: generated terrain */
  double cell, cell_y, height_scale, height_offset; /* the file's; height_scale 0 = 1 */
  int size;                          /* generated: N x N (0 = 512), seed 1 */
  double relief;                     /* generated: metres */
  int resample;                      /* > 1: the file resampled to N x N */
  daybake_method methods[BENCH_MAX_METHODS];
  int nmethods;
  double elevations[BENCH_MAX_LIST], azimuths[BENCH_MAX_LIST], tolerances[BENCH_MAX_LIST];
  int nel, naz, ntol;                /* ntol > 0: with day, the horizon day once per tolerance */
  int repeat;                        /* timed runs per frame (median) */
  int soft, day;
  int ref_rows;                      /* maps over 1024^2: rows the reference runs on (0 = all) */
  int load;                          /* busy threads competing while it measures */
} bench_options;

/* Every method, the default elevations and azimuths, 3 repeats, 128 reference rows. */
void bench_options_default(bench_options *o);

/* What the engine tells while it runs, one line each: the map, the reference subset, the memory
 * floor, the load, skipped methods, the day's plan (error 0); a measurement that failed (error 1,
 * the run goes on with the next). */
typedef void (*bench_say)(void *user, int error, const char *line);

/* Measures what `o` asks for into `rep` (initialised here unless the map cannot be loaded;
 * bench_report_free it either way). Returns 0, 1 when a measurement failed (the rows measured are
 * kept) or 2 when the map cannot be loaded. */
int bench_run(const bench_options *o, bench_report *rep, bench_say say, void *user);

#endif
