/* One frame of a scene (daybake/frame.h): the set-up a bake does before its first frame, kept in
 * a context, and the per-frame trace, slope term and composition the bake's workers, `shade` and
 * `bench --models` share. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/internal.h"
#include "scene/frame_internal.h"
#include "scene/lightmap.h"
#include "scene/pipeline.h"
#include "trace/trace_internal.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}


void daybake_frame_options_default(daybake_frame_options *opt) {
  memset(opt, 0, sizeof *opt);
  opt->first_frame = -1;
  opt->last_frame = -1;
}

void daybake_frame_context_free(daybake_frame_context *ctx) {
  if (!ctx) return;
  daybake_tracer_destroy(ctx->tracer);
  if (!ctx->hm_borrowed) daybake_heightmap_free(&ctx->hm);
  free(ctx->frames);
  free(ctx->svf);
  free(ctx->models_json);
  free(ctx->sc);
  scene_geo_free(&ctx->geo);
  terrain_overview_free(&ctx->ov);
  free(ctx);
}

/* The tracer, prepared for the azimuths of the frames first..last the sun is up in. */
static daybake_status make_tracer(daybake_frame_context *c, const daybake_frame_options *opt, daybake_error *err) {
  daybake_trace_options to;
  scene_trace_options(c->sc, &c->models, &to);
  to.threads = opt->threads;
  if (c->tile.count) { /* the halo's rows are only read (daybake_frame_render zeroes their visibility) */
    to.rows_first = c->tile.row0 - c->w0;
    to.rows_count = c->tile.rows;
  }
  daybake_status s = daybake_tracer_create(&c->hm, &to, &c->tracer, err);
  if (s != DAYBAKE_OK) return s;
  double *az = db_alloc((size_t)(c->last - c->first + 1), sizeof(double), err);
  if (!az) return DAYBAKE_E_NOMEM;
  int naz = 0;
  for (int i = c->first; i <= c->last; i++)
    if (c->frames[i].pos.elevation_deg > -DAYBAKE_SUN_RADIUS_DEG)
      az[naz++] = db_wrap360(c->frames[i].pos.azimuth_deg - c->sc->terrain.north_offset);
  s = daybake_tracer_prepare(c->tracer, az, naz, err);
  free(az);
  if (s == DAYBAKE_OK && *daybake_tracer_note(c->tracer)) db_notice(opt->notice, opt->user, "%s", daybake_tracer_note(c->tracer));
  return s;
}

/* The memory a bake plans for a window of `rows` rows (the strip `strip_rows` of them) of the
 * map: heightmap, tracer, frame buffers as the pipeline will plan them with `bake_threads`, the
 * sky-view factor and, for a tile part, the overview. */
static double planned_mib(const daybake_frame_context *c, int bake_threads, int W, int rows, int strip_rows, int part,
                          int *in_flight_out) {
  const scene_models *m = &c->models;
  daybake_trace_options to;
  scene_trace_options(c->sc, m, &to);
  int workers, tthreads, in_flight;
  size_t n = (size_t)W * (size_t)rows;
  bake_pipeline_plan(bake_threads, c->last - c->first + 1, n * (size_t)m->channels * sizeof(float), &workers, &tthreads,
                     &in_flight);
  double bytes = (double)daybake_heightmap_bytes(W, rows) + (double)daybake_tracer_bytes(to.method, W, rows, &to) +
                 (part ? (double)terrain_overview_bytes(&c->ov) : 0.0) + (double)n * sizeof(float) * m->channels * in_flight +
                 (double)n * sizeof(float) * workers * (m->channels == 3 ? 2 : 1) +
                 /* the outputs' converted copies of the strip, one per frame in flight */
                 (double)W * strip_rows * sizeof(float) * m->channels * in_flight +
                 (m->sky_svf ? (double)n * sizeof(float) : 0.0);
  if (in_flight_out) *in_flight_out = in_flight;
  return bytes / 1048576.0;
}

/* A tile part's window: the rows its frames' halo needs, checked against terrain.memory_budget
 * (heightmap, tracer and frame buffers as the pipeline will plan them) before it is loaded. */
