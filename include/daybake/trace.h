/* The shadow tracer: one visibility map per sun direction, by one of several methods that trade
 * speed for accuracy, plus the slope term max(0, N.L).
 *
 * A sample is in cast shadow when some point of the ray toward the sun lies strictly below the
 * bilinear surface through the samples (DESIGN.md). Every method is re-entrant, deterministic
 * (same bytes whatever the thread count) and finishes in bounded time for every sun direction:
 * at the zenith nothing is cast; at or below the horizon (elevation <= -sun radius for soft
 * shadows, <= 0 for hard) every sample is in shadow (night). */
#ifndef DAYBAKE_TRACE_H
#define DAYBAKE_TRACE_H

#include "daybake/error.h"
#include "daybake/terrain.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum daybake_method {
  DAYBAKE_METHOD_REFERENCE = 0, /* exact: 2-D DDA over cells + analytic bilinear-patch test (double) */
  DAYBAKE_METHOD_MARCH,         /* per-sample march, one-cell step, early exit above the map max */
  DAYBAKE_METHOD_SEED,          /* the seed document's flag-map algorithm, its defects 1-6 fixed */
  DAYBAKE_METHOD_SWEEP,         /* one step per sample along the dominant axis, exact near field */
  DAYBAKE_METHOD_HORIZON,       /* horizon angles by convex-hull sweeps, optionally per day */
  DAYBAKE_METHOD_SWEEPFAST,     /* one-step sweep in float (SSE2/AVX2/AVX-512, same bytes): exact
                                   first cell, interpolated far field, exact walks where marginal */
  DAYBAKE_METHOD_COUNT
} daybake_method;

/* "reference", "march", "seed", "sweep", "horizon", "sweepfast". */
const char *daybake_method_name(daybake_method m);
/* Returns 0 and sets *m for a known name, -1 otherwise. */
int daybake_method_parse(const char *name, daybake_method *m);

typedef enum daybake_edge {
  DAYBAKE_EDGE_OPEN = 0, /* outside the map there is no surface (the seed's behaviour) */
  DAYBAKE_EDGE_CLAMP,    /* the edge value continues outward */
  DAYBAKE_EDGE_WRAP      /* the map repeats (tiling game terrain) */
} daybake_edge;

const char *daybake_edge_name(daybake_edge e);
int daybake_edge_parse(const char *name, daybake_edge *e);

typedef enum daybake_normal_alg {
  DAYBAKE_NORMAL_CENTRAL = 0, /* central differences (one-sided at open edges) */
  DAYBAKE_NORMAL_HORN         /* Horn's 3x3 operator, as gdaldem hillshade -alg Horn */
} daybake_normal_alg;

#define DAYBAKE_SUN_RADIUS_DEG 0.2666

typedef struct daybake_trace_options {
  daybake_method method;
  daybake_edge edge;
  int soft;                  /* 1: visibility is the visible fraction of the sun's disk */
  double sun_radius_deg;     /* angular radius of the disk; 0 means DAYBAKE_SUN_RADIUS_DEG */
  double march_step_cells;   /* step of `march` in cells; 0 means 1 */
  double horizon_tolerance_deg; /* `horizon` with a day's azimuths: max azimuth gap between
                                   precomputed directions; 0 means 0.5 */
  double earth_radius_eff_m; /* > 0: Earth curvature with refraction, the target drops by
                                d^2 / (2 R_eff) over horizontal distance d; 0: flat Earth */
  int threads;               /* threads one call uses: 0 = OpenMP's default for the calling
                                thread (omp_get_max_threads()), 1 = the calling thread alone */
  int max_isa;               /* sweepfast's widest vector kernel: 0 = the widest this CPU has,
                                1 = SSE2, 2 = at most AVX2, 3 = at most AVX-512. The bytes are the
                                same at every level; this is for timing and testing the kernels */
  int rows_first, rows_count, rows_step; /* rows_count > 0: only the rows rows_first + k * rows_step
                                (0 <= k < rows_count; rows_step 0 means 1) are wanted, each in
                                [0, height): a tile's strip in its window (step 1), or evenly
                                spaced rows of a map too large for `reference` to trace whole (the
                                bench's accuracy checks). `reference` and `march` trace only those
                                rows, each exactly as in the whole map, and leave every other row
                                of the visibility buffer as it was (night included); the other
                                methods sweep the whole map and write every row.
                                rows_count 0 = every row */
} daybake_trace_options;

