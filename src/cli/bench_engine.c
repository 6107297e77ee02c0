/* The engine of `daybake bench`: times every tracer method on one map and measures its error
 * against the exact reference in the same run (per frame, or over a whole day), through the
 * public tracer API only. On maps over 1024^2 the reference runs on a subset of rows (the
 * tracer's `rows` option) and every method is compared on those rows. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "bench_engine.h"
#include "bench_load.h"
#include "daybake/sun.h"
#include "daybake/terrain.h"
#include "daybake/trace.h"

/* Maps larger than this get the reference on a subset of rows only (it is O(ray length) per
 * sample): ref_rows rows spread evenly, its time scaled to the whole map. */
#define BENCH_REF_FULL_SAMPLES (1024L * 1024L)
#define BENCH_REPEAT_MAX 64

void bench_options_default(bench_options *o) {
  memset(o, 0, sizeof *o);
  o->relief = 2000;
  o->repeat = 3;
  o->ref_rows = 128;
  o->nmethods = DAYBAKE_METHOD_COUNT;
  for (int i = 0; i < DAYBAKE_METHOD_COUNT; i++) o->methods[i] = (daybake_method)i;
  const double els[] = {2, 5, 10, 20, 45, 70}, azs[] = {90, 135, 213.7, 290};
  o->nel = 6;
  o->naz = 4;
  memcpy(o->elevations, els, sizeof els);
  memcpy(o->azimuths, azs, sizeof azs);
}

typedef struct bench_ctx {
  const bench_options *o;
  bench_report *rep;
  bench_say say;
  void *user;
  daybake_heightmap hm;
  int *rows, nrows, step, subset;   /* the rows compared (and traced by a subset reference) */
  float *ref, *vis, *slope;
  int status;
} bench_ctx;

