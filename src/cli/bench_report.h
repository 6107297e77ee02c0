/* Results of `daybake bench` (cmd_bench.c): collected rows, ratios to reference and seed, and
 * their table, JSON, and scatter plot (error vs time per frame) forms: SVG, and PNG drawn through
 * OpenImageIO with the same layout. */
#ifndef DAYBAKE_CLI_BENCH_REPORT_H
#define DAYBAKE_CLI_BENCH_REPORT_H

#include <stdio.h>
#include "daybake/error.h"

typedef struct bench_result {
  char method[48];     /* "sweep", "sweep+soft", "horizon (day)" */
  double az, el;       /* degrees (grid space); unused for day rows */
  int soft, day;
  double seconds;      /* per frame: median of repeats (day: total / 144) */
  double day_total, day_prepare; /* day rows: whole day and its prepare() part, seconds */
  double ratio_ref, ratio_seed;  /* seconds / the reference's (seed's) in the same setting; 0 if absent */
  double disagree_pct, light_mae, vis_mae;
  double work_bytes, peak_rss;
} bench_result;

typedef struct bench_report {
  char map[512];
  int width, height, threads;
  double dx, dy;
  int ref_subset, ref_rows, ref_step;
  bench_result *r;
  int n, cap;
} bench_report;

void bench_report_init(bench_report *rep, const char *map, int width, int height, double dx, double dy,
                       int threads, int ref_subset, int ref_rows, int ref_step);
void bench_report_add(bench_report *rep, const bench_result *res);
/* Fills ratio_ref / ratio_seed from the rows of the same setting (same az, el, soft, day). */
void bench_report_ratios(bench_report *rep);
void bench_report_print(const bench_report *rep, FILE *f);
daybake_status bench_report_json(const bench_report *rep, const char *path, daybake_error *err);
daybake_status bench_report_svg(const bench_report *rep, const char *path, daybake_error *err);
/* The same plot as bench_report_svg, 860x560 8-bit RGB in DejaVu Sans, written atomically
 * (path.tmp renamed). Fails, naming path, when the font is missing (Debian: fonts-dejavu-core)
 * or the file cannot be written. The same report gives the same bytes. */
daybake_status bench_report_png(const bench_report *rep, const char *path, daybake_error *err);
/* 1 when path ends in .svg or .png (any letter case): what --plot accepts. */
int bench_report_plot_path_ok(const char *path);
/* bench_report_svg or bench_report_png by path's extension; any other is DAYBAKE_E_INVALID,
 * naming path. */
daybake_status bench_report_plot(const bench_report *rep, const char *path, daybake_error *err);
void bench_report_free(bench_report *rep);

#endif
