/* Strict recursive-descent JSON parser behind json_reader.h (see there for why it exists). */
#define _POSIX_C_SOURCE 200809L /* read, ssize_t */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/internal.h"
#include "manifest/json_reader.h"

#define JSON_MAX_DEPTH 64

typedef struct parser {
  const char *s;
  size_t len, pos;
  const char *name;
  daybake_error *err;
  daybake_status status;
} parser;

static int bad(parser *p, size_t at, const char *what) {
  if (p->status == DAYBAKE_OK)
    p->status = db_fail(p->err, DAYBAKE_E_FORMAT, "%s: malformed JSON at byte %zu: %s", p->name, at, what);
  return -1;
}

static int nomem(parser *p) {
  if (p->status == DAYBAKE_OK) p->status = db_fail(p->err, DAYBAKE_E_NOMEM, "%s: out of memory reading JSON", p->name);
  return -1;
}

static void skip_ws(parser *p) {
  while (p->pos < p->len) {
    char c = p->s[p->pos];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') p->pos++;
    else break;
  }
}

static int peek(parser *p) { return p->pos < p->len ? (unsigned char)p->s[p->pos] : -1; }

static int literal(parser *p, const char *word) {
  size_t n = strlen(word);
  if (p->len - p->pos < n || memcmp(p->s + p->pos, word, n) != 0) return bad(p, p->pos, "unknown literal");
  p->pos += n;
  return 0;
}

static int hex4(parser *p, unsigned *out) {
  if (p->len - p->pos < 4) return bad(p, p->pos, "truncated \\u escape");
  unsigned v = 0;
  for (int i = 0; i < 4; i++) {
    char c = p->s[p->pos + i];
    v <<= 4;
    if (c >= '0' && c <= '9') v |= (unsigned)(c - '0');
    else if (c >= 'a' && c <= 'f') v |= (unsigned)(c - 'a' + 10);
    else if (c >= 'A' && c <= 'F') v |= (unsigned)(c - 'A' + 10);
    else return bad(p, p->pos + i, "bad hex digit in \\u escape");
  }
  p->pos += 4;
  *out = v;
  return 0;
}

static void put_utf8(char *d, size_t *n, unsigned cp) {
  if (cp < 0x80) d[(*n)++] = (char)cp;
  else if (cp < 0x800) { d[(*n)++] = (char)(0xc0 | (cp >> 6)); d[(*n)++] = (char)(0x80 | (cp & 0x3f)); }
  else if (cp < 0x10000) {
    d[(*n)++] = (char)(0xe0 | (cp >> 12)); d[(*n)++] = (char)(0x80 | ((cp >> 6) & 0x3f));
    d[(*n)++] = (char)(0x80 | (cp & 0x3f));
  } else {
    d[(*n)++] = (char)(0xf0 | (cp >> 18)); d[(*n)++] = (char)(0x80 | ((cp >> 12) & 0x3f));
    d[(*n)++] = (char)(0x80 | ((cp >> 6) & 0x3f)); d[(*n)++] = (char)(0x80 | (cp & 0x3f));
  }
}

