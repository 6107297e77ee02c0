/* Tracer method "seed": the flag-map algorithm of the seed document ("Faster Ray Traced Terrain
 * Shadow Maps", GPWiki), as published, with only the defects DESIGN.md lists fixed:
 *   1. the inner loop restarts with iY = 0 (the partial listing's `size = 0`);
 *   2. the march stops past the last sample (px > W-1), so x1 = ceil(px) never reads past a row;
 *   3. a sun at the zenith casts nothing (the listing's march never leaves the map);
 *   4. the ray rises tan(el) per unit of horizontal travel (the step has unit length in cells);
 *   5. W x H maps, cell sizes dx, dy and metre heights (converted to cell units, below);
 *   6. no static locals: re-entrant.
 * Defect 7 is kept on purpose: the flag map blends "reached the edge" (-1) with left-over heights
 * by bilinear weights and an epsilon of 0.5, and a ray that reaches the blend's lit band is
 * declared lit. Its error at shadow edges is the seed's own (measured in tests/trace/test_seed.c).
 *
 * Sign convention: the listing's lightDir is the direction the light travels horizontally (it
 * walks px -= lightDir[0] toward the sun) and starts at the edge nearest the sun, so every sample
 * a ray reaches has been processed before. Here the walk uses the unit index-space vector toward
 * the sun, (sx, sz) = -(lightDir[0], lightDir[2]).
 *
 * Units (defect 5): one step is one index unit along (sx, sz), i.e. L = 1 / |(east/dx, south/dy)|
 * metres (dx on a square grid); heights enter as (h - hmin) / L, cell units above the map's
 * lowest sample as a heightmap image would store them, so the ray rises tan(el) per step and the
 * flag map's left-over heights and its 0.5 epsilon mean what they mean in the listing.
 *
 * Extensions the listing does not have, each outside the flag-map logic: holes (a step whose four
 * corners are not all finite has no surface and is skipped), Earth curvature (the ray is raised by
 * d^2 / (2R) instead of the surface lowered; a reused left-over was stored relative to a nearer
 * sample's ray, and d1^2 + d2^2 < (d1 + d2)^2, so reuse under-counts the drop: shadows can stay a
 * few cells too long at grazing suns, see tests/trace/test_reference.c), and clamp/wrap edges (where the open listing marks
 * "reached the edge", the rest of the ray is walked exactly over the extended surface, surface.c).
 * Precision: heights and flags are float as in the listing; positions are computed in double
 * from the step count (px = X + n*sx) rather than accumulated, so long rays do not drift. */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>

#include "trace/trace_internal.h"
#include "trace/surface.h"

typedef struct seed_state {
  float *height; /* W*H heights in cell units of the current frame */
  float *flag;   /* W*H flag map: 0 unvisited, -1 lit (reached the edge), h >= 0 left-over */
  atomic_flag busy; /* a call holds height/flag; a concurrent call allocates its own pair */
} seed_state;

static daybake_status seed_create(const daybake_heightmap *hm, const daybake_trace_options *opt,
                                  void **state, daybake_error *err) {
  if (opt->soft)
    return db_fail(err, DAYBAKE_E_UNSUPPORTED,
                   "tracer: method seed computes hard shadows only (soft shadows: use reference, march or sweep)");
  size_t n = (size_t)hm->width * (size_t)hm->height;
  seed_state *s = db_calloc(1, sizeof *s, err);
  if (!s) return DAYBAKE_E_NOMEM;
  atomic_flag_clear(&s->busy);
  s->height = db_alloc(n, sizeof(float), err);
  s->flag = db_alloc(n, sizeof(float), err);
  if (!s->height || !s->flag) {
    free(s->height); free(s->flag); free(s);
    return DAYBAKE_E_NOMEM;
  }
  *state = s;
  return DAYBAKE_OK;
}

static void seed_destroy(void *state) {
  seed_state *s = state;
  if (!s) return;
  free(s->height);
  free(s->flag);
  free(s);
}

