/* Helpers every stage shares: error reporting, checked allocation, small numeric utilities.
 * Internal: not part of the public API in include/daybake/. */
#ifndef DAYBAKE_INTERNAL_H
#define DAYBAKE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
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

/* Prefix err's message (when err is not NULL) with context ("terrain.heightmap: ") and return
 * `status`, the failure being passed on: the status never comes from the record, which a caller
 * may have left out. */
daybake_status db_fail_prefix(daybake_error *err, daybake_status status, const char *fmt, ...) DB_PRINTF(3, 4);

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
 * (libpng would allocate it first), or with libpng's message when libpng cannot decode it;
 * DAYBAKE_E_INVALID when it declares more than max_samples (0 = the default) width x height
 * samples; DAYBAKE_OK for any other file (src/core/png_check.c). */
daybake_status db_png_check(const char *path, long long max_samples, daybake_error *err);
/* A PNG's channel 0 as OpenImageIO 2.4 reads it (bit depths below 8 expanded to 8, palette to
 * RGB; uint8, or uint16 in host order), from db_png_check's own pass: data is NULL (and DAYBAKE_OK
 * returned) when the file is not a PNG or cannot be opened, for another reader to say why. */
typedef struct db_png_image {
  int width, height, channels; /* channels after expansion (only channel 0 is kept) */
  int bytes;                   /* 1 or 2 per sample */
  void *data;                  /* width * height samples, malloc'd; NULL: not a PNG */
} db_png_image;
daybake_status db_png_read_first_channel(const char *path, long long max_samples, db_png_image *out,
                                         daybake_error *err);

/* OpenEXR opens a file by allocating whole chunks (lines per chunk x width x channels) several
 * times over; a chunk may hold at most this fraction of the image size limit. */
#define DB_EXR_CHUNK_FRACTION 16
/* The most channels a frame daybake writes has (1 grey, 3 RGB; 4 for RGBA): a frame file is
 * decoded whole, every channel, so its declared channel count is bounded too. */
#define DB_FRAME_MAX_CHANNELS 4
/* DAYBAKE_E_INVALID naming the part when an EXR file (read through fd) declares more than
 * max_samples (0 = the default) width x height samples in a part, chunks of more than
 * max_samples / DB_EXR_CHUNK_FRACTION samples, or (max_channels > 0) more than max_channels
 * channels in a part; DAYBAKE_OK for any other file (src/core/exr_check.c). */
daybake_status db_exr_check_header(const char *path, int fd, long long max_samples, int max_channels,
                                   daybake_error *err);

/* The blocks of subimage `dir` (0-based: TIFF directory dir + 1) of a file that starts as a TIFF
 * (classic or BigTIFF, either byte order), checked as OpenImageIO reads it before it allocates
 * the image (db_tiff_check_blocks, src/core/tiff_check.c): opened with GDAL's GTiff driver alone,
 * through fd when fd >= 0 (the descriptor the reader decodes, so the file checked is the file
 * decoded), else by path. Errors read "WHAT 'PATH': ..." (what: "terrain: heightmap", "image"):
 * DAYBAKE_E_FORMAT for a block past the end of the file or declaring more than its codec can
 * expand to, or a TIFF GDAL cannot open (with GDAL's reason); DAYBAKE_E_INVALID for more blocks
 * than the check visits (max_samples / 256, 0 = the default); any other file passes. */
daybake_status db_tiff_check_file(const char *what, const char *path, int fd, int dir, long long max_samples,
                                  daybake_error *err);

/* A temp file beside final_path, "FINAL.xxxxxxxx.tmp" with a random part, created with
 * O_CREAT|O_EXCL|O_NOFOLLOW (mode 0666 less the umask): nothing planted under that name, a
 * symlink included, is ever opened. fd is open read-write until commit or discard. */
typedef struct db_tempfile { int fd; char path[4200]; } db_tempfile;
daybake_status db_temp_open(const char *final_path, db_tempfile *t, daybake_error *err);
/* Closes fd (when still open) and renames the temp file over final_path (a symlink there is
 * replaced, its target untouched); removes the temp file on failure. */
daybake_status db_temp_commit(db_tempfile *t, const char *final_path, daybake_error *err);
/* Closes fd and removes the temp file. Safe to call twice. */
void db_temp_discard(db_tempfile *t);
/* A read-write scratch file created like db_temp_open beside near_path and unlinked at once. */
FILE *db_scratch_file(const char *near_path, daybake_error *err);

/* Write a file atomically through db_temp_open/db_temp_commit, so a reader never sees a
 * half-written file and a failure leaves the old file (if any) in place. */
daybake_status db_write_file_atomic(const char *path, const void *data, size_t size, daybake_error *err);

/* Opens path read-only only when it is a regular file of at most max_bytes (0: no bound), without
 * blocking on a FIFO or device and, with nofollow, refusing a symlink as the last component. */
daybake_status db_open_regular(const char *path, int nofollow, long long max_bytes, int *fd, long long *size,
                               daybake_error *err);

/* The output folder's advisory lock on frames first..last of the day: DIR/.daybake.lock, whose
 * byte ranges are locked per frame, so bakes of disjoint --frames ranges share a folder. An
 * overlapping caller is refused with a message naming the holder's PID. unlock with remove_file
 * drops the lock file too when nobody else holds a part of it (so a finished bake leaves none). */
#define DB_LOCK_NAME ".daybake.lock"
daybake_status db_folder_lock(const char *dir, int first, int last, int *fd, daybake_error *err);
void db_folder_unlock(const char *dir, int fd, int remove_file);

/* 1 when path ends in ext, ignoring ASCII case (".PNG" is ".png"): every extension test uses it. */
int db_has_ext(const char *path, const char *ext);
/* 1 when path has a ".." component (would leave the folder it is relative to). */
int db_has_dotdot(const char *path);

/* mkdir -p for the folder part of path (everything before the last '/'). */
daybake_status db_mkdir_parents(const char *path, daybake_error *err);
/* mkdir -p for path itself. */
daybake_status db_mkdir_p(const char *path, daybake_error *err);

/* The path of a shipped data file ("presets/ocio/config.ocio") in the first place that has it
 * (datadir.c says which places, in order). Returns 1 when found; else 0 with out holding the
 * installed location, for the error message. */
int db_data_path(const char *relative, char *out, size_t size);
/* 1 when path names a regular file this process may read. */
int db_file_readable(const char *path);

/* Growable string buffer, used for JSON and CSV output. */
typedef struct db_buf { char *data; size_t len, cap; int failed; } db_buf;
void db_buf_printf(db_buf *b, const char *fmt, ...) DB_PRINTF(2, 3);
/* A formatted line (up to 1023 bytes) to an options struct's notice callback; nothing when it is
 * NULL. */
void db_notice(void (*notice)(void *user, const char *text), void *user, const char *fmt, ...) DB_PRINTF(3, 4);
void db_buf_puts(db_buf *b, const char *s);
/* 1 when s is well-formed UTF-8. */
int db_utf8_valid(const char *s);
/* Append s as a JSON string literal, quotes included; bytes that are not UTF-8 become U+FFFD. */
void db_buf_json_string(db_buf *b, const char *s);
void db_buf_free(db_buf *b);

#ifdef __cplusplus
}
#endif
#endif
