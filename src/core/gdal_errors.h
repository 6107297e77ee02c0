/* GDAL's messages captured for daybake_error: a handler pushed on GDAL's thread-local handler
 * stack around each group of GDAL calls (CPLPushErrorHandlerEx / CPLPopErrorHandler), so the
 * process-wide handler and config options stay as the host set them. Header-only: the terrain and
 * encode stages both talk to GDAL and neither links the other. */
#ifndef DAYBAKE_CORE_GDAL_ERRORS_H
#define DAYBAKE_CORE_GDAL_ERRORS_H

#include <stdio.h>
#include <string.h>

#include <cpl_error.h>
#include <gdal.h>

typedef struct db_gdal_msgs {
  char first[512]; /* the first failure (or warning when no failure) GDAL reported */
  int failed;
} db_gdal_msgs;

static inline void CPL_STDCALL db_gdal_handler(CPLErr cls, CPLErrorNum num, const char *msg) {
  (void)num;
  db_gdal_msgs *m = (db_gdal_msgs *)CPLGetErrorHandlerUserData();
  if (!m || cls == CE_Debug || cls == CE_None) return;
  int failure = cls == CE_Failure || cls == CE_Fatal;
  if (m->first[0] && (m->failed || !failure)) return;
  snprintf(m->first, sizeof m->first, "%s", msg ? msg : "unknown GDAL error");
  for (char *p = m->first; *p; p++)
    if (*p == '\n' || *p == '\r') *p = ' ';
  m->failed |= failure;
}

/* GDALAllRegister is idempotent and only registers drivers: what opening any file requires. */
static inline void db_gdal_begin(db_gdal_msgs *m) {
  memset(m, 0, sizeof *m);
  GDALAllRegister();
  CPLPushErrorHandlerEx(db_gdal_handler, m);
}

static inline void db_gdal_end(void) { CPLPopErrorHandler(); }

static inline const char *db_gdal_text(const db_gdal_msgs *m) {
  return m->first[0] ? m->first : "no reason given by GDAL";
}

#endif
