/* The bake's frame pipeline. The frames of a day are independent, so `workers` threads each trace,
 * compose and write the per-frame files (image sequence) of their own frame, with no lock-step
 * between them (a thread the scheduler does not run delays only its own frame). Each output that
 * needs frames in order (video, texture arrays, stacks) has its own thread that takes the frames
 * as they become ready, in order; the calling thread writes the manifest in order and reports
 * progress. At most `in_flight` frames are held: frame i reuses the buffer of frame i - in_flight,
 * once every output and the manifest are done with it. Each frame is computed exactly as a
 * one-at-a-time bake computes it, so the bytes do not depend on the thread count or the load.
 * (pthreads: OpenMP tasks would share the process's OpenMP settings, which a library must not
 * change.) */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, pthread_cond_timedwait */
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/internal.h"
#include "scene/pipeline.h"
#include "scene/sun_hours.h"

/* A frame's buffer is counted in frames held at once: two beyond the ones being traced keep the
 * ordered outputs busy while the tracers start the next frames; frames of this size or more keep one. */
#define PIPELINE_SPARE_FRAMES 2
#define PIPELINE_LARGE_FRAME_BYTES ((size_t)256 << 20)
#define MAX_PIPE_SINKS 16

void bake_pipeline_plan(int threads, int count, size_t frame_bytes, int *workers, int *trace_threads,
                        int *in_flight) {
  if (threads < 1) threads = 1;
  int w = count < threads ? count : threads;
  if (w < 1) w = 1;
  *workers = w;
  *trace_threads = threads / w > 1 ? threads / w : 1;
  int spare = frame_bytes >= PIPELINE_LARGE_FRAME_BYTES ? 1 : PIPELINE_SPARE_FRAMES;
  int k = w + spare;
  *in_flight = k < count ? k : (count > 0 ? count : 1);
}

enum { F_WAITING = 0, F_CLAIMED, F_READY, F_FAILED, F_RETIRED };

typedef struct pipe_slot {
  float *lm;
  daybake_frame frame;
  daybake_frame_record image_rec;
} pipe_slot;

typedef struct pipe_state {
  const bake_pipeline *in;
  pthread_mutex_t mu;
  pthread_cond_t cv;
  int count;
  unsigned char *state;  /* per frame (offset from first) */
  pipe_slot *slots;
  int next;              /* next frame to claim */
  int stop, cancelled;
  daybake_status status;
  daybake_error err;     /* the first failure */
  int ordered[MAX_PIPE_SINKS], nordered;
  int progress[MAX_PIPE_SINKS]; /* per ordered sink: frames it has taken */
  int exited[MAX_PIPE_SINKS];
  double sink_s[MAX_PIPE_SINKS];
  double trace_s, compose_s;
} pipe_state;

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Records the first failure and stops everything; called with the lock held. */
static void pipe_fail_locked(pipe_state *p, daybake_status s, const daybake_error *e) {
  if (p->status == DAYBAKE_OK) {
    p->status = s;
    p->err = *e;
    p->err.status = s;
  }
  p->stop = 1;
  pthread_cond_broadcast(&p->cv);
}

static void pipe_fail(pipe_state *p, daybake_status s, const daybake_error *e) {
  pthread_mutex_lock(&p->mu);
  pipe_fail_locked(p, s, e);
  pthread_mutex_unlock(&p->mu);
}

/* Frame i into its slot: rendered through the frame context (the same calls, on the same data,
 * whatever the number of frames in flight), added to the sun-hours maps, described for the sinks. */
