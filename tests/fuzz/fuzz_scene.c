/* libFuzzer target: the preset parser (inih through src/scene/scene.c) from memory, no file IO.
 * An accepted scene is validated and its JSON summary must parse back; the first line is also
 * tried as a `--set section.key=value` override. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "daybake/daybake.h"
#include "scene/scene_internal.h"
#include "manifest/json_reader.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char *text = fuzz_string(data, size);
  daybake_scene sc;
  daybake_error err = {0};
  if (daybake_scene_parse(&sc, text, "fuzz.ini", &err) == DAYBAKE_OK) {
    (void)daybake_scene_validate(&sc, &err);
    char *json = daybake_scene_to_json(&sc);
    if (json) {
      db_json *v = NULL;
      if (db_json_parse(json, strlen(json), "summary", &v, &err) != DAYBAKE_OK) abort();
      db_json_free(v);
      free(json);
    }
  }
  char *eol = strchr(text, '\n');
  if (eol) *eol = 0;
  daybake_scene_init(&sc);
  (void)daybake_scene_set(&sc, text, &err);
  free(text);
  return 0;
}
