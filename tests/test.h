/* Minimal test harness shared by every unit test: checks that count failures and report where. */
#ifndef DAYBAKE_TEST_H
#define DAYBAKE_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

static int test_failures = 0;
static int test_checks = 0;

#define CHECK(cond) do { test_checks++; if (!(cond)) { test_failures++; \
  fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); } } while (0)

#define CHECK_MSG(cond, ...) do { test_checks++; if (!(cond)) { test_failures++; \
  fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond); \
  fprintf(stderr, __VA_ARGS__); fputc('\n', stderr); } } while (0)

#define CHECK_NEAR(a, b, tol) do { double _a = (double)(a), _b = (double)(b), _t = (double)(tol); \
  test_checks++; if (!(fabs(_a - _b) <= _t)) { test_failures++; \
  fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.10g, %s = %.10g, |diff| = %.3g > %.3g\n", \
          __FILE__, __LINE__, #a, _a, #b, _b, fabs(_a - _b), _t); } } while (0)

/* Status-returning call that must succeed; prints the library's message otherwise. */
#define CHECK_OK(call, errp) do { test_checks++; daybake_status _s = (call); if (_s != DAYBAKE_OK) { \
  test_failures++; fprintf(stderr, "%s:%d: %s failed: %s: %s\n", __FILE__, __LINE__, #call, \
  daybake_status_name(_s), (errp)->message); } } while (0)

#define TEST_SKIP(...) do { fprintf(stderr, "SKIP: "); fprintf(stderr, __VA_ARGS__); \
  fputc('\n', stderr); exit(77); } while (0)

static inline int test_done(void) {
  if (test_failures) fprintf(stderr, "%d of %d checks failed\n", test_failures, test_checks);
  else fprintf(stderr, "all %d checks passed\n", test_checks);
  return test_failures ? 1 : 0;
}

/* Path of a shared DEM, or skip the test when ../shared/data is not there. */
static inline const char *test_shared_file(const char *name) {
  static char path[4096];
  snprintf(path, sizeof path, "%s/%s", DAYBAKE_SHARED_DATA, name);
  if (access(path, R_OK) != 0) TEST_SKIP("%s not found (real terrain lives in ../shared/data)", path);
  return path;
}

/* A fresh per-test scratch folder under the build tree. */
static inline const char *test_tmpdir(const char *name) {
  static char path[2048];
  snprintf(path, sizeof path, "%s/%s", DAYBAKE_TEST_TMP, name);
  char cmd[4200];
  snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", path, path);
  if (system(cmd) != 0) { fprintf(stderr, "cannot create %s\n", path); exit(1); }
  return path;
}

/* Temp files (db_temp_open's "NAME.xxxxxxxx.tmp") left beside `path`: 0 after any write. */
static inline int test_temps_left(const char *path) {
  char dir[8192];
  snprintf(dir, sizeof dir, "%s", path);
  char *slash = strrchr(dir, '/');
  const char *base = slash ? slash + 1 : path;
  if (slash) *slash = 0; else snprintf(dir, sizeof dir, ".");
  size_t bl = strlen(base);
  DIR *d = opendir(dir);
  int n = 0;
  for (struct dirent *e; d && (e = readdir(d));) {
    size_t el = strlen(e->d_name);
    if (el > bl + 4 && !strncmp(e->d_name, base, bl) && !strcmp(e->d_name + el - 4, ".tmp")) n++;
  }
  if (d) closedir(d);
  return n;
}

#endif