static daybake_status tile_window(daybake_frame_context *c, const daybake_frame_options *opt, int bake_threads,
                                  const char *overview_from, daybake_error *err) {
  const daybake_scene *sc = c->sc;
  const scene_models *m = &c->models;
  int worst, worst_rows;
  daybake_status s = tile_window_rows(sc, &c->ov, &c->tile, m->soft, c->frames, c->first, c->last, &c->w0, &c->w1,
                                      &worst, &worst_rows, err);
  if (s != DAYBAKE_OK) return s;
  int rows = c->w1 - c->w0, W = c->ov.width, in_flight;
  double mib = planned_mib(c, bake_threads, W, rows, c->tile.rows, 1, &in_flight);
  db_notice(opt->notice, opt->user, "tile %d/%d: rows %d..%d of %d; window rows %d..%d (halo %d north, %d south%s%s); terrain %s; "
         "overview %s; planned memory %.1f MiB", c->tile.index, c->tile.count, c->tile.row0,
         c->tile.row0 + c->tile.rows - 1, c->ov.height, c->w0, c->w1 - 1, c->tile.row0 - c->w0,
         c->w1 - c->tile.row0 - c->tile.rows, worst >= 0 ? ", widest for frame " : "",
         worst >= 0 ? c->frames[worst].utc_text : "", c->ov.reader, overview_from, mib);
  if (sc->terrain.memory_budget > 0 && mib > sc->terrain.memory_budget)
    return db_fail(err, DAYBAKE_E_INVALID,
                   "terrain.memory_budget: tile %d/%d needs rows %d..%d (%d rows of %d samples%s%s, %d frames in flight), "
                   "%.1f MiB, more than the budget of %.1f MiB: raise terrain.memory_budget, use more tiles (--tile I/N "
                   "with a larger N, or a smaller terrain.tile) or fewer --threads", c->tile.index, c->tile.count, c->w0,
                   c->w1 - 1, rows, W, worst >= 0 ? "; the halo of frame " : "",
                   worst >= 0 ? c->frames[worst].utc_text : "", in_flight, mib, sc->terrain.memory_budget);
  if ((s = terrain_window_load(&c->src, &c->ov, c->w0, rows, opt->max_image_samples, &c->hm, err)) != DAYBAKE_OK)
    return db_fail_prefix(err, s, "%s: ", c->src.path[0] ? "terrain.heightmap" : "terrain (generated)");
  return DAYBAKE_OK;
}

/* Another's loaded map as the context's terrain (daybake_frame_context_create_with_heightmap). */
static daybake_status borrow_terrain(daybake_frame_context *c, const daybake_heightmap *hm, long long max_samples,
                                     daybake_error *err) {
  if (!hm->h || hm->width < 1 || hm->height < 1 || !(hm->dx > 0) || !(hm->dy > 0))
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: the heightmap given is empty (%d x %d samples, cells %g x %g m)",
                   hm->width, hm->height, hm->dx, hm->dy);
  if (hm->map_height != 0 || hm->row0 != 0)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: the heightmap given is a window (rows %d.. of %d), not a whole map",
                   hm->row0, hm->map_height);
  long long limit = max_samples > 0 ? max_samples : DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
  if ((long long)hm->width * hm->height > limit)
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: the heightmap given has %d x %d samples, more than the limit of %lld",
                   hm->width, hm->height, limit);
  c->hm = *hm;
  c->hm_borrowed = 1;
  return DAYBAKE_OK;
}

/* What every context needs before its terrain: the scene checked, its georeferencing, the sun
 * frames and the range. */
