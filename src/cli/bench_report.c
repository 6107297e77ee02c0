/* Table, JSON, SVG and PNG forms of `daybake bench` results (see bench_report.h). */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/bench_report.h"
#include "daybake/trace.h"
#include "core/internal.h"
#include "cli/oiio_draw.h"

void bench_report_init(bench_report *rep, const char *map, int width, int height, double dx, double dy,
                       int threads, int ref_subset, int ref_rows, int ref_step) {
  memset(rep, 0, sizeof *rep);
  snprintf(rep->map, sizeof rep->map, "%s", map);
  rep->width = width; rep->height = height; rep->dx = dx; rep->dy = dy; rep->threads = threads;
  rep->ref_subset = ref_subset; rep->ref_rows = ref_rows; rep->ref_step = ref_step;
}

void bench_report_add(bench_report *rep, const bench_result *res) {
  if (rep->n == rep->cap) {
    int cap = rep->cap ? rep->cap * 2 : 64;
    bench_result *r = realloc(rep->r, (size_t)cap * sizeof *r);
    if (!r) return;
    rep->r = r;
    rep->cap = cap;
  }
  rep->r[rep->n++] = *res;
}

static int bench_same_setting(const bench_result *a, const bench_result *b) {
  return a->day == b->day && a->soft == b->soft && (a->day || (a->az == b->az && a->el == b->el));
}

static int bench_is(const bench_result *a, const char *name) {
  size_t n = strlen(name);
  return strncmp(a->method, name, n) == 0 && (a->method[n] == 0 || a->method[n] == '+' || a->method[n] == ' ');
}

void bench_report_ratios(bench_report *rep) {
  for (int i = 0; i < rep->n; i++) {
    bench_result *a = &rep->r[i];
    a->ratio_ref = a->ratio_seed = 0;
    for (int j = 0; j < rep->n; j++) {
      const bench_result *b = &rep->r[j];
      if (!bench_same_setting(a, b) || !(b->seconds > 0)) continue;
      if (bench_is(b, "reference")) a->ratio_ref = a->seconds / b->seconds;
      if (bench_is(b, "seed")) a->ratio_seed = a->seconds / b->seconds;
    }
  }
}

void bench_report_print(const bench_report *rep, FILE *f) {
  fprintf(f, "%-20s %-11s %6s %5s %11s %8s %8s %10s %9s %9s %10s %10s %8s\n", "method", "map", "az", "el",
          "ms/frame", "x ref", "x seed", "differ %", "light MAE", "soft MAE", "work MiB", "RSS MiB", "x floor");
  char size[32];
  snprintf(size, sizeof size, "%dx%d", rep->width, rep->height);
  for (int i = 0; i < rep->n; i++) {
    const bench_result *r = &rep->r[i];
    char az[16], el[16], xr[16], xs[16], soft[16], xf[16];
    if (rep->floor_seconds > 0) snprintf(xf, sizeof xf, "%.1f", r->seconds / rep->floor_seconds); else snprintf(xf, sizeof xf, "-");
    if (r->day) { snprintf(az, sizeof az, "day"); snprintf(el, sizeof el, "-"); }
    else { snprintf(az, sizeof az, "%.1f", r->az); snprintf(el, sizeof el, "%.0f", r->el); }
    if (r->ratio_ref > 0) snprintf(xr, sizeof xr, "%.3f", r->ratio_ref); else snprintf(xr, sizeof xr, "-");
    if (r->ratio_seed > 0) snprintf(xs, sizeof xs, "%.3f", r->ratio_seed); else snprintf(xs, sizeof xs, "-");
    if (r->soft) snprintf(soft, sizeof soft, "%.5f", r->vis_mae); else snprintf(soft, sizeof soft, "-");
    fprintf(f, "%-20s %-11s %6s %5s %11.2f %8s %8s %10.4f %9.5f %9s %10.1f %10.1f %8s\n", r->method, size, az, el,
            r->seconds * 1e3, xr, xs, r->disagree_pct, r->light_mae, soft, r->work_bytes / 1048576.0,
            r->peak_rss / 1048576.0, xf);
    if (r->day)
      fprintf(f, "%-20s   whole day %.2f s (prepare %.2f s)\n", "", r->day_total, r->day_prepare);
  }
}