static daybake_status frame_compute(pipe_state *p, int i, float *vis, float *slope_buf, pipe_slot *slot,
                                    double *trace_s, double *compose_s, daybake_error *err) {
  const bake_pipeline *in = p->in;
  const daybake_frame_context *fc = in->fc;
  const daybake_sun_frame *f = &in->frames[i];
  daybake_frame_buffers buf = {slot->lm, vis, slope_buf};
  daybake_frame_stats fs;
  daybake_status s = daybake_frame_render(fc, &f->pos, &buf, &fs, err);
  if (s != DAYBAKE_OK) return db_fail_prefix(err, s, "frame %d: ", i);
  *trace_s += fs.trace_s;
  *compose_s += fs.compose_s;
  if (in->sunh && fs.lit) { /* a tile part sums its strip's rows only */
    size_t strip = (size_t)in->strip_row0 * (size_t)fc->hm.width;
    sun_hours_add(in->sunh, vis + strip, slope_buf + strip, sun_hours_frame_weight(in->frames, in->day_frames, i),
                  daybake_sun_direct_normal(f->utc, f->pos.elevation_true_deg, fc->sc->sun.site_elevation,
                                            fc->sc->light.turbidity));
  }

  daybake_frame *fr = &slot->frame;
  memset(fr, 0, sizeof *fr);
  scene_frame_info(f, i, &fr->info);
  fr->width = fc->hm.width;
  fr->height = fc->hm.height;
  fr->channels = fc->models.channels;
  fr->pixels = slot->lm;
  if (in->strip_rows > 0) { /* a tile part: the sinks get its strip of the traced window */
    fr->height = in->strip_rows;
    fr->pixels = slot->lm + (size_t)in->strip_row0 * (size_t)fc->hm.width * (size_t)fc->models.channels;
  }
  return DAYBAKE_OK;
}

typedef struct worker_arg {
  pipe_state *p;
  float *vis, *slope;
} worker_arg;

static void *worker_main(void *arg) {
  worker_arg *w = arg;
  pipe_state *p = w->p;
  const bake_pipeline *in = p->in;
  int k_slots = in->in_flight;
  for (;;) {
    pthread_mutex_lock(&p->mu);
    if (p->stop || p->next >= p->count) { pthread_mutex_unlock(&p->mu); break; }
    if (in->opt->cancel && *in->opt->cancel) {
      p->cancelled = 1;
      p->stop = 1;
      pthread_cond_broadcast(&p->cv);
      pthread_mutex_unlock(&p->mu);
      break;
    }
    int f = p->next++;
    p->state[f] = F_CLAIMED;
    while (!p->stop && f >= k_slots && p->state[f - k_slots] != F_RETIRED) pthread_cond_wait(&p->cv, &p->mu);
    if (f >= k_slots && p->state[f - k_slots] != F_RETIRED) { /* stopped while waiting for the buffer */
      p->state[f] = F_FAILED;
      pthread_cond_broadcast(&p->cv);
      pthread_mutex_unlock(&p->mu);
      break;
    }
    pthread_mutex_unlock(&p->mu);

    pipe_slot *slot = &p->slots[f % k_slots];
    daybake_error e;
    memset(&e, 0, sizeof e);
    double trace_s = 0, compose_s = 0, sink_s[MAX_PIPE_SINKS] = {0};
    int i = in->first + f;
    daybake_status s = frame_compute(p, i, w->vis, w->slope, slot, &trace_s, &compose_s, &e);
    memset(&slot->image_rec, 0, sizeof slot->image_rec);
    for (int k = 0; s == DAYBAKE_OK && k < in->nsinks; k++) {
      if (!daybake_sink_concurrent(in->sinks[k])) continue;
      daybake_frame_record rec;
      double t0 = now_s();
      s = daybake_sink_add_frame(in->sinks[k], &slot->frame, &rec, &e);
      sink_s[k] += now_s() - t0;
      if (s != DAYBAKE_OK) db_fail_prefix(&e, s, "frame %d: %s: ", i, daybake_sink_name(in->sinks[k]));
      else if (in->sinks[k] == in->images) slot->image_rec = rec;
    }
    pthread_mutex_lock(&p->mu);
    p->trace_s += trace_s;
    p->compose_s += compose_s;
    for (int k = 0; k < in->nsinks; k++) p->sink_s[k] += sink_s[k];
    p->state[f] = s == DAYBAKE_OK ? F_READY : F_FAILED;
    if (s != DAYBAKE_OK) pipe_fail_locked(p, s, &e);
    pthread_cond_broadcast(&p->cv);
    pthread_mutex_unlock(&p->mu);
    if (s != DAYBAKE_OK) break;
  }
  return NULL;
}