static daybake_status context_head(daybake_frame_context *c, const daybake_scene *scene, const daybake_frame_options *opt,
                                   daybake_error *err) {
  daybake_status s = daybake_scene_validate(scene, err);
  if (s != DAYBAKE_OK) return s;
  if (opt->threads < 0) return db_fail(err, DAYBAKE_E_INVALID, "--threads: %d is not a thread count", opt->threads);
  if (!(c->sc = db_alloc(1, sizeof *c->sc, err))) return DAYBAKE_E_NOMEM;
  if ((s = scene_resolve_georef(scene, c->sc, &c->geo, opt->notice, opt->user, err)) != DAYBAKE_OK) return s;
  char warning[512];
  s = scene_sun_frames(c->sc, opt->max_frames, &c->frames, &c->nframes, warning, sizeof warning, err);
  if (s != DAYBAKE_OK) return s;
  if (warning[0]) db_notice(opt->notice, opt->user, "warning: %s", warning);
  if (c->nframes < 1) return db_fail(err, DAYBAKE_E_INVALID, "sun: the span yields no frames");
  c->first = opt->first_frame;
  c->last = opt->last_frame;
  if (c->first < 0 && c->last < 0) { c->first = 0; c->last = c->nframes - 1; }
  if (c->first < 0 || c->last < c->first || c->last >= c->nframes)
    return db_fail(err, DAYBAKE_E_INVALID, "--frames %d:%d: the day has frames 0:%d", opt->first_frame,
                   opt->last_frame, c->nframes - 1);
  return DAYBAKE_OK;
}

static daybake_status context_init(daybake_frame_context *c, const daybake_scene *scene, const daybake_frame_options *opt,
                                   const frame_part *part, const daybake_heightmap *shared_hm, daybake_error *err) {
  daybake_status s = context_head(c, scene, opt, err);
  if (s != DAYBAKE_OK) return s;
  int tile_index = part ? part->tile_index : 0, tile_count = part ? part->tile_count : 0;
  const char *ov_file = part && part->overview_file && *part->overview_file ? part->overview_file : NULL;
  const terrain_overview *shared = part ? part->overview : NULL;
  char overview_from[DAYBAKE_PATH_MAX + 32];
  snprintf(overview_from, sizeof overview_from, "%s%s", shared ? "shared by the bake" : ov_file ? "from " : "made in one pass",
           shared ? "" : ov_file ? ov_file : "");
  if (tile_count > 1) {
    /* A tile part reads the whole map once, streamed, for its overview (unless the plan or the
     * bake that split itself made it); then only its window. */
    tile_part probe = {.index = tile_index, .count = tile_count};
    if ((s = tile_check_scene(c->sc, &probe, err)) != DAYBAKE_OK ||
        (s = tile_overview(c->sc, ov_file, shared, &c->src, &c->ov, &c->whole, err)) != DAYBAKE_OK ||
        (s = tile_part_init(tile_index, tile_count, c->whole.width, c->whole.height, &c->tile, err)) != DAYBAKE_OK)
      return s;
  } else {
    if ((s = shared_hm ? borrow_terrain(c, shared_hm, opt->max_image_samples, err)
                    : scene_load_terrain(c->sc, opt->max_image_samples, &c->hm, err)) != DAYBAKE_OK ||
        (s = tile_part_init(tile_index, tile_count, c->hm.width, c->hm.height, &c->tile, err)) != DAYBAKE_OK)
      return s;
  }
  scene_models *m = &c->models;
  scene_decide_models(c->sc, frame_context_map(c), c->frames, c->nframes, m);
  db_notice(opt->notice, opt->user, "refraction %s: %s", m->refraction ? "on" : "off", m->refraction_why);
  db_notice(opt->notice, opt->user, "curvature %s: %s", m->curvature ? "on" : "off", m->curvature_why);
  db_notice(opt->notice, opt->user, "soft shadows %s: %s", m->soft ? "on" : "off", m->soft_why);
  db_notice(opt->notice, opt->user, "atmosphere %s: %s", m->atmosphere ? "on" : "off", m->atmosphere_why);
  db_notice(opt->notice, opt->user, "sky light %s: %s", m->sky_svf ? "svf" : "constant", m->sky_why);
  if (!(c->models_json = scene_models_json(m))) return db_fail(err, DAYBAKE_E_NOMEM, "models: out of memory");
  if (c->tile.count && (s = tile_window(c, opt, part->bake_threads, overview_from, err)) != DAYBAKE_OK) return s;
  c->slope_only = opt->slope_only != 0;
  if (c->slope_only) return DAYBAKE_OK; /* only max(0, N.L) will be asked for: nothing else is modelled */
  if ((s = make_tracer(c, opt, err)) != DAYBAKE_OK) return s;

  if (m->sky_svf) {
    size_t n = (size_t)c->hm.width * (size_t)c->hm.height;
    if (!(c->svf = db_alloc(n, sizeof(float), err)))
      return db_fail_prefix(err, DAYBAKE_E_NOMEM, "sky-view factor for a %d x %d map: ", c->hm.width, c->hm.height);
    if ((s = trace_sky_view_threads(&c->hm, c->sc->terrain.edge, 0, opt->threads, c->svf, err)) != DAYBAKE_OK) return s;
  }
  c->render_threads = opt->threads;
  return DAYBAKE_OK;
}

