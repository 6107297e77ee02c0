/* daybake's reader of the system tz database's binary files (TZif, RFC 8536) and of the POSIX
 * TZ strings in their footers (POSIX.1-2017 section 8.3 with RFC 8536's extensions). Internal:
 * reentrant, no process-wide state; a parsed zone points into the caller's copy of the file. */
#ifndef DAYBAKE_SUN_TZIF_H
#define DAYBAKE_SUN_TZIF_H

#include <stddef.h>
#include <stdint.h>

/* No tz database file comes near this; a larger one is refused before it is read. */
#define SUN_TZIF_MAX_BYTES (1u << 20)

/* One rule date and time of a TZ string: 'J' Jn (1..365, February 29 never counted),
 * 'D' n (0..365, zero-based day of the year), 'M' Mm.w.d (day d of week w of month m, w = 5
 * the last); secs: local time of day of the change, -167..167 hours (RFC 8536 3.3.1). */
typedef struct sun_tz_rule {
  char kind;
  int m, w, d;
  int32_t secs;
} sun_tz_rule;

typedef struct sun_tz_posix {
  int32_t std_off, dst_off; /* seconds east of UTC */
  int has_dst;
  sun_tz_rule start, end; /* DST starts at `start` in standard time, ends at `end` in DST */
} sun_tz_posix;

typedef struct sun_tzif {
  const unsigned char *times; /* timecnt big-endian transition instants, tsize bytes each */
  const unsigned char *idx;   /* timecnt local time type indices (< typecnt) */
  const unsigned char *types; /* typecnt records: int32 UT offset, isdst, abbreviation index */
  uint32_t timecnt, typecnt;
  int tsize;       /* 8 (version 2+ data block) or 4 (version 1 file) */
  int first_type;  /* the type before the first transition */
  int has_footer;  /* a non-empty TZ string: it decides instants after the last transition */
  sun_tz_posix footer;
} sun_tzif;

/* Parses a NUL-terminated POSIX TZ string with rules (zic's footer form). NULL when it parses,
 * else a static reason. */
const char *sun_tz_posix_parse(const char *s, sun_tz_posix *out);

/* Seconds east of UTC at the instant t (seconds since 1970, |t| <= 1e14). */
int32_t sun_tz_posix_offset(const sun_tz_posix *p, int64_t t);

/* Checks and indexes a TZif file held in memory (data must outlive z). NULL when it is a
 * valid file, else a static reason. */
const char *sun_tzif_parse(const unsigned char *data, size_t size, sun_tzif *z);

/* Seconds east of UTC at the instant t (seconds since 1970, |t| <= 1e14). */
int32_t sun_tzif_offset(const sun_tzif *z, int64_t t);

enum { SUN_TZIF_READ_OK, SUN_TZIF_READ_MISSING, SUN_TZIF_READ_TOO_BIG, SUN_TZIF_READ_NOMEM };

/* Reads a whole regular file of at most SUN_TZIF_MAX_BYTES into *data (malloc'ed, the
 * caller frees it). MISSING: absent, unreadable or not a regular file. */
int sun_tzif_read_file(const char *path, unsigned char **data, size_t *size);

#endif
