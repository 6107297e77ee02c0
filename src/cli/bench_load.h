/* A competing CPU load for the benchmarks (`daybake bench --load N`, `bench --bake --load N`):
 * N busy threads that the bench starts before it times and stops after, so that the case of a
 * machine also doing other work is measured by the project, not assumed. */
#ifndef DAYBAKE_CLI_BENCH_LOAD_H
#define DAYBAKE_CLI_BENCH_LOAD_H

/* Starts n busy threads (n <= BENCH_LOAD_MAX; 0 does nothing). Returns 0, or -1 when a thread
 * could not be started (those started are stopped again). */
int bench_load_start(int n);
/* Stops and joins the threads bench_load_start started; safe to call when none run. */
void bench_load_stop(void);

#define BENCH_LOAD_MAX 64

#endif
