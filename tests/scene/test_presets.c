/* scene: every shipped preset and every key default parses; unknown sections/keys and malformed
 * values fail with a message naming them; --set overrides; the JSON summary is well formed. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>

#include "daybake/daybake.h"
#include "test.h"

static int json_balanced(const char *s) {
  int depth = 0, in_str = 0;
  for (; *s; s++) {
    if (in_str) { if (*s == '\\') s++; else if (*s == '"') in_str = 0; continue; }
    if (*s == '"') in_str = 1;
    else if (*s == '{' || *s == '[') depth++;
    else if (*s == '}' || *s == ']') { if (--depth < 0) return 0; }
  }
  return depth == 0 && !in_str;
}

static void write_file(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  fputs(text, f);
  fclose(f);
}

int main(void) {
  daybake_error err = {0};
  daybake_scene sc;

  /* Every key's documented default is accepted by its own parser. */
  int n;
  const daybake_scene_key *keys = daybake_scene_keys(&n);
  CHECK(n > 40);
  for (int i = 0; i < n; i++) {
    char a[512];
    snprintf(a, sizeof a, "%s.%s=%s", keys[i].section, keys[i].key, keys[i].default_value);
    daybake_scene_init(&sc);
    CHECK_MSG(daybake_scene_set(&sc, a, &err) == DAYBAKE_OK, "%s: %s", a, err.message);
  }

  /* The built-in scene and every shipped preset parse and validate. */
  CHECK_OK(daybake_scene_default(&sc, &err), &err);
  CHECK_OK(daybake_scene_validate(&sc, &err), &err);
  CHECK(strcmp(sc.name, "default") == 0);
  CHECK(sc.terrain.size == 512 && sc.terrain.heightmap[0] == 0);
  CHECK(strcmp(sc.sun.timezone, "Europe/Zurich") == 0);
  char *json = daybake_scene_to_json(&sc);
  CHECK(json && json_balanced(json) && strstr(json, "\"timezone\": \"Europe/Zurich\""));
  free(json);

  char dirpath[2048];
  snprintf(dirpath, sizeof dirpath, "%s/presets", DAYBAKE_SOURCE_DIR);
  DIR *d = opendir(dirpath);
  CHECK(d != NULL);
  int presets = 0;
  for (struct dirent *e; d && (e = readdir(d));) {
    size_t len = strlen(e->d_name);
    if (len < 5 || strcmp(e->d_name + len - 4, ".ini")) continue;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dirpath, e->d_name);
    CHECK_MSG(daybake_scene_load(&sc, path, &err) == DAYBAKE_OK, "%s: %s", path, err.message);
    CHECK_MSG(daybake_scene_validate(&sc, &err) == DAYBAKE_OK, "%s: %s", path, err.message);
    presets++;
  }
  if (d) closedir(d);
  CHECK(presets >= 3);

  /* The shipped default.ini is the compiled-in scene. */
  char path[4096];
  snprintf(path, sizeof path, "%s/default.ini", dirpath);
  daybake_scene a, b;
  CHECK_OK(daybake_scene_load(&a, path, &err), &err);
  CHECK_OK(daybake_scene_default(&b, &err), &err);
  char *ja = daybake_scene_to_json(&a), *jb = daybake_scene_to_json(&b);
  CHECK(ja && jb && strcmp(ja, jb) == 0);
  free(ja);
  free(jb);

  /* Relative heightmap paths resolve against the preset's folder. */
  snprintf(path, sizeof path, "%s/montblanc.ini", dirpath);
  CHECK_OK(daybake_scene_load(&sc, path, &err), &err);
  CHECK(strstr(sc.terrain.heightmap, "/presets/data/alps-montblanc.tif") != NULL);

  /* Errors name the file, the line and the key or value at fault. */
  const char *tmp = test_tmpdir("scene_presets");
  snprintf(path, sizeof path, "%s/bad_key.ini", tmp);
  write_file(path, "[terrain]\nsize = 64\ncolour = red\n");
  CHECK(daybake_scene_load(&sc, path, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "bad_key.ini:3") && strstr(err.message, "terrain.colour"), "%s", err.message);

  snprintf(path, sizeof path, "%s/bad_value.ini", tmp);
  write_file(path, "[sun]\nlatitude = north\n");
  CHECK(daybake_scene_load(&sc, path, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "bad_value.ini:2") && strstr(err.message, "sun.latitude") && strstr(err.message, "'north'"),
            "%s", err.message);

  snprintf(path, sizeof path, "%s/range.ini", tmp);
  write_file(path, "[sun]\nlatitude = 91\n");
  CHECK(daybake_scene_load(&sc, path, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "sun.latitude") && strstr(err.message, "91"), "%s", err.message);

  snprintf(path, sizeof path, "%s/bad_section.ini", tmp);
  write_file(path, "[terrain]\nsize = 64\n\n[lighting]\n");
  CHECK(daybake_scene_load(&sc, path, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "bad_section.ini:4") && strstr(err.message, "[lighting]"), "%s", err.message);

  snprintf(path, sizeof path, "%s/enum.ini", tmp);
  write_file(path, "[terrain]\nedge = mirror\n");
  CHECK(daybake_scene_load(&sc, path, &err) == DAYBAKE_E_INVALID);
  CHECK_MSG(strstr(err.message, "terrain.edge") && strstr(err.message, "mirror"), "%s", err.message);

  snprintf(path, sizeof path, "%s/missing.ini", tmp);
  CHECK(daybake_scene_load(&sc, path, &err) == DAYBAKE_E_IO);
  CHECK(strstr(err.message, "missing.ini") != NULL);

  /* Multi-line keyframes: indented continuation lines are appended. */
  snprintf(path, sizeof path, "%s/keys.ini", tmp);
  write_file(path, "[sun]\nmode = keyframes\nkeyframes = 06:00 90 0\n  12:00 180 60\n  18:00 270 0\n");
  CHECK_OK(daybake_scene_load(&sc, path, &err), &err);
  CHECK_MSG(strcmp(sc.sun.keyframes, "06:00 90 0; 12:00 180 60; 18:00 270 0") == 0, "%s", sc.sun.keyframes);

  /* --set overrides, and names what it rejects. */
  CHECK_OK(daybake_scene_default(&sc, &err), &err);
  CHECK_OK(daybake_scene_set(&sc, "light.method=reference", &err), &err);
  CHECK(sc.light.method == DAYBAKE_METHOD_REFERENCE);
  CHECK_OK(daybake_scene_set(&sc, "light.sun_color=1, 0.9,0.8", &err), &err);
  CHECK_NEAR(sc.light.sun_color[1], 0.9, 0);
  CHECK_OK(daybake_scene_set(&sc, "terrain.nodata=-32768", &err), &err);
  CHECK(sc.terrain.has_nodata && sc.terrain.nodata == -32768);
  CHECK_OK(daybake_scene_set(&sc, "sun.delta_t=69.2", &err), &err);
  CHECK_NEAR(sc.sun.delta_t, 69.2, 0);
  CHECK(daybake_scene_set(&sc, "light.method=raytrace", &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "light.method") && strstr(err.message, "raytrace"));
  CHECK(daybake_scene_set(&sc, "light.bogus=1", &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "light.bogus") != NULL);
  CHECK(daybake_scene_set(&sc, "nodot=1", &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_scene_set(&sc, "light.sun_color=1,2", &err) == DAYBAKE_E_INVALID);
  CHECK(daybake_scene_set(&sc, "output.fps=0", &err) == DAYBAKE_E_INVALID);

  /* Cross-key validation. */
  CHECK_OK(daybake_scene_set(&sc, "sun.frames=10", &err), &err);
  CHECK(daybake_scene_validate(&sc, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "sun.step") && strstr(err.message, "sun.frames"));
  CHECK_OK(daybake_scene_set(&sc, "sun.step=0", &err), &err);
  CHECK_OK(daybake_scene_validate(&sc, &err), &err);
  CHECK_OK(daybake_scene_set(&sc, "output.images=frames/f_%04d.jpg", &err), &err);
  CHECK(daybake_scene_validate(&sc, &err) == DAYBAKE_E_INVALID && strstr(err.message, "output.images"));
  return test_done();
}
