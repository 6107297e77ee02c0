/* The sweeps' line hand-over (sweep_sync.h): per-thread line counters, a short spin, then a
 * condition variable. Publishing takes the mutex only when someone sleeps. */
#define _POSIX_C_SOURCE 200809L
#include "trace/sweep_sync.h"

#include <stdint.h>
#include <stdlib.h>
#include <time.h>

/* Pause-hint spins before a waiter sleeps: about 5-20 us, the spread of two neighbours'
 * finishing times on a quiet machine, far below a scheduler's time slice. */
#define SWEEP_SYNC_SPINS 256

daybake_status sweep_sync_init(sweep_sync *s, int nthreads, int allow_solo, daybake_error *err) {
  s->live = 0;
  s->allow_solo = allow_solo;
  s->force_line = -1;
  atomic_init(&s->sleepers, 0);
  atomic_init(&s->solo, -1);
  s->stopped = 0;
  s->progress = db_calloc((size_t)nthreads * SWEEP_SYNC_STRIDE, sizeof(atomic_int), err);
  if (!s->progress) return DAYBAKE_E_NOMEM;
  for (int q = 0; q < nthreads; q++) atomic_init(&s->progress[q * SWEEP_SYNC_STRIDE], 0);
  if (pthread_mutex_init(&s->mu, NULL) != 0) goto fail;
  pthread_condattr_t ca;
  if (pthread_condattr_init(&ca) != 0) { pthread_mutex_destroy(&s->mu); goto fail; }
  pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
  int cs = pthread_cond_init(&s->cv, &ca);
  pthread_condattr_destroy(&ca);
  if (cs != 0) { pthread_mutex_destroy(&s->mu); goto fail; }
  s->live = 1;
  return DAYBAKE_OK;
fail:
  free(s->progress);
  s->progress = NULL;
  return db_fail(err, DAYBAKE_E_NOMEM, "trace: cannot create the threads' line hand-over");
}

void sweep_sync_free(sweep_sync *s) {
  if (s->live) {
    pthread_cond_destroy(&s->cv);
    pthread_mutex_destroy(&s->mu);
  }
  s->live = 0;
  free(s->progress);
  s->progress = NULL;
}

static int sweep_sync_ready(sweep_sync *s, int left, int right, long k) {
  if (left >= 0 && atomic_load(&s->progress[left * SWEEP_SYNC_STRIDE]) < k) return 0;
  if (right >= 0 && atomic_load(&s->progress[right * SWEEP_SYNC_STRIDE]) < k) return 0;
  return 1;
}

static long sweep_sync_now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (long)ts.tv_sec * 1000000000L + ts.tv_nsec;
}

int sweep_sync_wait(sweep_sync *s, int me, int left, int right, long k, long *slept_ns) {
  if (atomic_load(&s->solo) >= 0) return SWEEP_SYNC_STOP;
  if (s->allow_solo && s->force_line >= 0 && k >= s->force_line) {
    int none = -1;
    if (!atomic_compare_exchange_strong(&s->solo, &none, me)) return SWEEP_SYNC_STOP;
    pthread_mutex_lock(&s->mu);
    pthread_cond_broadcast(&s->cv);
    pthread_mutex_unlock(&s->mu);
    return SWEEP_SYNC_SOLO;
  }
  if (k == 0) return SWEEP_SYNC_GO;
  for (int spins = 0; spins < SWEEP_SYNC_SPINS; spins++) {
    if (sweep_sync_ready(s, left, right, k)) return SWEEP_SYNC_GO;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  /* The sleeper count goes up before the last check: a publisher that stores its counter and then
   * sees no sleeper (both sequentially consistent) stored it before that check saw it. */
  int r = SWEEP_SYNC_GO;
  const long t0 = sweep_sync_now_ns();
  const long deadline = t0 + (SWEEP_SYNC_SOLO_NS - *slept_ns > 0 ? SWEEP_SYNC_SOLO_NS - *slept_ns : 0);
  pthread_mutex_lock(&s->mu);
  atomic_fetch_add(&s->sleepers, 1);
  for (;;) {
    if (atomic_load(&s->solo) >= 0) { r = SWEEP_SYNC_STOP; break; }
    if (sweep_sync_ready(s, left, right, k)) break;
    struct timespec ts = { deadline / 1000000000L, deadline % 1000000000L };
    if (!s->allow_solo) { pthread_cond_wait(&s->cv, &s->mu); continue; }
    if (pthread_cond_timedwait(&s->cv, &s->mu, &ts) != 0 && sweep_sync_now_ns() >= deadline) {
      if (sweep_sync_ready(s, left, right, k)) break;
      int none = -1;
      r = atomic_compare_exchange_strong(&s->solo, &none, me) ? SWEEP_SYNC_SOLO : SWEEP_SYNC_STOP;
      pthread_cond_broadcast(&s->cv); /* the others stop at once, asleep or not */
      break;
    }
  }
  atomic_fetch_sub(&s->sleepers, 1);
  pthread_mutex_unlock(&s->mu);
  *slept_ns += sweep_sync_now_ns() - t0;
  return r;
}

void sweep_sync_stopped(sweep_sync *s) {
  pthread_mutex_lock(&s->mu);
  s->stopped++;
  pthread_cond_broadcast(&s->cv);
  pthread_mutex_unlock(&s->mu);
}

void sweep_sync_await_stopped(sweep_sync *s, int others) {
  pthread_mutex_lock(&s->mu);
  while (s->stopped < others) pthread_cond_wait(&s->cv, &s->mu);
  pthread_mutex_unlock(&s->mu);
}

void sweep_sync_publish(sweep_sync *s, int me, long k) {
  atomic_store(&s->progress[me * SWEEP_SYNC_STRIDE], (int)(k + 1));
  if (atomic_load(&s->sleepers) > 0) {
    pthread_mutex_lock(&s->mu);
    pthread_cond_broadcast(&s->cv);
    pthread_mutex_unlock(&s->mu);
  }
}