static daybake_status seed_shadow(void *state, const daybake_heightmap *hm, const daybake_trace_options *opt,
                                  const trace_sun *sun, float *visibility, daybake_error *err) {
  (void)err;
  seed_state *st = state;
  const long W = hm->width, H = hm->height;
  const size_t n = (size_t)W * (size_t)H;
  const daybake_edge e = opt->edge;

  /* Defect 3: at the zenith nothing is cast. */
  double pu = surf_snap_axis(sun->east) / hm->dx, pv = surf_snap_axis(sun->south) / hm->dy;
  double speed = hypot(pu, pv);
  if (!(sun->tan_el < INFINITY) || !(speed > 0)) {
    trace_visibility_all_lit(hm, visibility);
    return DAYBAKE_OK;
  }
  const double sx = pu / speed, sz = pv / speed; /* -(lightDir[0], lightDir[2]) */
  const double L = 1.0 / speed;                  /* metres per step */
  const double rise = sun->tan_el;               /* defect 4: lightDir[1] = tan(el) */
  const double inv_2r = opt->earth_radius_eff_m > 0 ? 0.5 / opt->earth_radius_eff_m : 0.0;
  const double curv = inv_2r * L;                /* cell units per step^2 */
  const double d_max = surf_max_distance(hm, e, sun->east, sun->south);
  const int own = !atomic_flag_test_and_set_explicit(&st->busy, memory_order_acquire);
  float *height = own ? st->height : db_alloc(n, sizeof(float), err);
  float *flag = own ? st->flag : db_alloc(n, sizeof(float), err);
  if (!height || !flag) {
    if (!own) { free(height); free(flag); }
    return DAYBAKE_E_NOMEM;
  }
  for (size_t k = 0; k < n; k++) {
    height[k] = (float)(((double)hm->h[k] - (double)hm->hmin) / L);
    flag[k] = 0.0f;
    visibility[k] = isnan(hm->h[k]) ? 0.0f : 1.0f;
  }

  /* The listing's loop set-up: the inner loop runs along the axis the light moves along most. */
  int inner_is_x = fabs(sx) > fabs(sz);
  long x_start = sx > 0 ? W - 1 : 0, x_dir = sx > 0 ? -1 : 1;
  long z_start = sz > 0 ? H - 1 : 0, z_dir = sz > 0 ? -1 : 1;
  long n_outer = inner_is_x ? H : W, n_inner = inner_is_x ? W : H;
  const double W1 = (double)(W - 1), H1 = (double)(H - 1);

  for (long o = 0; o < n_outer; o++) {
    /* Defect 1: each inner loop restarts at its starting edge. */
    for (long q = 0; q < n_inner; q++) {
      long X = inner_is_x ? x_start + x_dir * q : x_start + x_dir * o;
      long Y = inner_is_x ? z_start + z_dir * o : z_start + z_dir * q;
      size_t index = (size_t)Y * (size_t)W + (size_t)X;
      if (isnan(hm->h[index])) continue;
      for (long step = 1;; step++) {
        double dist = (double)step;
        double px = (double)X + sx * dist, py = (double)Y + sz * dist;
        /* Defect 2: the surface ends at the last sample, not one cell beyond it. */
        if (px < 0 || px > W1 || py < 0 || py > H1 || dist * L > d_max) {
          if (e == DAYBAKE_EDGE_OPEN || dist * L > d_max) { flag[index] = -1.0f; break; }
          surf_ray r;
          surf_ray_init(&r, hm, sun->east, sun->south, sun->tan_el, opt->earth_radius_eff_m, X, Y);
          if (surf_ray_shadowed(hm, e, &r, dist * L, d_max)) {
            flag[index] = 0.0f; /* shadowed, left-over unknown */
            visibility[index] = 0.0f;
          } else {
            flag[index] = -1.0f;
          }
          break;
        }
        long x0 = (long)floor(px), x1 = (long)ceil(px), y0 = (long)floor(py), y1 = (long)ceil(py);
        float du = (float)(px - (double)x0), dv = (float)(py - (double)y0);
        float invdu = 1.0f - du, invdv = 1.0f - dv;
        float w0 = invdu * invdv, w1 = invdu * dv, w2 = du * invdv, w3 = du * dv;
        size_t k00 = (size_t)y0 * (size_t)W + (size_t)x0, k01 = (size_t)y1 * (size_t)W + (size_t)x0;
        size_t k10 = (size_t)y0 * (size_t)W + (size_t)x1, k11 = (size_t)y1 * (size_t)W + (size_t)x1;
        float h00 = height[k00], h01 = height[k01], h10 = height[k10], h11 = height[k11];
        if (isnan(h00) || isnan(h01) || isnan(h10) || isnan(h11)) continue; /* a hole: no surface */
        float interpolated_height = w0 * h00 + w1 * h01 + w2 * h10 + w3 * h11;
        float interpolated_flag = w0 * flag[k00] + w1 * flag[k01] + w2 * flag[k10] + w3 * flag[k11];
        double ray = (double)height[index] + rise * dist + curv * dist * dist;
        /* Terrain or a stored left-over, whichever is higher (as the listing compares them). */
        float val = interpolated_height;
        if (interpolated_height < interpolated_flag) val = interpolated_flag;
        if (ray < (double)val) {
          flag[index] = (float)((double)val - ray);
          visibility[index] = 0.0f;
          break;
        }
        /* Defect 7, kept: near a lit sample the interpolated flag is near -1. */
        const float epsilon = 0.5f;
        if (interpolated_flag < -1.0f + epsilon && interpolated_flag > -1.0f - epsilon) {
          flag[index] = -1.0f;
          break;
        }
      }
    }
  }
  if (own) atomic_flag_clear_explicit(&st->busy, memory_order_release);
  else { free(height); free(flag); }
  return DAYBAKE_OK;
}

static size_t seed_bytes(int width, int height, const daybake_trace_options *opt) {
  (void)opt;
  return 2 * (size_t)width * (size_t)height * sizeof(float); /* cell-unit heights + flag map */
}

const trace_method_ops trace_seed_ops = {
  "seed", seed_create, NULL, seed_shadow, seed_destroy, seed_bytes, NULL,
};
