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

/* The whole map's overview and its figures as a heightmap without samples (for the models and
 * the manifest); a map with holes to fill is refused (terrain.nodata_hole). The overview is a copy
 * of `shared` when given, else read from `file` (the plan's, checked against the map) when given,
 * else made in one streamed pass over the map. */
daybake_status tile_overview(const daybake_scene *sc, const char *file, const terrain_overview *shared,
                             terrain_source *src, terrain_overview *ov, daybake_heightmap *stats, daybake_error *err);
/* tile_overview without the refusal: the overview alone (a whole-map bake's plan, which may bake
 * a map with holes to fill whole). */
daybake_status tile_overview_make(const daybake_scene *sc, const char *file, const terrain_overview *shared,
                                  terrain_source *src, terrain_overview *ov, daybake_error *err);
/* The whole map's figures from its overview, as a heightmap without samples (for the models and
 * the manifest). */
void tile_overview_figures(const terrain_overview *ov, daybake_heightmap *stats);

/* The shared overview file (overview_file.c; README "Tiled bakes"). The identity is the text
 * that names what the overview was made from: format and daybake version, the keys that change
 * heights and the map's files with size and time (terrain_source_identity). A load refuses a file
 * that is not an overview, is damaged, or was made from another identity, naming the file. */
#define TILE_OVERVIEW_FILE "overview.bin"
daybake_status tile_overview_identity(const terrain_source *src, char **out, daybake_error *err);
daybake_status tile_overview_save(const char *path, const terrain_overview *ov, const char *identity,
                                  daybake_error *err);
daybake_status tile_overview_load(const char *path, const char *identity, terrain_overview *ov, daybake_error *err);
daybake_status tile_overview_copy(const terrain_overview *from, terrain_overview *to, daybake_error *err);

/* The window of rows [*w0, *w1) that frames first..last of the part need: the strip plus, toward
 * each frame's sun, every row whose terrain can shadow the strip (README "Tiled bakes": the
 * halo), at least 2 rows each side. *worst_frame: the frame with the widest halo (-1 none). */
daybake_status tile_window_rows(const daybake_scene *sc, const terrain_overview *ov, const tile_part *t, int soft,
                                const daybake_sun_frame *frames, int first, int last, int *w0, int *w1,
                                int *worst_frame, int *worst_rows, daybake_error *err);

/* The same from each block row's maximum and minimum (tile_block_rows, malloc'ed), for trying
 * many tiles over one overview. */
daybake_status tile_block_rows(const terrain_overview *ov, float **rowmax, float **rowmin, daybake_error *err);
void tile_window_rows_of(const daybake_scene *sc, const terrain_overview *ov, const float *rowmax, const float *rowmin,
                         const tile_part *t, int soft, const daybake_sun_frame *frames, int first, int last, int *w0,
                         int *w1, int *worst_frame, int *worst_rows);

/* The notice of the process's peak memory at the end of a part. */
void tile_notice_peak(const daybake_bake_options *opt, const tile_part *t);

#endif