/* At the opening quote. Escapes never make the text longer, so the raw length bounds the size. */
static int parse_string(parser *p, char **out) {
  size_t start = p->pos++;
  size_t end = p->pos;
  while (end < p->len && p->s[end] != '"') end += (p->s[end] == '\\') ? 2 : 1;
  if (end >= p->len) return bad(p, start, "unterminated string");
  char *d = malloc(end - p->pos + 1);
  if (!d) return nomem(p);
  size_t n = 0;
  while (p->pos < end) {
    unsigned char c = (unsigned char)p->s[p->pos];
    if (c < 0x20) { free(d); return bad(p, p->pos, "control character in string"); }
    if (c != '\\') { d[n++] = (char)c; p->pos++; continue; }
    p->pos++;
    char e = p->s[p->pos++];
    switch (e) {
    case '"': d[n++] = '"'; break;
    case '\\': d[n++] = '\\'; break;
    case '/': d[n++] = '/'; break;
    case 'b': d[n++] = '\b'; break;
    case 'f': d[n++] = '\f'; break;
    case 'n': d[n++] = '\n'; break;
    case 'r': d[n++] = '\r'; break;
    case 't': d[n++] = '\t'; break;
    case 'u': {
      unsigned cp;
      if (hex4(p, &cp)) { free(d); return -1; }
      if (cp >= 0xd800 && cp < 0xdc00) { /* high surrogate: a low one must follow */
        unsigned lo;
        if (p->len - p->pos < 6 || p->s[p->pos] != '\\' || p->s[p->pos + 1] != 'u') {
          free(d); return bad(p, p->pos, "unpaired surrogate in \\u escape");
        }
        p->pos += 2;
        if (hex4(p, &lo)) { free(d); return -1; }
        if (lo < 0xdc00 || lo > 0xdfff) { free(d); return bad(p, p->pos - 4, "unpaired surrogate in \\u escape"); }
        cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
      } else if (cp >= 0xdc00 && cp < 0xe000) {
        free(d); return bad(p, p->pos - 4, "unpaired surrogate in \\u escape");
      }
      put_utf8(d, &n, cp);
      break;
    }
    default: free(d); return bad(p, p->pos - 1, "unknown escape in string");
    }
  }
  if (p->pos != end) { free(d); return bad(p, end, "unterminated escape"); }
  p->pos = end + 1;
  d[n] = 0;
  *out = d;
  return 0;
}

/* Checks the RFC 8259 number grammar (strtod alone would accept hex, "inf", leading zeros...). */
static int parse_number(parser *p, double *out) {
  size_t start = p->pos, i = p->pos;
  if (i < p->len && p->s[i] == '-') i++;
  if (i >= p->len) return bad(p, start, "truncated number");
  if (p->s[i] == '0') i++;
  else if (p->s[i] >= '1' && p->s[i] <= '9') { while (i < p->len && p->s[i] >= '0' && p->s[i] <= '9') i++; }
  else return bad(p, i, "expected a digit");
  if (i < p->len && p->s[i] == '.') {
    i++;
    if (i >= p->len || p->s[i] < '0' || p->s[i] > '9') return bad(p, i, "expected a digit after '.'");
    while (i < p->len && p->s[i] >= '0' && p->s[i] <= '9') i++;
  }
  if (i < p->len && (p->s[i] == 'e' || p->s[i] == 'E')) {
    i++;
    if (i < p->len && (p->s[i] == '+' || p->s[i] == '-')) i++;
    if (i >= p->len || p->s[i] < '0' || p->s[i] > '9') return bad(p, i, "expected a digit in the exponent");
    while (i < p->len && p->s[i] >= '0' && p->s[i] <= '9') i++;
  }
  char buf[128];
  if (i - start >= sizeof buf) return bad(p, start, "number too long");
  memcpy(buf, p->s + start, i - start);
  buf[i - start] = 0;
  errno = 0;
  double v = strtod(buf, NULL);
  if (errno == ERANGE && (v > 1.0 || v < -1.0)) return bad(p, start, "number out of range");
  *out = v;
  p->pos = i;
  return 0;
}

static int parse_value(parser *p, db_json *v, int depth);

static int push(parser *p, db_json *v, size_t *cap) {
  if (v->count < *cap) return 0;
  size_t nc = *cap ? *cap * 2 : 8;
  db_json *items = realloc(v->items, nc * sizeof *items);
  if (!items) return nomem(p);
  v->items = items;
  if (v->type == DB_JSON_OBJECT) {
    char **keys = realloc(v->keys, nc * sizeof *keys);
    if (!keys) return nomem(p);
    v->keys = keys;
  }
  *cap = nc;
  return 0;
}