/* method SWEEPFAST (the default, chosen from the measured trade in the README), edge OPEN, hard
 * shadows, defaults for the rest. */
void daybake_trace_options_default(daybake_trace_options *opt);

typedef struct daybake_tracer daybake_tracer;

/* The heightmap must outlive the tracer. */
daybake_status daybake_tracer_create(const daybake_heightmap *hm, const daybake_trace_options *opt,
                                     daybake_tracer **out, daybake_error *err);

/* Optional: the grid-space azimuths (degrees) a bake will ask for. `horizon` precomputes horizon
 * angles for only the azimuth range they span, at a spacing chosen from horizon_tolerance_deg;
 * other methods ignore it. */
daybake_status daybake_tracer_prepare(daybake_tracer *t, const double *azimuths_deg, int count,
                                      daybake_error *err);

/* What the method decided in daybake_tracer_prepare that a user may want to know, as one line
 * ("" when nothing): `horizon` says how many directions it precomputed and over which arc, or why
 * it fell back to per-frame horizons (the memory cap). Valid until the next prepare or destroy. */
const char *daybake_tracer_note(const daybake_tracer *t);

/* Visibility in [0, 1] per sample (1 = sun fully visible, 0 = in cast shadow), row-major.
 * azimuth_deg is in grid space (north_offset already subtracted). Holes get 0.
 * Several threads may call this at once on one tracer (each with its own visibility buffer), once
 * daybake_tracer_prepare has returned: a bake traces several frames at a time that way. */
daybake_status daybake_tracer_shadow(daybake_tracer *t, double azimuth_deg, double elevation_deg,
                                     float *visibility, daybake_error *err);

void daybake_tracer_destroy(daybake_tracer *t);

/* Slope term max(0, N.L) per sample for the grid-space sun direction; holes get 0. */
daybake_status daybake_slope(const daybake_heightmap *hm, daybake_normal_alg alg, daybake_edge edge,
                             double azimuth_deg, double elevation_deg, float *out,
                             daybake_error *err);

/* Sky-view factor per sample in [0, 1] (1 = the whole sky hemisphere is visible), from horizon
 * angles in `directions` azimuths (0 means 16), cosine-weighted as for diffuse sky light. */
daybake_status daybake_sky_view(const daybake_heightmap *hm, daybake_edge edge, int directions,
                                float *svf, daybake_error *err);

/* How `horizon` plans the precompute of daybake_tracer_prepare for these azimuths (degrees, grid
 * space) on a width x height map, without doing it: for a report of the trade of
 * horizon_tolerance_deg. */
typedef struct daybake_horizon_plan {
  int directions;            /* azimuths precomputed; 0 = per-frame horizons (see reason) */
  int own_azimuths;          /* 1: the day's own azimuths (frames at them are exact); 0: evenly spaced */
  double span_deg;           /* the arc the azimuths cover */
  double step_deg;           /* mean spacing of the precomputed azimuths */
  size_t bytes;              /* memory the precompute holds */
  char reason[160];          /* why directions is 0; "" otherwise */
} daybake_horizon_plan;
void daybake_horizon_plan_make(const double *azimuths_deg, int count, double tolerance_deg, int width, int height,
                               daybake_horizon_plan *plan);

/* Bytes of working memory a method needs per frame for a width x height map (excluding the
 * heightmap and the output), for the README's memory table and bench's peak-memory column. */
size_t daybake_tracer_bytes(daybake_method m, int width, int height, const daybake_trace_options *opt);

#ifdef __cplusplus
}
#endif
#endif