static daybake_status context_create(const daybake_scene *scene, const daybake_frame_options *opt_in,
                                     const frame_part *part, const daybake_heightmap *shared_hm,
                                     daybake_frame_context **out, daybake_error *err) {
  *out = NULL;
  daybake_frame_options opt;
  if (opt_in) opt = *opt_in; else daybake_frame_options_default(&opt);
  daybake_frame_context *c = db_calloc(1, sizeof *c, err);
  if (!c) return DAYBAKE_E_NOMEM;
  daybake_status s = context_init(c, scene, &opt, part, shared_hm, err);
  if (s != DAYBAKE_OK) { daybake_frame_context_free(c); return s; }
  *out = c;
  return DAYBAKE_OK;
}

daybake_status daybake_frame_context_create(const daybake_scene *scene, const daybake_frame_options *opt_in,
                                            daybake_frame_context **out, daybake_error *err) {
  return context_create(scene, opt_in, NULL, NULL, out, err);
}

daybake_status daybake_frame_context_create_with_heightmap(const daybake_scene *scene, const daybake_heightmap *hm,
                                                           const daybake_frame_options *opt_in,
                                                           daybake_frame_context **out, daybake_error *err) {
  if (!hm) {
    if (out) *out = NULL;
    return db_fail(err, DAYBAKE_E_INVALID, "terrain: no heightmap given");
  }
  return context_create(scene, opt_in, NULL, hm, out, err);
}

const daybake_heightmap *frame_context_map(const daybake_frame_context *ctx) {
  return ctx->tile.count ? &ctx->whole : &ctx->hm;
}

daybake_status frame_context_create_part(const daybake_scene *scene, const daybake_frame_options *opt_in,
                                         const frame_part *part, daybake_frame_context **out, daybake_error *err) {
  return context_create(scene, opt_in, part, NULL, out, err);
}

void frame_context_set_render_threads(daybake_frame_context *ctx, int threads) { ctx->render_threads = threads; }

int daybake_frame_context_width(const daybake_frame_context *ctx) { return ctx->hm.width; }
int daybake_frame_context_height(const daybake_frame_context *ctx) { return ctx->hm.height; }
int daybake_frame_context_channels(const daybake_frame_context *ctx) { return ctx->models.channels; }
const daybake_heightmap *daybake_frame_context_heightmap(const daybake_frame_context *ctx) { return &ctx->hm; }
const char *daybake_frame_context_models_json(const daybake_frame_context *ctx) { return ctx->models_json; }

const daybake_raster_geo *daybake_frame_context_geo(const daybake_frame_context *ctx, daybake_raster_geo *out) {
  return scene_raster_geo(&ctx->geo, &ctx->hm, ctx->sc->terrain.nodata_hole, out);
}

const daybake_sun_frame *daybake_frame_context_frames(const daybake_frame_context *ctx, int *count) {
  if (count) *count = ctx->nframes;
  return ctx->frames;
}

daybake_status daybake_frame_context_sun_at(const daybake_frame_context *ctx, double utc, daybake_sun_position *pos,
                                            daybake_error *err) {
  daybake_site site;
  scene_site(ctx->sc, &site);
  site.refraction = ctx->models.refraction;
  return daybake_sun_position_at(&site, utc, pos, err);
}

