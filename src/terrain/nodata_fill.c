/* Fills NaN holes from the nearest finite sample along each of the 8 grid directions, weighted
 * by inverse squared distance in metres: O(samples) per round, deterministic, memory 16 bytes per
 * hole. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/internal.h"
#include "terrain/terrain_internal.h"

/* Per-hole running sums; holes are numbered in row-major order, which both sweeps can follow
 * without a lookup table (one sweep counts up, the other down). */
typedef struct fill_acc {
  double w, wh;
} fill_acc;

static inline void acc_add(fill_acc *a, double value, long steps, double step_len) {
  double d = (double)steps * step_len;
  double w = 1.0 / (d * d);
  a->w += w;
  a->wh += w * value;
}

/* One round: every hole that sees a finite sample along some direction gets its weighted mean;
 * the others stay NaN. Returns how many holes were filled. */
static size_t fill_round(daybake_heightmap *hm, size_t holes, fill_acc *acc, long *last, double lo, double hi) {
  const long W = hm->width, H = hm->height;
  float *h = hm->h;
  const double dx = hm->dx, dy = hm->dy;
  const double len_h = dx, len_v = dy, len_d = sqrt(dx * dx + dy * dy);
  memset(acc, 0, holes * sizeof *acc);
  /* last[] holds, per column / diagonal / anti-diagonal, the row of the last finite sample seen
   * in the current sweep, or -1. */
  long *col = last, *diag = last + W, *anti = last + W + (W + H);

  /* Top-down: north, north-west, north-east, then west and east within the row. */
  for (long i = 0; i < W + 2 * (W + H); i++) last[i] = -1;
  size_t c = 0;
  for (long j = 0; j < H; j++) {
    const float *row = h + (size_t)j * (size_t)W;
    size_t row_start = c;
    for (long i = 0; i < W; i++) {
      long dg = i - j + (H - 1), ad = i + j;
      if (isnan(row[i])) {
        fill_acc *a = &acc[c++];
        if (col[i] >= 0) acc_add(a, h[(size_t)col[i] * W + i], j - col[i], len_v);
        if (diag[dg] >= 0) acc_add(a, h[(size_t)diag[dg] * W + (i - (j - diag[dg]))], j - diag[dg], len_d);
        if (anti[ad] >= 0) acc_add(a, h[(size_t)anti[ad] * W + (i + (j - anti[ad]))], j - anti[ad], len_d);
      } else {
        col[i] = j;
        diag[dg] = j;
        anti[ad] = j;
      }
    }
    if (c == row_start) continue;
    long prev = -1;
    size_t cc = row_start;
    for (long i = 0; i < W; i++) {
      if (isnan(row[i])) {
        if (prev >= 0) acc_add(&acc[cc], row[prev], i - prev, len_h);
        cc++;
      } else {
        prev = i;
      }
    }
    prev = -1;
    cc = c;
    for (long i = W - 1; i >= 0; i--) {
      if (isnan(row[i])) {
        cc--;
        if (prev >= 0) acc_add(&acc[cc], row[prev], prev - i, len_h);
      } else {
        prev = i;
      }
    }
  }

  /* Bottom-up: south, south-west, south-east; holes are met in reverse row-major order. */
  for (long i = 0; i < W + 2 * (W + H); i++) last[i] = -1;
  for (long j = H - 1; j >= 0; j--) {
    const float *row = h + (size_t)j * (size_t)W;
    for (long i = W - 1; i >= 0; i--) {
      long dg = i - j + (H - 1), ad = i + j;
      if (isnan(row[i])) {
        fill_acc *a = &acc[--c];
        if (col[i] >= 0) acc_add(a, h[(size_t)col[i] * W + i], col[i] - j, len_v);
        /* along i - j = const going south means i grows; along i + j = const, i shrinks */
        if (diag[dg] >= 0) acc_add(a, h[(size_t)diag[dg] * W + (i + (diag[dg] - j))], diag[dg] - j, len_d);
        if (anti[ad] >= 0) acc_add(a, h[(size_t)anti[ad] * W + (i - (anti[ad] - j))], anti[ad] - j, len_d);
      } else {
        col[i] = j;
        diag[dg] = j;
        anti[ad] = j;
      }
    }
  }

  /* Write only after both sweeps, so this round reads the same finite set everywhere. */
  size_t filled = 0, k = 0;
  size_t n = (size_t)W * (size_t)H;
  for (size_t p = 0; p < n; p++) {
    if (!isnan(h[p])) continue;
    const fill_acc *a = &acc[k++];
    if (a->w > 0.0) {
      double v = a->wh / a->w;
      /* a weighted mean lies between its inputs; clamp the last-ulp rounding so hmin/hmax hold */
      v = v < lo ? lo : (v > hi ? hi : v);
      h[p] = (float)v;
      filled++;
    }
  }
  return filled;
}

daybake_status terrain_fill_holes(daybake_heightmap *hm, daybake_error *err) {
  size_t n = (size_t)hm->width * (size_t)hm->height;
  size_t holes = 0;
  for (size_t p = 0; p < n; p++) holes += isnan(hm->h[p]) ? 1 : 0;
  if (holes == 0) {
    hm->holes = 0;
    return DAYBAKE_OK;
  }
  if (holes == n)
    return db_fail(err, DAYBAKE_E_FORMAT, "all %zu samples are missing, nothing to fill holes from", n);
  fill_acc *acc = db_alloc(holes, sizeof *acc, err);
  if (!acc) return db_fail_prefix(err, DAYBAKE_E_NOMEM, "filling %zu holes: ", holes);
  long *last = db_alloc((size_t)hm->width + 2 * ((size_t)hm->width + (size_t)hm->height), sizeof *last, err);
  if (!last) {
    free(acc);
    return db_fail_prefix(err, DAYBAKE_E_NOMEM, "filling %zu holes: ", holes);
  }
  double lo = hm->hmin, hi = hm->hmax;
  while (holes > 0) {
    size_t filled = fill_round(hm, holes, acc, last, lo, hi);
    if (filled == 0) { /* cannot happen while one finite sample exists: its 8 neighbours see it */
      free(acc);
      free(last);
      return db_fail(err, DAYBAKE_E_INTERNAL, "hole filling made no progress with %zu holes left", holes);
    }
    holes -= filled;
  }
  free(acc);
  free(last);
  hm->holes = 0;
  return DAYBAKE_OK;
}
