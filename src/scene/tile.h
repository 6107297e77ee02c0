/* Tile parts of a bake (README "Tiled bakes"): which rows a part covers, what its manifest is
 * called and says, and the staging files a merge rebuilds the whole-map outputs from. */
#ifndef DAYBAKE_SCENE_TILE_H
#define DAYBAKE_SCENE_TILE_H

#include <stddef.h>
#include "daybake/error.h"
#include "daybake/scene.h"
#include "daybake/sun.h"
#include "terrain/window.h"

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

/* The whole map's overview (one streamed pass) and its figures as a heightmap without samples
 * (for the models and the manifest); a map with holes to fill is refused (terrain.nodata_hole). */
daybake_status tile_overview(const daybake_scene *sc, terrain_source *src, terrain_overview *ov, daybake_heightmap *stats,
                             daybake_error *err);

/* The window of rows [*w0, *w1) that frames first..last of the part need: the strip plus, toward
 * each frame's sun, every row whose terrain can shadow the strip (README "Tiled bakes": the
 * halo), at least 2 rows each side. *worst_frame: the frame with the widest halo (-1 none). */
daybake_status tile_window_rows(const daybake_scene *sc, const terrain_overview *ov, const tile_part *t, int soft,
                                const daybake_sun_frame *frames, int first, int last, int *w0, int *w1,
                                int *worst_frame, int *worst_rows, daybake_error *err);

/* The notice of the process's peak memory at the end of a part. */
void tile_notice_peak(const daybake_bake_options *opt, const tile_part *t);

#endif
