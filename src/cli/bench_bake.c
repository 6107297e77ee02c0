/* daybake bench --bake: the whole bake a user runs (preset, every output), timed by stage from the
 * bake's own statistics (daybake_bake_stats), with its frames per second and the process's peak
 * memory. --load N starts N busy threads beside it for the contended case (a machine that is also
 * building or running other jobs); --alone also bakes with no outputs and with each output alone,
 * so the whole bake can be compared with its slowest stage measured on its own in the same run. */
#define _GNU_SOURCE 1 /* mkdtemp, nftw, sched_getaffinity */
#include <sched.h>
#include <ftw.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "bench_bake.h"
#include "bench_load.h"
#include "commands.h"
#include "daybake/scene.h"

#define BENCH_MAX_SETS 64

static void bench_bake_usage(FILE *f) {
  fputs("usage: daybake bench --bake [PRESET] [--set section.key=value]... [--threads N] [--load N]\n"
        "                     [--frames A:B] [--alone]\n"
        "Bakes PRESET (default: the built-in scene) with all its outputs into a temporary folder,\n"
        "removed afterwards, and prints the time per stage, frames per second and peak memory.\n"
        "Stages overlap (frames are traced several at a time while outputs of earlier frames are\n"
        "written on their own threads), so each stage's time is its own working time.\n"
        "  --threads N   the bake's thread count (default: all cores)\n"
        "  --load N      N busy threads compete with the bake for the CPU while it runs\n"
        "  --frames A:B  bake only frames A..B of the day\n"
        "  --alone       also bake with no outputs and with each output alone: the whole bake\n"
        "                against its slowest stage plus the fixed cost\n", f);
}

/* ---- temporary output folder ---- */

static int remove_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw) {
  (void)sb; (void)flag; (void)ftw;
  remove(path);
  return 0;
}

static void remove_tree(const char *dir) { nftw(dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS); }

static long peak_rss_kb(void) {
  struct rusage ru;
  return getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_maxrss : -1;
}

typedef struct bench_run {
  daybake_status status;
  daybake_bake_result res;
  double cpu_s; /* the process's user + system CPU while the bake ran (the --load threads' too) */
  char message[1024];
} bench_run;

static double process_cpu_s(void) {
  struct rusage ru;
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0.0;
  return (double)ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 + (double)ru.ru_stime.tv_sec +
         ru.ru_stime.tv_usec * 1e-6;
}

/* CPUs this process may run on: what bounds a CPU-bound bake, whatever its thread count. */
static int usable_cpus(void) {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? (int)n : 1;
}

/* one = sc with every output but kinds[keep] (none when keep < 0) switched off. */
static void without_outputs(daybake_scene *one, const daybake_scene *sc, int keep, const char *const kinds[3]) {
  daybake_scene_copy(one, sc);
  for (int k = 0; k < 3; k++) {
    char set[64];
    snprintf(set, sizeof set, "output.%s=", kinds[k]);
    if (k != keep) daybake_scene_set(one, set, NULL); /* emptying an output key cannot fail */
  }
}

static void run_bake(const daybake_scene *sc, const daybake_bake_options *base, const char *dir, bench_run *r) {
  daybake_bake_options opt = *base;
  opt.out_dir = dir;
  daybake_error err = {0};
  double cpu0 = process_cpu_s();
  r->status = daybake_bake(sc, &opt, &r->res, &err);
  r->cpu_s = process_cpu_s() - cpu0;
  snprintf(r->message, sizeof r->message, "%s", err.message);
  remove_tree(dir);
}

static void print_stage(const char *name, double s, int frames) {
  printf("  %-28s %9.3f s %9.1f ms/frame\n", name, s, frames > 0 ? 1000.0 * s / frames : 0.0);
}

