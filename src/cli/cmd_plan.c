/* daybake plan and daybake merge: a bake as independent jobs for a cluster or GNU parallel, and
 * the finished parts joined into one bake (include/daybake/plan.h does the work). */
#define _XOPEN_SOURCE 700 /* realpath, chdir */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "commands.h"
#include "daybake/daybake.h"

static void plan_usage(FILE *f) {
  fputs("usage: daybake plan [PRESET.ini] [--set section.key=value]... [--tiles N]\n"
        "                    [--frames-per-job K | --ranges M] [--out DIR] [--json FILE] [--threads N]\n"
        "                    [--max-frames N]\n"
        "\n"
        "Writes the bake as independent jobs, row strips x frame ranges: DIR/plan.json and\n"
        "DIR/jobs.txt (one `daybake bake ... --stage` command per line, printed too). Run the\n"
        "jobs anywhere that shares DIR (Slurm job array, GNU parallel), then `daybake merge DIR`.\n"
        "\n"
        "  --tiles N           split every frame into N row strips (default: terrain.tile rows\n"
        "                      each, else the fewest terrain.memory_budget allows, else 1)\n"
        "  --frames-per-job K  frame ranges of K frames\n"
        "  --ranges M          M frame ranges of near-equal length (default 1)\n"
        "  --out DIR           the bake's folder (default output.dir); parts go to DIR/parts/\n"
        "  --json FILE         also write the plan's JSON to FILE\n"
        "  --threads N         each job's bake threads (default: all cores of its node)\n", f);
}

static void merge_usage(FILE *f) {
  fputs("usage: daybake merge DIR [--out DIR] [--remove-staging] [--max-image-samples N]\n"
        "                    [--preset PRESET.ini [--set ...]]\n"
        "\n"
        "Joins the parts of a planned bake (DIR/plan.json) into one bake: image sequence, video,\n"
        "texture arrays, sun hours and manifest.json, verified. A missing, failed or damaged part is\n"
        "named with the command that bakes it again, and nothing is written (exit 3).\n"
        "\n"
        "  --out DIR          write the merged bake there (default DIR)\n"
        "  --remove-staging   delete the parts' staged lightmaps after a successful merge\n"        "  --max-image-samples N  largest frame or atlas written and verified, width x height\n"
        "                     (default 268435456; frames are streamed, so this bounds time, not memory)\n"
        "  --preset, --set    the scene of parts baked without a plan (DIR then holds their\n"
        "                     manifests, or DIR/parts/*/ does)\n", f);
}

static int exit_code(daybake_status s) {
  switch (s) {
  case DAYBAKE_OK: return 0;
  case DAYBAKE_E_INVALID: case DAYBAKE_E_FORMAT: return 2;
  case DAYBAKE_E_MISMATCH: return 3;
  default: return 1;
  }
}

/* The preset (or the built-in scene) with the overrides, as `daybake bake` loads it. */
static int load_scene(const char *preset, const char *const *sets, int nsets, daybake_scene **out) {
  daybake_error err = {0};
  daybake_scene *scene = daybake_scene_create();
  if (!scene) { cli_error("out of memory"); return 1; }
  daybake_status s = preset && *preset ? daybake_scene_load(scene, preset, &err) : daybake_scene_default(scene, &err);
  for (int i = 0; s == DAYBAKE_OK && i < nsets; i++) s = daybake_scene_set(scene, sets[i], &err);
  if (s != DAYBAKE_OK) {
    cli_error("%s", err.message);
    daybake_scene_free(scene);
    return 2;
  }
  *out = scene;
  return 0;
}

/* The program as the jobs should start it: by the absolute path when it was started by a path,
 * else by its name, found through PATH on the node that runs the job. */
static void program_path(char *dst, size_t size) {
  char real[PATH_MAX];
  if (strchr(cli_program, '/') && realpath(cli_program, real)) snprintf(dst, size, "%s", real);
  else snprintf(dst, size, "%s", cli_program);
}

static int positive(const char *opt, const char *val, int *out) {
  if (!val || cli_parse_int(val, out) != 0 || *out < 1) {
    cli_error("plan: %s: '%s' is not a positive count", opt, val ? val : "");
    return -1;
  }
  return 0;
}

