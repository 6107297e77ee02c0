/* The bake: scene -> sun frames -> terrain -> tracer -> lightmap -> sinks + manifest.
 * Everything that can be checked is checked before the first file is written, so bad input
 * leaves no output behind; a failure or interrupt half way keeps the frames already written and
 * a valid manifest that lists them ("complete": false). */
#define _POSIX_C_SOURCE 200809L /* POSIX calls (strtok_r, clock_gettime, isatty) under -std=c11 */
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/internal.h"
#include "daybake/color.h"
#include "daybake/encode.h"
#include "daybake/scene.h"
#include "daybake/video.h"
#include "scene/bake_internal.h"
#include "scene/frame_internal.h"
#include "scene/pipeline.h"
#include "scene/bake_split.h"
#include "scene/sun_hours.h"

#define EARTH_RADIUS_M 6371008.8
#define MAX_SINKS 8

void daybake_bake_options_default(daybake_bake_options *opt) {
  memset(opt, 0, sizeof *opt);
  opt->first_frame = -1;
  opt->last_frame = -1;
}

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

void scene_terrain_options(const daybake_scene *sc, daybake_terrain_options *to) {
  daybake_terrain_options_default(to);
  to->cell_size = sc->terrain.cell_size;
  to->cell_size_y = sc->terrain.cell_size_y;
  to->height_scale = sc->terrain.height_scale;
  to->height_offset = sc->terrain.height_offset;
  to->has_nodata = sc->terrain.has_nodata;
  to->nodata = sc->terrain.nodata;
  to->nodata_mode = sc->terrain.nodata_hole ? DAYBAKE_NODATA_HOLE : DAYBAKE_NODATA_FILL;
  to->band = sc->terrain.band;
}

daybake_status scene_load_terrain(const daybake_scene *sc, long long max_samples, daybake_heightmap *hm,
                                  daybake_error *err) {
  daybake_terrain_options to;
  scene_terrain_options(sc, &to);
  to.max_samples = max_samples;
  /* A repeating surface needs a generated map that repeats too, or every tile border is a seam. */
  to.periodic = sc->terrain.edge == DAYBAKE_EDGE_WRAP;
  daybake_status s;
  if (sc->terrain.heightmap[0]) {
    s = daybake_heightmap_load(sc->terrain.heightmap, &to, hm, err);
    if (s != DAYBAKE_OK) db_fail_prefix(err, s, "terrain.heightmap: ");
  } else {
    s = daybake_heightmap_generate(sc->terrain.size, sc->terrain.size, sc->terrain.seed, &to, hm, err);
    if (s != DAYBAKE_OK) db_fail_prefix(err, s, "terrain (generated): ");
  }
  return s;
}

daybake_status scene_sun_frames(const daybake_scene *sc, int max_frames, daybake_sun_frame **frames, int *count,
                                char *warning, int warning_size, daybake_error *err) {
  daybake_span span;
  memset(&span, 0, sizeof span);
  daybake_status s;
  warning[0] = 0;
  if ((s = daybake_date_parse(sc->sun.date, &span.date, err)) != DAYBAKE_OK) return db_fail_prefix(err, s, "sun.date: ");
  if ((s = daybake_timezone_parse(sc->sun.timezone, &span.tz, err)) != DAYBAKE_OK) return db_fail_prefix(err, s, "sun.timezone: ");
  if ((s = daybake_time_spec_parse(sc->sun.start, &span.start, err)) != DAYBAKE_OK) return db_fail_prefix(err, s, "sun.start: ");
  if ((s = daybake_time_spec_parse(sc->sun.end, &span.end, err)) != DAYBAKE_OK) return db_fail_prefix(err, s, "sun.end: ");
  span.step_minutes = sc->sun.frames > 0 ? 0 : sc->sun.step;
  span.frames = sc->sun.frames;
  span.max_frames = max_frames;
  if (sc->sun.mode == DAYBAKE_SUN_KEYFRAMES) {
    s = daybake_sun_frames_keyframes(sc->sun.keyframes, &span, frames, count, err);
    if (s != DAYBAKE_OK) db_fail_prefix(err, s, "sun.keyframes: ");
    return s;
  }
  daybake_site site;
  scene_site(sc, &site);
  s = daybake_sun_frames(&site, &span, frames, count, warning, warning_size, err);
  if (s != DAYBAKE_OK) db_fail_prefix(err, s, "sun: ");
  return s;
}

void scene_site(const daybake_scene *sc, daybake_site *site) {
  daybake_site_default(site);
  site->latitude_deg = sc->sun.latitude;
  site->longitude_deg = sc->sun.longitude;
  site->elevation_m = sc->sun.site_elevation;
  site->pressure_hpa = sc->sun.pressure;
  site->temperature_c = sc->sun.temperature;
  site->delta_t_s = sc->sun.delta_t;
  site->refraction = sc->sun.refraction != DAYBAKE_OFF; /* auto: on for astronomical scenes */
}

static int is_grey(const double c[3]) { return c[0] == c[1] && c[1] == c[2]; }

/* Decides each optional model from the whole day's frames (never from a --frames range, so that
 * split bakes agree) and explains the choice in words for the CLI and the manifest. */
