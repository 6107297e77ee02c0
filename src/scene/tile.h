/* Tile parts of a bake (README "Tiled bakes"): which rows a part covers, what its manifest is
 * called and says, and the staging files a merge rebuilds the whole-map outputs from. */
#ifndef DAYBAKE_SCENE_TILE_H
#define DAYBAKE_SCENE_TILE_H

#include <stddef.h>
#include "daybake/error.h"
#include "daybake/scene.h"

/* Each part's scene-linear float32 lightmap strip, relative to the part's folder: the merge
 * stacks these into the video, texture arrays and sun-hours maps of the whole frames. */
#define TILE_STAGING_PATTERN "staging/lightmap_%04d.exr"

typedef struct tile_part {
  int index, count;  /* count 0: not a tile part */
  int row0, rows;    /* the strip: rows [row0, row0 + rows) of the map */
  int width, height; /* the whole map */
} tile_part;

/* Checks --tile I/N against a map of `height` rows and fills *t (count <= 1: the whole map,
 * t->count = 0). */
daybake_status tile_part_init(int index, int count, int width, int height, tile_part *t, daybake_error *err);

/* Settings a tiled bake cannot honour exactly, refused with the key at fault. */
daybake_status tile_check_scene(const daybake_scene *sc, const tile_part *t, daybake_error *err);

/* "_tIIII-of-NNNN" followed by range_suffix ("" or "_AAAA-BBBB"). */
void tile_manifest_suffix(char *dst, size_t size, const tile_part *t, const char *range_suffix);

/* The manifest's "tile" member. */
void tile_json(char *dst, size_t size, const tile_part *t);

/* The manifest's "deferred" member (outputs only the merge writes) and "staging" member; NULL
 * when the scene has no output other than the image sequence (then no staging is written), or
 * on allocation failure (*failed = 1). malloc'ed. */
char *tile_deferred_json(const daybake_scene *sc, int *failed);
char *tile_staging_json(const tile_part *t, int channels, int first, int last, int *failed);

#endif
