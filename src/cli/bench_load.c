/* The benchmarks' competing load (bench_load.h): plain threads that spin on a counter until told
 * to stop, each a CPU-bound competitor for the scheduler like another process would be (Linux
 * schedules threads, not processes). Threads of this process, not child processes, so that a
 * bench killed or failing halfway leaves nothing running behind it. */
#define _POSIX_C_SOURCE 200809L
#include "bench_load.h"

#include <pthread.h>
#include <stdatomic.h>

static pthread_t load_threads[BENCH_LOAD_MAX];
static int load_count;
static atomic_int load_stop;

static void *load_spin(void *arg) {
  (void)arg;
  volatile unsigned long sink = 0;
  while (!atomic_load_explicit(&load_stop, memory_order_relaxed))
    for (int k = 0; k < 4096; k++) sink += (unsigned long)k;
  return NULL;
}

int bench_load_start(int n) {
  bench_load_stop();
  if (n < 0 || n > BENCH_LOAD_MAX) return -1;
  atomic_store(&load_stop, 0);
  for (int k = 0; k < n; k++) {
    if (pthread_create(&load_threads[k], NULL, load_spin, NULL) != 0) {
      bench_load_stop();
      return -1;
    }
    load_count++;
  }
  return 0;
}

void bench_load_stop(void) {
  atomic_store(&load_stop, 1);
  for (int k = 0; k < load_count; k++) pthread_join(load_threads[k], NULL);
  load_count = 0;
}