typedef struct ordered_arg {
  pipe_state *p;
  int j; /* index into p->ordered */
} ordered_arg;

/* One output that takes frames in order: each frame as soon as it is ready, then its finish. */
static void *ordered_main(void *arg) {
  ordered_arg *a = arg;
  pipe_state *p = a->p;
  const bake_pipeline *in = p->in;
  int k = p->ordered[a->j];
  daybake_sink *sink = in->sinks[k];
  int f;
  for (f = 0; f < p->count; f++) {
    pthread_mutex_lock(&p->mu);
    while (p->state[f] != F_READY && p->state[f] != F_FAILED && !(p->stop && p->state[f] == F_WAITING))
      pthread_cond_wait(&p->cv, &p->mu);
    int ready = p->state[f] == F_READY;
    pthread_mutex_unlock(&p->mu);
    if (!ready) break;
    const pipe_slot *slot = &p->slots[f % in->in_flight];
    daybake_frame_record rec;
    daybake_error e;
    memset(&e, 0, sizeof e);
    double t0 = now_s();
    daybake_status s = daybake_sink_add_frame(sink, &slot->frame, &rec, &e);
    double dt = now_s() - t0;
    pthread_mutex_lock(&p->mu);
    p->sink_s[k] += dt;
    if (s != DAYBAKE_OK) {
      db_fail_prefix(&e, s, "frame %d: %s: ", in->first + f, daybake_sink_name(sink));
      pipe_fail_locked(p, s, &e);
    } else {
      p->progress[a->j] = f + 1;
    }
    pthread_cond_broadcast(&p->cv);
    pthread_mutex_unlock(&p->mu);
    if (s != DAYBAKE_OK) break;
  }
  if (f == p->count) { /* every frame taken: finish now, beside the other outputs' finishes */
    daybake_error e;
    memset(&e, 0, sizeof e);
    double t0 = now_s();
    daybake_status s = daybake_sink_finish(sink, &e);
    double dt = now_s() - t0;
    pthread_mutex_lock(&p->mu);
    p->sink_s[k] += dt;
    if (s != DAYBAKE_OK) {
      db_fail_prefix(&e, s, "%s: ", daybake_sink_name(sink));
      pipe_fail_locked(p, s, &e);
    }
    pthread_mutex_unlock(&p->mu);
  }
  pthread_mutex_lock(&p->mu);
  p->exited[a->j] = 1;
  pthread_cond_broadcast(&p->cv);
  pthread_mutex_unlock(&p->mu);
  return NULL;
}

/* Whether frame f can be retired (1), must wait (0) or never will (-1); lock held. */
static int retire_check(const pipe_state *p, int f) {
  if (p->state[f] == F_FAILED || (p->state[f] == F_WAITING && p->stop)) return -1;
  int all = p->state[f] == F_READY;
  for (int j = 0; j < p->nordered; j++) {
    if (p->progress[j] > f) continue;
    if (p->exited[j]) return -1;
    all = 0;
  }
  return all;
}

static void wait_a_while(pipe_state *p) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  ts.tv_nsec += 50 * 1000000L; /* Ctrl-C is noticed within this, even while every thread waits */
  if (ts.tv_nsec >= 1000000000L) { ts.tv_sec++; ts.tv_nsec -= 1000000000L; }
  pthread_cond_timedwait(&p->cv, &p->mu, &ts);
}