daybake_status daybake_frame_context_day_events(const daybake_frame_context *ctx, daybake_sun_day *day,
                                                daybake_error *err) {
  const daybake_scene *sc = ctx->sc;
  if (sc->sun.mode != DAYBAKE_SUN_ASTRONOMICAL)
    return db_fail(err, DAYBAKE_E_INVALID, "sun.mode: the day's events need an astronomical sun");
  daybake_site site;
  scene_site(sc, &site);
  daybake_date date;
  daybake_timezone tz;
  daybake_status s = daybake_date_parse(sc->sun.date, &date, err);
  if (s != DAYBAKE_OK) return db_fail_prefix(err, s, "sun.date: ");
  if ((s = daybake_timezone_parse(sc->sun.timezone, &tz, err)) != DAYBAKE_OK) return db_fail_prefix(err, s, "sun.timezone: ");
  return daybake_sun_day_events(&site, &tz, date, day, err);
}

daybake_status daybake_frame_render(const daybake_frame_context *ctx, const daybake_sun_position *sun,
                                    const daybake_frame_buffers *buf, daybake_frame_stats *stats, daybake_error *err) {
  daybake_frame_stats st = {0};
  if (stats) *stats = st;
  if (!ctx || !sun || !buf) return db_fail(err, DAYBAKE_E_INVALID, "frame: no context, sun or buffers");
  if (ctx->slope_only ? !buf->slope : !buf->lightmap)
    return db_fail(err, DAYBAKE_E_INVALID, "frame: no %s buffer", ctx->slope_only ? "slope (slope_only context)" : "lightmap");
  const daybake_scene *sc = ctx->sc;
  const scene_models *m = &ctx->models;
  const daybake_heightmap *hm = &ctx->hm;
  const size_t n = (size_t)hm->width * (size_t)hm->height;
  const int threads = ctx->render_threads;
  double az = db_wrap360(sun->azimuth_deg - sc->terrain.north_offset);
  double el = sun->elevation_deg;
  lightmap_light light;
  light.ambient = sc->light.ambient;
  light.channels = m->channels;
  double tr[3] = {1, 1, 1};
  if (m->atmosphere) daybake_sun_transmittance(sun->elevation_true_deg, sc->sun.site_elevation, sc->light.turbidity, tr);
  for (int k = 0; k < 3; k++) {
    light.sun_rgb[k] = sc->light.sun_color[k] * tr[k];
    light.shadow_rgb[k] = sc->light.shadow_color[k];
  }
  const float *holes = hm->holes ? hm->h : NULL;
  int night = el <= (m->soft ? -DAYBAKE_SUN_RADIUS_DEG : 0.0);
  double t0 = now_s();
  if (ctx->slope_only) { /* the slope term of the full frame below, alone */
    daybake_status s = night ? DAYBAKE_OK
                             : trace_slope_threads(hm, sc->terrain.normals, sc->terrain.edge, az, el, threads, buf->slope, err);
    st.compose_s = now_s() - t0;
    st.lit = !night;
    if (stats && s == DAYBAKE_OK) *stats = st;
    return s;
  }
  if (night) {
    lightmap_compose(&light, NULL, NULL, ctx->svf, holes, n, threads, buf->lightmap);
    st.compose_s = now_s() - t0;
    if (stats) *stats = st;
    return DAYBAKE_OK;
  }
  float *vis = buf->visibility, *slope = buf->slope, *own_vis = NULL, *own_slope = NULL;
  if (!vis && !(vis = own_vis = db_alloc(n, sizeof(float), err))) return DAYBAKE_E_NOMEM;
  /* A grey frame composes in place over its slope term: one buffer less per sample. */
  if (!slope) slope = m->channels == 1 ? buf->lightmap : (own_slope = db_alloc(n, sizeof(float), err));
  daybake_status s = slope ? DAYBAKE_OK : DAYBAKE_E_NOMEM;
  if (s == DAYBAKE_OK && ctx->tile.count) { /* the tracer may leave the halo's rows as they were */
    const size_t W = (size_t)hm->width, r0 = (size_t)(ctx->tile.row0 - ctx->w0), r1 = r0 + (size_t)ctx->tile.rows;
    memset(vis, 0, r0 * W * sizeof *vis);
    memset(vis + r1 * W, 0, ((size_t)hm->height - r1) * W * sizeof *vis);
  }
  if (s == DAYBAKE_OK) s = trace_tracer_shadow_threads(ctx->tracer, az, el, threads, vis, err);
  double t1 = now_s();
  st.trace_s = t1 - t0;
  if (s == DAYBAKE_OK)
    s = trace_slope_threads(hm, sc->terrain.normals, sc->terrain.edge, az, el, threads, slope, err);
  if (s == DAYBAKE_OK) lightmap_compose(&light, vis, slope, ctx->svf, holes, n, threads, buf->lightmap);
  st.compose_s = now_s() - t1;
  st.lit = 1;
  st.traced = 1;
  free(own_vis);
  free(own_slope);
  if (stats && s == DAYBAKE_OK) *stats = st;
  return s;
}

