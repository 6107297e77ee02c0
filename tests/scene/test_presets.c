/* scene: every shipped preset and every key default parses; unknown sections/keys and malformed
 * values fail with a message naming them; --set overrides; the JSON summary is well formed. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdarg.h>

#include "daybake/daybake.h"
#include "scene/scene_internal.h"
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

/* Parses text as a preset; 0 when accepted, else checks that the message holds each of the
 * NULL-terminated strings given. */
static int parse_msg(daybake_scene *sc, const char *text, ...) {
  daybake_error err = {0};
  daybake_status s = daybake_scene_parse(sc, text, "t.ini", &err);
  if (s == DAYBAKE_OK) return 0;
  va_list ap;
  va_start(ap, text);
  for (const char *want; (want = va_arg(ap, const char *));)
    CHECK_MSG(strstr(err.message, want) != NULL, "'%s': message '%s' lacks '%s'", text, err.message, want);
  va_end(ap);
  return -1;
}

/* The preset syntax rules the README states: comments, number syntax, duplicates, line length. */
static void parser_rules(void) {
  daybake_scene sc;
  char text[1024];

  /* A line longer than inih's buffer is refused, naming the file and line: inih would parse the
   * tail of a long comment as a live line of its own. */
  char pad[400];
  memset(pad, 'x', 300);
  pad[300] = 0;
  snprintf(text, sizeof text, "[sun]\n; %s step = 120\n", pad);
  CHECK(parse_msg(&sc, text, "t.ini:2:", "inih", NULL) != 0);
  CHECK(sc.sun.step == 30);
  snprintf(text, sizeof text, "[terrain]\nheightmap = %s.png\n", pad);
  CHECK(parse_msg(&sc, text, "t.ini:2:", "characters", NULL) != 0);
  /* Just under the limit is fine (197 characters plus CRLF, the header's "3 more" rule). */
  memset(pad, ' ', 200);
  memcpy(pad, "step = 45", 9);
  pad[197] = 0;
  snprintf(text, sizeof text, "[sun]\r\n%s\r\n", pad);
  CHECK(parse_msg(&sc, text, NULL) == 0 && sc.sun.step == 45);
  pad[197] = ' ';
  pad[198] = 0;
  snprintf(text, sizeof text, "[sun]\r\n%s\r\n", pad);
  CHECK(parse_msg(&sc, text, "t.ini:2:", NULL) != 0);

  /* Inline comments: '#' or ';' after whitespace, or at the start of a value. */
  CHECK(parse_msg(&sc, "[sun]\nstep = 15 # every quarter hour\nlatitude = 46 ; Alps\n", NULL) == 0);
  CHECK(sc.sun.step == 15 && sc.sun.latitude == 46);
  CHECK(parse_msg(&sc, "[output]\nimages = f#%04d.png\n", NULL) == 0 && !strcmp(sc.output.images, "f#%04d.png"));
  CHECK(parse_msg(&sc, "[terrain]\nheightmap = # none\n", NULL) == 0 && sc.terrain.heightmap[0] == 0);
  CHECK(parse_msg(&sc, "[sun]\nmode = keyframes\nkeyframes = 06:00 90 0; 12:00 180 60 # noon\n  18:00 270 0 ; dusk\n", NULL) == 0);
  CHECK_MSG(!strcmp(sc.sun.keyframes, "06:00 90 0; 12:00 180 60; 18:00 270 0"), "%s", sc.sun.keyframes);

  /* Numbers are decimal only: strtod alone would take hex, inf and nan. */
  CHECK(parse_msg(&sc, "[terrain]\nsize = 0x10\n", "t.ini:2:", "terrain.size", "0x10", NULL) != 0);
  CHECK(parse_msg(&sc, "[terrain]\ncell_size = 0x1p4\n", "terrain.cell_size", NULL) != 0);
  CHECK(parse_msg(&sc, "[terrain]\nheight_scale = inf\n", "terrain.height_scale", NULL) != 0);
  CHECK(parse_msg(&sc, "[terrain]\nseed = 1e5\n", "terrain.seed", NULL) != 0);
  CHECK(parse_msg(&sc, "[terrain]\nsize = 64.0\n", "terrain.size", NULL) != 0);
  CHECK(parse_msg(&sc, "[light]\nsun_color = 0x1,1,1\n", "light.sun_color", NULL) != 0);
  CHECK(parse_msg(&sc, "[light]\nsun_color = 1, 0.5 ,2e-1\n", NULL) == 0 && sc.light.sun_color[2] == 0.2);
  CHECK(parse_msg(&sc, "[terrain]\nsize = +64\ncell_size = .5\nheight_scale = -2.5E3\n", NULL) == 0);
  CHECK(sc.terrain.size == 64 && sc.terrain.cell_size == 0.5 && sc.terrain.height_scale == -2500);
  daybake_error err = {0};
  daybake_scene_init(&sc);
  CHECK(daybake_scene_set(&sc, "terrain.size=0x10", &err) == DAYBAKE_E_INVALID);

  /* A key set twice in one file is refused with both lines; --set still overrides a preset. */
  CHECK(parse_msg(&sc, "[sun]\nstep = 10\n\n[light]\nambient = 0.1\n[sun]\nstep = 20\n",
                  "t.ini:7:", "sun.step", "line 2", NULL) != 0);
  /* An indented line continues only sun.keyframes; under another key it was silently last-wins. */
  CHECK(parse_msg(&sc, "[sun]\nstep = 10\n  20\n", "t.ini:3:", "sun.step", "indent", NULL) != 0);
  CHECK(parse_msg(&sc, "[sun]\n  step = 10\n", NULL) == 0 && sc.sun.step == 10);

  /* Error order: a malformed line before a bad value is the one reported. */
  CHECK(parse_msg(&sc, "[sun]\nno equals sign\nstep = abc\n", "t.ini:2:", "malformed", NULL) != 0);
  CHECK(parse_msg(&sc, "[sun]\nstep = abc\nno equals sign\n", "t.ini:2:", "sun.step", NULL) != 0);
  CHECK(parse_msg(&sc, "[sun]\nstep = 1\n[ligth]\n", "t.ini:3:", "[ligth]", NULL) != 0);

  /* sun.frames overrides the default sun.step, as the key table says. */
  CHECK(parse_msg(&sc, "[sun]\nframes = 12\n", NULL) == 0);
  CHECK_OK(daybake_scene_validate(&sc, &err), &err);
  CHECK(sc.sun.frames == 12);
}

