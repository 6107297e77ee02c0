/* The tracer front end: option defaults, method names, and dispatch to the method files. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "trace/trace_internal.h"

static const trace_method_ops *const method_table[DAYBAKE_METHOD_COUNT] = {
  &trace_reference_ops, &trace_march_ops, &trace_seed_ops, &trace_sweep_ops, &trace_horizon_ops,
  &trace_sweepfast_ops,
};

static const char *const method_names[DAYBAKE_METHOD_COUNT] = {
  "reference", "march", "seed", "sweep", "horizon", "sweepfast",
};

const char *daybake_method_name(daybake_method m) {
  return (m >= 0 && m < DAYBAKE_METHOD_COUNT) ? method_names[m] : "unknown";
}

int daybake_method_parse(const char *name, daybake_method *m) {
  for (int i = 0; i < DAYBAKE_METHOD_COUNT; i++)
    if (strcmp(name, method_names[i]) == 0) { *m = (daybake_method)i; return 0; }
  return -1;
}

static const char *const edge_names[] = {"open", "clamp", "wrap"};

const char *daybake_edge_name(daybake_edge e) {
  return (e >= 0 && e <= DAYBAKE_EDGE_WRAP) ? edge_names[e] : "unknown";
}

int daybake_edge_parse(const char *name, daybake_edge *e) {
  for (int i = 0; i <= DAYBAKE_EDGE_WRAP; i++)
    if (strcmp(name, edge_names[i]) == 0) { *e = (daybake_edge)i; return 0; }
  return -1;
}

void daybake_trace_options_default(daybake_trace_options *opt) {
  memset(opt, 0, sizeof *opt);
  opt->method = DAYBAKE_METHOD_SWEEPFAST; /* the default, chosen from the bench (README) */
  opt->edge = DAYBAKE_EDGE_OPEN;
  opt->sun_radius_deg = DAYBAKE_SUN_RADIUS_DEG;
  opt->march_step_cells = 1.0;
  opt->horizon_tolerance_deg = 0.5;
}

int trace_threads(const daybake_trace_options *opt) {
  if (opt && opt->threads > 0) return opt->threads;
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

void trace_sun_init(trace_sun *s, double azimuth_deg, double elevation_deg) {
  s->azimuth_deg = azimuth_deg;
  s->elevation_deg = elevation_deg;
  double az = db_rad(azimuth_deg), el = db_rad(elevation_deg);
  s->east = sin(az);
  s->south = -cos(az);
  s->sin_el = sin(el);
  s->cos_el = cos(el);
  s->tan_el = elevation_deg >= 90.0 ? INFINITY : tan(el);
  s->dir[0] = s->east * s->cos_el;
  s->dir[1] = s->sin_el;
  s->dir[2] = s->south * s->cos_el;
}

struct daybake_tracer {
  const daybake_heightmap *hm;
  daybake_trace_options opt;
  const trace_method_ops *ops;
  void *state;
};

daybake_status daybake_tracer_create(const daybake_heightmap *hm, const daybake_trace_options *opt,
                                     daybake_tracer **out, daybake_error *err) {
  *out = NULL;
  if (!hm || !hm->h || hm->width < 1 || hm->height < 1)
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: empty heightmap");
  if (!(hm->dx > 0) || !(hm->dy > 0) || !isfinite(hm->dx) || !isfinite(hm->dy))
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: cell size %g x %g m is not positive", hm->dx, hm->dy);
  daybake_trace_options o;
  if (opt) o = *opt; else daybake_trace_options_default(&o);
  if (o.method < 0 || o.method >= DAYBAKE_METHOD_COUNT)
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: unknown method %d", (int)o.method);
  if (o.edge < 0 || o.edge > DAYBAKE_EDGE_WRAP)
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: unknown edge mode %d", (int)o.edge);
  if (o.sun_radius_deg == 0) o.sun_radius_deg = DAYBAKE_SUN_RADIUS_DEG;
  if (o.march_step_cells == 0) o.march_step_cells = 1.0;
  if (o.horizon_tolerance_deg == 0) o.horizon_tolerance_deg = 0.5;
  if (!(o.sun_radius_deg > 0 && o.sun_radius_deg < 10))
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: sun radius %g deg is outside (0, 10)", o.sun_radius_deg);
  if (!(o.march_step_cells > 0 && o.march_step_cells <= 16))
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: march step %g cells is outside (0, 16]", o.march_step_cells);
  if (!(o.horizon_tolerance_deg > 0 && o.horizon_tolerance_deg <= 45))
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: horizon tolerance %g deg is outside (0, 45]", o.horizon_tolerance_deg);
  if (o.threads < 0)
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: %d is not a thread count", o.threads);
  if (o.max_isa < 0 || o.max_isa > 3)
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: max_isa %d is not 0 (any), 1 (SSE2), 2 (AVX2) or 3 (AVX-512)",
                   o.max_isa);
  if (!(o.earth_radius_eff_m >= 0) || !isfinite(o.earth_radius_eff_m))
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: effective Earth radius %g m is negative", o.earth_radius_eff_m);

  if (o.rows_count < 0 || o.rows_step < 0)
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: a row subset of %d rows, step %d", o.rows_count, o.rows_step);
  if (o.rows_step == 0) o.rows_step = 1;
  if (o.rows_count > 0) {
    long long last = (long long)o.rows_first + (long long)(o.rows_count - 1) * o.rows_step;
    if (o.rows_first < 0 || last >= hm->height)
      return db_fail(err, DAYBAKE_E_INVALID, "tracer: rows %d..%lld (step %d) are outside the map's %d rows",
                     o.rows_first, last, o.rows_step, hm->height);
  }

  daybake_tracer *t = db_calloc(1, sizeof *t, err);
  if (!t) return DAYBAKE_E_NOMEM;
  t->hm = hm;
  t->opt = o;
  t->ops = method_table[o.method];
  if (t->ops->create) {
    daybake_status s = t->ops->create(hm, &t->opt, &t->state, err);
    if (s != DAYBAKE_OK) { free(t); return s; }
  }
  *out = t;
  return DAYBAKE_OK;
}