static void say(bench_ctx *c, int error, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void say(bench_ctx *c, int error, const char *fmt, ...) {
  char line[2048];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  if (error) c->status = 1;
  if (c->say) c->say(c->user, error, line);
}

static int bench_cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static double bench_median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, bench_cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static double bench_peak_rss_bytes(void) {
  struct rusage ru;
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return (double)ru.ru_maxrss * 1024.0;
}

/* --resample N: a loaded DEM resampled to N x N samples with Catmull-Rom weights (separable, the
 * 4 x 4 samples around each point, edges clamped; a hole among them makes a hole), corner-aligned
 * so that the first and last samples stay where they were and the extent is unchanged: the cell
 * sizes become dx (W - 1) / (N - 1) and dy (H - 1) / (N - 1). Done here rather than through
 * OpenImageIO's resize because the bench needs exactly that alignment and the cell size that
 * follows from it, on the heights in metres after the loader's conversion. The lowest height is
 * moved back to 0 (the overshoot of the cubic below the old lowest goes into base). */
static void bench_catmull_rom(double w, double c[4]) {
  c[0] = (-w * w * w + 2 * w * w - w) / 2;
  c[1] = (3 * w * w * w - 5 * w * w + 2) / 2;
  c[2] = (-3 * w * w * w + 4 * w * w + w) / 2;
  c[3] = (w * w * w - w * w) / 2;
}

static int bench_resample(daybake_heightmap *hm, int N) {
  const int W = hm->width, H = hm->height;
  if (W < 2 || H < 2) return -1;
  float *tmp = malloc((size_t)N * (size_t)H * sizeof(float)), *out = malloc((size_t)N * (size_t)N * sizeof(float));
  if (!tmp || !out) { free(tmp); free(out); return -1; }
  /* along x, every source row; then along y */
  for (int pass = 0; pass < 2; pass++) {
    const int n_src = pass ? H : W, lines = pass ? N : H;
    const float *src = pass ? tmp : hm->h;
    float *dst = pass ? out : tmp;
#pragma omp parallel for schedule(static)
    for (int o = 0; o < N; o++) {
      const double x = (double)o * (double)(n_src - 1) / (double)(N - 1);
      int i0 = (int)floor(x);
      if (i0 > n_src - 2) i0 = n_src - 2;
      double c[4];
      bench_catmull_rom(x - i0, c);
      int idx[4];
      for (int q = 0; q < 4; q++) { int i = i0 - 1 + q; idx[q] = i < 0 ? 0 : (i >= n_src ? n_src - 1 : i); }
      for (int l = 0; l < lines; l++) {
        double v = 0;
        for (int q = 0; q < 4; q++)
          v += c[q] * (double)(pass ? src[(size_t)idx[q] * (size_t)N + (size_t)l] : src[(size_t)l * (size_t)W + (size_t)idx[q]]);
        if (pass) dst[(size_t)o * (size_t)N + (size_t)l] = (float)v;
        else dst[(size_t)l * (size_t)N + (size_t)o] = (float)v;
      }
    }
  }
  free(tmp);
  float lo = INFINITY, hi = -INFINITY;
  size_t holes = 0;
  for (size_t k = 0; k < (size_t)N * (size_t)N; k++) {
    if (isnan(out[k])) { holes++; continue; }
    if (out[k] < lo) lo = out[k];
    if (out[k] > hi) hi = out[k];
  }
  if (lo > hi) lo = hi = 0;
  for (size_t k = 0; k < (size_t)N * (size_t)N; k++) out[k] -= lo;
  free(hm->h);
  hm->h = out;
  hm->base += lo;
  hm->hmin = 0;
  hm->hmax = hi - lo;
  hm->holes = holes;
  hm->dx *= (double)(W - 1) / (double)(N - 1);
  hm->dy *= (double)(H - 1) / (double)(N - 1);
  hm->width = hm->height = N;
  return 0;
}

/* The memory floor of a frame: one pass that reads every height and writes one float per sample
 * (a threshold, so that neither is optimised away), with the bench's threads; median of repeat. */
static double bench_memory_floor(const daybake_heightmap *hm, float *out, int repeat) {
  const long n = (long)hm->width * (long)hm->height;
  const float cut = 0.5f * (hm->hmin + hm->hmax);
  double t[64];
  int nr = repeat < 64 ? repeat : 64;
  for (int r = 0; r < nr; r++) {
    double t0 = omp_get_wtime();
#pragma omp parallel for schedule(static)
    for (long k = 0; k < n; k++) out[k] = hm->h[k] > cut ? 1.0f : 0.0f;
    t[r] = omp_get_wtime() - t0;
  }
  return bench_median(t, nr);
}

/* The map the options name, loaded or generated (and resampled), and its name for the report. */
static int bench_load_map(bench_ctx *c, char *name, size_t name_size) {
  const bench_options *o = c->o;
  daybake_error err = {0};
  daybake_terrain_options to;
  daybake_terrain_options_default(&to);
  if (!o->heightmap) {
    to.cell_size = o->cell > 0 ? o->cell : 30.0;
    to.height_scale = o->relief;
    if (daybake_heightmap_generate(o->size ? o->size : 512, o->size ? o->size : 512, 1, &to, &c->hm, &err) != DAYBAKE_OK) {
      say(c, 1, "%s", err.message);
      return 2;
    }
    snprintf(name, name_size, "generated seed 1, %.0f m relief", o->relief);
    return 0;
  }
  to.cell_size = o->cell;
  to.cell_size_y = o->cell_y;
  if (o->height_scale != 0) to.height_scale = o->height_scale;
  to.height_offset = o->height_offset;
  if (daybake_heightmap_load(o->heightmap, &to, &c->hm, &err) != DAYBAKE_OK) { say(c, 1, "%s", err.message); return 2; }
  const char *base = strrchr(o->heightmap, '/');
  base = base ? base + 1 : o->heightmap;
  const int w0 = c->hm.width, h0 = c->hm.height;
  if (o->resample && bench_resample(&c->hm, o->resample) != 0) {
    say(c, 1, "cannot resample %s (%d x %d) to %d x %d (too small, or out of memory)", o->heightmap, w0, h0,
        o->resample, o->resample);
    return 1;
  }
  if (o->resample) snprintf(name, name_size, "%s %dx%d resampled", base, w0, h0);
  else snprintf(name, name_size, "%s", base);
  return 0;
}

/* Rows compared: all of them, or ref_rows spread evenly on a map over 1024^2. */
static int bench_choose_rows(bench_ctx *c) {
  const int W = c->hm.width, H = c->hm.height;
  if (!(c->rows = malloc((size_t)H * sizeof(int)))) return -1;
  c->subset = (long)W * (long)H > BENCH_REF_FULL_SAMPLES && c->o->ref_rows > 0 && c->o->ref_rows < H;
  c->step = c->subset ? (H + c->o->ref_rows - 1) / c->o->ref_rows : 1;
  c->nrows = 0;
  for (int j = c->subset ? c->step / 2 : 0; j < H; j += c->step) c->rows[c->nrows++] = j;
  return 0;
}

/* The reference tracer: on the chosen rows of a large map, on all of them otherwise. */
static daybake_status bench_reference(bench_ctx *c, int soft, daybake_tracer **tr, daybake_error *err) {
  daybake_trace_options o;
  daybake_trace_options_default(&o);
  o.method = DAYBAKE_METHOD_REFERENCE;
  o.soft = soft;
  if (c->subset) { o.rows_first = c->rows[0]; o.rows_count = c->nrows; o.rows_step = c->step; }
  return daybake_tracer_create(&c->hm, &o, tr, err);
}

/* Disagreement (% of sun-facing samples), lightmap MAE and visibility MAE on the chosen rows. */
static void bench_compare(const daybake_heightmap *hm, const int *rows, int nrows, const float *vis, const float *ref,
                          const float *slope, double *disagree_pct, double *light_mae, double *vis_mae) {
  long facing = 0, differ = 0, count = 0;
  double light = 0, vsum = 0;
  const long W = hm->width;
  for (int q = 0; q < nrows; q++) {
    long j = rows[q];
    /* Row by row in order: sums do not depend on the thread count. */
    for (long i = 0; i < W; i++) {
      size_t k = (size_t)j * (size_t)W + (size_t)i;
      if (isnan(hm->h[k])) continue;
      count++;
      double lv = 0.2 + 0.8 * vis[k] * slope[k], lr = 0.2 + 0.8 * ref[k] * slope[k];
      light += fabs(lv - lr);
      vsum += fabs((double)vis[k] - (double)ref[k]);
      if (slope[k] > 0.05f) {
        facing++;
        if ((vis[k] < 0.5f) != (ref[k] < 0.5f)) differ++;
      }
    }
  }
  *disagree_pct = facing ? 100.0 * (double)differ / (double)facing : 0.0;
  *light_mae = count ? light / (double)count : 0.0;
  *vis_mae = count ? vsum / (double)count : 0.0;
}

/* Seconds of one shadow call, the median of n runs; 0 with err filled on failure. */
static int bench_time_shadow(daybake_tracer *tr, double az, double el, int n, float *vis, double *seconds,
                             daybake_error *err) {
  double t[BENCH_REPEAT_MAX];
  if (n > BENCH_REPEAT_MAX) n = BENCH_REPEAT_MAX;
  for (int r = 0; r < n; r++) {
    double t0 = omp_get_wtime();
    if (daybake_tracer_shadow(tr, az, el, vis, err) != DAYBAKE_OK) return -1;
    t[r] = omp_get_wtime() - t0;
  }
  *seconds = bench_median(t, n);
  return 0;
}

/* One method at one sun setting, against the reference in c->ref. */
static void bench_setting_method(bench_ctx *c, daybake_method m, int soft, double az, double el, double tref,
                                 int first_setting) {
  daybake_error err = {0};
  bench_result res;
  memset(&res, 0, sizeof res);
  snprintf(res.method, sizeof res.method, "%s%s", daybake_method_name(m), soft ? "+soft" : "");
  res.az = az;
  res.el = el;
  res.soft = soft;
  daybake_trace_options o;
  daybake_trace_options_default(&o);
  o.method = m;
  o.soft = soft;
  if (m == DAYBAKE_METHOD_REFERENCE) {
    res.seconds = tref;
  } else {
    daybake_tracer *tr = NULL;
    daybake_status cs = daybake_tracer_create(&c->hm, &o, &tr, &err);
    if (cs == DAYBAKE_E_UNSUPPORTED) {
      if (first_setting) say(c, 0, "note: %s skipped: %s", res.method, err.message);
      return;
    }
    if (cs != DAYBAKE_OK) { say(c, 1, "%s: %s", daybake_method_name(m), err.message); return; }
    int ok = bench_time_shadow(tr, az, el, c->o->repeat, c->vis, &res.seconds, &err) == 0;
    daybake_tracer_destroy(tr);
    if (!ok) { say(c, 1, "%s: %s", daybake_method_name(m), err.message); return; }
    bench_compare(&c->hm, c->rows, c->nrows, c->vis, c->ref, c->slope, &res.disagree_pct, &res.light_mae, &res.vis_mae);
  }
  res.work_bytes = (double)daybake_tracer_bytes(m, c->hm.width, c->hm.height, &o);
  res.peak_rss = bench_peak_rss_bytes();
  bench_report_add(c->rep, &res);
}

/* Every method at one sun setting: the slope term, the reference first (every other row of the
 * setting is compared with it), then each method. Returns -1 when the setting cannot be measured. */
static int bench_setting(bench_ctx *c, int soft, double az, double el, int first_setting) {
  daybake_error err = {0};
  if (daybake_slope(&c->hm, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_OPEN, az, el, c->slope, &err) != DAYBAKE_OK) {
    say(c, 1, "%s", err.message);
    return -1;
  }
  daybake_tracer *ref = NULL;
  double tref = 0;
  int ok = bench_reference(c, soft, &ref, &err) == DAYBAKE_OK &&
           bench_time_shadow(ref, az, el, c->subset ? 1 : c->o->repeat, c->ref, &tref, &err) == 0;
  daybake_tracer_destroy(ref);
  if (!ok) { say(c, 1, "reference: %s", err.message); return -1; }
  if (c->subset) tref *= (double)c->hm.height / c->nrows;
  for (int im = 0; im < c->o->nmethods; im++) bench_setting_method(c, c->o->methods[im], soft, az, el, tref, first_setting);
  return 0;
}

static void bench_frames(bench_ctx *c) {
  const bench_options *o = c->o;
  for (int sm = 0; sm <= o->soft; sm++)
    for (int ia = 0; ia < o->naz; ia++)
      for (int ie = 0; ie < o->nel; ie++)
        if (bench_setting(c, sm, o->azimuths[ia], o->elevations[ie], ia == 0 && ie == 0) != 0) return;
}

/* A day: 144 frames, every 10 minutes from 00:00 UTC on 2026-06-21 at Mont Blanc. */
enum { DAY_FRAMES = 144 };
typedef struct bench_day {
  double az[DAY_FRAMES], el[DAY_FRAMES];
  double up_az[DAY_FRAMES];           /* the azimuths of the frames with the sun up */
  int up;
} bench_day;

static int bench_day_frames(bench_ctx *c, bench_day *d) {
  daybake_error err = {0};
  daybake_site site;
  daybake_site_default(&site);
  site.latitude_deg = 45.83;
  site.longitude_deg = 6.87;
  site.elevation_m = 1000;
  double utc0;
  if (daybake_utc_parse("2026-06-21T00:00:00Z", &utc0, &err) != DAYBAKE_OK) { say(c, 1, "%s", err.message); return -1; }
  d->up = 0;
  for (int f = 0; f < DAY_FRAMES; f++) {
    daybake_sun_position sp;
    if (daybake_sun_position_at(&site, utc0 + 600.0 * f, &sp, &err) != DAYBAKE_OK) { say(c, 1, "%s", err.message); return -1; }
    d->az[f] = sp.azimuth_deg;
    d->el[f] = sp.elevation_deg;
    if (d->el[f] > 0) d->up_az[d->up++] = d->az[f];
  }
  return 0;
}

/* One method over the day (for horizon, at tolerance tol; < 0: the default): prepare and every
 * frame timed, accuracy on every 8th daytime frame outside the timed part. */
static void bench_day_method(bench_ctx *c, const bench_day *d, daybake_method m, double tol) {
  const int soft = c->o->soft, W = c->hm.width, H = c->hm.height;
  daybake_error err = {0};
  daybake_trace_options o;
  daybake_trace_options_default(&o);
  o.method = m;
  o.soft = soft;
  bench_result res;
  memset(&res, 0, sizeof res);
  res.day = 1;
  snprintf(res.method, sizeof res.method, "%s%s (day)", daybake_method_name(m), soft ? "+soft" : "");
  daybake_horizon_plan plan;
  if (tol >= 0) {
    /* Tolerance 0: below any spacing of the day's azimuths, so each frame's own is precomputed
     * (the tracer takes (0, 45]; 0 there means the default). */
    o.horizon_tolerance_deg = tol > 0 ? tol : 1e-6;
    daybake_horizon_plan_make(d->up_az, d->up, o.horizon_tolerance_deg, W, H, &plan);
    char name[128];
    snprintf(name, sizeof name, "horizon%s tol=%g K=%d%s (day)", soft ? "+soft" : "", tol, plan.directions,
             plan.directions ? (plan.own_azimuths ? " own" : " even") : " per-frame");
    snprintf(res.method, sizeof res.method, "%.*s", (int)sizeof res.method - 1, name);
  } else {
    daybake_horizon_plan_make(d->up_az, d->up, o.horizon_tolerance_deg, W, H, &plan);
  }
  daybake_tracer *tr = NULL, *ref = NULL;
  if (daybake_tracer_create(&c->hm, &o, &tr, &err) != DAYBAKE_OK) { say(c, 1, "%s", err.message); return; }
  double t0 = omp_get_wtime();
  if (daybake_tracer_prepare(tr, d->up_az, d->up, &err) != DAYBAKE_OK) { say(c, 1, "%s", err.message); daybake_tracer_destroy(tr); return; }
  double tprep = omp_get_wtime() - t0;
  double total = tprep, dsum = 0, lsum = 0, vsum = 0;
  int ncmp = 0, ok = m == DAYBAKE_METHOD_REFERENCE || bench_reference(c, soft, &ref, &err) == DAYBAKE_OK, dayi = 0;
  for (int f = 0; f < DAY_FRAMES && ok; f++) {
    double t1 = omp_get_wtime();
    if (daybake_tracer_shadow(tr, d->az[f], d->el[f], c->vis, &err) != DAYBAKE_OK) { ok = 0; break; }
    total += omp_get_wtime() - t1;
    if (d->el[f] > 0 && (dayi++ % 8) == 0 && m != DAYBAKE_METHOD_REFERENCE) {
      if (daybake_tracer_shadow(ref, d->az[f], d->el[f], c->ref, &err) != DAYBAKE_OK ||
          daybake_slope(&c->hm, DAYBAKE_NORMAL_CENTRAL, DAYBAKE_EDGE_OPEN, d->az[f], d->el[f], c->slope, &err) != DAYBAKE_OK) {
        ok = 0;
        break;
      }
      double dd, l, v;
      bench_compare(&c->hm, c->rows, c->nrows, c->vis, c->ref, c->slope, &dd, &l, &v);
      if (dd > dsum) dsum = dd;
      lsum += l;
      vsum += v;
      ncmp++;
    }
  }
  daybake_tracer_destroy(tr);
  daybake_tracer_destroy(ref);
  if (!ok) { say(c, 1, "%s: %s", daybake_method_name(m), err.message); return; }
  res.seconds = total / DAY_FRAMES;
  res.day_total = total;
  res.day_prepare = tprep;
  res.disagree_pct = dsum;
  res.light_mae = ncmp ? lsum / ncmp : 0;
  res.vis_mae = ncmp ? vsum / ncmp : 0;
  res.work_bytes = (double)daybake_tracer_bytes(m, W, H, &o) + (m == DAYBAKE_METHOD_HORIZON ? (double)plan.bytes : 0);
  res.peak_rss = bench_peak_rss_bytes();
  bench_report_add(c->rep, &res);
}

static void bench_days(bench_ctx *c) {
  bench_day d;
  if (bench_day_frames(c, &d) != 0) return;
  daybake_trace_options def;
  daybake_trace_options_default(&def);
  daybake_horizon_plan plan;
  daybake_horizon_plan_make(d.up_az, d.up, def.horizon_tolerance_deg, c->hm.width, c->hm.height, &plan);
  if (plan.directions)
    say(c, 0, "day: 144 frames (%d with the sun up), 2026-06-21 at 45.83 N 6.87 E; horizon plan: %d %s azimuths over "
        "%.1f deg (mean step %.3f deg, %.1f MiB)", d.up, plan.directions, plan.own_azimuths ? "of the day's own" : "evenly spaced",
        plan.span_deg, plan.step_deg, plan.bytes / 1048576.0);
  else
    say(c, 0, "day: 144 frames (%d with the sun up), 2026-06-21 at 45.83 N 6.87 E; horizon plan: per frame (%s)", d.up,
        plan.reason);
  for (int im = 0; im < c->o->nmethods; im++) {
    daybake_method m = c->o->methods[im];
    /* horizon with tolerances: one day per tolerance (the trade curve). */
    if (m == DAYBAKE_METHOD_HORIZON && c->o->ntol)
      for (int ir = 0; ir < c->o->ntol; ir++) bench_day_method(c, &d, m, c->o->tolerances[ir]);
    else
      bench_day_method(c, &d, m, -1);
  }
}

int bench_run(const bench_options *o, bench_report *rep, bench_say say_fn, void *user) {
  bench_ctx c;
  memset(&c, 0, sizeof c);
  c.o = o;
  c.rep = rep;
  c.say = say_fn;
  c.user = user;
  memset(rep, 0, sizeof *rep);
  char map_name[512];
  int rc = bench_load_map(&c, map_name, sizeof map_name);
  if (rc) { daybake_heightmap_free(&c.hm); return rc; }
  const int W = c.hm.width, H = c.hm.height;
  const size_t npix = (size_t)W * (size_t)H;
  c.ref = malloc(npix * sizeof(float));
  c.vis = malloc(npix * sizeof(float));
  c.slope = malloc(npix * sizeof(float));
  if (!c.ref || !c.vis || !c.slope || bench_choose_rows(&c) != 0) {
    say(&c, 1, "out of memory for a %d x %d map", W, H);
    goto done;
  }
  bench_report_init(rep, map_name, W, H, c.hm.dx, c.hm.dy, omp_get_max_threads(), c.subset, c.nrows, c.step);
  say(&c, 0, "daybake bench: %s, %d x %d, cells %.3f x %.3f m, %d threads", map_name, W, H, c.hm.dx, c.hm.dy,
      omp_get_max_threads());
  if (c.subset)
    say(&c, 0, "reference on %d of %d rows (every %d-th row from %d); its time is scaled by %.2f to the whole map; "
        "errors are measured on those rows for every method", c.nrows, H, c.step, c.step / 2, (double)H / c.nrows);
  rep->floor_seconds = bench_memory_floor(&c.hm, c.vis, o->repeat > 5 ? o->repeat : 5);
  say(&c, 0, "memory floor: %.2f ms per frame (one pass reading the heights and writing one float per sample)",
      rep->floor_seconds * 1e3);
  if (o->load) {
    if (bench_load_start(o->load) != 0) { say(&c, 1, "could not start %d load threads", o->load); goto done; }
    say(&c, 0, "load: %d busy threads compete for the CPUs while every row is measured", o->load);
  }
  if (o->day) bench_days(&c);
  else bench_frames(&c);
  bench_report_ratios(rep);

done:
  bench_load_stop();
  free(c.ref);
  free(c.vis);
  free(c.slope);
  free(c.rows);
  daybake_heightmap_free(&c.hm);
  return c.status;
}