void scene_decide_models(const daybake_scene *sc, const daybake_heightmap *hm,
                         const daybake_sun_frame *frames, int count, scene_models *m) {
  memset(m, 0, sizeof *m);
  double relief = (double)hm->hmax - (double)hm->hmin;
  double cell = hm->dx < hm->dy ? hm->dx : hm->dy;

  /* Refraction of the sun's elevation: the sun module applies it; astronomical scenes only. */
  if (sc->sun.mode == DAYBAKE_SUN_KEYFRAMES) {
    m->refraction = 0;
    snprintf(m->refraction_why, sizeof m->refraction_why, "keyframed sun: directions are used as given");
  } else {
    m->refraction = sc->sun.refraction != DAYBAKE_OFF;
    snprintf(m->refraction_why, sizeof m->refraction_why, "%s",
             sc->sun.refraction == DAYBAKE_AUTO ? "astronomical sun (auto)"
             : m->refraction ? "sun.refraction = true" : "sun.refraction = false");
  }

  /* Earth curvature: drop of the target across the map's diagonal against the relief. */
  double w = (hm->width - 1) * hm->dx, h = (hm->height - 1) * hm->dy;
  double diag = sqrt(w * w + h * h);
  m->earth_radius_eff = EARTH_RADIUS_M / (1.0 - sc->light.refraction_coefficient);
  double drop = diag * diag / (2.0 * m->earth_radius_eff);
  double frac = relief > 0 ? drop / relief : 0;
  if (sc->light.curvature == DAYBAKE_AUTO) {
    m->curvature = relief > 0 && frac > SCENE_CURVATURE_RELIEF_FRACTION;
    snprintf(m->curvature_why, sizeof m->curvature_why,
             "drop %.3g m across the %.3g km diagonal is %.3g%% of the %.4g m relief (%s %.3g%%)",
             drop, diag / 1000, frac * 100, relief, m->curvature ? ">" : "<=", SCENE_CURVATURE_RELIEF_FRACTION * 100);
  } else {
    m->curvature = sc->light.curvature == DAYBAKE_ON;
    snprintf(m->curvature_why, sizeof m->curvature_why, "light.curvature = %s (drop %.3g m across the diagonal)",
             m->curvature ? "true" : "false", drop);
  }

  /* Soft shadows: penumbra of a typical occluder (a quarter of the relief) at the median sunlit
   * elevation, h * (cot(e - r) - cot(e + r)), against one cell. */
  double r = DAYBAKE_SUN_RADIUS_DEG;
  double *els = malloc(sizeof(double) * (count > 0 ? count : 1));
  int lit = 0;
  for (int i = 0; els && i < count; i++)
    if (frames[i].pos.elevation_deg > r) els[lit++] = frames[i].pos.elevation_deg;
  double median = 0;
  if (lit) {
    for (int i = 1; i < lit; i++) { /* insertion sort: a day has few frames */
      double v = els[i];
      int j = i - 1;
      while (j >= 0 && els[j] > v) { els[j + 1] = els[j]; j--; }
      els[j + 1] = v;
    }
    median = els[lit / 2];
  }
  free(els);
  double penumbra = 0;
  if (lit && relief > 0) {
    double e = db_rad(median), rr = db_rad(r);
    double lo = e - rr > 1e-6 ? e - rr : 1e-6;
    penumbra = (relief / 4) * (1.0 / tan(lo) - 1.0 / tan(e + rr));
  }
  if (sc->light.soft == DAYBAKE_AUTO && sc->light.method == DAYBAKE_METHOD_SEED) {
    m->soft = 0;
    snprintf(m->soft_why, sizeof m->soft_why,
             "light.method = seed casts hard shadows only (penumbra %.3g m, cell %.4g m)", penumbra, cell);
  } else if (sc->light.soft == DAYBAKE_AUTO) {
    m->soft = penumbra > cell;
    snprintf(m->soft_why, sizeof m->soft_why,
             "penumbra %.3g m of a %.4g m occluder at the median sun elevation %.3g deg is %s one cell (%.4g m)",
             penumbra, relief / 4, median, m->soft ? ">" : "<=", cell);
  } else {
    m->soft = sc->light.soft == DAYBAKE_ON;
    snprintf(m->soft_why, sizeof m->soft_why, "light.soft = %s (penumbra %.3g m, cell %.4g m)",
             m->soft ? "true" : "false", penumbra, cell);
  }

  /* Sun colour and intensity from air mass: colour lightmaps of a real place only. */
  int colour = !is_grey(sc->light.sun_color) || !is_grey(sc->light.shadow_color);
  if (sc->light.atmosphere == DAYBAKE_AUTO) {
    m->atmosphere = colour && sc->sun.mode == DAYBAKE_SUN_ASTRONOMICAL;
    snprintf(m->atmosphere_why, sizeof m->atmosphere_why, "%s",
             !colour ? "single-channel lightmap (auto)"
             : m->atmosphere ? "colour lightmap of an astronomical sun (auto)" : "keyframed sun (auto)");
  } else {
    m->atmosphere = sc->light.atmosphere == DAYBAKE_ON;
    snprintf(m->atmosphere_why, sizeof m->atmosphere_why, "light.atmosphere = %s", m->atmosphere ? "true" : "false");
  }
  m->channels = (colour || m->atmosphere) ? 3 : 1;

  m->sky_svf = sc->light.sky == DAYBAKE_SKY_SVF;
  snprintf(m->sky_why, sizeof m->sky_why, "%s",
           m->sky_svf ? "light.sky = svf: ambient scaled by the sky-view factor (computed once)"
                      : "light.sky = constant");
}

char *scene_models_json(const scene_models *m) {
  db_buf b = {0};
  db_buf_puts(&b, "{");
  const struct { const char *name; int on; const char *why; } rows[] = {
    {"refraction", m->refraction, m->refraction_why}, {"curvature", m->curvature, m->curvature_why},
    {"soft_shadows", m->soft, m->soft_why}, {"atmosphere", m->atmosphere, m->atmosphere_why},
    {"sky_view", m->sky_svf, m->sky_why},
  };
  for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
    db_buf_printf(&b, "%s\"%s\": {\"used\": %s, \"why\": ", i ? ", " : "", rows[i].name, rows[i].on ? "true" : "false");
    db_buf_json_string(&b, rows[i].why);
    db_buf_puts(&b, "}");
  }
  db_buf_printf(&b, ", \"channels\": %d", m->channels);
  if (m->curvature) db_buf_printf(&b, ", \"earth_radius_eff_m\": %.10g", m->earth_radius_eff);
  db_buf_puts(&b, "}");
  if (b.failed) { db_buf_free(&b); return NULL; }
  return b.data;
}