daybake_status daybake_tracer_prepare(daybake_tracer *t, const double *azimuths_deg, int count,
                                      daybake_error *err) {
  if (!t->ops->prepare || count <= 0) return DAYBAKE_OK;
  return t->ops->prepare(t->state, t->hm, &t->opt, azimuths_deg, count, err);
}

long trace_rows(const daybake_trace_options *opt, const daybake_heightmap *hm, long *first, long *step) {
  if (opt->rows_count <= 0) { *first = 0; *step = 1; return hm->height; }
  *first = opt->rows_first;
  *step = opt->rows_step > 0 ? opt->rows_step : 1;
  return opt->rows_count;
}

void trace_visibility_all_lit(const daybake_heightmap *hm, float *visibility) {
  const size_t n = (size_t)hm->width * (size_t)hm->height;
  for (size_t k = 0; k < n; k++) visibility[k] = isnan(hm->h[k]) ? 0.0f : 1.0f;
}

const char *daybake_tracer_note(const daybake_tracer *t) {
  const char *n = t && t->ops->note ? t->ops->note(t->state) : NULL;
  return n ? n : "";
}

daybake_status daybake_tracer_shadow(daybake_tracer *t, double azimuth_deg, double elevation_deg,
                                     float *visibility, daybake_error *err) {
  return trace_tracer_shadow_threads(t, azimuth_deg, elevation_deg, t->opt.threads, visibility, err);
}

daybake_status trace_tracer_shadow_threads(daybake_tracer *t, double azimuth_deg, double elevation_deg, int threads,
                                           float *visibility, daybake_error *err) {
  const daybake_heightmap *hm = t->hm;
  size_t n = (size_t)hm->width * (size_t)hm->height;
  if (!isfinite(azimuth_deg) || !isfinite(elevation_deg))
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: sun direction (%g, %g) is not finite", azimuth_deg, elevation_deg);
  if (elevation_deg > 90.0 || elevation_deg < -90.0)
    return db_fail(err, DAYBAKE_E_INVALID, "tracer: sun elevation %g deg is outside [-90, 90]", elevation_deg);
  double night_limit = t->opt.soft ? -t->opt.sun_radius_deg : 0.0;
  if (elevation_deg <= night_limit) {
    /* The methods that trace only the wanted rows leave the others as they were at night too. */
    const int subset = t->opt.method == DAYBAKE_METHOD_REFERENCE || t->opt.method == DAYBAKE_METHOD_MARCH;
    long first, step, count = subset ? trace_rows(&t->opt, hm, &first, &step) : 0;
    if (!subset || count == hm->height) memset(visibility, 0, n * sizeof *visibility);
    else
      for (long q = 0; q < count; q++)
        memset(visibility + (size_t)(first + q * step) * (size_t)hm->width, 0, (size_t)hm->width * sizeof *visibility);
    return DAYBAKE_OK;
  }
  trace_sun sun;
  trace_sun_init(&sun, db_wrap360(azimuth_deg), elevation_deg);
  daybake_trace_options o = t->opt;
  o.threads = threads;
  return t->ops->shadow(t->state, hm, &o, &sun, visibility, err);
}

void daybake_tracer_destroy(daybake_tracer *t) {
  if (!t) return;
  if (t->ops->destroy) t->ops->destroy(t->state);
  free(t);
}

size_t daybake_tracer_bytes(daybake_method m, int width, int height, const daybake_trace_options *opt) {
  if (m < 0 || m >= DAYBAKE_METHOD_COUNT || !method_table[m]->bytes) return 0;
  daybake_trace_options o;
  if (opt) o = *opt; else daybake_trace_options_default(&o);
  return method_table[m]->bytes(width, height, &o);
}
