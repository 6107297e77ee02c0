/* Where the shipped data (the OCIO config, the presets) lives, found at run time so that an
 * installed prefix can be moved: $DAYBAKE_DATA_DIR, else share/daybake beside the module this
 * code was linked into (libdaybake.so in lib/, or a program in bin/ that linked it statically),
 * else (for a program or library inside this build's own folder, never installed) the source
 * tree, else the configured install prefix.
 * The module's own path comes from dladdr (glibc): the one call that names the file a function
 * was loaded from, whichever of the library or the program holds it. */
#define _GNU_SOURCE /* dladdr */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/internal.h"

int db_file_readable(const char *path) {
  struct stat st;
  return path && stat(path, &st) == 0 && S_ISREG(st.st_mode) && access(path, R_OK) == 0;
}

/* The folder of the loaded module holding this function ("" when it cannot be told). glibc names
 * the main program by its argv[0] and a library by the path the loader found it at, either of which
 * may be relative: resolved against the working folder (still the one it was started in, for the
 * usual `./build/daybake`), else, for a program started through PATH, /proc/self/exe. */
static void module_dir(char *out, size_t size) {
  Dl_info info;
  out[0] = '\0';
  if (!dladdr((void *)&module_dir, &info) || !info.dli_fname || !info.dli_fname[0]) return;
  if (info.dli_fname[0] == '/') {
    snprintf(out, size, "%s", info.dli_fname);
  } else {
    char *resolved = realpath(info.dli_fname, NULL);
    if (resolved) {
      snprintf(out, size, "%s", resolved);
      free(resolved);
    } else {
      ssize_t n = readlink("/proc/self/exe", out, size - 1);
      out[n > 0 ? n : 0] = '\0';
    }
  }
  char *slash = strrchr(out, '/');
  if (slash) *slash = '\0';
  else out[0] = '\0';
}

int db_data_path(const char *relative, char *out, size_t size) {
  const char *env = getenv("DAYBAKE_DATA_DIR");
  if (env && *env) {
    snprintf(out, size, "%s/%s", env, relative);
    return db_file_readable(out);
  }
  char dir[4096];
  module_dir(dir, sizeof dir);
  if (dir[0]) {
    /* From lib/ (or lib/<multiarch>/) and from bin/ to share/daybake: computed by CMake. */
    static const char *const hops[] = {DAYBAKE_LIBDIR_TO_DATADIR, DAYBAKE_BINDIR_TO_DATADIR};
    for (size_t i = 0; i < sizeof hops / sizeof hops[0]; i++) {
      snprintf(out, size, "%s/%s/%s", dir, hops[i], relative);
      if (db_file_readable(out)) return 1;
    }
  }
  size_t build_len = strlen(DAYBAKE_BUILD_DIR);
  if (dir[0] && !strncmp(dir, DAYBAKE_BUILD_DIR, build_len) && (dir[build_len] == '/' || !dir[build_len])) {
    snprintf(out, size, "%s/%s", DAYBAKE_SOURCE_DIR, relative);
    if (db_file_readable(out)) return 1;
  }
  snprintf(out, size, "%s/%s", DAYBAKE_INSTALL_DATADIR, relative);
  if (db_file_readable(out)) return 1;
  if (dir[0]) snprintf(out, size, "%s/%s/%s", dir, DAYBAKE_LIBDIR_TO_DATADIR, relative);
  return 0;
}

int daybake_data_path(const char *relative, char *out, size_t size) {
  if (!relative || !out || size == 0) return 0;
  return db_data_path(relative, out, size);
}