static void print_stats(const bench_run *r, long rss_kb) {
  const daybake_bake_stats *st = &r->res.stats;
  int n = r->res.frames_written;
  printf("  %d frames, %d threads: %d frame(s) traced at once, %d thread(s) each, %d frame(s) in flight\n", n,
         st->threads, st->workers, st->trace_threads, st->in_flight);
  print_stage("load (sun, terrain, set-up)", st->load_s, 0);
  print_stage("trace", st->trace_s, n);
  print_stage("slope + compose", st->compose_s, n);
  print_stage("colour (in the outputs)", st->color_s, n);
  for (int k = 0; k < st->outputs; k++) {
    char label[64];
    snprintf(label, sizeof label, "output %s", st->output[k].name);
    print_stage(label, st->output[k].seconds, n);
  }
  print_stage("manifest", st->manifest_s, n);
  print_stage("frames (all stages)", st->pipeline_s, n);
  printf("  %-28s %9.3f s  %.2f frames/s", "whole bake", st->wall_s, st->wall_s > 0 ? n / st->wall_s : 0.0);
  if (rss_kb >= 0) printf(", peak RSS %.1f MiB", rss_kb / 1024.0);
  printf("\n");
}

int bench_bake(int argc, char **argv) {
  const char *preset = NULL;
  const char *sets[BENCH_MAX_SETS];
  int nsets = 0, threads = 0, load = 0, alone = 0, first = -1, last = -1;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(a, "--bake")) continue;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) { bench_bake_usage(stdout); return 0; }
    if (!strcmp(a, "--alone")) { alone = 1; continue; }
    if (!strcmp(a, "--set") || !strcmp(a, "--threads") || !strcmp(a, "--load") || !strcmp(a, "--frames")) {
      if (!v) { cli_error("bench --bake: %s needs a value", a); return 2; }
      i++;
      if (!strcmp(a, "--set")) {
        if (nsets == BENCH_MAX_SETS) { cli_error("bench --bake: more than %d --set", BENCH_MAX_SETS); return 2; }
        sets[nsets++] = v;
      } else if (!strcmp(a, "--threads")) {
        if (cli_parse_int(v, &threads) != 0 || threads < 1 || threads > 4096) {
          cli_error("bench --bake: --threads: '%s' is not a thread count (1..4096)", v);
          return 2;
        }
      } else if (!strcmp(a, "--load")) {
        if (cli_parse_int(v, &load) != 0 || load < 0 || load > BENCH_LOAD_MAX) {
          cli_error("bench --bake: --load: '%s' is not a number of busy threads (0..%d)", v, BENCH_LOAD_MAX);
          return 2;
        }
      } else {
        char extra;
        if (sscanf(v, "%d:%d%c", &first, &last, &extra) != 2 || first < 0 || last < first) {
          cli_error("bench --bake: --frames: '%s' is not a range A:B with 0 <= A <= B", v);
          return 2;
        }
      }
    } else if (a[0] == '-') {
      cli_error("bench --bake: unknown option '%s' (see daybake bench --bake --help)", a);
      return 2;
    } else if (!preset) {
      preset = a;
    } else {
      cli_error("bench --bake: more than one preset given ('%s' and '%s')", preset, a);
      return 2;
    }
  }

  daybake_error err = {0};
  daybake_scene *sc = daybake_scene_create(), *one = daybake_scene_create();
  if (!sc || !one) { daybake_scene_free(sc); daybake_scene_free(one); cli_error("out of memory"); return 1; }
  daybake_status s = preset ? daybake_scene_load(sc, preset, &err) : daybake_scene_default(sc, &err);
  for (int i = 0; s == DAYBAKE_OK && i < nsets; i++) s = daybake_scene_set(sc, sets[i], &err);
  if (s != DAYBAKE_OK) { cli_error("%s", err.message); daybake_scene_free(sc); daybake_scene_free(one); return 2; }

  const char *tmp = getenv("TMPDIR");
  char dir[4096];
  snprintf(dir, sizeof dir, "%s/daybake-bench-XXXXXX", tmp && *tmp ? tmp : "/tmp");
  if (!mkdtemp(dir)) { cli_error("bench --bake: cannot create a temporary folder in %s", tmp && *tmp ? tmp : "/tmp"); daybake_scene_free(sc); daybake_scene_free(one); return 1; }
  char out[4200];
  snprintf(out, sizeof out, "%s/out", dir);

  daybake_bake_options opt;
  daybake_bake_options_default(&opt);
  opt.threads = threads;
  opt.first_frame = first;
  opt.last_frame = last;

  int rc = 0;
  if (bench_load_start(load) != 0) { cli_error("bench --bake: cannot start %d busy threads", load); rc = 1; goto done; }

  printf("daybake bench --bake: %s, competing load %d busy thread(s)\n", preset ? preset : "(built-in scene)", load);
  bench_run full;
  run_bake(sc, &opt, out, &full);
  long rss = peak_rss_kb();
  if (full.status != DAYBAKE_OK) { bench_load_stop(); cli_error("bench --bake: %s", full.message); rc = 1; goto done; }
  printf("whole bake, every output:\n");
  print_stats(&full, rss);

  if (alone) {
    /* The tracer alone (no outputs), then each output alone: its own working time. */
    const char *kinds[3] = {"images", "video", "texture_array"};
    without_outputs(one, sc, -1, kinds);
    bench_run r;
    run_bake(one, &opt, out, &r);
    if (r.status != DAYBAKE_OK) { bench_load_stop(); cli_error("bench --bake: no outputs: %s", r.message); rc = 1; goto done; }
    double slowest = r.res.stats.pipeline_s;
    char slowest_name[64] = "trace + compose";
    printf("alone (same run):\n");
    print_stage("trace + compose", r.res.stats.pipeline_s, r.res.frames_written);
    for (int k = 0; k < 3; k++) {
      char key[64], value[8];
      snprintf(key, sizeof key, "output.%s", kinds[k]);
      if (daybake_scene_get(sc, key, value, sizeof value, NULL) == DAYBAKE_OK && !value[0]) continue;
      without_outputs(one, sc, k, kinds);
      run_bake(one, &opt, out, &r);
      if (r.status != DAYBAKE_OK) { bench_load_stop(); cli_error("bench --bake: %s alone: %s", kinds[k], r.message); rc = 1; goto done; }
      for (int j = 0; j < r.res.stats.outputs; j++) {
        char label[64];
        snprintf(label, sizeof label, "output %s", r.res.stats.output[j].name);
        print_stage(label, r.res.stats.output[j].seconds, r.res.frames_written);
        if (r.res.stats.output[j].seconds > slowest) {
          slowest = r.res.stats.output[j].seconds;
          snprintf(slowest_name, sizeof slowest_name, "%s", label);
        }
      }
    }
    double fixed = full.res.stats.wall_s - full.res.stats.pipeline_s;
    printf("whole bake %.3f s = %.2fx the slowest stage (%s, %.3f s alone) + fixed cost %.3f s (load, finish);"
           " target <= 1.25x\n", full.res.stats.wall_s, slowest > 0 ? (full.res.stats.wall_s - fixed) / slowest : 0.0,
           slowest_name, slowest, fixed);
    if (load == 0) {
      /* No schedule finishes a CPU-bound bake faster than its CPU time spread over every core. The
       * CPU time is the whole process's during the bake (set-up included), so the bound is for the
       * whole bake's wall, not for its frames alone. */
      int cpus = usable_cpus();
      double floor_s = full.cpu_s / cpus;
      printf("CPU bound: the whole bake used %.3f CPU-s (set-up included) on %d CPU(s): >= %.3f s of wall"
             " for the whole bake, which took %.3f s\n", full.cpu_s, cpus, floor_s, full.res.stats.wall_s);
    }
  }
  bench_load_stop();

done:
  remove_tree(dir);
  daybake_scene_free(sc);
  daybake_scene_free(one);
  return rc;
}
