/* daybake status codes and the error record every fallible function fills.
 * The library never prints and never exits: it returns a status and, when the caller passes a
 * daybake_error, a message naming the file, key or value at fault. `err` is optional in every
 * call: with NULL the same status comes back, only the message is lost. */
#ifndef DAYBAKE_ERROR_H
#define DAYBAKE_ERROR_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum daybake_status {
  DAYBAKE_OK = 0,
  DAYBAKE_E_INVALID,     /* an argument, key or value is malformed or out of its bounds */
  DAYBAKE_E_IO,          /* a file cannot be opened, read or written */
  DAYBAKE_E_FORMAT,      /* a file was read but its content is not understood */
  DAYBAKE_E_NOMEM,       /* an allocation failed (the message says how much was asked for) */
  DAYBAKE_E_UNSUPPORTED, /* valid request this build cannot serve (e.g. an encoder missing) */
  DAYBAKE_E_INTERRUPTED, /* the caller's cancel flag was raised */
  DAYBAKE_E_MISMATCH,    /* verification found frames whose checksum differs */
  DAYBAKE_E_INTERNAL     /* a bug: please report */
} daybake_status;

#define DAYBAKE_ERROR_MESSAGE_MAX 1024

/* Limits on what an input may declare, checked before anything is allocated for it; each can be
 * raised by its caller (options below, CLI flags --max-image-samples and --max-frames).
 * Image size: width x height of any image read (heightmaps, frames verify decodes) or written as
 * one canvas (the atlas); the default admits 16384 x 16384. Frame count: frames of one day. */
#define DAYBAKE_MAX_IMAGE_SAMPLES_DEFAULT (16384LL * 16384LL)
#define DAYBAKE_MAX_FRAMES_DEFAULT 100000

typedef struct daybake_error {
  daybake_status status;
  char message[DAYBAKE_ERROR_MESSAGE_MAX]; /* "" when status is DAYBAKE_OK */
} daybake_error;

/* Short stable name of a status ("ok", "invalid", "io", ...). Never NULL. */
const char *daybake_status_name(daybake_status status);

/* Library version, "MAJOR.MINOR.PATCH". */
const char *daybake_version(void);

/* The path of a file daybake ships ("presets/montblanc.ini", "presets/ocio/config.ocio"), in the
 * first place that has it: $DAYBAKE_DATA_DIR, share/daybake beside the installed library or
 * program, the source tree of a build-tree program. Returns 1 when found; else 0 with out holding
 * the installed location (for a message). */
int daybake_data_path(const char *relative, char *out, size_t size);

/* A whole string in plain decimal notation, [+-]digits[.digits][e[+-]digits], as a finite double
 * (no hex, inf, nan or surrounding space, which strtod alone accepts; any locale): how preset
 * values are read. Returns 0 on success, -1 otherwise. */
int daybake_parse_decimal(const char *text, double *out);

#ifdef __cplusplus
}
#endif
#endif
