/* Line-by-line hand-over between the threads of one sweep (sweep.c, sweep_fast.c): thread `me`
 * owns a chunk of every line and may start line k once both neighbouring chunks (left, right;
 * -1 = none) have finished line k - 1, which is all a sample of line k reads. No barrier per line.
 *
 * A wait spins briefly (a neighbour that is running arrives within microseconds), then sleeps on a
 * condition variable until a neighbour publishes: a waiter that stayed runnable would take the
 * core from the very neighbour it waits for when other processes compete for the cores.
 *
 * Hand-over to one thread (sweep_sync_wait returning SWEEP_SYNC_SOLO): a thread that has slept
 * longer than SWEEP_SYNC_SOLO_NS in all over one frame sees its neighbours descheduled by other
 * work, and every further line would pay for that again. It then takes the rest of the frame
 * alone: the others stop at their next line (SWEEP_SYNC_STOP), record how far their chunk got
 * and call sweep_sync_stopped; the solo thread waits for that (sweep_sync_await_stopped) and
 * continues every chunk from where it stopped, line by line. Each chunk's samples are computed by
 * the same code from the same inputs whoever runs them, so the bytes do not change. */
#ifndef DAYBAKE_SWEEP_SYNC_H
#define DAYBAKE_SWEEP_SYNC_H

#include <pthread.h>
#include <stdatomic.h>

#include "core/internal.h"

typedef struct sweep_sync {
  atomic_int *progress; /* lines finished by thread q at progress[q * SWEEP_SYNC_STRIDE] */
  atomic_int sleepers;  /* threads asleep (or about to be) in a wait */
  pthread_mutex_t mu;
  pthread_cond_t cv;
  atomic_int solo;      /* the thread that took the frame over, -1 while none */
  int stopped;          /* threads out of the line loop (under mu) */
  int allow_solo;       /* 0: waits only block (a sweep that cannot hand its chunks over) */
  long force_line;      /* >= 0: the first thread waiting at or past this line takes over (tests) */
  int live;             /* mu and cv initialised */
} sweep_sync;

/* Each thread's counter sits on its own cache line: with two counters on one line every publish
 * stole the line its neighbour was reading. */
#define SWEEP_SYNC_STRIDE 16

daybake_status sweep_sync_init(sweep_sync *s, int nthreads, int allow_solo, daybake_error *err);
void sweep_sync_free(sweep_sync *s);
/* Threads slept this long in all before one takes the frame over (a scheduler's time slice is
 * about 1-4 ms: a neighbour that is running is never this late). */
#define SWEEP_SYNC_SOLO_NS 1000000L

enum { SWEEP_SYNC_GO = 0, SWEEP_SYNC_STOP = 1, SWEEP_SYNC_SOLO = 2 };
/* Waits until threads left and right (-1: none) have finished line k - 1 (SWEEP_SYNC_GO), or
 * another thread has taken the frame over (SWEEP_SYNC_STOP), or this one does (SWEEP_SYNC_SOLO).
 * *slept_ns accumulates this thread's time asleep over the frame (start it at 0). */
int sweep_sync_wait(sweep_sync *s, int me, int left, int right, long k, long *slept_ns);
/* This thread has left the line loop (finished, or stopped for the solo thread). */
void sweep_sync_stopped(sweep_sync *s);
/* The solo thread: returns once the other `others` threads have called sweep_sync_stopped. */
void sweep_sync_await_stopped(sweep_sync *s, int others);
/* Thread me has finished line k (its results are visible to whoever waits for it). */
void sweep_sync_publish(sweep_sync *s, int me, long k);

#endif
