/* The day's sun-hours and direct-irradiation maps, accumulated from the frames the bake traces. */
#ifndef DAYBAKE_SCENE_SUN_HOURS_H
#define DAYBAKE_SCENE_SUN_HOURS_H

#include <stddef.h>
#include "daybake/encode.h"
#include "daybake/error.h"
#include "daybake/sun.h"

typedef struct sun_hours sun_hours;

/* Either path may be NULL (that map is not kept). n = width * height samples. */
daybake_status sun_hours_open(const char *hours_path, const char *irradiation_path, int width, int height,
                              sun_hours **out, daybake_error *err);

/* Adds one frame: a sample is in direct sun for vis[k] * weight_s seconds where slope[k] > 0
 * (facing the sun), and receives vis * slope * dni_wm2 * weight_s of direct energy. Each
 * contribution is rounded to a fixed point (2^-16 s, 2^-20 Wh/m^2) and summed in integers, so the
 * maps are the same bytes whatever order the frames arrive in; safe to call from several threads. */
void sun_hours_add(sun_hours *s, const float *vis, const float *slope, double weight_s, double dni_wm2);

/* Writes the maps as Float32 GeoTIFFs (hours; Wh/m^2) with `geo` (may be NULL) and the given
 * metadata; samples that are holes (NaN in holes_h, may be NULL) get NoData -9999. */
daybake_status sun_hours_write(sun_hours *s, const float *holes_h, const daybake_raster_geo *geo,
                               const char *span_text, daybake_error *err);

/* A part for a merge (a tile, `daybake bake --stage`): the fixed-point sums of rows
 * row0..row0+rows as they stand, so that parts of a day (frame ranges, row strips) add up to the
 * whole day's integers exactly. The file is "DAYBAKE-SUNHOURS 1 WIDTH ROWS HOURS IRRADIATION\n"
 * then the kept int64 arrays, little-endian, row-major; written atomically. */
daybake_status sun_hours_write_partial(const sun_hours *s, int row0, int rows, const char *path, daybake_error *err);

void sun_hours_free(sun_hours *s);

/* The maps of a merge written strip by strip, so that only a strip's sums are held: open takes
 * the whole map's size, whether it has holes (the NoData -9999 declared; sun_hours_write finds it
 * from the samples), georeferencing and span; each strip (rows in order, top to bottom) gets the
 * staged parts that cover it added (sun_hours_strip_add: every part's rows must be the strip's),
 * then sun_hours_strip_write converts them as sun_hours_write does (holes_h: the strip's heights,
 * NaN at holes, may be NULL) and appends them to both files. commit renames the files into place
 * once every row is written; free discards what is not committed. The files are
 * sun_hours_write's bytes. */
typedef struct sun_hours_stream sun_hours_stream;
daybake_status sun_hours_stream_open(const char *hours_path, const char *irradiation_path, int width, int height,
                                     int max_rows, int has_holes, const daybake_raster_geo *geo, const char *span_text,
                                     sun_hours_stream **out, daybake_error *err);
daybake_status sun_hours_strip_begin(sun_hours_stream *s, int row0, int rows, daybake_error *err);
daybake_status sun_hours_strip_add(sun_hours_stream *s, const char *path, daybake_error *err);
daybake_status sun_hours_strip_write(sun_hours_stream *s, const float *holes_h, daybake_error *err);
daybake_status sun_hours_stream_commit(sun_hours_stream *s, daybake_error *err);
void sun_hours_stream_free(sun_hours_stream *s);

/* Seconds frame i of the day's `count` frames stands for: half the time to each neighbour (the
 * trapezoid rule), so the weights of the day sum to its span (0 for a day of one frame). */
double sun_hours_frame_weight(const daybake_sun_frame *frames, int count, int i);

#endif
