/* core: error records, atomic writes, folder creation and the JSON string buffer. */
#define _POSIX_C_SOURCE 200809L /* umask, mode_t under -std=c11 */
#include "core/internal.h"
#include "test.h"

int main(void) {
  daybake_error err;
  db_error_clear(&err);
  CHECK(db_fail(&err, DAYBAKE_E_INVALID, "key %s", "sun.date") == DAYBAKE_E_INVALID);
  CHECK(strcmp(err.message, "key sun.date") == 0);
  CHECK(db_fail_prefix(&err, DAYBAKE_E_INVALID, "preset.ini: ") == DAYBAKE_E_INVALID);
  CHECK(strcmp(err.message, "preset.ini: key sun.date") == 0);
  CHECK(err.status == DAYBAKE_E_INVALID);
  /* without a record the status passed in comes back (it never comes from the record) */
  CHECK(db_fail_prefix(NULL, DAYBAKE_E_FORMAT, "preset.ini: ") == DAYBAKE_E_FORMAT);
  CHECK(strcmp(daybake_status_name(DAYBAKE_E_IO), "io") == 0);

  CHECK_NEAR(db_wrap360(-90), 270, 0);
  CHECK_NEAR(db_wrap360(720.5), 0.5, 1e-12);
  CHECK(db_wrap360(-1e-300) < 360.0);

  const char *dir = test_tmpdir("core_util");
  char path[4200];
  snprintf(path, sizeof path, "%s/a/b/c.txt", dir);
  CHECK_OK(db_mkdir_parents(path, &err), &err);
  CHECK_OK(db_write_file_atomic(path, "hello", 5, &err), &err);
  FILE *f = fopen(path, "rb");
  char got[8] = {0};
  CHECK(f && fread(got, 1, 8, f) == 5);
  if (f) fclose(f);
  CHECK(strcmp(got, "hello") == 0);
  CHECK(test_temps_left(path) == 0);
  /* A folder where a file should be is reported, naming the path. */
  snprintf(path, sizeof path, "%s/a/b/c.txt/d", dir);
  CHECK(db_mkdir_p(path, &err) == DAYBAKE_E_IO);
  CHECK(strstr(err.message, "c.txt") != NULL);

  db_buf b = {0};
  db_buf_json_string(&b, "a\"b\\c\n\x01");
  CHECK(!b.failed && strcmp(b.data, "\"a\\\"b\\\\c\\n\\u0001\"") == 0);
  db_buf_free(&b);
  /* JSON is UTF-8: well-formed sequences pass, stray bytes, overlongs and surrogates become U+FFFD */
  db_buf u = {0};
  db_buf_json_string(&u, "\xc3\xa9t\xc3\xa9 \xff \xc0\xaf \xed\xa0\x80 \xf0\x9f\x8c\x84 \xe2\x82");
  CHECK_MSG(!u.failed && strcmp(u.data, "\"\xc3\xa9t\xc3\xa9 \\ufffd \\ufffd\\ufffd \\ufffd\\ufffd\\ufffd \xf0\x9f\x8c\x84 \\ufffd\\ufffd\"") == 0,
            "%s", u.data);
  CHECK(db_utf8_valid("\xc3\xa9t\xc3\xa9") && !db_utf8_valid("a\xff") && !db_utf8_valid("\xe2\x82"));
  db_buf_free(&u);
  /* a temp file: beside its target, a fresh name, mode 0666 less the umask (not mkstemp's 0600) */
  char target[4200];
  snprintf(target, sizeof target, "%s/t.bin", dir);
  db_tempfile tf;
  CHECK_OK(db_temp_open(target, &tf, &err), &err);
  struct stat ts;
  mode_t mask = umask(022);
  umask(mask);
  CHECK(fstat(tf.fd, &ts) == 0 && (ts.st_mode & 0777) == (0666 & ~mask));
  CHECK(strncmp(tf.path, target, strlen(target)) == 0 && test_temps_left(target) == 1);
  CHECK(write(tf.fd, "x", 1) == 1);
  CHECK_OK(db_temp_commit(&tf, target, &err), &err);
  CHECK(test_temps_left(target) == 0 && access(target, F_OK) == 0);
  CHECK_OK(db_temp_open(target, &tf, &err), &err);
  db_temp_discard(&tf);
  CHECK(test_temps_left(target) == 0);
  return test_done();
}
