/* daybake bench --bake (bench_bake.c): the whole bake, timed by stage, quiet or under load. */
#ifndef DAYBAKE_CLI_BENCH_BAKE_H
#define DAYBAKE_CLI_BENCH_BAKE_H

/* argv as given to `daybake bench` (argv[0] = "bench"); returns the exit code. */
int bench_bake(int argc, char **argv);

#endif