int cmd_plan(int argc, char **argv) {
  daybake_plan_options o = {0};
  const char *json = NULL;
  const char **sets = calloc((size_t)argc + 1, sizeof *sets);
  if (!sets) { cli_error("out of memory"); return 1; }
  int rc = 0;
  for (int i = 1; i < argc && !rc; i++) {
    const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) { plan_usage(stdout); free(sets); return 0; }
    else if (!strcmp(a, "--set") && val) { sets[o.nsets++] = val; i++; }
    else if (!strncmp(a, "--set=", 6)) sets[o.nsets++] = a + 6;
    else if (!strcmp(a, "--tiles")) { rc = positive(a, val, &o.tiles) ? 2 : 0; i++; }
    else if (!strcmp(a, "--frames-per-job")) { rc = positive(a, val, &o.frames_per_job) ? 2 : 0; i++; }
    else if (!strcmp(a, "--ranges")) { rc = positive(a, val, &o.ranges) ? 2 : 0; i++; }
    else if (!strcmp(a, "--max-frames")) { rc = positive(a, val, &o.max_frames) ? 2 : 0; i++; }
    else if (!strcmp(a, "--threads")) { rc = positive(a, val, &o.threads) ? 2 : 0; i++; }
    else if ((!strcmp(a, "--out") || !strcmp(a, "--json")) && val) { *(a[2] == 'o' ? &o.out_dir : &json) = val; i++; }
    else if (a[0] == '-' && a[1]) { cli_error("plan: unknown option or missing value '%s' (try daybake plan --help)", a); rc = 2; }
    else if (!o.preset) o.preset = a;
    else { cli_error("plan: more than one preset given ('%s' and '%s')", o.preset, a); rc = 2; }
  }
  daybake_scene *scene = NULL;
  if (!rc) rc = load_scene(o.preset, sets, o.nsets, &scene);
  if (rc) { free(sets); return rc; }
  char program[PATH_MAX];
  program_path(program, sizeof program);
  o.program = program;
  o.sets = sets;
  daybake_error err = {0};
  daybake_plan *plan = NULL;
  daybake_status s = daybake_plan_make(scene, &o, &plan, &err);
  daybake_scene_free(scene);
  free(sets);
  if (s == DAYBAKE_OK) s = daybake_plan_write(plan, json, &err);
  if (s != DAYBAKE_OK) {
    cli_error("%s", err.message);
    daybake_plan_free(plan);
    return exit_code(s);
  }
  fputs(daybake_plan_commands(plan), stdout);
  printf("# when every job has finished: %s\n", daybake_plan_merge_command(plan));
  fprintf(stderr, "daybake: %d job(s); %s/plan.json and %s/jobs.txt written\n", daybake_plan_job_count(plan),
          daybake_plan_dir(plan), daybake_plan_dir(plan));
  daybake_plan_free(plan);
  return 0;
}

static void on_notice(void *user, const char *text) {
  if (!*(int *)user || !strncmp(text, "warning", 7)) fprintf(stderr, "daybake: %s\n", text);
}

int cmd_merge(int argc, char **argv) {
  const char *dir = NULL, *out = NULL, *preset = NULL;
  int quiet = 0, nsets = 0, rc = 0;
  daybake_merge_options o = {0};
  const char **sets = calloc((size_t)argc + 1, sizeof *sets);
  if (!sets) { cli_error("out of memory"); return 1; }
  for (int i = 1; i < argc && !rc; i++) {
    const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) { merge_usage(stdout); free(sets); return 0; }
    else if (!strcmp(a, "--remove-staging")) o.remove_staging = 1;
    else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) quiet = 1;
    else if (!strcmp(a, "--max-image-samples")) {
      double v = 0;
      if (!val || cli_parse_double(val, &v) != 0 || v < 1 || v > 1e15) {
        cli_error("merge: --max-image-samples: '%s' is not a positive count", val ? val : "");
        rc = 2;
      } else {
        o.max_image_samples = (long long)v;
        i++;
      }
    }
    else if (!strcmp(a, "--set") && val) { sets[nsets++] = val; i++; }
    else if ((!strcmp(a, "--out") || !strcmp(a, "--preset")) && val) { *(a[2] == 'o' ? &out : &preset) = val; i++; }
    else if (a[0] == '-' && a[1]) { cli_error("merge: unknown option or missing value '%s' (try daybake merge --help)", a); rc = 2; }
    else if (!dir) dir = a;
    else { cli_error("merge: more than one folder given ('%s' and '%s')", dir, a); rc = 2; }
  }
  if (!rc && !dir) { merge_usage(stderr); rc = 2; }
  char dir_abs[PATH_MAX], out_abs[PATH_MAX + 2] = "";
  if (!rc && !realpath(dir, dir_abs)) { cli_error("merge: %s: no such folder", dir); rc = 2; }
  if (!rc && out && out[0] != '/') {
    char cwd[PATH_MAX];
    if (!getcwd(cwd, sizeof cwd)) { cli_error("merge: cannot read the current folder"); rc = 1; }
    else snprintf(out_abs, sizeof out_abs, "%.*s/%.*s", PATH_MAX / 2, cwd, PATH_MAX / 2, out);
  } else if (out) snprintf(out_abs, sizeof out_abs, "%s", out);
  daybake_error err = {0};
  daybake_scene *scene = NULL;
  if (!rc && preset) rc = load_scene(preset, sets, nsets, &scene);
  else if (!rc) {
    daybake_plan_scene ps;
    daybake_status s = daybake_plan_read_scene(dir_abs, &ps, &err);
    if (s != DAYBAKE_OK) {
      cli_error("%s%s", err.message, s == DAYBAKE_E_IO ? " (parts baked without a plan: name their scene with --preset)" : "");
      rc = exit_code(s);
    } else {
      /* The overrides' relative paths are relative to the folder the plan was made in. */
      if (ps.cwd[0] && chdir(ps.cwd) != 0) { cli_error("merge: cannot enter %s, the plan's folder", ps.cwd); rc = 1; }
      if (!rc) rc = load_scene(ps.preset, (const char *const *)ps.sets, ps.nsets, &scene);
      daybake_plan_scene_free(&ps);
    }
  }
  free(sets);
  if (rc) return rc;
  o.out_dir = out_abs[0] ? out_abs : NULL;
  o.notice = on_notice;
  o.user = &quiet;
  daybake_merge_result res;
  daybake_status s = daybake_merge(scene, dir_abs, &o, &res, &err);
  daybake_scene_free(scene);
  if (s != DAYBAKE_OK) {
    cli_error("%s", err.message);
    if (res.problems[0]) fputs(res.problems, stderr);
    return exit_code(s);
  }
  if (!quiet)
    fprintf(stderr, "daybake: merged %d part(s) (%d tile(s)) into %d frame(s); manifest %s (verified)\n", res.parts,
            res.tiles, res.frames, res.manifest);
  return 0;
}