void scene_trace_options(const daybake_scene *sc, const scene_models *m, daybake_trace_options *to) {
  daybake_trace_options_default(to);
  to->method = sc->light.method;
  to->edge = sc->terrain.edge;
  to->soft = m->soft;
  to->horizon_tolerance_deg = sc->light.horizon_tolerance;
  to->march_step_cells = sc->light.march_step;
  to->earth_radius_eff_m = m->curvature ? m->earth_radius_eff : 0.0;
}

/* Inserts "_A-B" before the extension of name (a file name relative to the output folder). */
static void range_name(char *dst, size_t size, const char *name, const char *suffix) {
  const char *slash = strrchr(name, '/');
  const char *dot = strrchr(name, '.');
  if (!dot || (slash && dot < slash)) { snprintf(dst, size, "%s%s", name, suffix); return; }
  /* keep double extensions like .atlas.png together */
  if (db_has_ext(name, ".atlas.png")) dot = name + strlen(name) - 10;
  snprintf(dst, size, "%.*s%s%s", (int)(dot - name), name, suffix, dot);
}

static daybake_status join_out(char *dst, size_t size, const char *dir, const char *name, daybake_error *err) {
  int n = name[0] == '/' ? snprintf(dst, size, "%s", name) : snprintf(dst, size, "%s/%s", dir, name);
  if (n < 0 || (size_t)n >= size) return db_fail(err, DAYBAKE_E_INVALID, "%s/%s: path too long", dir, name);
  return DAYBAKE_OK;
}

static daybake_ktx2_format ktx2_format(const char *name, int channels) {
  if (!strcmp(name, "r8")) return DAYBAKE_KTX2_R8_UNORM;
  if (!strcmp(name, "rgba8_srgb")) return DAYBAKE_KTX2_R8G8B8A8_SRGB;
  if (!strcmp(name, "r16f")) return DAYBAKE_KTX2_R16_SFLOAT;
  if (!strcmp(name, "rgba16f")) return DAYBAKE_KTX2_R16G16B16A16_SFLOAT;
  return channels == 1 ? DAYBAKE_KTX2_R8_UNORM : DAYBAKE_KTX2_R8G8B8A8_SRGB;
}

static const char *nonempty(const char *s) { return s && *s ? s : NULL; }

/* A file the bake writes besides the frame images, relative to the output folder, and the key
 * that names it (for the collision check). */
typedef struct out_name { const char *key; char name[DAYBAKE_PATH_MAX]; } out_name;

typedef struct bake_state {
  daybake_sink *sinks[MAX_SINKS];
  int nsinks;
  daybake_sink *images;            /* also in sinks[]; its records feed the manifest */
  daybake_manifest *manifest;
  daybake_color_config *color;
  daybake_frame_context *fc;       /* terrain, sun path, models, tracer: what every frame needs */
  const daybake_heightmap *hm;     /* fc's */
  const daybake_sun_frame *frames;
  const scene_geo *geo;
  int atlas_cols, atlas_rows;
  sun_hours *sunh;                 /* output.sun_hours / output.irradiation; NULL when neither */
  char sunh_json[4 * DAYBAKE_PATH_MAX + 64]; /* the manifest's "sun_hours" member */
  out_name named[MAX_SINKS + 4];
  int nnamed;
  tile_part tile;                  /* count 0: the whole map */
  int stage;                       /* a part for a merge (a tile, or --stage): see scene.h */
  const terrain_overview *shared_ov; /* a part of a bake that split itself: its overview */
  int staged;                      /* the part writes the staging lightmaps */
  char staging_sunh[DAYBAKE_PATH_MAX * 2 + 64];  /* the staged sun-hours sums, or "" */
  char staging_sunh_rel[DAYBAKE_PATH_MAX];
  char manifest_suffix[96];        /* a tile part's "_tIIII-of-NNNN" and the range suffix */
  daybake_bake_options opt;
  const daybake_scene *sc;         /* fc's: the scene with the values its heightmap file declares */
  int threads, workers, trace_threads, in_flight;
  int nframes, first, last, count; /* the day's frames; the range baked */
  char suffix[64];                 /* "_A-B" in file names of a --frames range, "" otherwise */
  scene_models models;
  char dir[DAYBAKE_PATH_MAX];
  char manifest_path[DAYBAKE_PATH_MAX * 2 + 32];
  int writing;                     /* the folder is made: failures go through abort_output */
  int dir_existed, lock_fd, listed;
  size_t dir_existing;
} bake_state;

static void bake_state_free(bake_state *st) {
  for (int i = 0; i < st->nsinks; i++) daybake_sink_free(st->sinks[i]);
  daybake_color_config_free(st->color);
  daybake_frame_context_free(st->fc);
  sun_hours_free(st->sunh);
}

/* The sun-hours maps are written once, at the end of the span; nothing is on disk before. */
static daybake_status open_sun_hours(const daybake_scene *sc, const char *dir, const char *suffix, bake_state *st,
                                     daybake_error *err) {
  const char *keys[2] = {"output.sun_hours", "output.irradiation"};
  const char *names[2] = {sc->output.sun_hours, sc->output.irradiation};
  char paths[2][DAYBAKE_PATH_MAX * 2], rel[2][DAYBAKE_PATH_MAX];
  if (!names[0][0] && !names[1][0]) return DAYBAKE_OK;
  for (int i = 0; i < 2; i++) {
    rel[i][0] = paths[i][0] = 0;
    if (!names[i][0]) continue;
    range_name(rel[i], sizeof rel[i], names[i], suffix);
    daybake_status s = join_out(paths[i], sizeof paths[i], dir, rel[i], err);
    if (s != DAYBAKE_OK) return db_fail_prefix(err, s, "%s: ", keys[i]);
    st->named[st->nnamed] = (out_name){keys[i], ""};
    snprintf(st->named[st->nnamed++].name, sizeof st->named[0].name, "%.*s", (int)sizeof st->named[0].name - 1, rel[i]);
  }
  db_buf j = {0};
  db_buf_puts(&j, "{\"hours\": ");
  db_buf_json_string(&j, rel[0]);
  db_buf_puts(&j, ", \"irradiation\": ");
  db_buf_json_string(&j, rel[1]);
  db_buf_puts(&j, "}");
  int failed = j.failed || !j.data || strlen(j.data) >= sizeof st->sunh_json;
  if (!failed) strcpy(st->sunh_json, j.data);
  db_buf_free(&j);
  if (failed) return db_fail(err, DAYBAKE_E_NOMEM, "output.sun_hours: manifest entry too long");
  /* A tile part sums only its strip's rows (the pipeline adds from the strip's first row). */
  return sun_hours_open(names[0][0] ? paths[0] : NULL, names[1][0] ? paths[1] : NULL, st->hm->width,
                        st->tile.count ? st->tile.rows : st->hm->height, &st->sunh, err);
}
static daybake_status open_images(const daybake_scene *sc, const char *dir, bake_state *st, daybake_error *err);

