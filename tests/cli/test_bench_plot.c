/* The bench plot's two forms (bench_report_svg, bench_report_png) from one synthetic report:
 * the PNG shows the points, grid, frame and labels where the shared layout puts them, the SVG
 * has the same points, the same report gives the same PNG bytes, and a bad path fails by name.
 * Linked against the CLI's command library (daybake_clicmd). */
#include <sys/stat.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/bench_report.h"
#include "daybake/trace.h"
#include "encode/oiio_image.h"
#include "test.h"

/* A painter that records what the layout asked for, to know where to look in the PNG. */
typedef struct recorded {
  int markers, lines, texts, vertical_texts;
  double mx[64], my[64], mr[64];
  char mc[64][8];
  double grid_x[16];
  int grid_n;
} recorded;

static void rec_line(void *ctx, double x0, double y0, double x1, double y1, const char *colour) {
  recorded *r = ctx;
  r->lines++;
  if (x0 == x1 && r->grid_n < 16) r->grid_x[r->grid_n++] = x0;
}
static void rec_frame(void *ctx, double x, double y, double w, double h, const char *colour) {}
static void rec_text(void *ctx, double x, double y, int size, plot_anchor anchor, int vertical,
                     const char *colour, const char *text) {
  recorded *r = ctx;
  r->texts++;
  r->vertical_texts += vertical != 0;
}
static void rec_marker(void *ctx, double cx, double cy, double rad, const char *colour, const char *tip) {
  recorded *r = ctx;
  if (r->markers < 64) {
    r->mx[r->markers] = cx; r->my[r->markers] = cy; r->mr[r->markers] = rad;
    snprintf(r->mc[r->markers], sizeof r->mc[0], "%s", colour);
  }
  r->markers++;
}

typedef struct image { int w, h, c; unsigned char *px; } image;
static int keep(void *ctx, int sub, const db_image *im) {
  image *r = ctx;
  r->w = im->width; r->h = im->height; r->c = im->channels;
  size_t n = (size_t)im->width * im->height * im->channels;
  r->px = im->type == DB_PIXEL_U8 ? malloc(n) : NULL;
  if (r->px) memcpy(r->px, im->pixels, n);
  return 1;
}
static const unsigned char *px_at(const image *im, int x, int y) { return im->px + ((size_t)y * im->w + x) * 3; }
static int px_is(const image *im, int x, int y, const char *hex) {
  unsigned long v = strtoul(hex + 1, NULL, 16); /* "#rrggbb" */
  const unsigned char *p = px_at(im, x, y);
  return p[0] == ((v >> 16) & 255) && p[1] == ((v >> 8) & 255) && p[2] == (v & 255);
}
static int ink_count(const image *im, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++) n += px_at(im, x, y)[0] < 160;
  return n;
}

static void add(bench_report *rep, const char *method, double az, double el, int day, double ms, double pct) {
  bench_result r = {0};
  snprintf(r.method, sizeof r.method, "%s", method);
  r.az = az; r.el = el; r.day = day; r.seconds = ms * 1e-3; r.disagree_pct = pct;
  bench_report_add(rep, &r);
}

