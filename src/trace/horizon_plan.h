/* How method "horizon" plans a day's precompute: how many azimuths, over which range, and the
 * memory cap beyond which it falls back to per-frame horizons. Shared with `daybake bench` so
 * that it can print the plan and the reason for a fallback. */
#ifndef DAYBAKE_HORIZON_PLAN_H
#define DAYBAKE_HORIZON_PLAN_H

#include <stddef.h>

/* Precomputed horizons are 16-bit angles (180/65535 = 0.0027 deg steps, a 100th of the sun's
 * radius) per sample per azimuth; their total is capped at this many bytes. */
#define HORIZON_PRECOMPUTE_CAP_BYTES ((size_t)1 << 30)

typedef struct horizon_plan {
  double az_start_deg; /* first precomputed azimuth (grid space, [0, 360)) */
  double span_deg;     /* the azimuth range the day's sun covers (smallest arc holding them all) */
  double step_deg;     /* spacing between precomputed azimuths, <= the tolerance */
  int count;           /* number of precomputed azimuths K; 0 when falling back to per frame */
  int own_azimuths;    /* 1: K of the day's own distinct azimuths, the fewest that leave no gap
                          wider than the tolerance with a frame inside it (all of them when the
                          tolerance is below their spacing): those frames are exact; chosen when
                          no more than evenly spaced ones; 0: K evenly spaced */
  size_t bytes;        /* memory the precompute needs (K * W * H * 2) */
  char reason[160];    /* why count is 0 ("" otherwise) */
} horizon_plan;

/* Plans the precompute for the given azimuths (degrees) on a width x height map:
 * K = min(ceil(span / tolerance) + 1, the own azimuths needed for that tolerance). A tolerance
 * below the azimuths' smallest spacing (e.g. 1e-6) precomputes every distinct one. */
void horizon_plan_make(const double *azimuths_deg, int count, double tolerance_deg, int width,
                       int height, horizon_plan *plan);

/* Horizon slope (tan of the horizon angle along azimuth_deg, grid space; -INFINITY where nothing
 * rises ahead) of every sample, by the hull sweep of horizon.c; flat Earth. tan_out: W*H.
 * threads: the team size (trace_threads). */
#include "daybake/trace.h"
daybake_status horizon_map(const daybake_heightmap *hm, daybake_edge edge, double azimuth_deg, int threads,
                           float *tan_out, daybake_error *err);

#endif