/* A part for a merge (a tile, or daybake_bake_options.stage) writes its strip of the image
 * sequence and, where the scene has outputs only the merge can write (video, texture arrays, sun
 * hours), the scene-linear float32 lightmaps they are made from (lossless, so the merged outputs
 * are the bytes a single-process bake writes) and its fixed-point sun-hours sums. */
static daybake_status open_part_sinks(const daybake_scene *sc, const char *dir, const char *suffix, bake_state *st,
                                      daybake_error *err) {
  int failed = 0;
  char *deferred = tile_deferred_json(sc, &failed);
  free(deferred);
  if (failed) return db_fail(err, DAYBAKE_E_NOMEM, "manifest: out of memory");
  if (deferred) {
    if (!strcmp(sc->output.images, TILE_STAGING_PATTERN))
      return db_fail(err, DAYBAKE_E_INVALID, "output.images: '%s' is where a part keeps its staged lightmaps",
                     sc->output.images);
    daybake_image_options io = {0};
    io.dir = dir;
    io.pattern = TILE_STAGING_PATTERN;
    io.bits = 32;
    daybake_sink *k;
    daybake_status s = daybake_sink_images_open(&io, &k, err);
    if (s != DAYBAKE_OK) return db_fail_prefix(err, s, "tile staging: ");
    st->sinks[st->nsinks++] = k;
    st->staged = 1;
    if (sc->output.sun_hours[0] || sc->output.irradiation[0]) {
      char part_suffix[96];
      snprintf(part_suffix, sizeof part_suffix, "%s", suffix);
      if (st->tile.count) tile_manifest_suffix(part_suffix, sizeof part_suffix, &st->tile, suffix);
      snprintf(st->staging_sunh_rel, sizeof st->staging_sunh_rel, "staging/sun_hours%s.bin", part_suffix);
      if ((s = join_out(st->staging_sunh, sizeof st->staging_sunh, dir, st->staging_sunh_rel, err)) != DAYBAKE_OK) return s;
      st->named[st->nnamed] = (out_name){"the staged sun hours", ""};
      snprintf(st->named[st->nnamed++].name, sizeof st->named[0].name, "%s", st->staging_sunh_rel);
    }
  }
  daybake_status s = open_images(sc, dir, st, err);
  if (s == DAYBAKE_OK && st->staging_sunh[0]) s = open_sun_hours(sc, dir, suffix, st, err);
  return s;
}


