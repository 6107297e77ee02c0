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
  double floor_seconds; /* the memory floor: one pass reading the heights and writing a frame; 0 = not measured */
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
/* The scatter is laid out once (bench_plot_paint) and drawn through a painter, so the SVG and
 * the PNG show the same axes, ticks, labels and points. Coordinates are pixels from the top
 * left; text sits on its baseline at (x, y); colours are "#rrggbb". */
typedef enum plot_anchor { PLOT_START, PLOT_MIDDLE, PLOT_END } plot_anchor;
typedef struct plot_painter {
  void *ctx;
  void (*line)(void *ctx, double x0, double y0, double x1, double y1, const char *colour);
  void (*frame)(void *ctx, double x, double y, double w, double h, const char *colour);
  /* vertical: turned 90 degrees counter-clockwise about (x, y), reading upwards */
  void (*text)(void *ctx, double x, double y, int size, plot_anchor anchor, int vertical,
               const char *colour, const char *text);
  /* tip: what the point is (a tooltip where the format has them) */
  void (*marker)(void *ctx, double cx, double cy, double r, const char *colour, const char *tip);
} plot_painter;

enum { PLOT_W = 860, PLOT_H = 560 };

/* Lays the scatter out (disagreement % against time per frame, both log) and draws it through p. */
void bench_plot_paint(const bench_report *rep, const plot_painter *p);

void bench_report_free(bench_report *rep);

#endif
