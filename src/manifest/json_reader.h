/* A small strict JSON reader (RFC 8259) for manifests. Written here because no JSON library is
 * among daybake's allowed dependencies (Debian's OIIO/OCIO/FFmpeg/inih/xxhash), and reading our
 * own manifests back needs only a DOM of a few thousand values. Errors name the file and the
 * byte offset. */
#ifndef DAYBAKE_ENCODE_JSON_READER_H
#define DAYBAKE_ENCODE_JSON_READER_H

#include <stddef.h>
#include "daybake/error.h"

typedef enum db_json_type {
  DB_JSON_NULL, DB_JSON_FALSE, DB_JSON_TRUE, DB_JSON_NUMBER, DB_JSON_STRING, DB_JSON_ARRAY, DB_JSON_OBJECT
} db_json_type;

typedef struct db_json db_json;
struct db_json {
  db_json_type type;
  double number;       /* DB_JSON_NUMBER */
  char *string;        /* DB_JSON_STRING, NUL-terminated UTF-8 (embedded \u0000 ends it early) */
  size_t count;        /* items of an array or members of an object */
  db_json *items;      /* values */
  char **keys;         /* object member names, parallel to items */
  size_t offset;       /* byte offset of the value in the text, for messages */
};

/* Parses exactly one JSON value (surrounded by optional whitespace) from text[0..len); an object
 * with two members of one name is refused.
 * `name` (a file name) prefixes error messages: "NAME: malformed JSON at byte N: ...". */
daybake_status db_json_parse(const char *text, size_t len, const char *name, db_json **out, daybake_error *err);
void db_json_free(db_json *v);

/* The first member named key of an object, or NULL (also when obj is not an object). */
const db_json *db_json_member(const db_json *obj, const char *key);

/* A number that is a whole value in [min, max], as an int: 0, else -1 (also for NULL and
 * non-numbers). Every double from JSON becomes an int through here. */
int db_json_int(const db_json *v, int min, int max, int *out);

/* Reads and parses a regular file of at most max_bytes (never blocking on a FIFO). */
daybake_status db_json_load_file(const char *path, long long max_bytes, db_json **out, daybake_error *err);

/* 1 when a and b are the same value (objects: the same members in the same order). */
int db_json_equal(const db_json *a, const db_json *b);

/* Appends v as JSON text (numbers in the shortest form that reads back to the same double), to
 * copy a member from one manifest into another. */
struct db_buf;
void db_json_write(struct db_buf *b, const db_json *v);

#endif