static int compare_keys(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* RFC 8259 leaves duplicate member names to the reader; a manifest with two "frames" would
 * verify one list and show another, so they are refused (sorted: objects may be large). */
static int check_duplicates(parser *p, const db_json *v) {
  if (v->count < 2) return 0;
  char **sorted = malloc(v->count * sizeof *sorted);
  if (!sorted) return nomem(p);
  memcpy(sorted, v->keys, v->count * sizeof *sorted);
  qsort(sorted, v->count, sizeof *sorted, compare_keys);
  const char *dup = NULL;
  for (size_t i = 1; i < v->count && !dup; i++)
    if (!strcmp(sorted[i - 1], sorted[i])) dup = sorted[i];
  int r = 0;
  if (dup) {
    char what[120];
    snprintf(what, sizeof what, "duplicate member name \"%.80s\" in the object", dup);
    r = bad(p, v->offset, what);
  }
  free(sorted);
  return r;
}

static int parse_container(parser *p, db_json *v, int depth) {
  int object = v->type == DB_JSON_OBJECT;
  char close = object ? '}' : ']';
  size_t cap = 0;
  p->pos++;
  skip_ws(p);
  if (peek(p) == close) { p->pos++; return 0; }
  for (;;) {
    if (push(p, v, &cap)) return -1;
    char *key = NULL;
    skip_ws(p);
    if (object) {
      if (peek(p) != '"') return bad(p, p->pos, "expected a member name in quotes");
      if (parse_string(p, &key)) return -1;
      skip_ws(p);
      if (peek(p) != ':') { free(key); return bad(p, p->pos, "expected ':' after a member name"); }
      p->pos++;
      v->keys[v->count] = key;
    }
    db_json *item = &v->items[v->count];
    memset(item, 0, sizeof *item);
    v->count++; /* counted before parsing so a failure frees what was allocated */
    if (parse_value(p, item, depth + 1)) return -1;
    skip_ws(p);
    int c = peek(p);
    if (c == ',') { p->pos++; continue; }
    if (c == close) { p->pos++; return object ? check_duplicates(p, v) : 0; }
    return bad(p, p->pos, object ? "expected ',' or '}'" : "expected ',' or ']'");
  }
}

static int parse_value(parser *p, db_json *v, int depth) {
  if (depth > JSON_MAX_DEPTH) return bad(p, p->pos, "nested too deeply");
  skip_ws(p);
  v->offset = p->pos;
  int c = peek(p);
  switch (c) {
  case -1: return bad(p, p->pos, "unexpected end of text");
  case '{': v->type = DB_JSON_OBJECT; return parse_container(p, v, depth);
  case '[': v->type = DB_JSON_ARRAY; return parse_container(p, v, depth);
  case '"': v->type = DB_JSON_STRING; return parse_string(p, &v->string);
  case 't': v->type = DB_JSON_TRUE; return literal(p, "true");
  case 'f': v->type = DB_JSON_FALSE; return literal(p, "false");
  case 'n': v->type = DB_JSON_NULL; return literal(p, "null");
  default:
    if (c == '-' || (c >= '0' && c <= '9')) { v->type = DB_JSON_NUMBER; return parse_number(p, &v->number); }
    return bad(p, p->pos, "unexpected character");
  }
}

static void json_release(db_json *v) {
  if (v->type == DB_JSON_STRING) free(v->string);
  if (v->type == DB_JSON_ARRAY || v->type == DB_JSON_OBJECT) {
    for (size_t i = 0; i < v->count; i++) {
      json_release(&v->items[i]);
      if (v->keys) free(v->keys[i]);
    }
    free(v->items);
    free(v->keys);
  }
}

void db_json_free(db_json *v) {
  if (!v) return;
  json_release(v);
  free(v);
}

daybake_status db_json_parse(const char *text, size_t len, const char *name, db_json **out, daybake_error *err) {
  *out = NULL;
  parser p = {.s = text, .len = len, .name = name ? name : "JSON", .err = err, .status = DAYBAKE_OK};
  db_json *root = calloc(1, sizeof *root);
  if (!root) return db_fail(err, DAYBAKE_E_NOMEM, "%s: out of memory reading JSON", p.name);
  if (parse_value(&p, root, 0) == 0) {
    skip_ws(&p);
    if (p.pos != p.len) bad(&p, p.pos, "text after the JSON value");
  }
  if (p.status != DAYBAKE_OK) {
    db_json_free(root);
    return p.status;
  }
  *out = root;
  return DAYBAKE_OK;
}

const db_json *db_json_member(const db_json *obj, const char *key) {
  if (!obj || obj->type != DB_JSON_OBJECT) return NULL;
  for (size_t i = 0; i < obj->count; i++)
    if (strcmp(obj->keys[i], key) == 0) return &obj->items[i];
  return NULL;
}

int db_json_int(const db_json *v, int min, int max, int *out) {
  if (!v || v->type != DB_JSON_NUMBER) return -1;
  double d = v->number;
  /* compared as doubles first: converting an out-of-range double to int is undefined */
  if (!(d >= (double)min && d <= (double)max) || d != floor(d)) return -1;
  *out = (int)d;
  return 0;
}

daybake_status db_json_load_file(const char *path, long long max_bytes, db_json **out, daybake_error *err) {
  *out = NULL;
  int fd;
  long long size;
  daybake_status s = db_open_regular(path, 0, max_bytes, &fd, &size, err);
  if (s != DAYBAKE_OK) return s;
  char *text = db_alloc((size_t)size + 1, 1, err);
  if (!text) { close(fd); return DAYBAKE_E_NOMEM; }
  long long got = 0;
  while (got < size) {
    ssize_t r = read(fd, text + got, (size_t)(size - got));
    if (r <= 0) break;
    got += r;
  }
  close(fd);
  if (got != size) { free(text); return db_fail(err, DAYBAKE_E_IO, "%s: cannot read", path); }
  s = db_json_parse(text, (size_t)size, path, out, err);
  free(text);
  return s;
}

int db_json_equal(const db_json *a, const db_json *b) {
  if (!a || !b) return a == b;
  if (a->type != b->type) return 0;
  switch (a->type) {
  case DB_JSON_NUMBER: return a->number == b->number;
  case DB_JSON_STRING: return strcmp(a->string, b->string) == 0;
  case DB_JSON_ARRAY: case DB_JSON_OBJECT:
    if (a->count != b->count) return 0;
    for (size_t i = 0; i < a->count; i++) {
      if (a->type == DB_JSON_OBJECT && strcmp(a->keys[i], b->keys[i])) return 0;
      if (!db_json_equal(&a->items[i], &b->items[i])) return 0;
    }
    return 1;
  default: return 1;
  }
}

void db_json_write(db_buf *b, const db_json *v) {
  switch (v->type) {
  case DB_JSON_NULL: db_buf_puts(b, "null"); break;
  case DB_JSON_FALSE: db_buf_puts(b, "false"); break;
  case DB_JSON_TRUE: db_buf_puts(b, "true"); break;
  case DB_JSON_STRING: db_buf_json_string(b, v->string); break;
  case DB_JSON_NUMBER: {
    char t[40];
    for (int digits = 6; digits <= 17; digits++) {
      snprintf(t, sizeof t, "%.*g", digits, v->number);
      if (strtod(t, NULL) == v->number) break;
    }
    db_buf_puts(b, t);
    break;
  }
  case DB_JSON_ARRAY: case DB_JSON_OBJECT:
    db_buf_puts(b, v->type == DB_JSON_ARRAY ? "[" : "{");
    for (size_t i = 0; i < v->count; i++) {
      if (i) db_buf_puts(b, ", ");
      if (v->type == DB_JSON_OBJECT) {
        db_buf_json_string(b, v->keys[i]);
        db_buf_puts(b, ": ");
      }
      db_json_write(b, &v->items[i]);
    }
    db_buf_puts(b, v->type == DB_JSON_ARRAY ? "]" : "}");
    break;
  }
}
