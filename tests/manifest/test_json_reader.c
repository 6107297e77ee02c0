/* The manifest JSON reader: accepts RFC 8259 JSON, rejects malformed text naming the byte. */
#include <string.h>

#include "manifest/json_reader.h"
#include "daybake/error.h"
#include "test.h"

static db_json *ok(const char *text) {
  db_json *v = NULL;
  daybake_error err = {0};
  daybake_status s = db_json_parse(text, strlen(text), "t.json", &v, &err);
  CHECK_MSG(s == DAYBAKE_OK, "'%s' rejected: %s", text, err.message);
  return v;
}

static void bad(const char *text, size_t byte) {
  db_json *v = NULL;
  daybake_error err = {0};
  daybake_status s = db_json_parse(text, strlen(text), "t.json", &v, &err);
  CHECK_MSG(s == DAYBAKE_E_FORMAT, "'%s' accepted", text);
  CHECK(v == NULL);
  char want[64];
  snprintf(want, sizeof want, "t.json: malformed JSON at byte %zu:", byte);
  CHECK_MSG(strstr(err.message, want) == err.message, "'%s': message '%s', want '%s'", text, err.message, want);
}

int main(void) {
  db_json *v = ok(" {\"a\": [1, -2.5e3, true, false, null], \"s\": \"x\\\"\\\\\\/\\n\\u00e9\\ud83d\\ude00\", \"o\": {}} ");
  if (v) {
    CHECK(v->type == DB_JSON_OBJECT && v->count == 3);
    const db_json *a = db_json_member(v, "a");
    CHECK(a && a->type == DB_JSON_ARRAY && a->count == 5);
    if (a && a->count == 5) {
      CHECK(a->items[0].number == 1.0 && a->items[1].number == -2500.0);
      CHECK(a->items[2].type == DB_JSON_TRUE && a->items[3].type == DB_JSON_FALSE && a->items[4].type == DB_JSON_NULL);
      CHECK(a->items[1].offset == 11);
    }
    const db_json *s = db_json_member(v, "s");
    CHECK(s && s->type == DB_JSON_STRING && strcmp(s->string, "x\"\\/\n\xc3\xa9\xf0\x9f\x98\x80") == 0);
    CHECK(db_json_member(v, "o") && db_json_member(v, "o")->count == 0);
    CHECK(db_json_member(v, "missing") == NULL);
  }
  db_json_free(v);
  db_json_free(ok("[]"));
  db_json_free(ok("0"));
  db_json_free(ok("\"\""));
  db_json_free(ok("[0.5, 1E+2, -0]"));

  bad("", 0);
  bad("   ", 3);
  bad("{", 1);
  bad("{\"a\" 1}", 5);
  bad("{\"a\": 1,}", 8);
  bad("[1,]", 3);
  bad("[1 2]", 3);
  bad("{a: 1}", 1);
  bad("[01]", 2);
  bad("[1.]", 3);
  bad("[.5]", 1);
  bad("[1e]", 3);
  bad("[+1]", 1);
  bad("[0x10]", 2);
  bad("[nan]", 1);
  bad("[tru]", 1);
  bad("\"abc", 0);
  bad("\"a\tb\"", 2);
  bad("\"\\x\"", 2);
  bad("\"\\u12g4\"", 5);
  bad("\"\\ud800\"", 7);
  bad("\"\\udc00\"", 3);
  bad("{} {}", 3);
  bad("[1e999]", 1);
  /* Duplicate member names: two "frames" lists would verify one and show another. */
  bad("{\"frames\": [], \"x\": 1, \"frames\": [1]}", 0);
  bad("[1, {\"a\": 1, \"a\": 1}]", 4);
  db_json_free(ok("{\"a\": {\"a\": 1}, \"b\": [{\"a\": 1}, {\"a\": 2}]}"));

  /* Doubles become ints only inside the range: (int)1e300 is undefined behaviour. */
  db_json *n = ok("[7, -1, 2.5, 1e300, -1e300, 2147483647, 2147483648, \"7\"]");
  if (n) {
    int i = -5;
    CHECK(db_json_int(&n->items[0], 0, 2147483647, &i) == 0 && i == 7);
    CHECK(db_json_int(&n->items[1], 0, 2147483647, &i) != 0);
    CHECK(db_json_int(&n->items[1], -1, 0, &i) == 0 && i == -1);
    CHECK(db_json_int(&n->items[2], 0, 9, &i) != 0);
    CHECK(db_json_int(&n->items[3], 0, 2147483647, &i) != 0);
    CHECK(db_json_int(&n->items[4], -2147483647 - 1, 2147483647, &i) != 0);
    CHECK(db_json_int(&n->items[5], 0, 2147483647, &i) == 0 && i == 2147483647);
    CHECK(db_json_int(&n->items[6], 0, 2147483647, &i) != 0);
    CHECK(db_json_int(&n->items[7], 0, 9, &i) != 0);
    CHECK(db_json_int(NULL, 0, 9, &i) != 0 && i == 2147483647);
  }
  db_json_free(n);

  char deep[200];
  memset(deep, '[', 100);
  deep[100] = 0;
  bad(deep, 65);
  return test_done();
}