daybake_status frame_plan_tiles(const daybake_scene *scene, const daybake_frame_options *opt_in, int bake_threads,
                                frame_tile_plan *out, daybake_error *err) {
  memset(out, 0, sizeof *out);
  out->tiles = 1;
  out->part_index = -1;
  daybake_frame_options opt;
  if (opt_in) opt = *opt_in; else daybake_frame_options_default(&opt);
  daybake_frame_context *c = db_calloc(1, sizeof *c, err);
  if (!c) return DAYBAKE_E_NOMEM;
  daybake_status s = context_head(c, scene, &opt, err);
  /* The overview gives the whole map's size and relief (the models) in one streamed pass, and the
   * block maxima the parts' halos are planned from. */
  if (s == DAYBAKE_OK) s = tile_overview_make(c->sc, NULL, NULL, &c->src, &c->ov, err);
  float *rowmax = NULL, *rowmin = NULL;
  if (s == DAYBAKE_OK) {
    tile_overview_figures(&c->ov, &c->whole);
    scene_decide_models(c->sc, &c->whole, c->frames, c->nframes, &c->models);
    out->width = c->ov.width;
    out->height = c->ov.height;
    out->nframes = c->nframes;
    out->whole_mib = planned_mib(c, bake_threads, c->ov.width, c->ov.height, c->ov.height, 0, NULL);
    double budget = c->sc->terrain.memory_budget;
    if (budget > 0 && out->whole_mib > budget) s = tile_block_rows(&c->ov, &rowmax, &rowmin, err);
    if (s == DAYBAKE_OK && budget > 0 && out->whole_mib > budget) {
      int H = c->ov.height, found = 0;
      int n = (int)(out->whole_mib / budget);
      if (n < 2) n = 2;
      /* Consecutive counts first, then 1.25 times larger steps, up to one row a tile. */
      for (int step = 0; n <= H && !found; step++) {
        double worst = 0;
        int worst_i = 0, worst_rows = 0;
        for (int i = 0; i < n; i++) {
          tile_part tp;
          if ((s = tile_part_init(i, n, c->ov.width, H, &tp, err)) != DAYBAKE_OK) break;
          int w0, w1, wf, wr;
          tile_window_rows_of(c->sc, &c->ov, rowmax, rowmin, &tp, c->models.soft, c->frames, c->first, c->last, &w0,
                              &w1, &wf, &wr);
          double mib = planned_mib(c, bake_threads, c->ov.width, w1 - w0, tp.rows, 1, NULL);
          if (mib > worst) { worst = mib; worst_i = i; worst_rows = w1 - w0; }
          if (mib > budget) break;
        }
        if (s != DAYBAKE_OK) break;
        out->part_mib = worst;
        out->part_index = worst_i;
        out->part_rows = worst_rows;
        if (worst <= budget) { found = 1; out->tiles = n; break; }
        if (n == H) break;
        int next = step < 16 ? n + 1 : n + n / 4;
        n = next > H ? H : next;
      }
      if (s == DAYBAKE_OK && !found)
        s = db_fail(err, DAYBAKE_E_INVALID,
                    "terrain.memory_budget: the whole %d x %d map plans %.1f MiB, and no split into row strips fits "
                    "the budget of %.1f MiB (the last tried, %d tiles, plans %.1f MiB for tile %d: its halo needs %d "
                    "rows); raise terrain.memory_budget or use fewer --threads",
                    c->ov.width, H, out->whole_mib, budget, n, out->part_mib, out->part_index, out->part_rows);
    }
  }
  free(rowmax);
  free(rowmin);
  if (s == DAYBAKE_OK) { out->ov = c->ov; memset(&c->ov, 0, sizeof c->ov); }
  daybake_frame_context_free(c);
  return s;
}
