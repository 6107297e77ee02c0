/* core: error records, atomic writes, folder creation and the JSON string buffer. */
#include "core/internal.h"
#include "test.h"

int main(void) {
  daybake_error err;
  db_error_clear(&err);
  CHECK(db_fail(&err, DAYBAKE_E_INVALID, "key %s", "sun.date") == DAYBAKE_E_INVALID);
  CHECK(strcmp(err.message, "key sun.date") == 0);
  db_fail_prefix(&err, "preset.ini: ");
  CHECK(strcmp(err.message, "preset.ini: key sun.date") == 0);
  CHECK(err.status == DAYBAKE_E_INVALID);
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
  return test_done();
}
