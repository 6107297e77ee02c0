/* libFuzzer target: the manifest JSON reader (src/manifest/json_reader.c) on any bytes, then every
 * value walked the way verify reads a manifest (members looked up, numbers taken as ints). */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "manifest/json_reader.h"

static void walk(const db_json *v, int depth) {
  int i;
  (void)db_json_int(v, 0, 2147483647, &i);
  if (v->type == DB_JSON_OBJECT) {
    for (size_t k = 0; k < v->count; k++)
      if (db_json_member(v, v->keys[k]) != &v->items[k]) abort(); /* duplicates are refused */
  }
  if (v->type == DB_JSON_OBJECT || v->type == DB_JSON_ARRAY)
    for (size_t k = 0; k < v->count; k++) walk(&v->items[k], depth + 1);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  db_json *v = NULL;
  daybake_error err = {0};
  if (db_json_parse((const char *)data, size, "fuzz.json", &v, &err) == DAYBAKE_OK) {
    walk(v, 0);
    db_json_free(v);
  } else if (v) {
    abort(); /* a failure leaves nothing allocated */
  }
  return 0;
}
