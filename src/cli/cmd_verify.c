/* daybake verify MANIFEST.json: recomputes every frame's checksum from the files on disk and
 * lists the frames that differ or are missing. Exit 0 all match, 1 some differ, 2 bad input,
 * 3 all listed frames match but the manifest says the bake did not finish. */
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "daybake/encode.h"

static void verify_usage(FILE *f) {
  fputs("usage: daybake verify [--quiet] [--allow-outside] [--allow-incomplete] [--max-image-samples N]\n"
        "                      MANIFEST.json\n"
        "\n"
        "Decodes every frame file the manifest lists (paths relative to the manifest's folder) and\n"
        "compares the XXH3-128 checksum of its pixel data with the manifest's.\n"
        "\n"
        "  --quiet, -q   print nothing when all frames match; only the differing frames otherwise\n"
        "  --allow-outside  also read frame files that are absolute, contain '..', are symlinks\n"
        "                or lie outside the manifest's folder (refused, as unreadable, without it)\n"
        "  --allow-incomplete  exit 0, not 3, when the frames match but the bake did not finish\n"
        "  --max-image-samples N  largest frame decoded, width x height (default 268435456)\n"
        "  --help, -h    this text\n"
        "\n"
        "exit status: 0 all frames match, 1 some differ or are missing (listed as INDEX FILE: WHY),\n"
        "             2 the manifest is missing, unreadable or malformed, or bad arguments,\n"
        "             3 every listed frame matches but the manifest says \"complete\": false\n"
        "               (an interrupted or failed bake; 0 with --allow-incomplete)\n",
        f);
}

/* What verify found, and the exit code: 0 all match (3 when the bake did not finish, unless
 * allowed), 1 some differ or are missing, 2 the manifest cannot be read. */
static int verify_print(const char *manifest, daybake_status s, const daybake_verify_report *r, const daybake_error *err,
                        int quiet, int allow_incomplete) {
  if (s != DAYBAKE_OK && s != DAYBAKE_E_MISMATCH) {
    cli_error("verify: %s", err->message);
    return 2;
  }
  int frames = daybake_verify_report_frames(r), checked = daybake_verify_report_checked(r);
  int complete = daybake_verify_report_complete(r);
  if (s == DAYBAKE_OK) {
    if (!quiet) {
      printf("%s: all %d frame files match", manifest, checked);
      if (checked != frames) printf(" (%d listed frames have no file of their own)", frames - checked);
      if (!complete) printf("; the manifest says the bake did not finish (\"complete\": false)");
      putchar('\n');
    }
    return complete || allow_incomplete ? 0 : 3;
  }
  if (!quiet)
    printf("%s: %d of %d frames differ, %d missing or unreadable:\n", manifest, daybake_verify_report_mismatched(r),
           frames, daybake_verify_report_missing(r));
  fputs(daybake_verify_report_details(r), stdout); /* "INDEX FILE: why", one line per frame */
  return 1;
}

int cmd_verify(int argc, char **argv) {
  const char *manifest = NULL;
  int quiet = 0, allow_incomplete = 0;
  daybake_verify_options vo = {0};
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) { verify_usage(stdout); return 0; }
    if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) { quiet = 1; continue; }
    if (!strcmp(a, "--allow-outside")) { vo.allow_outside = 1; continue; }
    if (!strcmp(a, "--allow-incomplete")) { allow_incomplete = 1; continue; }
    if (!strcmp(a, "--max-image-samples")) {
      double v = 0;
      if (i + 1 >= argc || cli_parse_double(argv[i + 1], &v) != 0 || v < 1 || v > 1e15) {
        cli_error("verify: --max-image-samples: '%s' is not a positive count", i + 1 < argc ? argv[i + 1] : "");
        return 2;
      }
      vo.max_image_samples = (long long)v;
      i++;
      continue;
    }
    if (!strcmp(a, "--")) { if (i + 1 < argc && !manifest) manifest = argv[++i]; continue; }
    if (a[0] == '-' && a[1]) { cli_error("verify: unknown option '%s' (try daybake verify --help)", a); return 2; }
    if (manifest) { cli_error("verify: one manifest at a time ('%s' and '%s')", manifest, a); return 2; }
    manifest = a;
  }
  if (!manifest) { verify_usage(stderr); return 2; }

  daybake_verify_report *report = daybake_verify_report_create();
  if (!report) { cli_error("verify: out of memory"); return 1; }
  daybake_error err = {0};
  daybake_status s = daybake_verify_with(manifest, &vo, report, &err);
  int rc = verify_print(manifest, s, report, &err, quiet, allow_incomplete);
  daybake_verify_report_free(report);
  return rc;
}