int main(void) {
  const char *dir = test_tmpdir("cli_bench_plot");
  daybake_error err = {0};
  bench_report rep;
  bench_report_init(&rep, "maps/a<b>&c.tif", 64, 64, 1.0, 1.0, 2, 0, 0, 1);
  add(&rep, "reference", 90, 10, 0, 400.0, 0.0);   /* exact: on the floor line */
  add(&rep, "seed", 90, 10, 0, 30.0, 2.5);
  add(&rep, "sweep", 90, 10, 0, 3.0, 0.02);
  add(&rep, "sweepfast", 90, 10, 0, 0.9, 0.3);
  add(&rep, "horizon (day)", 0, 0, 1, 0.2, 0.008);
  add(&rep, "march", 90, 10, 0, 0.0, 1.0);          /* no time: not plotted */
  bench_report_ratios(&rep);

  recorded rec = {0};
  plot_painter p = {&rec, rec_line, rec_frame, rec_text, rec_marker};
  bench_plot_paint(&rep, &p);
  CHECK(rec.markers == 5 + DAYBAKE_METHOD_COUNT);
  CHECK(rec.vertical_texts == 1);
  CHECK(rec.grid_n >= 4);

  char png[2200], png2[2200], svg[2200];
  snprintf(png, sizeof png, "%s/plot.png", dir);
  snprintf(png2, sizeof png2, "%s/again.png", dir);
  snprintf(svg, sizeof svg, "%s/plot.svg", dir);
  CHECK_OK(bench_report_png(&rep, png, &err), &err);
  CHECK_OK(bench_report_plot(&rep, png2, &err), &err); /* by extension, as --plot does */
  CHECK_OK(bench_report_plot(&rep, svg, &err), &err);

  /* determinism: the same report, the same bytes; another report, other bytes */
  char cmd[4600];
  snprintf(cmd, sizeof cmd, "cmp -s '%s' '%s'", png, png2);
  CHECK(system(cmd) == 0);
  rep.r[1].seconds *= 3;
  CHECK_OK(bench_report_png(&rep, png2, &err), &err);
  rep.r[1].seconds /= 3;
  CHECK(system(cmd) != 0);

  image im = {0};
  CHECK_OK(db_image_read(png, keep, &im, &err), &err);
  CHECK(im.w == PLOT_W && im.h == PLOT_H && im.c == 3 && im.px);
  if (im.px && im.w == PLOT_W && im.h == PLOT_H && im.c == 3) {
    /* every marker's centre has its method's colour; the plot rows' colours differ by method */
    for (int i = 0; i < rec.markers && i < 64; i++)
      CHECK_MSG(px_is(&im, (int)lround(rec.mx[i]), (int)lround(rec.my[i]), rec.mc[i]),
                "marker %d at %.1f,%.1f is not %s", i, rec.mx[i], rec.my[i], rec.mc[i]);
    CHECK(strcmp(rec.mc[0], rec.mc[1]) != 0 && strcmp(rec.mc[2], rec.mc[3]) != 0);
    /* the exact method sits on the floor line, the leftmost grid line */
    CHECK_NEAR(rec.mx[0], rec.grid_x[0], 1e-9);
    /* background, frame (drawn over the grid's outer lines), grid inside */
    CHECK(px_is(&im, PLOT_W - 1, PLOT_H - 1, "#ffffff") && px_is(&im, 2, PLOT_H / 2 + 80, "#ffffff"));
    CHECK(px_is(&im, 80, 300, "#000000") && px_is(&im, PLOT_W - 200, 300, "#000000") &&
          px_is(&im, 300, 40, "#000000") && px_is(&im, 300, PLOT_H - 60, "#000000"));
    CHECK(px_is(&im, (int)lround(rec.grid_x[1]), 45, "#dddddd"));
    /* text: the title, the rotated y-axis label (none above it), the x-axis label; none right
     * of the plot below the legend */
    CHECK(ink_count(&im, 20, 8, 400, 28) > 100);
    CHECK(ink_count(&im, 4, 200, 20, 340) > 60 && ink_count(&im, 4, 120, 20, 190) == 0);
    CHECK(ink_count(&im, 200, PLOT_H - 32, 560, PLOT_H - 12) > 100);
    CHECK(ink_count(&im, PLOT_W - 199, 160, PLOT_W - 1, PLOT_H - 70) == 0);
    free(im.px);
  }

  /* the SVG is drawn from the same layout: one circle per recorded marker, the map escaped */
  FILE *f = fopen(svg, "r");
  CHECK(f != NULL);
  int circles = 0, escaped = 0, rotated = 0;
  char line[2048];
  while (f && fgets(line, sizeof line, f)) {
    circles += strncmp(line, "<circle", 7) == 0;
    escaped += strstr(line, "maps/a&lt;b&gt;&amp;c.tif") != NULL;
    rotated += strstr(line, "rotate(-90") != NULL;
  }
  if (f) fclose(f);
  CHECK(circles == rec.markers && escaped == 1 && rotated == 1);

  /* a folder that does not exist: the error names the file and nothing is left */
  char bad[2300], bad_tmp[2400];
  snprintf(bad, sizeof bad, "%s/missing/plot.png", dir);
  snprintf(bad_tmp, sizeof bad_tmp, "%s.tmp", bad);
  err = (daybake_error){0};
  CHECK(bench_report_png(&rep, bad, &err) == DAYBAKE_E_IO);
  CHECK_MSG(strstr(err.message, bad) != NULL, "%s", err.message);
  struct stat st;
  CHECK(stat(bad, &st) != 0 && stat(bad_tmp, &st) != 0);
  CHECK(bench_report_png(&rep, bad, NULL) == DAYBAKE_E_IO);

  /* --plot's formats by extension, any letter case; another extension writes nothing */
  CHECK(bench_report_plot_path_ok("a/b.SVG") && bench_report_plot_path_ok("b.Png"));
  CHECK(!bench_report_plot_path_ok("b.jpg") && !bench_report_plot_path_ok("png") &&
        !bench_report_plot_path_ok("b.pngx") && !bench_report_plot_path_ok(""));
  snprintf(png2, sizeof png2, "%s/UPPER.PNG", dir);
  CHECK_OK(bench_report_plot(&rep, png2, &err), &err);
  CHECK(stat(png2, &st) == 0);
  snprintf(bad, sizeof bad, "%s/plot.jpg", dir);
  err = (daybake_error){0};
  CHECK(bench_report_plot(&rep, bad, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, bad) != NULL, "%s", err.message);
  CHECK(stat(bad, &st) != 0);

  bench_report_free(&rep);
  return test_done();
}
