/* Helpers every stage shares: error reporting, checked allocation, small numeric utilities.
 * Internal: not part of the public API in include/daybake/. */
#ifndef DAYBAKE_INTERNAL_H
#define DAYBAKE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include "daybake/error.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define DB_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define DB_PRINTF(f, a)
#endif

/* Fill err (may be NULL) and return status, so a failure is one line: `return db_fail(err, ...);` */
daybake_status db_fail(daybake_error *err, daybake_status status, const char *fmt, ...) DB_PRINTF(3, 4);

/* Prefix an existing message with context ("terrain.heightmap: "), keeping the status. */
daybake_status db_fail_prefix(daybake_error *err, const char *fmt, ...) DB_PRINTF(2, 3);

/* Clear err to DAYBAKE_OK. */
void db_error_clear(daybake_error *err);

/* malloc/calloc of count*size with overflow check; NULL + err filled on failure. */
void *db_alloc(size_t count, size_t size, daybake_error *err);
void *db_calloc(size_t count, size_t size, daybake_error *err);
/* A malloc'ed copy of s; NULL + err filled on failure. */
char *db_strdup(const char *s, daybake_error *err);

/* Degrees <-> radians in double. */
#define DB_PI 3.14159265358979323846
static inline double db_rad(double deg) { return deg * (DB_PI / 180.0); }
static inline double db_deg(double rad) { return rad * (180.0 / DB_PI); }

/* Wrap an angle in degrees into [0, 360). */
double db_wrap360(double deg);

/* A whole string in plain decimal notation, [+-]digits[.digits][e[+-]digits] (no hex, inf, nan
 * or surrounding space, which strtod alone would accept), as a finite double. 0 on success. */
int db_parse_decimal(const char *s, double *out);

/* DAYBAKE_E_FORMAT naming the chunk when a PNG file declares a chunk longer than the file
 * (libpng would allocate it first); DAYBAKE_OK for any other file (src/core/png_check.c). */
daybake_status db_png_check_chunks(const char *path, daybake_error *err);

/* Write a file atomically: data goes to "path.tmp" and is renamed over path, so a reader never
 * sees a half-written file and a failure leaves the old file (if any) in place. */
daybake_status db_write_file_atomic(const char *path, const void *data, size_t size, daybake_error *err);

/* mkdir -p for the folder part of path (everything before the last '/'). */
daybake_status db_mkdir_parents(const char *path, daybake_error *err);
/* mkdir -p for path itself. */
daybake_status db_mkdir_p(const char *path, daybake_error *err);

/* The path of a shipped data file ("presets/ocio/config.ocio") in the first place that has it
 * (datadir.c says which places, in order). Returns 1 when found; else 0 with out holding the
 * installed location, for the error message. */
int db_data_path(const char *relative, char *out, size_t size);

/* Growable string buffer, used for JSON and CSV output. */
typedef struct db_buf { char *data; size_t len, cap; int failed; } db_buf;
void db_buf_printf(db_buf *b, const char *fmt, ...) DB_PRINTF(2, 3);
void db_buf_puts(db_buf *b, const char *s);
/* Append s as a JSON string literal, quotes included. */
void db_buf_json_string(db_buf *b, const char *s);
void db_buf_free(db_buf *b);

#ifdef __cplusplus
}
#endif
#endif