/* The public accessors of the opaque scene: every key's text value set back gives the same
 * scene, numbers and bounds are those of the key table, unknown keys are errors naming them. */
static void check_accessors(void) {
  daybake_error err = {0};
  daybake_scene *a = daybake_scene_create(), *b = daybake_scene_create();
  CHECK(a && b);
  if (!a || !b) return;
  CHECK_OK(daybake_scene_load(a, DAYBAKE_SOURCE_DIR "/presets/montblanc.ini", &err), &err);
  CHECK_OK(daybake_scene_set(a, "terrain.nodata=-32768", &err), &err);
  CHECK_OK(daybake_scene_set(a, "light.soft=true", &err), &err);
  CHECK(strcmp(daybake_scene_name(a), "montblanc") == 0);
  daybake_scene_init(b);
  int n;
  const daybake_scene_key *keys = daybake_scene_keys(&n);
  for (int i = 0; i < n; i++) {
    char key[128], value[4096], set[4300];
    snprintf(key, sizeof key, "%s.%s", keys[i].section, keys[i].key);
    CHECK_MSG(daybake_scene_get(a, key, value, sizeof value, &err) == DAYBAKE_OK, "%s: %s", key, err.message);
    snprintf(set, sizeof set, "%s=%s", key, value);
    if (strcmp(key, "output.dir") || value[0]) /* "" = output/<preset name>, resolved at bake time */
      CHECK_MSG(daybake_scene_set(b, set, &err) == DAYBAKE_OK, "%s: %s", set, err.message);
  }
  char *ja = daybake_scene_to_json(a), *jb = daybake_scene_to_json(b);
  /* the names differ (b has no preset); everything after them is the same */
  CHECK(ja && jb && strcmp(strchr(ja, ','), strchr(jb, ',')) == 0);
  free(ja);
  free(jb);
  char v[8];
  CHECK(daybake_scene_get(a, "light.sun_colour", v, sizeof v, &err) == DAYBAKE_E_INVALID && strstr(err.message, "light.sun_colour"));
  CHECK(daybake_scene_get(a, "terrain.heightmap", v, sizeof v, &err) == DAYBAKE_E_INVALID); /* longer than 7 bytes */
  double x;
  CHECK(daybake_scene_get_number(a, "sun.site_elevation", &x, &err) == DAYBAKE_OK && x == 2500);
  CHECK(daybake_scene_get_number(a, "terrain.nodata", &x, &err) == DAYBAKE_OK && x == -32768);
  CHECK(daybake_scene_get_number(a, "terrain.north_offset", &x, &err) == DAYBAKE_OK && isnan(x)); /* auto */
  CHECK(daybake_scene_get_number(a, "light.method", &x, &err) == DAYBAKE_E_INVALID);
  int bounded_size = 0, unbounded_method = 0;
  for (int i = 0; i < n; i++) {
    if (!strcmp(keys[i].key, "size") && keys[i].bounded && keys[i].min == 1 && keys[i].max == 65536) bounded_size = 1;
    if (!strcmp(keys[i].key, "method") && !keys[i].bounded) unbounded_method = 1;
  }
  CHECK(bounded_size && unbounded_method);
  daybake_scene_copy(b, a);
  CHECK(daybake_scene_key_given(b, "light", "soft") && strcmp(daybake_scene_name(b), "montblanc") == 0);
  daybake_scene_free(a);
  daybake_scene_free(b);
}

int main(void) {
  daybake_error err = {0};
  daybake_scene sc;
  check_accessors();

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
  CHECK_OK(daybake_scene_set(&sc, "sun.step=0", &err), &err);
  CHECK(daybake_scene_validate(&sc, &err) == DAYBAKE_E_INVALID);
  CHECK(strstr(err.message, "sun.step") && strstr(err.message, "sun.frames"));
  CHECK_OK(daybake_scene_set(&sc, "sun.frames=10", &err), &err);
  CHECK_OK(daybake_scene_validate(&sc, &err), &err);
  CHECK_OK(daybake_scene_set(&sc, "output.images=frames/f_%04d.jpg", &err), &err);
  CHECK(daybake_scene_validate(&sc, &err) == DAYBAKE_E_INVALID && strstr(err.message, "output.images"));

  parser_rules();
  return test_done();
}