daybake_status bench_report_json(const bench_report *rep, const char *path, daybake_error *err) {
  db_buf b = {0};
  db_buf_puts(&b, "{\n  \"map\": ");
  db_buf_json_string(&b, rep->map);
  db_buf_printf(&b, ",\n  \"width\": %d, \"height\": %d, \"dx\": %.6g, \"dy\": %.6g, \"threads\": %d,\n",
                rep->width, rep->height, rep->dx, rep->dy, rep->threads);
  db_buf_printf(&b, "  \"reference_rows\": {\"subset\": %s, \"rows\": %d, \"step\": %d},\n",
                rep->ref_subset ? "true" : "false", rep->ref_rows, rep->ref_step);
  if (rep->floor_seconds > 0) db_buf_printf(&b, "  \"memory_floor_s\": %.6g,\n", rep->floor_seconds);
  db_buf_puts(&b, "  \"results\": [\n");
  for (int i = 0; i < rep->n; i++) {
    const bench_result *r = &rep->r[i];
    db_buf_puts(&b, "    {\"method\": ");
    db_buf_json_string(&b, r->method);
    if (r->day) db_buf_printf(&b, ", \"day\": true, \"day_total_s\": %.6g, \"day_prepare_s\": %.6g", r->day_total, r->day_prepare);
    else db_buf_printf(&b, ", \"day\": false, \"azimuth_deg\": %.6g, \"elevation_deg\": %.6g", r->az, r->el);
    db_buf_printf(&b, ", \"soft\": %s, \"seconds_per_frame\": %.6g", r->soft ? "true" : "false", r->seconds);
    if (r->ratio_ref > 0) db_buf_printf(&b, ", \"ratio_reference\": %.6g", r->ratio_ref);
    else db_buf_puts(&b, ", \"ratio_reference\": null");
    if (r->ratio_seed > 0) db_buf_printf(&b, ", \"ratio_seed\": %.6g", r->ratio_seed);
    if (rep->floor_seconds > 0) db_buf_printf(&b, ", \"ratio_memory_floor\": %.6g", r->seconds / rep->floor_seconds);
    else db_buf_puts(&b, ", \"ratio_seed\": null");
    db_buf_printf(&b, ", \"disagree_pct\": %.6g, \"lightmap_mae\": %.6g", r->disagree_pct, r->light_mae);
    if (r->soft) db_buf_printf(&b, ", \"soft_visibility_mae\": %.6g", r->vis_mae);
    else db_buf_puts(&b, ", \"soft_visibility_mae\": null");
    db_buf_printf(&b, ", \"work_bytes\": %.0f, \"peak_rss_bytes\": %.0f}%s\n", r->work_bytes, r->peak_rss,
                  i + 1 < rep->n ? "," : "");
  }
  db_buf_puts(&b, "  ]\n}\n");
  if (b.failed) { db_buf_free(&b); return db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory building JSON", path); }
  daybake_status s = db_write_file_atomic(path, b.data, b.len, err);
  db_buf_free(&b);
  return s;
}

/* One colour per method; a row's method label is the method name, optionally followed by
 * "+soft" or " (day)", so the name is matched up to that suffix (sweepfast is not sweep). */
static const char *const method_colours[DAYBAKE_METHOD_COUNT] = {
  "#444444", "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
};

static const char *bench_colour(const char *label) {
  size_t n = strcspn(label, "+ ");
  for (int i = 0; i < DAYBAKE_METHOD_COUNT; i++) {
    const char *name = daybake_method_name((daybake_method)i);
    if (strlen(name) == n && strncmp(label, name, n) == 0) return method_colours[i];
  }
  return "#8c564b";
}


/* Scatter: disagreement % (x, log) against time per frame (y, log). Zero errors sit on a
 * marked floor line so that exact methods still show. */
void bench_plot_paint(const bench_report *rep, const plot_painter *p) {
  const double W = PLOT_W, H = PLOT_H, L = 80, R = 200, T = 40, B = 60;
  const char *ink = "#000000", *grid = "#dddddd";
  double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
  for (int i = 0; i < rep->n; i++) {
    const bench_result *r = &rep->r[i];
    if (r->disagree_pct > 0) { xmin = fmin(xmin, r->disagree_pct); xmax = fmax(xmax, r->disagree_pct); }
    if (r->seconds > 0) { ymin = fmin(ymin, r->seconds * 1e3); ymax = fmax(ymax, r->seconds * 1e3); }
  }
  if (!(xmin < INFINITY)) { xmin = 1e-3; xmax = 1; }
  if (!(ymin < INFINITY)) { ymin = 1; ymax = 10; }
  /* the floor is the grid line a decade or more below the smallest error, labelled "0 (exact)" */
  double lx0 = floor(log10(xmin / 10)), lx1 = ceil(log10(xmax * 1.01));
  double floor_x = pow(10, lx0);
  double ly0 = floor(log10(ymin)), ly1 = ceil(log10(ymax * 1.01));
  if (lx1 <= lx0) lx1 = lx0 + 1;
  if (ly1 <= ly0) ly1 = ly0 + 1;
  double pw = W - L - R, ph = H - T - B;
  char text[700];

  snprintf(text, sizeof text, "daybake bench: %s %dx%d, %d threads", rep->map, rep->width, rep->height, rep->threads);
  p->text(p->ctx, 20, 24, 14, PLOT_START, 0, ink, text);
  for (double e = lx0; e <= lx1 + 1e-9; e += 1) {
    double x = L + (e - lx0) / (lx1 - lx0) * pw;
    p->line(p->ctx, x, T, x, T + ph, grid);
    if (e == lx0) snprintf(text, sizeof text, "0 (exact)");
    else snprintf(text, sizeof text, "%g", pow(10, e));
    p->text(p->ctx, x, T + ph + 16, 11, PLOT_MIDDLE, 0, ink, text);
  }
  for (double e = ly0; e <= ly1 + 1e-9; e += 1) {
    double y = T + ph - (e - ly0) / (ly1 - ly0) * ph;
    p->line(p->ctx, L, y, L + pw, y, grid);
    snprintf(text, sizeof text, "%g", pow(10, e));
    p->text(p->ctx, L - 6, y + 4, 11, PLOT_END, 0, ink, text);
  }
  /* after the grid, whose outermost lines lie on it */
  p->frame(p->ctx, L, T, pw, ph, ink);
  p->text(p->ctx, L + pw / 2, H - 18, 12, PLOT_MIDDLE, 0, ink,
          "shadow disagreement with reference, % of sun-facing samples (log)");
  p->text(p->ctx, 18, T + ph / 2, 12, PLOT_MIDDLE, 1, ink, "time per frame, ms (log)");
  for (int i = 0; i < rep->n; i++) {
    const bench_result *r = &rep->r[i];
    if (!(r->seconds > 0)) continue;
    double xv = r->disagree_pct > 0 ? r->disagree_pct : floor_x;
    double x = L + (log10(xv) - lx0) / (lx1 - lx0) * pw;
    double y = T + ph - (log10(r->seconds * 1e3) - ly0) / (ly1 - ly0) * ph;
    const char *c = bench_colour(r->method);
    char label[128];
    if (r->day) snprintf(label, sizeof label, "%s", r->method);
    else snprintf(label, sizeof label, "%s %g/%g", r->method, r->az, r->el);
    if (r->day) snprintf(text, sizeof text, "%s: %.4f%%, %.2f ms", r->method, r->disagree_pct, r->seconds * 1e3);
    else snprintf(text, sizeof text, "%s az %g el %g: %.4f%%, %.2f ms", r->method, r->az, r->el,
                  r->disagree_pct, r->seconds * 1e3);
    p->marker(p->ctx, x, y, 4, c, text);
    p->text(p->ctx, x + 6, y - 4, 9, PLOT_START, 0, c, label);
  }
  for (int i = 0; i < DAYBAKE_METHOD_COUNT; i++) {
    double y = T + 14 + i * 18;
    const char *name = daybake_method_name((daybake_method)i);
    p->marker(p->ctx, L + pw + 20, y, 5, bench_colour(name), NULL);
    p->text(p->ctx, L + pw + 30, y + 4, 12, PLOT_START, 0, ink, name);
  }
}

static void svg_escaped(db_buf *b, const char *s) {
  for (; *s; s++) {
    if (*s == '<') db_buf_puts(b, "&lt;");
    else if (*s == '&') db_buf_puts(b, "&amp;");
    else if (*s == '>') db_buf_puts(b, "&gt;");
    else if (*s == '"') db_buf_puts(b, "&quot;");
    else db_buf_printf(b, "%c", *s);
  }
}

static void svg_line(void *ctx, double x0, double y0, double x1, double y1, const char *colour) {
  db_buf_printf(ctx, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\"/>\n", x0, y0, x1, y1, colour);
}

static void svg_frame(void *ctx, double x, double y, double w, double h, const char *colour) {
  db_buf_printf(ctx, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"%s\"/>\n",
                x, y, w, h, colour);
}

static void svg_text(void *ctx, double x, double y, int size, plot_anchor anchor, int vertical,
                     const char *colour, const char *text) {
  static const char *const anchors[] = {"start", "middle", "end"};
  db_buf_printf(ctx, "<text x=\"%.1f\" y=\"%.1f\" font-family=\"sans-serif\" font-size=\"%d\" fill=\"%s\"", x, y,
                size, colour);
  if (anchor != PLOT_START) db_buf_printf(ctx, " text-anchor=\"%s\"", anchors[anchor]);
  if (vertical) db_buf_printf(ctx, " transform=\"rotate(-90 %.1f %.1f)\"", x, y);
  db_buf_puts(ctx, ">");
  svg_escaped(ctx, text);
  db_buf_puts(ctx, "</text>\n");
}

static void svg_marker(void *ctx, double cx, double cy, double r, const char *colour, const char *tip) {
  db_buf_printf(ctx, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%g\" fill=\"%s\"", cx, cy, r, colour);
  if (!tip) { db_buf_puts(ctx, "/>\n"); return; }
  db_buf_puts(ctx, "><title>");
  svg_escaped(ctx, tip);
  db_buf_puts(ctx, "</title></circle>\n");
}

daybake_status bench_report_svg(const bench_report *rep, const char *path, daybake_error *err) {
  db_buf b = {0};
  db_buf_printf(&b, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\">\n",
                PLOT_W, PLOT_H, PLOT_W, PLOT_H);
  db_buf_puts(&b, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n");
  plot_painter p = {&b, svg_line, svg_frame, svg_text, svg_marker};
  bench_plot_paint(rep, &p);
  db_buf_puts(&b, "</svg>\n");
  if (b.failed) { db_buf_free(&b); return db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory building SVG", path); }
  daybake_status s = db_write_file_atomic(path, b.data, b.len, err);
  db_buf_free(&b);
  return s;
}

/* The PNG painter: the first text that fails (a missing font) is kept and reported. */
typedef struct png_painter { db_canvas *canvas; daybake_status status; daybake_error *err; } png_painter;

static db_rgb png_colour(const char *hex) {
  unsigned v = (unsigned)strtoul(hex + 1, NULL, 16);
  return (db_rgb){(float)((v >> 16) & 255) / 255.0f, (float)((v >> 8) & 255) / 255.0f, (float)(v & 255) / 255.0f};
}

static int png_px(double v) { return (int)lround(v); }

static void png_line(void *ctx, double x0, double y0, double x1, double y1, const char *colour) {
  png_painter *p = ctx;
  db_canvas_line(p->canvas, png_px(x0), png_px(y0), png_px(x1), png_px(y1), png_colour(colour));
}

static void png_frame(void *ctx, double x, double y, double w, double h, const char *colour) {
  png_painter *p = ctx;
  db_canvas_box(p->canvas, png_px(x), png_px(y), png_px(x + w), png_px(y + h), png_colour(colour), 0);
}

static void png_text(void *ctx, double x, double y, int size, plot_anchor anchor, int vertical,
                     const char *colour, const char *text) {
  png_painter *p = ctx;
  if (p->status != DAYBAKE_OK) return;
  db_text_align align = anchor == PLOT_MIDDLE ? DB_TEXT_CENTER : anchor == PLOT_END ? DB_TEXT_RIGHT : DB_TEXT_LEFT;
  p->status = db_canvas_text(p->canvas, png_px(x), png_px(y), text, size, png_colour(colour), align, vertical, p->err);
}

static void png_marker(void *ctx, double cx, double cy, double r, const char *colour, const char *tip) {
  png_painter *p = ctx;
  db_canvas_disc(p->canvas, cx, cy, r, png_colour(colour));
}

daybake_status bench_report_png(const bench_report *rep, const char *path, daybake_error *err) {
  daybake_error local = {0};
  if (!err) err = &local;
  db_canvas *canvas = db_canvas_create(PLOT_W, PLOT_H, (db_rgb){1, 1, 1}, err);
  if (!canvas) return db_fail_prefix(err, err->status, "%s: ", path); /* err is never NULL here */
  png_painter pp = {canvas, DAYBAKE_OK, err};
  plot_painter p = {&pp, png_line, png_frame, png_text, png_marker};
  bench_plot_paint(rep, &p);
  daybake_status s = pp.status != DAYBAKE_OK ? db_fail_prefix(err, pp.status, "%s: ", path) : db_canvas_write(canvas, path, err);
  db_canvas_free(canvas);
  return s;
}

/* The plot format a path names by its extension, in any letter case: 's' (.svg), 'p' (.png), or 0. */
static int bench_plot_kind(const char *path) {
  const char *dot = strrchr(path, '.');
  if (!dot || strlen(dot) != 4) return 0;
  char ext[5] = {0};
  for (int i = 0; i < 4; i++) ext[i] = (char)tolower((unsigned char)dot[i]);
  return strcmp(ext, ".svg") == 0 ? 's' : strcmp(ext, ".png") == 0 ? 'p' : 0;
}

int bench_report_plot_path_ok(const char *path) { return bench_plot_kind(path) != 0; }

daybake_status bench_report_plot(const bench_report *rep, const char *path, daybake_error *err) {
  switch (bench_plot_kind(path)) {
  case 's': return bench_report_svg(rep, path, err);
  case 'p': return bench_report_png(rep, path, err);
  }
  return db_fail(err, DAYBAKE_E_INVALID, "%s: the plot is written as .svg or .png", path);
}

void bench_report_free(bench_report *rep) {
  free(rep->r);
  memset(rep, 0, sizeof *rep);
}
