/* The interface each tracer method implements (one file per method under src/trace/), and the
 * per-frame sun geometry they share. tracer.c dispatches to these. */
#ifndef DAYBAKE_TRACE_INTERNAL_H
#define DAYBAKE_TRACE_INTERNAL_H

#include "daybake/trace.h"
#include "core/internal.h"

/* Sun geometry of one frame in grid space, in double. */
typedef struct trace_sun {
  double azimuth_deg, elevation_deg; /* grid-space azimuth */
  double east, south;   /* unit horizontal vector toward the sun: (sin az, -cos az) */
  double tan_el;        /* ray rise per metre of horizontal travel; +Inf at the zenith */
  double sin_el, cos_el;
  double dir[3];        /* (east, up, south) unit vector toward the sun */
} trace_sun;

void trace_sun_init(trace_sun *s, double azimuth_deg, double elevation_deg);

/* The team size of a method's parallel regions for one call: opt->threads, or OpenMP's default
 * for the calling thread when 0. */
int trace_threads(const daybake_trace_options *opt);
/* daybake_sky_view on `threads` threads (0 = the calling thread's OpenMP default). */
daybake_status trace_sky_view_threads(const daybake_heightmap *hm, daybake_edge edge, int directions, int threads,
                                      float *svf, daybake_error *err);
/* daybake_slope on `threads` threads (0 = the calling thread's OpenMP default): a bake that
 * composes several frames at once gives each its share. */
daybake_status trace_slope_threads(const daybake_heightmap *hm, daybake_normal_alg alg, daybake_edge edge,
                                   double azimuth_deg, double elevation_deg, int threads, float *out,
                                   daybake_error *err);
/* trace_slope_threads with at most the vector kernel max_isa: 0 the widest this CPU runs, 1 SSE2,
 * 2 AVX2; -1 no vectors, -2 every sample through the edge-mode definition. The bits are the same
 * at every level (tests compare them). */
daybake_status trace_slope_isa(const daybake_heightmap *hm, daybake_normal_alg alg, daybake_edge edge,
                               double azimuth_deg, double elevation_deg, int threads, int max_isa, float *out,
                               daybake_error *err);

/* daybake_tracer_shadow on `threads` threads (0 = the calling thread's OpenMP default) instead of
 * the count the tracer was created with: a bake's frames traced at once each take their share. */
daybake_status trace_tracer_shadow_threads(daybake_tracer *t, double azimuth_deg, double elevation_deg, int threads,
                                           float *visibility, daybake_error *err);

/* The rows of hm a per-sample method traces: the count returned, rows *first + q * *step for q
 * below it (opt->rows_first/rows_count/rows_step, else every row); the others are left as they
 * were. */
long trace_rows(const daybake_trace_options *opt, const daybake_heightmap *hm, long *first, long *step);

/* Every sample with a surface lit (1), holes 0: a zenith sun, which casts nothing. */
void trace_visibility_all_lit(const daybake_heightmap *hm, float *visibility);

typedef struct trace_method_ops {
  const char *name;
  /* Optional per-tracer state (NULL allowed). */
  daybake_status (*create)(const daybake_heightmap *hm, const daybake_trace_options *opt,
                           void **state, daybake_error *err);
  /* Optional: azimuths a bake will ask for (horizon precompute). */
  daybake_status (*prepare)(void *state, const daybake_heightmap *hm, const daybake_trace_options *opt,
                            const double *azimuths_deg, int count, daybake_error *err);
  /* Required: visibility for one sun with 0 < elevation < 90 (tracer.c handles the zenith,
   * night and soft-shadow horizon clipping only where a method says it cannot). */
  daybake_status (*shadow)(void *state, const daybake_heightmap *hm, const daybake_trace_options *opt,
                           const trace_sun *sun, float *visibility, daybake_error *err);
  void (*destroy)(void *state);
  size_t (*bytes)(int width, int height, const daybake_trace_options *opt);
  /* Optional: daybake_tracer_note's line ("" or NULL for nothing). */
  const char *(*note)(const void *state);
} trace_method_ops;

extern const trace_method_ops trace_reference_ops;
extern const trace_method_ops trace_march_ops;
extern const trace_method_ops trace_seed_ops;
extern const trace_method_ops trace_sweep_ops;
extern const trace_method_ops trace_horizon_ops;
extern const trace_method_ops trace_sweepfast_ops;

/* sweepfast's hand-over to one thread (sweep_sync.h) happens only when other work takes the cores;
 * a line >= 0 makes the first waiting thread take the frame over from that line on, so that the
 * test of its bytes (tests/trace/test_sweepfast.c) does not depend on the machine's load; -1 (the
 * default) leaves it to the measured waits. Process-wide, for tests only. */
void trace_sweepfast_set_handover_line(long line);

#endif