static daybake_status open_sinks(const daybake_scene *sc, const scene_models *m, const char *dir,
                                 const char *suffix, int nframes, bake_state *st, daybake_error *err) {
  daybake_status s;
  char path[DAYBAKE_PATH_MAX * 2];
  if (st->tile.count || st->stage) return open_part_sinks(sc, dir, suffix, st, err);
  if (sc->output.video[0]) {
    char name[DAYBAKE_PATH_MAX];
    range_name(name, sizeof name, sc->output.video, suffix);
    if ((s = join_out(path, sizeof path, dir, name, err)) != DAYBAKE_OK) return s;
    st->named[st->nnamed] = (out_name){"output.video", ""};
    snprintf(st->named[st->nnamed++].name, sizeof st->named[0].name, "%s", name);
    daybake_video_options vo = {0};
    vo.path = path;
    vo.codec = strcmp(sc->output.video_codec, "auto") ? nonempty(sc->output.video_codec) : NULL;
    vo.fps = sc->output.fps;
    vo.crf = sc->output.crf;
    vo.bitrate = sc->output.bitrate;
    vo.preset = nonempty(sc->output.video_preset);
    vo.color = st->color;
    vo.colorspace = nonempty(sc->output.video_colorspace);
    vo.overlay = sc->output.overlay;
    vo.max_size = sc->output.video_size;
    vo.width = st->hm->width; /* the encoder is opened now: a size it refuses fails before any file */
    vo.height = st->hm->height;
    vo.channels = m->channels;
    daybake_sink *v;
    if ((s = daybake_sink_video_open(&vo, &v, err)) != DAYBAKE_OK) return db_fail_prefix(err, s, "output.video: ");
    st->sinks[st->nsinks++] = v;
  }
  /* output.texture_array: a comma-separated list, the kind chosen by each file's extension. */
  char list[DAYBAKE_PATH_MAX];
  snprintf(list, sizeof list, "%s", sc->output.texture_array);
  char *save = NULL;
  for (char *tok = strtok_r(list, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    while (*tok == ' ') tok++;
    size_t n = strlen(tok);
    while (n && tok[n - 1] == ' ') tok[--n] = 0;
    if (!n) continue;
    if (st->nsinks >= MAX_SINKS) return db_fail(err, DAYBAKE_E_INVALID, "output.texture_array: too many files");
    char name[DAYBAKE_PATH_MAX];
    range_name(name, sizeof name, tok, suffix);
    if ((s = join_out(path, sizeof path, dir, name, err)) != DAYBAKE_OK) return s;
    daybake_sink *k = NULL;
    if (db_has_ext(tok, ".ktx2")) {
      daybake_ktx2_options ko = {0};
      ko.path = path;
      ko.format = ktx2_format(sc->output.texture_format, m->channels);
      ko.mipmaps = sc->output.mipmaps;
      ko.layers = nframes;
      ko.color = st->color;
      ko.colorspace = nonempty(sc->output.texture_colorspace);
      s = daybake_sink_ktx2_open(&ko, &k, err);
    } else if (db_has_ext(tok, ".atlas.png")) {
      daybake_stack_options so = {0};
      so.path = path;
      so.frames = nframes;
      so.color = st->color;
      so.colorspace = nonempty(sc->output.texture_colorspace);
      s = daybake_sink_atlas_open(&so, &k, &st->atlas_cols, &st->atlas_rows, err);
    } else if (db_has_ext(tok, ".exr")) {
      daybake_stack_options so = {0};
      so.path = path;
      so.frames = nframes;
      so.color = st->color;
      so.colorspace = nonempty(sc->output.texture_colorspace);
      s = daybake_sink_exr_layers_open(&so, &k, err);
    } else {
      return db_fail(err, DAYBAKE_E_INVALID, "output.texture_array: '%s' must end in .ktx2, .exr or .atlas.png", tok);
    }
    if (s != DAYBAKE_OK) return db_fail_prefix(err, s, "output.texture_array: ");
    st->sinks[st->nsinks++] = k;
    if (st->nnamed < MAX_SINKS) st->named[st->nnamed++] = (out_name){"output.texture_array", ""};
    snprintf(st->named[st->nnamed - 1].name, sizeof st->named[0].name, "%s", name);
  }
  /* The images sink comes last, so that a sink refusing the first frame (an encoder that cannot
   * take the size, an atlas that cannot be allocated) does so before any frame file exists. */
  if ((s = open_images(sc, dir, st, err)) != DAYBAKE_OK) return s;
  return open_sun_hours(sc, dir, suffix, st, err);
}

static daybake_status open_images(const daybake_scene *sc, const char *dir, bake_state *st, daybake_error *err) {
  daybake_status s;
  if (sc->output.images[0]) {
    daybake_image_options io = {0};
    io.dir = dir;
    io.pattern = sc->output.images;
    io.bits = sc->output.image_bits;
    io.color = st->color;
    io.colorspace = nonempty(sc->output.image_colorspace);
    daybake_raster_geo geo;
    /* The whole map's holes, not the window's: every part's frames declare the NoData of the
     * whole-map bake, so a part's bytes are its strip of the whole bake's. */
    io.geo = scene_raster_geo(st->geo, st->fc ? frame_context_map(st->fc) : st->hm, sc->terrain.nodata_hole, &geo);
    if (io.geo && st->tile.count && geo.has_transform) /* the strip's first row */
      geo.transform[3] += st->tile.row0 * geo.transform[5];
    if ((s = daybake_sink_images_open(&io, &st->images, err)) != DAYBAKE_OK) return db_fail_prefix(err, s, "output.images: ");
    if (st->nsinks >= MAX_SINKS) return db_fail(err, DAYBAKE_E_INVALID, "output: too many files");
    st->sinks[st->nsinks++] = st->images;
  }
  return DAYBAKE_OK;
}
daybake_status scene_open_day_outputs(const daybake_scene *sc, const scene_models *m, const char *dir, int width,
                                      int height, int nframes, daybake_color_config *color, daybake_sink **sinks,
                                      int *nsinks, int *atlas_cols, int *atlas_rows, daybake_error *err) {
  *nsinks = 0;
  bake_state st;
  memset(&st, 0, sizeof st);
  daybake_scene *only = db_alloc(1, sizeof *only, err);
  if (!only) return DAYBAKE_E_NOMEM;
  *only = *sc;
  only->output.images[0] = only->output.sun_hours[0] = only->output.irradiation[0] = 0;
  st.color = color;
  daybake_heightmap frame = {0};
  frame.width = width;
  frame.height = height;
  st.hm = &frame;
  daybake_status s = open_sinks(only, m, dir, "", nframes, &st, err);
  free(only);
  if (s != DAYBAKE_OK) {
    for (int i = 0; i < st.nsinks; i++) daybake_sink_free(st.sinks[i]);
    return s;
  }
  for (int i = 0; i < st.nsinks; i++) sinks[i] = st.sinks[i];
  *nsinks = st.nsinks;
  *atlas_cols = st.atlas_cols;
  *atlas_rows = st.atlas_rows;
  return DAYBAKE_OK;
}

void scene_frame_info(const daybake_sun_frame *f, int index, daybake_frame_info *info) {
  memset(info, 0, sizeof *info);
  info->index = index;
  info->utc = f->utc;
  snprintf(info->utc_text, sizeof info->utc_text, "%s", f->utc_text);
  snprintf(info->local_text, sizeof info->local_text, "%s", f->local_text);
  info->azimuth_deg = f->pos.azimuth_deg;
  info->elevation_deg = f->pos.elevation_deg;
}



/* Aborts every sink, the ones that keep partial output (the video) last, and adds what an abort
 * could not keep to the failure message. */
static void abort_sinks(bake_state *st, daybake_error *err) {
  for (int pass = 0; pass < 2; pass++)
    for (int k = 0; k < st->nsinks; k++)
      if ((strcmp(daybake_sink_name(st->sinks[k]), "video") == 0) == pass) daybake_sink_abort(st->sinks[k]);
  for (int k = 0; err && k < st->nsinks; k++) {
    const char *note = daybake_sink_abort_note(st->sinks[k]);
    if (!*note) continue;
    size_t len = strlen(err->message);
    snprintf(err->message + len, sizeof err->message - len, "; %s: %s", daybake_sink_name(st->sinks[k]), note);
  }
}

/* "a/./b" and "a//b" name the same file as "a/b". */
static void normal_name(char *dst, size_t size, const char *name) {
  size_t o = 0;
  for (const char *p = name; *p && o + 1 < size;) {
    if (p[0] == '/' && (p[1] == '/' || o == 0)) { p++; continue; }
    if ((p == name || p[-1] == '/') && p[0] == '.' && (p[1] == '/' || p[1] == 0)) { p += p[1] ? 2 : 1; continue; }
    dst[o++] = *p++;
  }
  dst[o] = 0;
}

/* Every file the bake will write, checked before the folder is made: two outputs at one name
 * would overwrite each other and leave a manifest that lies. */
static daybake_status check_output_names(const daybake_scene *sc, bake_state *st, const char *manifest_name,
                                         int first, int last, daybake_error *err) {
  st->named[st->nnamed++] = (out_name){"the manifest", ""};
  snprintf(st->named[st->nnamed - 1].name, sizeof st->named[0].name, "%s", manifest_name);
  st->named[st->nnamed++] = (out_name){"the folder lock", DB_LOCK_NAME};
  char a[DAYBAKE_PATH_MAX], b[DAYBAKE_PATH_MAX];
  for (int i = 0; i < st->nnamed; i++) {
    normal_name(a, sizeof a, st->named[i].name);
    for (int j = i + 1; j < st->nnamed; j++) {
      normal_name(b, sizeof b, st->named[j].name);
      if (!strcmp(a, b))
        return db_fail(err, DAYBAKE_E_INVALID, "%s '%s' and %s '%s' are the same file", st->named[i].key,
                       st->named[i].name, st->named[j].key, st->named[j].name);
    }
    if (!sc->output.images[0]) continue;
    for (int f = first; f <= last; f++) {
      char img[DAYBAKE_PATH_MAX];
      snprintf(img, sizeof img, sc->output.images, f); /* the images sink checked the pattern */
      normal_name(b, sizeof b, img);
      if (!strcmp(a, b))
        return db_fail(err, DAYBAKE_E_INVALID, "%s '%s' is also output.images' file of frame %d", st->named[i].key,
                       st->named[i].name, f);
    }
  }
  return DAYBAKE_OK;
}

/* Removes the folders of dir that did not exist before (from the deepest), when a bake that
 * wrote nothing fails: bad input leaves nothing behind. `existing` is the length of the longest
 * prefix of dir that existed. */
static void remove_new_folders(const char *dir, size_t existing) {
  char buf[DAYBAKE_PATH_MAX];
  snprintf(buf, sizeof buf, "%s", dir);
  for (size_t n = strlen(buf); n > existing;) {
    if (rmdir(buf) != 0) return; /* not empty: something else lives there */
    while (n > existing && buf[n - 1] != '/') n--;
    while (n > existing && buf[n - 1] == '/') n--;
    buf[n] = 0;
  }
}

static size_t existing_prefix(const char *dir) {
  char buf[DAYBAKE_PATH_MAX];
  snprintf(buf, sizeof buf, "%s", dir);
  struct stat sb;
  for (size_t n = strlen(buf); n > 0; n--) {
    if (buf[n] != 0 && buf[n] != '/') continue;
    char c = buf[n];
    buf[n] = 0;
    int ok = stat(buf, &sb) == 0;
    buf[n] = c;
    if (ok) return n;
  }
  return 0;
}

/* The manifest members a merge reads: "tile" (a tile part), and "staging", "deferred" and
 * "staging_sun_hours" when the scene has outputs only the merge writes. */
static daybake_status tile_manifest_members(bake_state *st, int channels, int first, int last, daybake_error *err) {
  char buf[256];
  tile_json(buf, sizeof buf, &st->tile);
  daybake_status s = st->tile.count ? daybake_manifest_set(st->manifest, "tile", buf, err) : DAYBAKE_OK;
  if (s != DAYBAKE_OK || !st->staged) return s;
  if (st->staging_sunh_rel[0]) {
    db_buf b = {0};
    db_buf_json_string(&b, st->staging_sunh_rel);
    s = b.failed ? db_fail(err, DAYBAKE_E_NOMEM, "manifest: out of memory")
                 : daybake_manifest_set(st->manifest, "staging_sun_hours", b.data, err);
    db_buf_free(&b);
    if (s != DAYBAKE_OK) return s;
  }
  int failed = 0;
  char *deferred = tile_deferred_json(st->sc, &failed);
  char *staging = deferred ? tile_staging_json(&st->tile, channels, first, last, &failed) : NULL;
  if (!deferred || !staging) s = db_fail(err, DAYBAKE_E_NOMEM, "manifest: out of memory");
  if (s == DAYBAKE_OK) s = daybake_manifest_set(st->manifest, "deferred", deferred, err);
  if (s == DAYBAKE_OK) s = daybake_manifest_set(st->manifest, "staging", staging, err);
  free(deferred);
  free(staging);
  return s;
}

/* Terrain, sun path, models, tracer and sky view: the frame context every frame renders through,
 * with the threads split between the frames traced at once and the tracer of each. */
static daybake_status open_frame_context(const daybake_scene *scene_in, bake_state *st, daybake_bake_stats *stats,
                                         daybake_error *err) {
  daybake_frame_options fo;
  daybake_frame_options_default(&fo);
  fo.threads = st->threads;
  fo.first_frame = st->opt.first_frame;
  fo.last_frame = st->opt.last_frame;
  fo.max_image_samples = st->opt.max_image_samples;
  fo.max_frames = st->opt.max_frames;
  fo.notice = st->opt.notice;
  fo.user = st->opt.user;
  frame_part part = {st->opt.tile_index, st->opt.tile_count, st->threads, st->opt.overview, st->shared_ov};
  daybake_status s = frame_context_create_part(scene_in, &fo, &part, &st->fc, err);
  if (s != DAYBAKE_OK) return s;
  st->tile = st->fc->tile;
  st->sc = st->fc->sc;
  st->models = st->fc->models;
  st->hm = &st->fc->hm;
  st->geo = &st->fc->geo;
  st->frames = st->fc->frames;
  st->nframes = st->fc->nframes;
  st->first = st->fc->first;
  st->last = st->fc->last;
  st->count = st->last - st->first + 1;
  if (!(st->opt.first_frame < 0 && st->opt.last_frame < 0))
    snprintf(st->suffix, sizeof st->suffix, "_%04d-%04d", st->first, st->last);
  snprintf(st->manifest_suffix, sizeof st->manifest_suffix, "%s", st->suffix);
  if (st->tile.count) tile_manifest_suffix(st->manifest_suffix, sizeof st->manifest_suffix, &st->tile, st->suffix);
  bake_pipeline_plan(st->threads, st->count,
                     (size_t)st->hm->width * (size_t)st->hm->height * (size_t)st->models.channels * sizeof(float),
                     &st->workers, &st->trace_threads, &st->in_flight);
  frame_context_set_render_threads(st->fc, st->trace_threads);
  if (stats) {
    stats->threads = st->threads;
    stats->workers = st->workers;
    stats->trace_threads = st->trace_threads;
    stats->in_flight = st->in_flight;
  }
  return DAYBAKE_OK;
}

static daybake_status check_atlas_size(const bake_state *st, daybake_error *err) {
  if (st->atlas_cols <= 0) return DAYBAKE_OK;
  double samples = (double)st->atlas_cols * st->hm->width * (double)st->atlas_rows * st->hm->height;
  long long limit = st->opt.max_image_samples > 0 ? st->opt.max_image_samples : DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT;
  if (samples <= (double)limit) return DAYBAKE_OK;
  return db_fail(err, DAYBAKE_E_INVALID,
                 "output.texture_array: the atlas would be %d x %d frames of %d x %d (%.4g samples), more than the "
                 "image size limit of %lld samples (--max-image-samples)", st->atlas_cols, st->atlas_rows,
                 st->hm->width, st->hm->height, samples, limit);
}

/* Everything that can be checked without touching the disk: the scene, frames, terrain, models,
 * tracer, colour config, and every sink's settings and file name. */
static daybake_status check_inputs(const daybake_scene *scene_in, bake_state *st, daybake_bake_stats *stats,
                                   daybake_error *err) {
  daybake_status s;
  /* From here on the scene is the one with the heightmap's declared values filled in. */
  if ((s = open_frame_context(scene_in, st, stats, err)) != DAYBAKE_OK) return s;
  const daybake_scene *sc = st->sc;
  if ((s = daybake_color_config_open(nonempty(sc->output.ocio_config), &st->color, err)) != DAYBAKE_OK)
    return db_fail_prefix(err, s, "output.ocio_config: ");

  if (st->opt.out_dir && *st->opt.out_dir) snprintf(st->dir, sizeof st->dir, "%s", st->opt.out_dir);
  else if (sc->output.dir[0]) snprintf(st->dir, sizeof st->dir, "%s", sc->output.dir);
  else snprintf(st->dir, sizeof st->dir, "output/%s", sc->name);
  /* Opening a sink checks its settings (extensions, colour spaces, codecs) without touching the
   * disk; the frame sizes and names are checked here too, all before the folder is made. */
  st->stage = st->opt.stage;
  if ((s = open_sinks(sc, &st->models, st->dir, st->suffix, st->count, st, err)) != DAYBAKE_OK) return s;
  char manifest_name[128];
  snprintf(manifest_name, sizeof manifest_name, "manifest%s.json", st->manifest_suffix);
  if ((s = check_output_names(sc, st, manifest_name, st->first, st->last, err)) != DAYBAKE_OK) return s;
  return check_atlas_size(st, err);
}

/* Makes the output folder and takes its lock. A folder this call made is removed again when the
 * lock cannot be taken; after this st->writing is set and failures go through abort_output. */
static daybake_status start_output(bake_state *st, daybake_error *err) {
  struct stat dst;
  st->dir_existed = stat(st->dir, &dst) == 0;
  st->dir_existing = existing_prefix(st->dir);
  daybake_status s = db_mkdir_p(st->dir, err);
  if (s != DAYBAKE_OK) { remove_new_folders(st->dir, st->dir_existing); return s; }
  st->writing = 1;
  /* One bake per frame in a folder: a second one would reuse the frame names and manifest. */
  return db_folder_lock(st->dir, st->first, st->last, &st->lock_fd, err);
}

/* The manifest with everything known before the first frame: scene, models, terrain, range,
 * georeferencing, atlas layout. */
static daybake_status open_manifest(bake_state *st, daybake_error *err) {
  snprintf(st->manifest_path, sizeof st->manifest_path, "%s/manifest%s.json", st->dir, st->manifest_suffix);
  char *scene_json = daybake_scene_to_json(st->sc);
  const char *models_json = st->fc->models_json;
  if (!scene_json) return db_fail(err, DAYBAKE_E_NOMEM, "manifest: out of memory");
  daybake_status s = daybake_manifest_open(st->manifest_path, scene_json, &st->manifest, err);
  if (s == DAYBAKE_OK) s = daybake_manifest_set(st->manifest, "models", models_json, err);
  if (s == DAYBAKE_OK) {
    char buf[512];
    const daybake_heightmap *hm = frame_context_map(st->fc); /* the whole map's figures */
    snprintf(buf, sizeof buf,
             "{\"width\": %d, \"height\": %d, \"dx\": %.10g, \"dy\": %.10g, \"base_m\": %.10g, \"relief_m\": %.10g, \"holes\": %zu}",
             hm->width, hm->height, hm->dx, hm->dy, hm->base, (double)hm->hmax - hm->hmin, hm->holes);
    s = daybake_manifest_set(st->manifest, "terrain", buf, err);
  }
  if (s == DAYBAKE_OK) {
    char buf[256];
    snprintf(buf, sizeof buf, "{\"first\": %d, \"last\": %d, \"day_frames\": %d, \"channels\": %d, \"method\": \"%s\"}",
             st->first, st->last, st->nframes, st->models.channels, daybake_method_name(st->sc->light.method));
    s = daybake_manifest_set(st->manifest, "frames_range", buf, err);
  }
  if (s == DAYBAKE_OK && st->geo->json) s = daybake_manifest_set(st->manifest, "georef", st->geo->json, err);
  if (s == DAYBAKE_OK && st->atlas_cols > 0) {
    char buf[128];
    snprintf(buf, sizeof buf, "{\"columns\": %d, \"rows\": %d}", st->atlas_cols, st->atlas_rows);
    s = daybake_manifest_set(st->manifest, "atlas", buf, err);
  }
  free(scene_json);
  if (s == DAYBAKE_OK && (st->tile.count || st->staged)) s = tile_manifest_members(st, st->models.channels, st->first, st->last, err);
  return s;
}

/* Traces and writes the range's frames. */
static daybake_status run_frames(bake_state *st, daybake_bake_result *result, double t_call, daybake_error *err) {
  daybake_bake_stats *stats = result ? &result->stats : NULL;
  if (result) {
    result->frames_total = st->nframes;
    snprintf(result->manifest, sizeof result->manifest, "%s", st->manifest_path);
  }
  bake_pipeline pl = {
    .fc = st->fc, .frames = st->frames,
    .first = st->first, .last = st->last, .sinks = st->sinks, .nsinks = st->nsinks, .images = st->images,
    .manifest = st->manifest, .workers = st->workers, .trace_threads = st->trace_threads, .in_flight = st->in_flight,
    .opt = &st->opt, .result = result, .sunh = st->sunh, .day_frames = st->nframes,
    .strip_row0 = st->tile.count ? st->tile.row0 - st->fc->w0 : 0, .strip_rows = st->tile.count ? st->tile.rows : 0,
  };
  if (stats) stats->load_s = now_s() - t_call;
  int done = 0;
  daybake_status s = bake_pipeline_run(&pl, &done, &st->listed, err);
  if (result) result->frames_written = st->listed;
  return s;
}

/* The sun-hours maps of the range, written once all its frames are traced. */
static daybake_status write_sun_hours(bake_state *st, daybake_error *err) {
  if (!st->sunh) return DAYBAKE_OK;
  daybake_raster_geo geo;
  char span[128];
  snprintf(span, sizeof span, "%s .. %s (%d frames)", st->frames[st->first].utc_text, st->frames[st->last].utc_text,
           st->count);
  if (st->staged) return sun_hours_write_partial(st->sunh, 0, st->tile.count ? st->tile.rows : st->hm->height,
                                                 st->staging_sunh, err);
  daybake_status s = sun_hours_write(st->sunh, st->hm->holes ? st->hm->h : NULL,
                                     scene_raster_geo(st->geo, st->hm, 0, &geo), span, err);
  if (s != DAYBAKE_OK) return s;
  return daybake_manifest_set(st->manifest, "sun_hours", st->sunh_json, err);
}

static daybake_status finish_output(bake_state *st, daybake_error *err) {
  daybake_status s = daybake_manifest_close(st->manifest, 1, err);
  st->manifest = NULL;
  if (st->tile.count) tile_notice_peak(&st->opt, &st->tile);
  db_folder_unlock(st->dir, st->lock_fd, 1); /* the PID inside is no output: same inputs, same files */
  st->lock_fd = -1;
  return s;
}

/* Frames already written stay, with a manifest that says the bake is incomplete; when none was
 * written, nothing is left behind (the sinks remove their empty files on abort) and a previous
 * bake's manifest in the folder is left as it was (the manifest is first written with the first
 * frame). The video is finalised last, after the other outputs have removed their temp files:
 * on a full disk that is the space its trailer needs. */
static void abort_output(bake_state *st, daybake_error *err) {
  abort_sinks(st, err);
  if (st->manifest) {
    daybake_error ignored;
    if (st->listed > 0) daybake_manifest_close(st->manifest, 0, &ignored);
    else daybake_manifest_discard(st->manifest);
    st->manifest = NULL;
  }
  db_folder_unlock(st->dir, st->lock_fd, 1);
  st->lock_fd = -1;
  if (st->listed == 0 && !st->dir_existed) remove_new_folders(st->dir, st->dir_existing); /* only where empty */
}

daybake_status daybake_bake(const daybake_scene *scene_in, const daybake_bake_options *opt_in,
                            daybake_bake_result *result, daybake_error *err) {
  /* A whole-map bake under terrain.memory_budget may split itself into tiles (bake_split.c). */
  if (bake_split_wanted(scene_in, opt_in)) return bake_split(scene_in, opt_in, result, err);
  return bake_one(scene_in, opt_in, NULL, result, err);
}

daybake_status bake_one(const daybake_scene *scene_in, const daybake_bake_options *opt_in,
                        const terrain_overview *shared_ov, daybake_bake_result *result, daybake_error *err) {
  if (result) memset(result, 0, sizeof *result);
  daybake_status s;
  double t_call = now_s();
  daybake_bake_stats *stats = result ? &result->stats : NULL;
  bake_state st;
  memset(&st, 0, sizeof st);
  st.lock_fd = -1;
  st.shared_ov = shared_ov;
  if (opt_in) st.opt = *opt_in; else daybake_bake_options_default(&st.opt);
  if (st.opt.threads < 0) return db_fail(err, DAYBAKE_E_INVALID, "--threads: %d is not a thread count", st.opt.threads);
#ifdef _OPENMP
  st.threads = st.opt.threads > 0 ? st.opt.threads : omp_get_max_threads();
#else
  st.threads = 1;
#endif

  s = check_inputs(scene_in, &st, stats, err);
  /* Output starts here: everything above was checked without touching the disk. */
  if (s == DAYBAKE_OK) s = start_output(&st, err);
  if (s == DAYBAKE_OK) s = open_manifest(&st, err);
  if (s == DAYBAKE_OK) s = run_frames(&st, result, t_call, err);
  if (s == DAYBAKE_OK) s = write_sun_hours(&st, err);
  if (s == DAYBAKE_OK) s = finish_output(&st, err);
  else if (st.writing) abort_output(&st, err);
  bake_state_free(&st);
  if (stats) stats->wall_s = now_s() - t_call;
  return s;
}