daybake_status bake_pipeline_run(const bake_pipeline *in, int *done_out, int *listed_out, daybake_error *err) {
  *done_out = 0;
  *listed_out = 0;
  pipe_state p;
  memset(&p, 0, sizeof p);
  p.in = in;
  p.count = in->last - in->first + 1;
  if (in->nsinks > MAX_PIPE_SINKS) return db_fail(err, DAYBAKE_E_INTERNAL, "bake: too many outputs");
  const daybake_heightmap *hm = &in->fc->hm;
  const int channels = in->fc->models.channels;
  size_t n = (size_t)hm->width * (size_t)hm->height;
  int nw = in->workers, nk = in->in_flight;
  daybake_status s = DAYBAKE_OK;
  worker_arg *wa = db_calloc((size_t)nw, sizeof *wa, err);
  p.slots = db_calloc((size_t)nk, sizeof *p.slots, err);
  p.state = db_calloc((size_t)p.count, 1, err);
  pthread_t *wt = db_calloc((size_t)nw, sizeof *wt, err);
  pthread_t ot[MAX_PIPE_SINKS];
  ordered_arg oa[MAX_PIPE_SINKS];
  if (!wa || !p.slots || !p.state || !wt) { s = DAYBAKE_E_NOMEM; goto out; }
  for (int k = 0; k < nk; k++)
    if (!(p.slots[k].lm = db_alloc(n * (size_t)channels, sizeof(float), err))) { s = DAYBAKE_E_NOMEM; goto out; }
  for (int w = 0; w < nw; w++) {
    wa[w].p = &p;
    if (!(wa[w].vis = db_alloc(n, sizeof(float), err))) { s = DAYBAKE_E_NOMEM; goto out; }
    /* A grey frame composes over its slope term unless the sun-hours maps need it after. */
    if ((channels == 3 || in->sunh) && !(wa[w].slope = db_alloc(n, sizeof(float), err))) { s = DAYBAKE_E_NOMEM; goto out; }
  }
  for (int k = 0; k < in->nsinks; k++)
    if (!daybake_sink_concurrent(in->sinks[k])) p.ordered[p.nordered++] = k;

  pthread_mutex_init(&p.mu, NULL);
  pthread_cond_init(&p.cv, NULL);
  int started_w = 0, started_o = 0;
  for (; started_w < nw; started_w++)
    if (pthread_create(&wt[started_w], NULL, worker_main, &wa[started_w]) != 0) break;
  for (; started_o < p.nordered; started_o++) {
    oa[started_o] = (ordered_arg){&p, started_o};
    if (pthread_create(&ot[started_o], NULL, ordered_main, &oa[started_o]) != 0) break;
  }
  if (started_w < nw || started_o < p.nordered) {
    daybake_error e;
    db_fail(&e, DAYBAKE_E_NOMEM, "bake: cannot start a thread (%d workers, %d output threads wanted)", nw, p.nordered);
    pipe_fail(&p, DAYBAKE_E_NOMEM, &e);
    /* an output thread that was never started must not be waited for */
    pthread_mutex_lock(&p.mu);
    for (int j = started_o; j < p.nordered; j++) p.exited[j] = 1;
    pthread_mutex_unlock(&p.mu);
  }

  /* The manifest, in frame order, on the calling thread (so are the progress callbacks). */
  double t_start = now_s(), manifest_s = 0;
  int done = 0;
  for (int f = 0; f < p.count; f++) {
    pthread_mutex_lock(&p.mu);
    int r;
    while ((r = retire_check(&p, f)) == 0) {
      if (!p.stop && in->opt->cancel && *in->opt->cancel && p.next < p.count) {
        p.cancelled = 1;
        p.stop = 1;
        pthread_cond_broadcast(&p.cv);
      }
      wait_a_while(&p);
    }
    pthread_mutex_unlock(&p.mu);
    if (r < 0) break;
    pipe_slot *slot = &p.slots[f % nk];
    daybake_error e;
    memset(&e, 0, sizeof e);
    double t0 = now_s();
    daybake_status ms = daybake_manifest_add_frame(in->manifest, &slot->frame.info, &slot->image_rec, &e);
    manifest_s += now_s() - t0;
    if (ms != DAYBAKE_OK) { pipe_fail(&p, ms, &e); break; }
    pthread_mutex_lock(&p.mu);
    p.state[f] = F_RETIRED;
    pthread_cond_broadcast(&p.cv);
    pthread_mutex_unlock(&p.mu);
    done++;
    if (in->result) in->result->frames_written = done;
    if (in->opt->progress) {
      daybake_bake_progress pr = {done, p.count, in->first + f, now_s() - t_start};
      in->opt->progress(in->opt->user, &pr);
    }
  }
  pthread_mutex_lock(&p.mu);
  p.stop = 1;
  pthread_cond_broadcast(&p.cv);
  pthread_mutex_unlock(&p.mu);
  for (int w = 0; w < started_w; w++) pthread_join(wt[w], NULL);
  for (int j = 0; j < started_o; j++) pthread_join(ot[j], NULL);

  s = p.status;
  if (s == DAYBAKE_OK && done < p.count) {
    /* only a cancel stops the pipeline without a failure */
    s = db_fail(err, DAYBAKE_E_INTERRUPTED, "interrupted after %d of %d frames", done, p.count);
  } else if (s != DAYBAKE_OK) {
    if (err) *err = p.err;
  }
  for (int k = 0; s == DAYBAKE_OK && k < in->nsinks; k++) {
    if (!daybake_sink_concurrent(in->sinks[k])) continue;
    double t0 = now_s();
    s = daybake_sink_finish(in->sinks[k], err);
    p.sink_s[k] += now_s() - t0;
    if (s != DAYBAKE_OK) db_fail_prefix(err, s, "%s: ", daybake_sink_name(in->sinks[k]));
  }
  int listed = done;
  if (s != DAYBAKE_OK) {
    /* Image files written beyond the failure are complete: list them too, in order, so that no
     * file this bake wrote is left out of its manifest. */
    for (int f = done; f < p.count; f++) {
      if (p.state[f] != F_READY || !p.slots[f % nk].image_rec.file[0]) continue;
      daybake_error ignored;
      if (daybake_manifest_add_frame(in->manifest, &p.slots[f % nk].frame.info, &p.slots[f % nk].image_rec, &ignored) == DAYBAKE_OK)
        listed++;
    }
  }
  *done_out = done;
  *listed_out = listed;
  if (in->result) {
    daybake_bake_stats *st = &in->result->stats;
    st->trace_s = p.trace_s;
    st->compose_s = p.compose_s;
    st->manifest_s = manifest_s;
    st->pipeline_s = now_s() - t_start;
    st->outputs = in->nsinks < DAYBAKE_BAKE_MAX_OUTPUTS ? in->nsinks : DAYBAKE_BAKE_MAX_OUTPUTS;
    st->color_s = 0;
    for (int k = 0; k < in->nsinks; k++) {
      double c = daybake_sink_color_seconds(in->sinks[k]);
      st->color_s += c;
      if (k >= DAYBAKE_BAKE_MAX_OUTPUTS) continue;
      snprintf(st->output[k].name, sizeof st->output[k].name, "%s", daybake_sink_name(in->sinks[k]));
      st->output[k].seconds = p.sink_s[k];
      st->output[k].color_s = c;
    }
  }
  pthread_cond_destroy(&p.cv);
  pthread_mutex_destroy(&p.mu);

out:
  for (int w = 0; wa && w < nw; w++) { free(wa[w].vis); free(wa[w].slope); }
  for (int k = 0; p.slots && k < nk; k++) free(p.slots[k].lm);
  free(wa);
  free(wt);
  free(p.slots);
  free(p.state);
  return s;
}
